//! One error form's bound: the CIN over `log10 f`, its calibration, the W_delta fitted to it,
//! and the checks of both against fresh runs and against the exact model error.
//!
//! With runs enough to calibrate on whole runs the CIN bound is [`super::residual_cin`]'s: a CIN on
//! the residual about the per-frequency mean. With fewer, the CIN is trained on `log10 e` itself
//! with a point split, as follows (its bound over the largest of 10 held-out runs of 40 reached 15
//! dB, which is why the residual form replaced it where the runs allow). This CIN has (by default)
//! one Gaussian neuron per two grid frequencies (47 on the rig's 94-point grid; measured when the
//! grid had 60 points, with 30 neurons: 12 smoothed the bending peaks away; one per frequency fits
//! 14 training samples per frequency and its spread estimate is noisy enough to make the bound
//! jagged by 5-15 dB between neighbours, which no low-order W_delta follows). The result is
//! sensitive to this choice: on the rig, 24-36 neurons give W_delta mean excesses of 2.7-10 dB,
//! because a few frequencies where the two networks misfit differently inflate the spread and the
//! bound. The normalised conformal scores (score / local spread, the spread `hi - median` from the
//! networks) make the correction frequency-local: the bound is `median(f) + c(f) (hi(f) -
//! median(f))`. `c` is one Mondrian correction per frequency band, with as many bands as the
//! calibration data allow at the target coverage (each needs `q / (1 - q)` scores, 999 at 0.999);
//! the guarantee is `P(fresh run covered at a frequency drawn from the band's grid points) >= q`
//! per band (Vovk et al. 2005, Mondrian conformal prediction), under exchangeable runs.

use super::location_scale::{fit_location_scale, LocationScale};
use super::residual_cin::{fit_residual_cin, whole_run_calibration_possible, ResidualCin, RESIDUAL_POINTS_PER_NEURON};
use super::{finer_measured_grid, BoundEstimator, StudyOptions};
use crate::error::Result;
use synthesis::mixsyn::UncertaintyForm;
use uncertainty::cin::{Cin, CinSpec, Training};
use uncertainty::rbf::Placement;
use uncertainty::weight::{fit_overbound, WeightFit, WeightSpec};

/// W_delta is fitted on a grid this many times finer than the measurement grid...
pub const FIT_DENSITY: usize = 4;
/// ... and checked on a grid this many times finer than the fit grid.
pub const CHECK_DENSITY: usize = 10;

/// One error form's results.
#[derive(Debug, Clone)]
pub struct ErrorBound {
    /// Samples per run (training runs first, held-out last), per frequency.
    pub samples: Vec<Vec<f64>>,
    /// Runs that trained (and calibrated) the CIN; the rest are held out.
    pub train_runs: usize,
    /// The bound's model: the CIN (on log10 f -> log10 e) or the location-scale fit.
    pub model: BoundModel,
    /// The bound on the grid.
    pub bound: Vec<f64>,
    /// Coverage of the raw network on the held-out runs.
    pub raw_coverage: f64,
    /// Coverage of the (calibrated) bound on the held-out runs.
    pub coverage: f64,
    /// The exact model error on the grid (the rig's sampled linearisation against the
    /// sampled design model), when it is known (simulated runs, not logs).
    pub truth: Option<Vec<f64>>,
    /// The fitted weight.
    pub fit: WeightFit,
}

/// What a bound is computed from.
#[derive(Debug, Clone)]
pub enum BoundModel {
    /// A CIN over `log10 f` (its input at `f` is given by the caller).
    Cin(Box<Cin>),
    /// A CIN over `log10 f` on the residual about a per-frequency location, calibrated on
    /// whole runs ([`super::residual_cin`]).
    ResidualCin(Box<ResidualCin>),
    /// A location-scale fit per grid frequency ([`super::location_scale`]).
    LocationScale(LocationScale),
}

impl BoundModel {
    /// `(raw, calibrated)` upper bounds of `log10 e` at grid point `i` (frequency `f`,
    /// CIN input `input(f)`).
    pub fn upper(&self, i: usize, f: f64, input: &dyn Fn(f64) -> Vec<f64>) -> (f64, f64) {
        match self {
            BoundModel::Cin(c) => {
                let x = input(f);
                (c.raw_bounds(&x).1, c.bounds(&x).1)
            }
            BoundModel::ResidualCin(r) => r.upper(i, f),
            BoundModel::LocationScale(l) => l.upper(i, f),
        }
    }

