//! A location-scale bound per grid frequency, the alternative to the CIN over `log10 f`
//! (`--estimator location-scale`): at every grid frequency the mean `m(f)` and standard
//! deviation of `log10 e` over the fitting runs, the scale `s(f)` the largest deviation of
//! the frequency and its two grid neighbours (a deviation estimated from some twenty runs is
//! itself uncertain by ~16 %, and an underestimate at one frequency would dominate the pooled
//! scores), floored at a quarter of the median; then normalised split-conformal calibration
//! (Lei et al., JASA 113, 2018, Sec. 5.2) of the scores `(log10 e - m(f)) / s(f)` from runs
//! that did not fit `m` and `s` (a run split, not a point split: the points of one run are
//! correlated over frequency), in Mondrian frequency bands when the scores allow. The bound
//! is `m(f) + c(f) s(f)`: it follows the narrow bending-mode peaks that the RBF networks
//! smooth over, because nothing is shared between frequencies except the calibration.
//! Guarantee: as the CIN's, per band, under exchangeable runs.
//!
//! Measured on the rig (analytic model, 30 training runs, 19 fit and 11 calibrate), against
//! the largest of 400 fresh runs: bound excess median 0.18 / max 3.38 dB (additive), 0.13 /
//! 3.91 dB (multiplicative), held-out coverage 0.9988 / 0.9986; without the neighbour
//! maximum: max 4.75 / 8.72 dB. Against the 10 held-out runs of a 40-run study: max 6.0 /
//! 7.2 dB, the point-split CIN on the same runs 14.8 / 15.1 dB and the residual CIN
//! ([`super::residual_cin`]) 11.5 / 8.5 dB.

use super::{median_max, StudyOptions};
use crate::error::{Result, StudyError};
use serde::Serialize;
use uncertainty::cin::Calibration;
use uncertainty::conformal::needed_scores;

/// Gaussian 0.95 quantile: the raw (uncalibrated) bound is `m + 1.645 s`, the analogue of the
/// CIN's raw 0.95 network.
const RAW_Z: f64 = 1.645;
/// Fewest runs that fit the location and scale.
pub const MIN_FIT_RUNS: usize = 5;

/// The fitted per-frequency bound (`log10` units).
#[derive(Debug, Clone, Serialize)]
pub struct LocationScale {
    /// `m(f)` on the grid.
    pub location: Vec<f64>,
    /// `s(f)` on the grid.
    pub scale: Vec<f64>,
    /// The conformal calibration (bands over `log10 f`).
    pub calibration: Calibration,
    /// Runs that fitted `m, s` and runs that calibrated.
    pub runs: (usize, usize),
}

impl LocationScale {
    /// `(raw, calibrated)` upper bounds of `log10 e` at grid point `i` (frequency `f`).
    pub fn upper(&self, i: usize, f: f64) -> (f64, f64) {
        let (m, s) = (self.location[i], self.scale[i]);
        (m + RAW_Z * s, m + self.calibration.correction_at(f.log10()) * s)
    }
}

/// Calibration runs the location-scale bound needs at `quantile` on `points` grid points:
/// enough scores for the quantile, and at least three tenths of the training runs.
pub fn location_scale_calibration_runs(quantile: f64, points: usize, train_runs: usize) -> usize {
    needed_scores(quantile).div_ceil(points.max(1)).max(3 * train_runs / 10)
}

/// The calibration runs of a location-scale bound of `nf` grid frequencies on `train_runs`
/// training runs; too few runs for whole calibration runs and [`MIN_FIT_RUNS`] fitting runs
/// are refused naming `runs`.
pub(crate) fn checked_calibration_runs(opt: &StudyOptions, nf: usize, train_runs: usize) -> Result<usize> {
    let cal = location_scale_calibration_runs(opt.quantile, nf, train_runs);
    if train_runs < cal + MIN_FIT_RUNS {
        let total = (4 * (cal + MIN_FIT_RUNS)).div_ceil(3);
        return Err(StudyError::invalid(
            "runs",
            opt.runs,
            format!(
                "at least {total} for a bound calibrated on whole runs at {} ({cal} calibration runs of {nf} frequencies \
                 and {MIN_FIT_RUNS} fitting runs, a quarter held out)",
                opt.quantile
            ),
        ));
    }
    Ok(cal)
}

/// `log10` of a sample (floored at the smallest positive double).
fn lg(v: f64) -> f64 {
    v.max(1e-300).log10()
}

/// `(m, s)` per grid frequency from runs `0..fit` of `samples`: the mean and the
/// neighbour-maximum standard deviation of `log10 e`, floored at a quarter of the median.
fn location_and_scale(samples: &[Vec<f64>], nf: usize, fit: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut location, mut sd) = (vec![0.0; nf], vec![0.0; nf]);
    for i in 0..nf {
        let m = (0..fit).map(|r| lg(samples[r][i])).sum::<f64>() / fit as f64;
        let v = (0..fit).map(|r| (lg(samples[r][i]) - m).powi(2)).sum::<f64>() / (fit - 1) as f64;
        location[i] = m;
        sd[i] = v.sqrt();
    }
    let floor = 0.25 * median_max(&sd).0;
    let scale = (0..nf)
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(1), (i + 1).min(nf - 1));
            sd[lo..=hi].iter().copied().fold(floor, f64::max).max(1e-12)
        })
        .collect();
    (location, scale)
}

