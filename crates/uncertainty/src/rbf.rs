//! Gaussian radial-basis-function networks (seed Ch. 4 nomenclature: `n_p` basis functions
//! with centres `c_p`, widths `s_p`, output weights `w_p`; inputs normalised):
//! `f(x) = w_0 + sum_p w_p exp(-||x_n - c_p||^2 / (2 s_p^2))`, `x_n` the input scaled to zero
//! mean and unit variance per component.
//!
//! Centres by k-means (Lloyd's algorithm from a seeded k-means++ start; Arthur &
//! Vassilvitskii, SODA 2007) on the normalised inputs; widths by the common heuristic
//! `s_p = overlap * (mean distance from c_p to its two nearest centres)` (Moody & Darken,
//! Neural Computation 1, 1989), so neighbouring basis functions overlap.

use crate::error::{Result, UncertaintyError};
use serde::{Deserialize, Serialize};

/// A Gaussian RBF network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RbfNetwork {
    /// Input means (normalisation).
    pub mean: Vec<f64>,
    /// Input standard deviations (normalisation).
    pub scale: Vec<f64>,
    /// Centres `c_p` in normalised coordinates, one row per basis function.
    pub centres: Vec<Vec<f64>>,
    /// Widths `s_p`.
    pub widths: Vec<f64>,
    /// Output weights: `weights[0]` is the bias `w_0`, then `w_1..w_np`.
    pub weights: Vec<f64>,
}

/// How to place the basis functions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Number of basis functions `n_p`.
    pub neurons: usize,
    /// Width factor (`s_p = overlap * mean distance to the 2 nearest centres`).
    pub overlap: f64,
    /// Seed of the k-means++ start.
    pub seed: u64,
}

impl Default for Placement {
    fn default() -> Self {
        Placement {
            neurons: 20,
            overlap: 1.0,
            seed: 1,
        }
    }
}

fn dist2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Checks inputs `x` (rows) and targets: finite, consistent, enough, not constant.
pub fn check_data(x: &[Vec<f64>], y: &[f64], neurons: usize) -> Result<usize> {
    if x.len() != y.len() {
        return Err(UncertaintyError::BadData {
            what: format!("{} input rows but {} targets", x.len(), y.len()),
        });
    }
    if x.len() <= neurons {
        return Err(UncertaintyError::NotEnoughData {
            what: format!("{neurons} neurons"),
            needed: neurons + 1,
            have: x.len(),
        });
    }
    let d = x.first().map_or(0, |r| r.len());
    if d == 0 {
        return Err(UncertaintyError::BadData {
            what: "inputs have no columns".into(),
        });
    }
    for (i, r) in x.iter().enumerate() {
        if r.len() != d {
            return Err(UncertaintyError::BadData {
                what: format!("row {i} has {} inputs, row 0 has {d}", r.len()),
            });
        }
        if let Some(j) = r.iter().position(|v| !v.is_finite()) {
            return Err(UncertaintyError::BadData {
                what: format!("input {j} of row {i} is not finite"),
            });
        }
        if !y[i].is_finite() {
            return Err(UncertaintyError::BadData {
                what: format!("target of row {i} is not finite"),
            });
        }
    }
    for j in 0..d {
        let first = x[0][j];
        if x.iter().all(|r| r[j] == first) {
            return Err(UncertaintyError::BadData {
                what: format!("input {j} is constant ({first}): it cannot be normalised"),
            });
        }
    }
    Ok(d)
}

