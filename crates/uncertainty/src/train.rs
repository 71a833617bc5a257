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
//! (Koenker & Bassett 1978). It is solved in its dual form, `max y^T d  s.t.  Phi^T d = 0,
//! -c2 <= d <= c1`, by the Frisch-Newton interior point (Portnoy & Koenker, Statistical
//! Science 12, 1997; [`lti::lp::solve_bounded_lp`]), whose Newton systems are `m x m` for
//! `m` weights; the network weights are the multipliers of `Phi^T d = 0`. Clarabel's
//! interior-point method (Goulart & Chen, arXiv:2405.12762, 2024) on the primal LP is the
//! fallback for a program the dual method does not finish.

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
            net.weights = match quantile_dual(&phis, y, c1, c2) {
                Ok(w) => w,
                Err(_) => quantile_primal(&phis, y, c1, c2)?,
            };
        }
    }
    Ok(())
}

/// The bilinear-cost weights from the dual LP with `x = d + c2` in `[0, c1 + c2]`:
/// `min -y^T x  s.t.  Phi^T x = c2 Phi^T 1`, started at `x = c2 1` (feasible and interior);
/// the weights are minus the multipliers of the equality (Portnoy & Koenker 1997, Sec. 3).
fn quantile_dual(phis: &[Vec<f64>], y: &[f64], c1: f64, c2: f64) -> Result<Vec<f64>> {
    let m = phis.first().map_or(0, Vec::len);
    let at: Vec<f64> = phis.iter().flatten().copied().collect();
    let mut b = vec![0.0; m];
    for phi in phis {
        b.iter_mut().zip(phi).for_each(|(bk, p)| *bk += c2 * p);
    }
    let cost: Vec<f64> = y.iter().map(|v| -v).collect();
    let (upper, start) = (vec![c1 + c2; y.len()], vec![c2; y.len()]);
    let sol = lti::lp::solve_bounded_lp("quantile LP (dual)", &cost, &at, &b, &upper, Some(&start))?;
    Ok(sol.y.iter().map(|v| -v).collect())
}

/// The bilinear-cost weights from the primal LP by the conic solver (the fallback).
fn quantile_primal(phis: &[Vec<f64>], y: &[f64], c1: f64, c2: f64) -> Result<Vec<f64>> {
    let (n, m) = (y.len(), phis.first().map_or(0, Vec::len));
    // Variables [w (m, free); u (n >= 0); v (n >= 0)].
    let nv = m + 2 * n;
    let mut lp = ConicProgram::new(nv);
    for k in m..nv {
        lp.set_objective(k, if k < m + n { c1 } else { c2 })?;
    }
    // Rows 0..n: Phi w + u - v = y (zero cone); rows n..3n: -u <= 0, -v <= 0.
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
    Ok(sol.x[..m].to_vec())
}

/// Mean cost of the network on a data set.
pub fn mean_cost(net: &RbfNetwork, x: &[Vec<f64>], y: &[f64], cost: Cost) -> f64 {
    x.iter()
        .zip(y)
        .map(|(r, t)| cost.value(t - net.predict(r)))
        .sum::<f64>()
        / x.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::{quantile_dual, quantile_primal, Cost};
    use crate::rbf::{Placement, RbfNetwork};

    /// The dual (Frisch-Newton) and the primal (conic) quantile LPs reach the same empirical
    /// cost on heteroscedastic, skewed data, at the quantiles the CINs train.
    #[test]
    fn the_dual_quantile_lp_reaches_the_primal_optimum() {
        let mut r = lti::rng::Xorshift64::new(9);
        let x: Vec<Vec<f64>> = (0..1500).map(|_| vec![10.0 * r.uniform()]).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|v| v[0].sin() + (0.1 + 0.1 * v[0]) * r.normal().exp())
            .collect();
        let place = Placement {
            neurons: 12,
            overlap: 1.0,
            seed: 1,
        };
        let net = RbfNetwork::place(&x, &y, &place).unwrap();
        let phis = super::design(&net, &x);
        for q in [0.01, 0.5, 0.95, 0.999] {
            let cost = Cost::quantile(q).unwrap();
            let mean = |w: &[f64]| {
                let mut n = net.clone();
                n.weights = w.to_vec();
                super::mean_cost(&n, &x, &y, cost)
            };
            let dual = mean(&quantile_dual(&phis, &y, q, 1.0 - q).unwrap());
            let primal = mean(&quantile_primal(&phis, &y, q, 1.0 - q).unwrap());
            assert!(
                (dual - primal).abs() <= 1e-6 * primal.abs().max(1e-3),
                "Koenker & Bassett LP at q = {q}: dual {dual} vs primal {primal}"
            );
        }
    }
}