    /// `(fitting, calibration)` runs of a bound calibrated on whole runs.
    pub fn whole_run_split(&self) -> Option<(usize, usize)> {
        match self {
            BoundModel::Cin(_) => None,
            BoundModel::ResidualCin(r) => Some(r.runs),
            BoundModel::LocationScale(l) => Some(l.runs),
        }
    }

    /// The conformal calibration, if the bound is calibrated.
    pub fn calibration(&self) -> Option<&uncertainty::cin::Calibration> {
        match self {
            BoundModel::Cin(c) => c.calibration.as_ref(),
            BoundModel::ResidualCin(r) => r.cin.calibration.as_ref(),
            BoundModel::LocationScale(l) => Some(&l.calibration),
        }
    }
}

fn db(v: f64) -> f64 {
    20.0 * v.log10()
}

impl ErrorBound {
    /// The largest held-out sample per frequency.
    pub fn held_out_max(&self) -> Vec<f64> {
        let held = &self.samples[self.train_runs..];
        (0..self.bound.len())
            .map(|i| held.iter().map(|s| s[i]).fold(0.0, f64::max))
            .collect()
    }

    /// The bound over the largest held-out run per frequency (dB).
    pub fn bound_over_runs_db(&self) -> Vec<f64> {
        self.bound
            .iter()
            .zip(self.held_out_max())
            .map(|(b, m)| db(b / m))
            .collect()
    }

    /// The bound over the exact error per frequency (dB; >= 0 where it covers), when the
    /// exact error is known.
    pub fn truth_margin_db(&self) -> Option<Vec<f64>> {
        let t = self.truth.as_ref()?;
        Some(self.bound.iter().zip(t).map(|(b, t)| db(b / t)).collect())
    }

    /// Fraction of grid frequencies where the bound covers the exact error, when it is known.
    pub fn truth_coverage(&self) -> Option<f64> {
        let m = self.truth_margin_db()?;
        Some(m.iter().filter(|v| **v >= 0.0).count() as f64 / m.len().max(1) as f64)
    }
}

/// `b` (at ascending `freqs`) at `at`, linear in dB over log frequency between neighbours
/// (held constant beyond the ends). The bound is certified where it was measured; between two
/// measured frequencies this is what W_delta is fitted and checked against (a dense RBF
/// network's values between its centres ring, and nothing was measured there either).
pub fn log_log_interpolation(freqs: &[f64], b: &[f64], at: &[f64]) -> Vec<f64> {
    at.iter()
        .map(|&f| {
            let j = freqs.partition_point(|&g| g <= f);
            if j == 0 {
                b[0]
            } else if j >= freqs.len() {
                b[freqs.len() - 1]
            } else {
                let t = (f / freqs[j - 1]).ln() / (freqs[j] / freqs[j - 1]).ln();
                (b[j - 1].ln() * (1.0 - t) + b[j].ln() * t).exp()
            }
        })
        .collect()
}

/// Median and largest of `v` (NaN-free).
pub fn median_max(v: &[f64]) -> (f64, f64) {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let med = if s.is_empty() {
        0.0
    } else if s.len() % 2 == 1 {
        s[s.len() / 2]
    } else {
        0.5 * (s[s.len() / 2 - 1] + s[s.len() / 2])
    };
    (med, s.last().copied().unwrap_or(0.0))
}

/// The CIN's training points of `runs` of `samples` on `freqs`: input `log10 f` followed by
/// `extra` (e.g. the speed), target `log10 e`.
pub fn training_points(
    samples: &[Vec<f64>],
    freqs: &[f64],
    runs: std::ops::Range<usize>,
    extra: &[f64],
) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for r in runs {
        for (f, e) in freqs.iter().zip(&samples[r]) {
            let mut row = vec![f.log10()];
            row.extend_from_slice(extra);
            x.push(row);
            y.push(e.max(1e-300).log10());
        }
    }
    (x, y)
}

/// Largest fraction of the training points set aside to calibrate the bound (the rest train
/// the networks); fewer points than the calibration needs at this fraction leave the bound
/// uncalibrated.
pub const CALIBRATION_FRACTION_MAX: f64 = 0.7;

