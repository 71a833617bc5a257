//! Training the output weights of an RBF network for a cost (seed Ch. 4, Appendices D-E).
//!
//! Costs on the error `e = y - f(x)`:
//! - quadratic `e^2 / 2`: the minimiser of the expected cost is the conditional mean
//!   (Appendix D; Bayes estimation);
//! - asymmetric bilinear `c1 e` for `e >= 0`, `-c2 e` for `e < 0` (the "pinball" or
//!   check loss): the minimiser is the conditional quantile of order `q = c1 / (c1 + c2)`
//!   (Appendix E; Koenker & Bassett, Econometrica 46, 1978).
//!
//! Online training (the seed's form) is stochastic gradient descent sample by sample,
//! `w += eta_k (-dC/de) phi(x)`, with the schedule `eta_k = eta_0 / (1 + k / tau)`; with a
//! fixed `eta` the weights form a Markov chain whose stationary distribution concentrates
//! around the optimum as `eta` shrinks (Appendix E.2). Batch training minimises the empirical
//! cost exactly: regularised least squares for the quadratic cost, and for the bilinear cost
//! the linear program `min sum c1 u_i + c2 v_i  s.t.  Phi w + u - v = y, u, v >= 0`
//! (Koenker & Bassett 1978), solved by Clarabel's interior-point method (Goulart & Chen,
//! arXiv:2405.12762, 2024).

use crate::error::{Result, UncertaintyError};
use crate::rbf::RbfNetwork;
use lti::conic::{Cone, ConicProgram, ConicSettings};
use serde::{Deserialize, Serialize};

/// A training cost.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Cost {
    /// `e^2 / 2`: the conditional mean.
    Quadratic,
    /// `c1 e` (e >= 0), `-c2 e` (e < 0): the conditional quantile `c1 / (c1 + c2)`.
    Bilinear {
        /// Penalty on positive errors (target above the output).
        c1: f64,
        /// Penalty on negative errors.
        c2: f64,
    },
}

impl Cost {
    /// The bilinear cost for quantile `q` (`c1 = q`, `c2 = 1 - q`).
    pub fn quantile(q: f64) -> Result<Self> {
        if !(q > 0.0 && q < 1.0) {
            return Err(UncertaintyError::InvalidParameter {
                field: "quantile".into(),
                value: q.to_string(),
                allowed: "0 < q < 1".into(),
            });
        }
        Ok(Cost::Bilinear { c1: q, c2: 1.0 - q })
    }

    /// `-dC/de` at error `e` (a subgradient for the bilinear cost).
    #[inline]
    pub fn descent(&self, e: f64) -> f64 {
        match *self {
            Cost::Quadratic => e,
            Cost::Bilinear { c1, c2 } => {
                if e > 0.0 {
                    c1
                } else if e < 0.0 {
                    -c2
                } else {
                    0.0
                }
            }
        }
    }

    /// The cost of error `e`.
    pub fn value(&self, e: f64) -> f64 {
        match *self {
            Cost::Quadratic => 0.5 * e * e,
            Cost::Bilinear { c1, c2 } => {
                if e >= 0.0 {
                    c1 * e
                } else {
                    -c2 * e
                }
            }
        }
    }

    fn check(&self) -> Result<()> {
        if let Cost::Bilinear { c1, c2 } = *self {
            if !(c1 > 0.0 && c2 > 0.0 && c1.is_finite() && c2.is_finite()) {
                return Err(UncertaintyError::InvalidParameter {
                    field: "bilinear cost".into(),
                    value: format!("c1 = {c1}, c2 = {c2}"),
                    allowed: "c1, c2 > 0".into(),
                });
            }
        }
        Ok(())
    }
}

/// Online training schedule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Online {
    /// Initial learning rate `eta_0`.
    pub eta0: f64,
    /// Decay constant `tau` (samples); infinite = fixed rate.
    pub tau: f64,
    /// Passes over the data.
    pub epochs: usize,
    /// Seed of the sample order.
    pub seed: u64,
}

fn design(net: &RbfNetwork, x: &[Vec<f64>]) -> Vec<Vec<f64>> {
    x.iter()
        .map(|r| {
            let mut phi = vec![0.0; net.neurons() + 1];
            net.features(r, &mut phi);
            phi
        })
        .collect()
}

