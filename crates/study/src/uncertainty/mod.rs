//! Intelligent uncertainty identification on the rig (seed Ch. 4, Figs. 4.1-4.5, Table 4.1):
//! the identification experiment repeated `runs` times ("multiple-time sampled data"), the
//! plant's frequency response from each run by the closed-loop cross-spectral ratio
//! (`uncertainty::frf`), model-error samples against a design model (additive
//! `sigma_max(G - G0)` and multiplicative `sigma_max((G - G0) G0^-1)`), a CIN over frequency
//! for the chosen bound (default 99.9%), and a fitted W_delta (`uncertainty::weight`).
//!
//! The design model is compared as the controller sees it: with the loop's nominal
//! electronics (`DesignModel::electronics_model`, the plant the controllers are synthesised
//! on), sampled (ZOH) at the rig's rate with the rig's computation delay, so the error is
//! model error, not sampling or electronics the design plant already has. The CIN
//! learns `log10 e` against `log10 f` (quantiles are equivariant under the monotone log).
//! Its bound is trained at the 0.95 quantile (many exceedances) and calibrated by
//! normalised split-conformal prediction to the target when there are enough calibration
//! samples (`ceil(q / (1 - q))`, 999 for 0.999); otherwise the network is trained at the
//! target directly and the result says it is uncalibrated. A quarter of the runs is held out
//! to measure the coverage of the raw and the calibrated bounds on fresh data (`bound`).
//!
//! In simulation the true model error is known: the rig's exact linearisation at the design
//! speed, sampled with its delay, against the same sampled design model ([`exact_error`]).
//! Each bound is checked against it, and the FRF estimates' bias and spread against the
//! exact response are reported ([`frf_quality`]).

mod bound;
pub mod location_scale;
mod measure;
pub mod residual_cin;
pub mod speeds;
mod summary;
#[cfg(test)]
mod synthetic;
pub mod time_domain;

pub use bound::{
    bound_for, check_and_fit, held_out_coverage, log_log_interpolation, median_max, train_bound_cin, training_points,
    weight_max_order, BoundModel, ErrorBound, CALIBRATION_FRACTION_MAX, CHECK_DENSITY, FIT_DENSITY,
};
pub use measure::{measure, measure_excited, measure_logs, IdentificationLoop, Measurements};
pub use summary::{FormSummary, MedianMax, SpeedSliceSummary, SpeedStudySummary, StudySummary};

use crate::context::Study;
use crate::controller::ControllerSpec;
use crate::design::{sampled_model, DesignModel};
use crate::error::{Result, StudyError};
use lti::matrix::{complex_right_divide, complex_sigma_max, CMat};
use lti::StateSpace;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;
use synthesis::mixsyn::UncertaintyForm::{Additive, Multiplicative};
use uncertainty::weight::MAX_ORDER;

/// Default largest number of Mondrian calibration bands over frequency.
pub const DEFAULT_BANDS: usize = 8;

/// Allowed numbers of identification runs (a quarter is held out).
pub const RUNS_RANGE: std::ops::RangeInclusive<usize> = 4..=1000;
/// Welch segment length of the FRF estimates (samples).
pub const WELCH_SEGMENT: usize = 4096;

/// Checks a number of runs (or logs, named by `what`) against [`RUNS_RANGE`].
pub(crate) fn check_runs(runs: usize, what: &'static str) -> Result<()> {
    if RUNS_RANGE.contains(&runs) {
        return Ok(());
    }
    Err(StudyError::invalid(
        what,
        runs,
        format!("{}..={} (a quarter is held out)", RUNS_RANGE.start(), RUNS_RANGE.end()),
    ))
}

/// Study options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StudyOptions {
    /// Design model.
    pub model: DesignModel,
    /// Identification runs.
    pub runs: usize,
    /// Bound quantile.
    pub quantile: f64,
    /// W_delta order (`None`: the lowest that meets mean <= 2 dB, max <= 6 dB).
    pub order: Option<usize>,
    /// CIN neurons (`None`: one per [`residual_cin::RESIDUAL_POINTS_PER_NEURON`] grid
    /// frequencies, or one per two for the point-split CIN when the runs are too few).
    pub neurons: Option<usize>,
    /// Largest number of Mondrian calibration bands over frequency.
    pub bands: usize,
    /// What the bound is computed from.
    pub estimator: BoundEstimator,
}