/// Trains the bound's CIN on `(x, y)` with `neurons` basis functions: at the 0.95 quantile
/// and conformally calibrated to `opt.quantile` (normalised scores, Mondrian bands over the
/// first input) when the points hold enough calibration scores for it, else at the target
/// quantile uncalibrated. Returns the network and whether it is calibrated.
pub fn train_bound_cin(x: &[Vec<f64>], y: &[f64], neurons: usize, opt: &StudyOptions) -> Result<(Cin, bool)> {
    let needed = (opt.quantile / (1.0 - opt.quantile)).ceil();
    let fraction = (needed + 1.0) / x.len() as f64;
    let calibrated = fraction <= CALIBRATION_FRACTION_MAX;
    let placement = bound_placement(neurons, x.len());
    let spec = if calibrated {
        CinSpec {
            lower_q: None,
            upper_q: Some(0.95_f64.min(opt.quantile)),
            placement,
            training: Training::Batch,
            calibrate: fraction.max(0.3),
            normalised: opt.quantile > 0.95,
            target: Some(opt.quantile),
            bands: opt.bands,
            seed: 2,
        }
    } else {
        CinSpec {
            lower_q: None,
            upper_q: Some(opt.quantile),
            placement,
            training: Training::Batch,
            calibrate: 0.0,
            normalised: false,
            target: None,
            bands: 1,
            seed: 2,
        }
    };
    Ok((Cin::train(x, y, &spec)?, calibrated))
}

/// The bound's basis functions: `neurons`, at most a quarter of the `points`.
fn bound_placement(neurons: usize, points: usize) -> Placement {
    Placement {
        neurons: neurons.min(points / 4).max(1),
        overlap: 1.0,
        seed: 1,
    }
}

/// Trains the 0.95 and median networks of a spread CIN on `(x, y)` with `neurons` basis
/// functions, uncalibrated: the caller calibrates it on scores of its choice
/// ([`Cin::score`], e.g. of whole runs).
pub(crate) fn train_spread_cin(x: &[Vec<f64>], y: &[f64], neurons: usize, opt: &StudyOptions) -> Result<Cin> {
    let spec = CinSpec {
        lower_q: None,
        upper_q: Some(0.95_f64.min(opt.quantile)),
        placement: bound_placement(neurons, x.len()),
        training: Training::Batch,
        calibrate: 0.0,
        normalised: true,
        target: None,
        bands: 1,
        seed: 2,
    };
    Ok(Cin::train(x, y, &spec)?)
}

/// Coverage `(raw, calibrated)` of the upper bound of `model` over the held-out runs of
/// `samples` (from `train_runs` on; its input at `f` is `input(f)`).
pub fn held_out_coverage(
    samples: &[Vec<f64>],
    freqs: &[f64],
    train_runs: usize,
    model: &BoundModel,
    input: &dyn Fn(f64) -> Vec<f64>,
) -> (f64, f64) {
    let upper: Vec<(f64, f64)> = freqs
        .iter()
        .enumerate()
        .map(|(i, &f)| model.upper(i, f, input))
        .collect();
    let (mut held, mut covered_raw, mut covered) = (0usize, 0usize, 0usize);
    for s in &samples[train_runs..] {
        for (&(raw, cal), e) in upper.iter().zip(s) {
            let t = e.max(1e-300).log10();
            held += 1;
            covered_raw += usize::from(t <= raw);
            covered += usize::from(t <= cal);
        }
    }
    (
        covered_raw as f64 / held.max(1) as f64,
        covered as f64 / held.max(1) as f64,
    )
}

/// Highest W_delta order the single-speed study's search tries for `form` (unless `--order`
/// asks for one). The additive W_delta is the Ch. 5 and Ch. 6 designs' weight and the
/// controller's order grows with it: up to 16. The multiplicative one is reported, not
/// designed with: up to the fit's limit, 24. Measured (40 runs): the FE and SysId models'
/// multiplicative bounds meet the excess targets at orders 18 and 24 (up to 16: 2.06 / 8.63
/// and 2.64 / 7.58 dB mean / max).
///
/// The surfaces over speed search each form to the same limit. Measured on the report's
/// location-scale surface (11 speeds, 24 runs each): the multiplicative slices at 7-10 krpm
/// meet the targets at orders 18-21 (up to 16 they missed at 6.4-7.4 dB max); `amb
/// reproduce` took 151.8 s against 130-140 s with 16 for both (the scheduling stage's two
/// over-speed studies fit their multiplicative slices too). The additive slices at 7-10 krpm
/// missed at order 16 (6.8-8.0 dB max) until the fit's later width passes
/// (`uncertainty::weight`); 8 krpm still misses (6.34 dB). With 24 for the
/// additive form the scheduling stage took 37 s longer (measured 2026-12-23): not done.
pub fn weight_max_order(form: UncertaintyForm) -> usize {
    match form {
        UncertaintyForm::Additive => uncertainty::weight::DEFAULT_MAX_ORDER,
        UncertaintyForm::Multiplicative => uncertainty::weight::MAX_ORDER,
    }
}