/// Trains sample by sample; calls `trace(k, weights)` after every update (for the
/// stationary-distribution study), returns the final weights in the network.
pub fn train_online(
    net: &mut RbfNetwork,
    x: &[Vec<f64>],
    y: &[f64],
    cost: Cost,
    sched: &Online,
    mut trace: impl FnMut(usize, &[f64]),
) -> Result<()> {
    cost.check()?;
    if !(sched.eta0 > 0.0 && sched.eta0.is_finite() && sched.tau > 0.0 && sched.epochs >= 1) {
        return Err(UncertaintyError::InvalidParameter {
            field: "online schedule".into(),
            value: format!("{sched:?}"),
            allowed: "eta0 > 0, tau > 0, epochs >= 1".into(),
        });
    }
    crate::rbf::check_data(x, y, net.neurons())?;
    let phis = design(net, x);
    let mut rng = lti::rng::Xorshift64::new(sched.seed);
    let mut k = 0usize;
    for _ in 0..sched.epochs {
        for _ in 0..x.len() {
            let i = (rng.next_u64() % x.len() as u64) as usize;
            let phi = &phis[i];
            let f: f64 = phi.iter().zip(&net.weights).map(|(a, b)| a * b).sum();
            let eta = sched.eta0 / (1.0 + k as f64 / sched.tau);
            let g = eta * cost.descent(y[i] - f);
            for (w, p) in net.weights.iter_mut().zip(phi) {
                *w += g * p;
            }
            k += 1;
            trace(k, &net.weights);
        }
    }
    Ok(())
}

/// Batch training: exact minimiser of the empirical cost (plus `ridge ||w||^2 / 2` for the
/// quadratic cost).
pub fn train_batch(net: &mut RbfNetwork, x: &[Vec<f64>], y: &[f64], cost: Cost, ridge: f64) -> Result<()> {
    cost.check()?;
    crate::rbf::check_data(x, y, net.neurons())?;
    let phis = design(net, x);
    let (n, m) = (x.len(), net.neurons() + 1);
    match cost {
        Cost::Quadratic => {
            if !(ridge >= 0.0 && ridge.is_finite()) {
                return Err(UncertaintyError::InvalidParameter {
                    field: "ridge".into(),
                    value: ridge.to_string(),
                    allowed: ">= 0".into(),
                });
            }
            // [Phi; sqrt(ridge) I] w ~ [y; 0] by QR.
            let a = lti::Mat::from_fn(n + m, m, |i, j| {
                if i < n {
                    phis[i][j]
                } else if i - n == j {
                    ridge.sqrt()
                } else {
                    0.0
                }
            });
            let b = lti::Mat::from_fn(n + m, 1, |i, _| if i < n { y[i] } else { 0.0 });
            let w = lti::matrix::least_squares("RBF least squares", a.as_ref(), b.as_ref())?;
            net.weights = (0..m).map(|j| w[(j, 0)]).collect();
        }
        Cost::Bilinear { c1, c2 } => {
            // Variables [w (m, free); u (n >= 0); v (n >= 0)].
            let nv = m + 2 * n;
            let mut q = vec![0.0; nv];
            q[m..m + n].iter_mut().for_each(|v| *v = c1);
            q[m + n..].iter_mut().for_each(|v| *v = c2);
            // Rows 0..n: Phi w + u - v = y (zero cone); rows n..3n: -u <= 0, -v <= 0.
            let mut lp = ConicProgram::new(nv);
            for (k, qk) in q.iter().enumerate() {
                lp.set_objective(k, *qk)?;
            }
            let mut eq = Vec::with_capacity(n * (m + 2));
            for (i, phi) in phis.iter().enumerate() {
                eq.extend(phi.iter().enumerate().map(|(j, p)| (i, j, *p)));
                eq.push((i, m + i, 1.0));
                eq.push((i, m + n + i, -1.0));
            }
            lp.add_block(Cone::Zero(n), &eq, y)?;
            let signs: Vec<(usize, usize, f64)> = (0..2 * n).map(|i| (i, m + i, -1.0)).collect();
            lp.add_block(Cone::Nonnegative(2 * n), &signs, &vec![0.0; 2 * n])?;
            // Reduced accuracy is accepted with small residuals: the quantile of the trained
            // network is what the calibration step measures and corrects.
            let sol = lp
                .solve("quantile LP", &ConicSettings::default())?
                .solved_within("quantile LP", 1e-6)?;
            net.weights = sol.x[..m].to_vec();
        }
    }
    Ok(())
}

/// Mean cost of the network on a data set.
pub fn mean_cost(net: &RbfNetwork, x: &[Vec<f64>], y: &[f64], cost: Cost) -> f64 {
    x.iter()
        .zip(y)
        .map(|(r, t)| cost.value(t - net.predict(r)))
        .sum::<f64>()
        / x.len().max(1) as f64
}