/// What the bound of the model error is computed from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoundEstimator {
    /// The seed's CIN: RBF networks over `log10 f` at the 0.95 quantile and the median, on
    /// the residual about the per-frequency mean and calibrated on whole runs
    /// ([`residual_cin`]; with too few runs for that, on `log10 e` with a point split).
    Cin,
    /// Location and scale per grid frequency, conformally calibrated
    /// ([`location_scale`]).
    LocationScale,
}

impl StudyOptions {
    /// Checks the options; errors name the option.
    pub fn validate(&self) -> Result<()> {
        check_runs(self.runs, "runs")?;
        if !(self.quantile > 0.5 && self.quantile < 1.0) {
            return Err(StudyError::invalid(
                "quantile",
                self.quantile,
                "0.5 < q < 1 (an upper bound)",
            ));
        }
        if let Some(o) = self.order {
            if !(1..=MAX_ORDER).contains(&o) {
                return Err(StudyError::invalid("order", o, format!("1..={MAX_ORDER}")));
            }
        }
        if let Some(n) = self.neurons {
            if !(1..=1000).contains(&n) {
                return Err(StudyError::invalid("neurons", n, "1..=1000"));
            }
        }
        if !(1..=64).contains(&self.bands) {
            return Err(StudyError::invalid("bands", self.bands, "1..=64"));
        }
        Ok(())
    }
}

/// The study's results.
#[derive(Debug, Clone)]
pub struct StudyResult {
    /// Frequency grid (Hz).
    pub freqs: Vec<f64>,
    /// Runs used for training (the rest are held out).
    pub train_runs: usize,
    /// Additive error.
    pub additive: ErrorBound,
    /// Multiplicative error.
    pub multiplicative: ErrorBound,
    /// Whether the CIN bounds are conformally calibrated.
    pub calibrated: bool,
}

/// Lowest grid frequency (Hz): two periods per 0.41 s Welch segment.
pub const GRID_LOW_HZ: f64 = 5.0;
/// Highest grid frequency (Hz).
pub const GRID_HIGH_HZ: f64 = 1000.0;
/// Points of the full log grid over 5 Hz - 1 kHz (before the harmonics are removed).
pub const GRID_POINTS: usize = 96;
/// Frequencies within this distance of a rotor harmonic are not measured (Hz). The
/// synchronous components are removed from the record first ([`harmonics`],
/// `uncertainty::frf::remove_harmonics`), so what is left there is the excitation's response
/// and the residual of that fit; the Hann window's main lobe is +-2 bins (+-4.9 Hz at 4096
/// samples and 10 kHz), and one more bin is kept clear.
pub const HARMONIC_GUARD_HZ: f64 = 3.0;
/// Rotor harmonics removed from the records and kept clear of the grid.
pub const HARMONICS: usize = 3;

/// The first [`HARMONICS`] rotor harmonics at `rpm` (Hz).
pub fn harmonics(rpm: f64) -> Vec<f64> {
    (1..=HARMONICS).map(|k| k as f64 * rpm / 60.0).collect()
}

/// The frequency grid: 5 Hz (two periods per 0.41 s Welch segment) to 1 kHz, without the
/// bins within [`HARMONIC_GUARD_HZ`] of the rotor [`harmonics`] (deterministic components,
/// not the plant's response).
pub fn grid(rpm: f64) -> Vec<f64> {
    let h = harmonics(rpm);
    lti::freq::logspace(GRID_LOW_HZ.log10(), GRID_HIGH_HZ.log10(), GRID_POINTS)
        .into_iter()
        .filter(|f| h.iter().all(|hk| (f - hk).abs() > HARMONIC_GUARD_HZ))
        .collect()
}

/// `factor`-times finer grid over the measured pieces of `freqs` (a [`grid`]): between two
/// neighbours of the full log grid only, never across a harmonic's gap, where nothing was
/// measured (W_delta is fitted and checked on these points; across a gap it interpolates).
pub fn finer_measured_grid(freqs: &[f64], factor: usize) -> Vec<f64> {
    let step = (GRID_HIGH_HZ / GRID_LOW_HZ).powf(1.0 / (GRID_POINTS - 1) as f64) * 1.001;
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=freqs.len() {
        if i == freqs.len() || freqs[i] / freqs[i - 1] > step {
            let piece = &freqs[start..i];
            let fine = uncertainty::weight::finer_grid(piece, factor);
            out.extend(fine);
            start = i;
        }
    }
    out
}