impl RbfNetwork {
    /// Places `n_p` basis functions on the inputs `x` (weights zero).
    pub fn place(x: &[Vec<f64>], y: &[f64], p: &Placement) -> Result<Self> {
        if p.neurons == 0 || p.neurons > 10_000 {
            return Err(UncertaintyError::InvalidParameter {
                field: "neurons".into(),
                value: p.neurons.to_string(),
                allowed: "1..=10000".into(),
            });
        }
        if !(p.overlap > 0.0 && p.overlap <= 100.0) {
            return Err(UncertaintyError::InvalidParameter {
                field: "overlap".into(),
                value: p.overlap.to_string(),
                allowed: "0 < overlap <= 100".into(),
            });
        }
        let d = check_data(x, y, p.neurons)?;
        let n = x.len() as f64;
        let mean: Vec<f64> = (0..d).map(|j| x.iter().map(|r| r[j]).sum::<f64>() / n).collect();
        let scale: Vec<f64> = (0..d)
            .map(|j| (x.iter().map(|r| (r[j] - mean[j]).powi(2)).sum::<f64>() / n).sqrt())
            .collect();
        let xn: Vec<Vec<f64>> = x
            .iter()
            .map(|r| r.iter().enumerate().map(|(j, v)| (v - mean[j]) / scale[j]).collect())
            .collect();
        // k-means++ start.
        let mut rng = lti::rng::Xorshift64::new(p.seed);
        let mut centres = vec![xn[(rng.next_u64() % xn.len() as u64) as usize].clone()];
        let mut best: Vec<f64> = xn.iter().map(|r| dist2(r, &centres[0])).collect();
        while centres.len() < p.neurons {
            let total: f64 = best.iter().sum();
            let mut pick = rng.uniform() * total;
            let mut k = 0;
            while k + 1 < xn.len() && pick > best[k] {
                pick -= best[k];
                k += 1;
            }
            centres.push(xn[k].clone());
            for (b, r) in best.iter_mut().zip(&xn) {
                *b = b.min(dist2(r, centres.last().expect("just pushed")));
            }
        }
        // Lloyd iterations.
        let mut assign = vec![0usize; xn.len()];
        for _ in 0..50 {
            let mut changed = false;
            for (i, r) in xn.iter().enumerate() {
                let k = (0..centres.len())
                    .min_by(|&a, &b| dist2(r, &centres[a]).total_cmp(&dist2(r, &centres[b])))
                    .unwrap_or(0);
                if k != assign[i] {
                    assign[i] = k;
                    changed = true;
                }
            }
            let mut sum = vec![vec![0.0; d]; centres.len()];
            let mut count = vec![0usize; centres.len()];
            for (r, &k) in xn.iter().zip(&assign) {
                count[k] += 1;
                for j in 0..d {
                    sum[k][j] += r[j];
                }
            }
            for k in 0..centres.len() {
                if count[k] > 0 {
                    centres[k] = sum[k].iter().map(|v| v / count[k] as f64).collect();
                }
            }
            if !changed {
                break;
            }
        }
        let widths = (0..centres.len())
            .map(|k| {
                let mut ds: Vec<f64> = (0..centres.len())
                    .filter(|&j| j != k)
                    .map(|j| dist2(&centres[k], &centres[j]).sqrt())
                    .collect();
                ds.sort_by(f64::total_cmp);
                let near = ds.iter().take(2).copied().collect::<Vec<_>>();
                let m = if near.is_empty() {
                    1.0
                } else {
                    near.iter().sum::<f64>() / near.len() as f64
                };
                (p.overlap * m).max(1e-6)
            })
            .collect();
        Ok(RbfNetwork {
            mean,
            scale,
            centres,
            widths,
            weights: vec![0.0; p.neurons + 1],
        })
    }

    /// Checks a network read from a file: consistent lengths (`mean`, `scale` and every
    /// centre of the input dimension, one width per centre, `weights` = centres + 1), positive
    /// finite scales and widths, finite centres and weights of a size a trained network has.
    /// `what` names it in errors.
    pub fn validate(&self, what: &str) -> Result<()> {
        let bad = |field: &str, value: String, allowed: &str| UncertaintyError::InvalidParameter {
            field: format!("{what}.{field}"),
            value,
            allowed: allowed.into(),
        };
        let d = self.mean.len();
        if d == 0 {
            return Err(bad("mean", "[]".into(), "one entry per input"));
        }
        if self.scale.len() != d {
            return Err(bad(
                "scale",
                format!("{} entries", self.scale.len()),
                &format!("{d} (one per input)"),
            ));
        }
        if self.centres.is_empty() {
            return Err(bad("centres", "[]".into(), "at least one basis function"));
        }
        if let Some((k, c)) = self.centres.iter().enumerate().find(|(_, c)| c.len() != d) {
            return Err(bad(
                &format!("centres[{k}]"),
                format!("{} entries", c.len()),
                &format!("{d} (the input dimension)"),
            ));
        }
        if self.widths.len() != self.centres.len() {
            return Err(bad(
                "widths",
                format!("{} entries", self.widths.len()),
                "one per centre",
            ));
        }
        if self.weights.len() != self.centres.len() + 1 {
            return Err(bad(
                "weights",
                format!("{} entries", self.weights.len()),
                "one per centre plus the bias",
            ));
        }
        let positive = |v: &f64| v.is_finite() && *v > 0.0;
        if let Some(v) = self.scale.iter().find(|v| !positive(v)) {
            return Err(bad("scale", v.to_string(), "finite and > 0"));
        }
        if let Some(v) = self.widths.iter().find(|v| !positive(v)) {
            return Err(bad("widths", v.to_string(), "finite and > 0"));
        }
        let finite = |v: &f64| v.is_finite() && v.abs() <= 1e100;
        if let Some(v) = self
            .mean
            .iter()
            .chain(self.centres.iter().flatten())
            .find(|v| !finite(v))
        {
            return Err(bad("mean / centres", v.to_string(), "finite, |v| <= 1e100"));
        }
        if let Some(v) = self.weights.iter().find(|v| !finite(v)) {
            return Err(bad("weights", v.to_string(), "finite, |w| <= 1e100"));
        }
        Ok(())
    }

    /// Number of basis functions.
    pub fn neurons(&self) -> usize {
        self.centres.len()
    }

    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.mean.len()
    }

    /// The regressor `phi(x) = [1, g_1(x), .., g_np(x)]` into `out` (length `n_p + 1`).
    pub fn features(&self, x: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
        for (k, (c, s)) in self.centres.iter().zip(&self.widths).enumerate() {
            let mut r2 = 0.0;
            for j in 0..x.len() {
                let z = (x[j] - self.mean[j]) / self.scale[j] - c[j];
                r2 += z * z;
            }
            out[k + 1] = (-r2 / (2.0 * s * s)).exp();
        }
    }

    /// The network output at `x`.
    pub fn predict(&self, x: &[f64]) -> f64 {
        let mut phi = vec![0.0; self.neurons() + 1];
        self.features(x, &mut phi);
        phi.iter().zip(&self.weights).map(|(a, b)| a * b).sum()
    }
}
