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
use super::location_scale::{checked_calibration_runs, split_and_locate, RunSplit};
use super::StudyOptions;
use crate::error::Result;
use serde::Serialize;
use uncertainty::cin::{Calibration, Cin};

/// Grid frequencies per neuron of the residual CIN by default (32 neurons on the rig's
/// 94-point grid). Measured on the rig against the largest of 100 fresh runs (300 training
/// runs), bound excess max additive / multiplicative, analytic and FE model: 47 neurons (one
/// per two points) 4.49 / 2.61 and 4.23 / 5.06 dB; 32 (one per three) 3.56 / 2.34 and 3.59 /
/// 4.08 dB; 20 neurons 3.87 / 3.06 and 3.60 / 4.34 dB; 12 neurons 3.63 / 3.47 and 4.61 /
/// 4.53 dB. The spread varies slowly with frequency; more neurons fit its noise.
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
    /// The CIN's inputs after `log10 f` (over speed: the speed coordinate; else none).
    pub extra: Vec<f64>,
}

impl ResidualCin {
    /// `(raw, calibrated)` upper bounds of `log10 e` at grid point `i` (frequency `f`).
    pub fn upper(&self, i: usize, f: f64) -> (f64, f64) {
        let mut x = Vec::with_capacity(1 + self.extra.len());
        x.push(f.log10());
        x.extend_from_slice(&self.extra);
        let m = self.location[i];
        (m + self.cin.raw_bounds(&x).1, m + self.cin.bounds(&x).1)
    }
}

/// The residual CIN's points of `runs` of `samples` about `location`: input `log10 f`
/// followed by `extra`, target `log10 e - m(f)`; appended to `(x, y)`.
pub(crate) fn residual_points(
    (samples, freqs, location): (&[Vec<f64>], &[f64], &[f64]),
    runs: std::ops::Range<usize>,
    extra: &[f64],
    (x, y): (&mut Vec<Vec<f64>>, &mut Vec<f64>),
) {
    for r in runs {
        for (i, f) in freqs.iter().enumerate() {
            let mut row = vec![f.log10()];
            row.extend_from_slice(extra);
            x.push(row);
            y.push(samples[r][i].max(1e-300).log10() - location[i]);
        }
    }
}

/// The normalised scores of `(x, y)` under `cin`, calibrated to `opt.quantile` in Mondrian
/// bands over `log10 f` (the first input).
pub(crate) fn calibrate_on(cin: &mut Cin, x: &[Vec<f64>], y: &[f64], opt: &StudyOptions) -> Result<()> {
    let keys: Vec<f64> = x.iter().map(|r| r[0]).collect();
    let scores: Vec<f64> = x.iter().zip(y).map(|(r, t)| cin.score(r, *t)).collect();
    cin.calibration = Some(Calibration::fit(&keys, &scores, opt.quantile, true, opt.bands)?);
    Ok(())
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
    let RunSplit { fit, cal, location, .. } = split_and_locate(samples, freqs.len(), train_runs, opt)?;
    let data = (samples, freqs, location.as_slice());
    let (mut x, mut y) = (Vec::new(), Vec::new());
    residual_points(data, 0..fit, &[], (&mut x, &mut y));
    let mut cin = train_spread_cin(&x, &y, neurons, opt)?;
    let (mut xc, mut yc) = (Vec::new(), Vec::new());
    residual_points(data, fit..train_runs, &[], (&mut xc, &mut yc));
    calibrate_on(&mut cin, &xc, &yc, opt)?;
    Ok(ResidualCin {
        location,
        cin,
        runs: (fit, cal),
        extra: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::DesignModel;

    use crate::uncertainty::synthetic::{coverage, runs as synthetic_runs, Synthetic};

    /// The synthetic runs with a spread that varies smoothly 4x over the grid (what the
    /// network is for).
    fn runs(n: usize, seed: u64) -> Synthetic {
        synthetic_runs(n, seed, |i| {
            0.01 + 0.03 * (std::f64::consts::PI * i as f64 / 59.0).sin()
        })
    }

    #[test]
    fn residual_cin_covers_fresh_runs_at_the_promised_rate_and_keeps_a_narrow_peak() {
        let (freqs, mut samples, truth) = runs(40, 3);
        samples.extend(runs(400, 4).1);
        let opt = StudyOptions {
            runs: samples.len(),
            ..crate::uncertainty::report_options(DesignModel::Analytic)
        };
        // 40 training runs: 23 fit, 17 calibrate (999 scores need 17 runs of 60 points).
        let b = fit_residual_cin(&samples, &freqs, 40, 20, &opt).unwrap();
        assert_eq!(b.runs, (23, 17));
        // Conformal: coverage >= 0.999 in expectation over calibration draws; one calibration
        // set's realised coverage has a standard deviation of about sqrt(q (1 - q) / 999) =
        // 0.001, so the limit is two of those below.
        let cov = coverage(&samples[40..], &freqs, |i, f| b.upper(i, f).1);
        assert!(cov >= 0.997, "coverage {cov}");
        // At the peak and away from it the bound is near the true 0.999 quantile (m + 3.09 s):
        // the location carries the peak, which a network on log10 e smooths over.
        // Measured 0.012-0.034 decades; the limit, 0.05 decades, is 1 dB.
        for i in [10, 30, 50] {
            let (m, s) = truth[i];
            let excess = b.upper(i, freqs[i]).1 - (m + 3.09 * s);
            eprintln!("point {i}: bound - true quantile = {excess:.4} decades");
            assert!(
                excess.abs() < 0.05,
                "point {i}: bound - true quantile = {excess} decades"
            );
        }
    }
}
