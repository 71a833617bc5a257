//! The CIN's convergence claims on synthetic data with a known conditional distribution
//! (`y = sin x + (0.1 + 0.1 x) eps`, seed Ch. 4 and App. E): quantile recovery raw and
//! calibrated, and the stationary distribution of online training at two learning rates
//! (App. E.2).

use crate::error::Result;
use uncertainty::cin::{Cin, CinSpec, Training};
use uncertainty::rbf::{Placement, RbfNetwork};
use uncertainty::train::{train_batch, train_online, Cost, Online};

/// Standard-normal quantiles used below: z(0.95), z(0.999).
const Z_095: f64 = 1.644_853_626_951_472_2;
const Z_0999: f64 = 3.090_232_306_167_813;

/// One quantile-recovery experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct RecoveryRow {
    /// Target quantile.
    pub quantile: f64,
    /// Whether the bound is a 0.95 network calibrated to the target (else trained directly).
    pub calibrated: bool,
    /// Coverage of the raw network on fresh data.
    pub raw_coverage: f64,
    /// Coverage of the final bound on fresh data.
    pub coverage: f64,
    /// Mean absolute distance to the true quantile on fresh data.
    pub mae: f64,
    /// Training time in this run (s).
    pub train_s: f64,
}

/// The weight histogram of online training at one learning rate.
#[derive(Debug, Clone, PartialEq)]
pub struct StationaryHistogram {
    /// Learning rate.
    pub eta: f64,
    /// `(bin centre, fraction of samples)`.
    pub bins: Vec<(f64, f64)>,
    /// Standard deviation of the weight after burn-in.
    pub spread: f64,
}

/// The synthetic study's results.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticStudy {
    /// Quantile recovery.
    pub recovery: Vec<RecoveryRow>,
    /// Online training at two fixed learning rates.
    pub histograms: Vec<StationaryHistogram>,
    /// The LP optimum of the tracked weight.
    pub lp_weight: f64,
}

/// Samples of `y = sin x + (0.1 + 0.1 x) eps`, `x` uniform on [0, 10].
pub fn data(n: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut r = lti::rng::Xorshift64::new(seed);
    let x: Vec<Vec<f64>> = (0..n).map(|_| vec![10.0 * r.uniform()]).collect();
    let y: Vec<f64> = x.iter().map(|v| v[0].sin() + (0.1 + 0.1 * v[0]) * r.normal()).collect();
    (x, y)
}

/// Runs the synthetic study (5000 training points, 2e4 fresh points).
pub fn run() -> Result<SyntheticStudy> {
    let (x, y) = data(5000, 1);
    let (xf, yf) = data(20_000, 2);
    let mut recovery = Vec::new();
    for (q, z, train_q) in [
        (0.5, 0.0, 0.5),
        (0.95, Z_095, 0.95),
        (0.999, Z_0999, 0.999),
        (0.999, Z_0999, 0.95),
    ] {
        let calibrated = train_q != q;
        let spec = CinSpec {
            lower_q: None,
            upper_q: Some(train_q),
            placement: Placement {
                neurons: if calibrated { 12 } else { 20 },
                overlap: 1.0,
                seed: 1,
            },
            training: Training::Batch,
            calibrate: if calibrated { 0.3 } else { 0.0 },
            normalised: calibrated,
            target: Some(q),
            bands: 1,
            seed: 3,
        };
        let t0 = std::time::Instant::now();
        let cin = Cin::train(&x, &y, &spec)?;
        let train_s = t0.elapsed().as_secs_f64();
        let truth = |v: f64| v.sin() + (0.1 + 0.1 * v) * z;
        let mae = xf.iter().map(|v| (cin.bounds(v).1 - truth(v[0])).abs()).sum::<f64>() / xf.len() as f64;
        let raw = xf.iter().zip(&yf).filter(|(v, t)| **t <= cin.raw_bounds(v).1).count() as f64 / xf.len() as f64;
        recovery.push(RecoveryRow {
            quantile: q,
            calibrated,
            raw_coverage: raw,
            coverage: cin.coverage(&xf, &yf),
            mae,
            train_s,
        });
    }
    let (xs, ys) = data(4000, 3);
    let cost = Cost::quantile(0.9)?;
    let mut lp = RbfNetwork::place(
        &xs,
        &ys,
        &Placement {
            neurons: 10,
            overlap: 1.0,
            seed: 1,
        },
    )?;
    train_batch(&mut lp, &xs, &ys, cost, 0.0)?;
    let mut histograms = Vec::new();
    for eta in [0.02, 0.005] {
        let mut net = lp.clone();
        let mut w = Vec::new();
        let online = Online {
            eta0: eta,
            tau: f64::INFINITY,
            epochs: 40,
            seed: 2,
        };
        train_online(&mut net, &xs, &ys, cost, &online, |k, wt| {
            if k > 40_000 && k % 50 == 0 {
                w.push(wt[1]);
            }
        })?;
        let mean = w.iter().sum::<f64>() / w.len() as f64;
        let spread = (w.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / w.len() as f64).sqrt();
        let (lo, hi) = (lp.weights[1] - 0.2, lp.weights[1] + 0.2);
        let nbins = 40;
        let mut counts = vec![0usize; nbins];
        for v in &w {
            let b = (((v - lo) / (hi - lo)) * nbins as f64).floor();
            if b >= 0.0 && (b as usize) < nbins {
                counts[b as usize] += 1;
            }
        }
        let bins = counts
            .iter()
            .enumerate()
            .map(|(b, c)| {
                (
                    lo + (b as f64 + 0.5) * (hi - lo) / nbins as f64,
                    *c as f64 / w.len() as f64,
                )
            })
            .collect();
        histograms.push(StationaryHistogram { eta, bins, spread });
    }
    Ok(SyntheticStudy {
        recovery,
        histograms,
        lp_weight: lp.weights[1],
    })
}
