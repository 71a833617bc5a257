//! The CIN bound of the model error (`--estimator cin`) when the runs allow whole-run
//! calibration: the error's location `m(f)` per grid frequency (the mean of `log10 e` over
//! the fitting runs, as in [`super::location_scale`]), a CIN over `log10 f` on the residuals
//! `log10 e - m(f)` of the same runs (the seed's network, Ch. 4: a 0.95 upper network and a
//! median network whose difference is the spread), and normalised split-conformal calibration
//! (Lei et al., JASA 113, 2018, Sec. 5.2) of the residual scores from whole runs that neither
//! fitted `m` nor trained the networks, in Mondrian frequency bands when the scores allow.
//! The bound is `m(f) + hi(f) + c(f) (hi(f) - med(f))`.
//!
//! Why not the CIN on `log10 e` itself: its networks smooth over the narrow bending-mode
//! peaks (a peak a few grid points wide against one neuron per two points), so the scores
//! at the peaks set the band's correction and the bound sits up to 15 dB above the largest
//! fresh run elsewhere in the band. The location carries the peaks; the networks carry the
//! spread, which varies slowly with frequency. Why whole runs calibrate: the points of one
//! run are correlated over frequency, so calibration points drawn from the training runs
//! (the CIN's own point split) are not exchangeable with a fresh run's (measured on the FE
//! model against 400 fresh runs: coverage 0.9957-0.9967 with a point split).
//! Guarantee: as the location-scale bound's, per band, under exchangeable runs.

use super::bound::train_spread_cin;
use super::location_scale::{checked_calibration_runs, location_and_scale};
use super::StudyOptions;
use crate::error::Result;
use serde::Serialize;
use uncertainty::cin::{Calibration, Cin};

/// Grid frequencies per neuron of the residual CIN by default (20 on the rig's 60-point
/// grid). Measured on the rig against the largest of 100 fresh runs (300 training runs),
/// bound excess max additive / multiplicative, analytic and FE model: one neuron per two
/// points 4.49 / 2.61 and 4.23 / 5.06 dB; per three 3.87 / 3.06 and 3.60 / 4.34 dB; 12
/// neurons 3.63 / 3.47 and 4.61 / 4.53 dB. The spread varies slowly with frequency; more
/// neurons fit its noise.
pub const RESIDUAL_POINTS_PER_NEURON: usize = 3;

/// The fitted bound (`log10` units).
#[derive(Debug, Clone, Serialize)]
pub struct ResidualCin {
    /// `m(f)` on the grid.
    pub location: Vec<f64>,
    /// The CIN on the residuals (calibrated).
    pub cin: Cin,
    /// Runs that fitted `m` and trained the CIN, and runs that calibrated.
    pub runs: (usize, usize),
}

impl ResidualCin {
    /// `(raw, calibrated)` upper bounds of `log10 e` at grid point `i` (frequency `f`).
    pub fn upper(&self, i: usize, f: f64) -> (f64, f64) {
        let x = [f.log10()];
        let m = self.location[i];
        (m + self.cin.raw_bounds(&x).1, m + self.cin.bounds(&x).1)
    }
}

/// Whether `train_runs` runs of `nf` grid frequencies allow whole-run calibration at
/// `opt.quantile` (the same run counts as the location-scale bound).
pub fn whole_run_calibration_possible(opt: &StudyOptions, nf: usize, train_runs: usize) -> bool {
    checked_calibration_runs(opt, nf, train_runs).is_ok()
}

/// Fits the bound on the first `train_runs` runs of `samples` (per run, per grid frequency)
/// with `neurons` basis functions; too few runs for whole-run calibration are refused naming
/// `runs`.
pub fn fit_residual_cin(
    samples: &[Vec<f64>],
    freqs: &[f64],
    train_runs: usize,
    neurons: usize,
    opt: &StudyOptions,
) -> Result<ResidualCin> {
    let nf = freqs.len();
    let cal = checked_calibration_runs(opt, nf, train_runs)?;
    let fit = train_runs - cal;
    let (location, _) = location_and_scale(samples, nf, fit);
    let residuals = |runs: std::ops::Range<usize>| {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for r in runs {
            for (i, f) in freqs.iter().enumerate() {
                x.push(vec![f.log10()]);
                y.push(samples[r][i].max(1e-300).log10() - location[i]);
            }
        }
        (x, y)
    };
    let (x, y) = residuals(0..fit);
    let mut cin = train_spread_cin(&x, &y, neurons, opt)?;
    let (xc, yc) = residuals(fit..train_runs);
    let keys: Vec<f64> = xc.iter().map(|r| r[0]).collect();
    let scores: Vec<f64> = xc.iter().zip(&yc).map(|(r, t)| cin.score(r, *t)).collect();
    cin.calibration = Some(Calibration::fit(&keys, &scores, opt.quantile, true, opt.bands)?);
    Ok(ResidualCin {
        location,
        cin,
        runs: (fit, cal),
    })
}