/// The bound of a fitted `model` on `freqs` (a CIN's input at `f` is `input(f)`), checked on
/// the held-out runs of `samples` (from `train_runs` on) and against `truth` when it is
/// known, and W_delta fitted to it on a finer grid, its search up to order `max_order`.
#[allow(clippy::too_many_arguments)]
pub fn check_and_fit(
    samples: &[Vec<f64>],
    truth: Option<&[f64]>,
    freqs: &[f64],
    train_runs: usize,
    model: BoundModel,
    input: &dyn Fn(f64) -> Vec<f64>,
    opt: &StudyOptions,
    max_order: usize,
) -> Result<ErrorBound> {
    let bound: Vec<f64> = freqs
        .iter()
        .enumerate()
        .map(|(i, &f)| 10f64.powf(model.upper(i, f, input).1))
        .collect();
    let (raw_coverage, coverage) = held_out_coverage(samples, freqs, train_runs, &model, input);
    let fit_hz = finer_measured_grid(freqs, FIT_DENSITY);
    let check_hz = finer_measured_grid(freqs, FIT_DENSITY * CHECK_DENSITY);
    let fit_b = log_log_interpolation(freqs, &bound, &fit_hz);
    let check_b = log_log_interpolation(freqs, &bound, &check_hz);
    let wspec = WeightSpec {
        order: opt.order,
        max_order,
        ..WeightSpec::default()
    };
    let fit = fit_overbound(&fit_hz, &fit_b, &check_hz, &check_b, &wspec)?;
    Ok(ErrorBound {
        samples: samples.to_vec(),
        train_runs,
        model,
        bound,
        raw_coverage,
        coverage,
        truth: truth.map(<[f64]>::to_vec),
        fit,
    })
}

/// Fits the bound on the first `train_runs` runs of `samples` (`opt.estimator`: the CIN
/// with one neuron per two grid frequencies unless `opt.neurons`, or the location-scale fit),
/// checks it on the rest (and on the exact error `truth` when it is known), and fits
/// W_delta to it on a finer grid. Returns the bound and whether it is calibrated (enough
/// calibration samples for the quantile; the location-scale fit refuses too few runs).
pub fn bound_for(
    samples: &[Vec<f64>],
    truth: Option<&[f64]>,
    freqs: &[f64],
    train_runs: usize,
    opt: &StudyOptions,
    max_order: usize,
) -> Result<(ErrorBound, bool)> {
    let (model, calibrated) = match opt.estimator {
        BoundEstimator::Cin => {
            if whole_run_calibration_possible(opt, freqs.len(), train_runs) {
                let neurons = opt.neurons.unwrap_or(freqs.len().div_ceil(RESIDUAL_POINTS_PER_NEURON));
                let r = fit_residual_cin(samples, freqs, train_runs, neurons, opt)?;
                (BoundModel::ResidualCin(Box::new(r)), true)
            } else {
                let neurons = opt.neurons.unwrap_or(freqs.len().div_ceil(2));
                let (x, y) = training_points(samples, freqs, 0..train_runs, &[]);
                let (cin, calibrated) = train_bound_cin(&x, &y, neurons, opt)?;
                (BoundModel::Cin(Box::new(cin)), calibrated)
            }
        }
        BoundEstimator::LocationScale => (
            BoundModel::LocationScale(fit_location_scale(samples, freqs, train_runs, opt)?),
            true,
        ),
    };
    let b = check_and_fit(
        samples,
        truth,
        freqs,
        train_runs,
        model,
        &|f| vec![f.log10()],
        opt,
        max_order,
    )?;
    Ok((b, calibrated))
}