/// The run split of a bound calibrated on whole runs and the location and scale of its
/// fitting runs ([`split_and_locate`]).
pub(crate) struct RunSplit {
    /// Runs that fit (the first ones).
    pub fit: usize,
    /// Runs that calibrate (the next ones).
    pub cal: usize,
    /// `m(f)` of the fitting runs ([`location_and_scale`]).
    pub location: Vec<f64>,
    /// `s(f)` of the fitting runs.
    pub scale: Vec<f64>,
}

/// Splits the first `train_runs` runs of `samples` (on `nf` grid frequencies) into fitting
/// and calibration runs ([`checked_calibration_runs`]) and fits the location and scale.
pub(crate) fn split_and_locate(
    samples: &[Vec<f64>],
    nf: usize,
    train_runs: usize,
    opt: &StudyOptions,
) -> Result<RunSplit> {
    let cal = checked_calibration_runs(opt, nf, train_runs)?;
    let fit = train_runs - cal;
    let (location, scale) = location_and_scale(samples, nf, fit);
    Ok(RunSplit {
        fit,
        cal,
        location,
        scale,
    })
}

/// Appends the normalised scores `(log10 e - m) / s` of `runs` of `samples` to `scores`,
/// keyed by `log10 f` in `keys`.
fn push_scores(
    samples: &[Vec<f64>],
    freqs: &[f64],
    runs: std::ops::Range<usize>,
    (location, scale): (&[f64], &[f64]),
    keys: &mut Vec<f64>,
    scores: &mut Vec<f64>,
) {
    for r in runs {
        for (i, f) in freqs.iter().enumerate() {
            keys.push(f.log10());
            scores.push((lg(samples[r][i]) - location[i]) / scale[i]);
        }
    }
}

/// Fits the bound on the first `train_runs` runs of `samples` (per run, per grid frequency).
pub fn fit_location_scale(
    samples: &[Vec<f64>],
    freqs: &[f64],
    train_runs: usize,
    opt: &StudyOptions,
) -> Result<LocationScale> {
    let RunSplit {
        fit,
        cal,
        location,
        scale,
    } = split_and_locate(samples, freqs.len(), train_runs, opt)?;
    let (mut keys, mut scores) = (Vec::new(), Vec::new());
    push_scores(
        samples,
        freqs,
        fit..train_runs,
        (&location, &scale),
        &mut keys,
        &mut scores,
    );
    let calibration = Calibration::fit(&keys, &scores, opt.quantile, true, opt.bands)?;
    Ok(LocationScale {
        location,
        scale,
        calibration,
        runs: (fit, cal),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::DesignModel;

    use crate::uncertainty::synthetic::{coverage, runs as synthetic_runs, Synthetic};

    /// The synthetic runs with a spread that varies 5x over the grid, jumping between
    /// neighbours.
    fn runs(n: usize, seed: u64) -> Synthetic {
        synthetic_runs(n, seed, |i| 0.01 + 0.04 * (i % 5) as f64 / 4.0)
    }

    #[test]
    fn location_scale_bound_covers_fresh_runs_at_the_promised_rate_and_follows_a_narrow_peak() {
        let (freqs, mut samples, truth) = runs(40, 7);
        let (_, fresh, _) = runs(400, 8);
        samples.extend(fresh);
        let opt = StudyOptions {
            runs: samples.len(),
            ..crate::uncertainty::report_options(DesignModel::Analytic)
        };
        // 40 training runs: 23 fit, 17 calibrate (999 scores need 17 runs of 60 points).
        let ls = fit_location_scale(&samples, &freqs, 40, &opt).unwrap();
        assert_eq!(ls.runs, (23, 17));
        // Conformal: coverage >= 0.999 in expectation over calibration draws; the realised
        // coverage of one calibration set has a standard deviation of about
        // sqrt(q (1 - q) / 999) = 0.001, so the limit is two of those below.
        let cov = coverage(&samples[40..], &freqs, |i, f| ls.upper(i, f).1);
        assert!(cov >= 0.997, "coverage {cov}");
        // The bound at the peak is within a few of its spreads of the true 0.999 quantile
        // (3.09 s): the networks' smoothing is what this estimator avoids.
        let (m, s) = truth[30];
        let excess = ls.upper(30, freqs[30]).1 - (m + 3.09 * s);
        assert!(excess.abs() < 0.1, "peak: bound - true quantile = {excess} decades");
    }

    #[test]
    fn too_few_runs_for_whole_calibration_runs_are_refused_naming_runs() {
        let (freqs, samples, _) = runs(12, 1);
        let opt = StudyOptions {
            runs: 12,
            ..crate::uncertainty::report_options(DesignModel::Analytic)
        };
        let e = fit_location_scale(&samples, &freqs, 9, &opt).unwrap_err().to_string();
        assert!(e.contains("runs") && e.contains("at least"), "{e}");
        // The residual CIN has the same run split, so the same refusal.
        use crate::uncertainty::residual_cin::{fit_residual_cin, whole_run_calibration_possible};
        assert!(!whole_run_calibration_possible(&opt, freqs.len(), 9));
        let e = fit_residual_cin(&samples, &freqs, 9, 20, &opt).unwrap_err().to_string();
        assert!(e.contains("runs") && e.contains("at least"), "{e}");
    }
}