/// The nominal multiplicative W_delta of the mixed-sensitivity design
/// (reference/p1-amb-mixsyn.json, W3): `(tau s + 0.05) / ((tau / 2) s + 1)`,
/// `tau = 1 / (2 pi 300)`: 5% at low frequency, crossing 1 near 300 Hz, 2 at high frequency.
pub fn nominal_wdelta() -> Result<StateSpace> {
    let tau = 1.0 / (2.0 * PI * 300.0);
    Ok(lti::weights::tf(
        &[tau, 0.05],
        &[tau / 2.0, 1.0],
        lti::TimeDomain::Continuous,
    )?)
}

/// Model-error samples per run and frequency.
#[derive(Debug, Clone)]
pub struct ErrorSamples {
    /// `sigma_max(G - G0)`.
    pub additive: Vec<Vec<f64>>,
    /// `sigma_max((G - G0) G0^-1)`.
    pub multiplicative: Vec<Vec<f64>>,
}

/// Additive and multiplicative error samples of `m` against the sampled model `g0d`.
pub fn error_samples(m: &Measurements, g0d: &StateSpace) -> Result<ErrorSamples> {
    let omegas: Vec<f64> = m.freqs.iter().map(|f| 2.0 * PI * f).collect();
    let h0 = lti::freq::freqresp(g0d, &omegas)?;
    let mut add = Vec::with_capacity(m.frfs.len());
    let mut mul = Vec::with_capacity(m.frfs.len());
    for g in &m.frfs {
        let (mut a, mut u) = (Vec::with_capacity(h0.len()), Vec::with_capacity(h0.len()));
        for (gi, h) in g.iter().zip(&h0) {
            let diff = gi - h;
            a.push(complex_sigma_max(diff.as_ref())?);
            let rel = complex_right_divide("design model G0(jw)", diff.as_ref(), h.as_ref())?;
            u.push(complex_sigma_max(rel.as_ref())?);
        }
        add.push(a);
        mul.push(u);
    }
    Ok(ErrorSamples {
        additive: add,
        multiplicative: mul,
    })
}

/// The rig's exact sampled response at the design speed on `freqs` (Hz).
pub fn exact_response(study: &Study, freqs: &[f64]) -> Result<Vec<CMat>> {
    let cfg = study.config();
    let truth = study.plant()?.sampled_linearisation(
        cfg.design_speed_rad_s(),
        cfg.rig.sample_time_s,
        cfg.virtual_rig.delay_samples,
    )?;
    let omegas: Vec<f64> = freqs.iter().map(|f| 2.0 * PI * f).collect();
    Ok(lti::freq::freqresp(&truth, &omegas)?)
}

/// The exact additive and multiplicative model error of the sampled model `g0d` (the rig's
/// sampled linearisation in place of a measured FRF).
pub fn exact_error(study: &Study, freqs: &[f64], g0d: &StateSpace) -> Result<ErrorSamples> {
    let m = Measurements {
        freqs: freqs.to_vec(),
        frfs: vec![exact_response(study, freqs)?],
        simulated: true,
    };
    error_samples(&m, g0d)
}

/// Bias and spread of the closed-loop FRF estimates at one frequency, relative to the exact
/// response's largest singular value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrfQuality {
    /// Frequency (Hz).
    pub hz: f64,
    /// `sigma_max(mean_r G_r - G) / sigma_max(G)`.
    pub bias: f64,
    /// `sqrt(mean_r ||G_r - mean G_r||_F^2) / sigma_max(G)`.
    pub spread: f64,
}

/// [`FrfQuality`] of the measurements against the rig's exact response.
pub fn frf_quality(study: &Study, m: &Measurements) -> Result<Vec<FrfQuality>> {
    let exact = exact_response(study, &m.freqs)?;
    let runs = m.frfs.len() as f64;
    m.freqs
        .iter()
        .enumerate()
        .map(|(i, &hz)| {
            let g = &exact[i];
            let mean = CMat::from_fn(g.nrows(), g.ncols(), |a, b| {
                m.frfs.iter().map(|r| r[i][(a, b)]).sum::<lti::Complex64>() / runs
            });
            let scale = complex_sigma_max(g.as_ref())?.max(1e-300);
            let bias = complex_sigma_max((&mean - g).as_ref())? / scale;
            let var = m
                .frfs
                .iter()
                .map(|r| {
                    let d = &r[i] - &mean;
                    (0..d.nrows())
                        .flat_map(|a| (0..d.ncols()).map(move |b| (a, b)))
                        .map(|(a, b)| d[(a, b)].norm_sqr())
                        .sum::<f64>()
                })
                .sum::<f64>()
                / runs;
            Ok(FrfQuality {
                hz,
                bias,
                spread: var.sqrt() / scale,
            })
        })
        .collect()
}

/// Error samples, CIN bounds and weights of the measurements against one design model (the
/// bounds are checked against the exact model error when the measurements are simulated).
pub fn analyse(study: &Study, m: &Measurements, opt: &StudyOptions) -> Result<StudyResult> {
    opt.validate()?;
    let g0d = sampled_model(study, &opt.model.electronics_model(study)?)?;
    let e = error_samples(m, &g0d)?;
    // The exact model error is known only for runs of this study's virtual rig.
    let t = if m.simulated {
        Some(exact_error(study, &m.freqs, &g0d)?)
    } else {
        None
    };
    let train_runs = m.frfs.len() - m.frfs.len() / 4;
    let (add_truth, mul_truth) = match &t {
        Some(t) => (Some(t.additive[0].as_slice()), Some(t.multiplicative[0].as_slice())),
        None => (None, None),
    };
    let (add_top, mul_top) = (weight_max_order(Additive), weight_max_order(Multiplicative));
    let (additive, calibrated) = bound_for(&e.additive, add_truth, &m.freqs, train_runs, opt, add_top)?;
    let (multiplicative, _) = bound_for(&e.multiplicative, mul_truth, &m.freqs, train_runs, opt, mul_top)?;
    Ok(StudyResult {
        freqs: m.freqs.clone(),
        train_runs,
        additive,
        multiplicative,
        calibrated,
    })
}

/// Measures (the seed's PID in the loop) and analyses against `opt.model`.
pub fn run_study(study: &Study, opt: &StudyOptions, progress: &(dyn Fn() + Sync)) -> Result<StudyResult> {
    opt.validate()?;
    let m = measure(study, &ControllerSpec::SeedPid, opt.runs, progress)?;
    analyse(study, &m, opt)
}

/// Runs of the identification experiment in the report (30 train the CIN, 10 check it).
pub const REPORT_RUNS: usize = 40;

/// The report's options: 99.9 % bound, W_delta at the lowest order that meets the targets,
/// the CIN's default neurons, up to 8 calibration bands, against `model`.
pub fn report_options(model: DesignModel) -> StudyOptions {
    StudyOptions {
        model,
        runs: REPORT_RUNS,
        quantile: 0.999,
        order: None,
        neurons: None,
        bands: DEFAULT_BANDS,
        estimator: BoundEstimator::Cin,
    }
}

/// The study's result per design model.
pub type ModelResults = Vec<(DesignModel, StudyResult)>;

/// The uncertainty identification against every design model from one set of
/// [`REPORT_RUNS`] measurements (the seed's PID in the loop), and the quality of those
/// measurements against the rig's exact response.
pub fn all_models(study: &Study, progress: &(dyn Fn() + Sync)) -> Result<(ModelResults, Vec<FrfQuality>)> {
    let (results, quality, _) = all_models_and_location_scale(study, false, progress)?;
    Ok((results, quality))
}

/// [`all_models`], and with `location_scale` also the analytic model's bound by the
/// location-scale estimator on the same runs (in the same parallel batch).
pub fn all_models_and_location_scale(
    study: &Study,
    location_scale: bool,
    progress: &(dyn Fn() + Sync),
) -> Result<(ModelResults, Vec<FrfQuality>, Option<StudyResult>)> {
    let m = measure(study, &ControllerSpec::SeedPid, REPORT_RUNS, progress)?;
    let mut jobs: Vec<(DesignModel, StudyOptions)> = DesignModel::ALL.iter().map(|&d| (d, report_options(d))).collect();
    if location_scale {
        jobs.push((
            DesignModel::Analytic,
            StudyOptions {
                estimator: BoundEstimator::LocationScale,
                ..report_options(DesignModel::Analytic)
            },
        ));
    }
    let mut results = jobs
        .par_iter()
        .map(|(d, o)| Ok((*d, analyse(study, &m, o)?)))
        .collect::<Result<Vec<_>>>()?;
    let ls = location_scale.then(|| results.pop().map(|(_, r)| r)).flatten();
    Ok((results, frf_quality(study, &m)?, ls))
}
