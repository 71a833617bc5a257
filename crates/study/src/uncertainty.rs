//! Intelligent uncertainty identification on the rig (seed Ch. 4, Figs. 4.1-4.5, Table 4.1):
//! the identification experiment repeated `runs` times ("multiple-time sampled data"), the
//! plant's frequency response from each run by the closed-loop cross-spectral ratio
//! (`uncertainty::frf`), model-error samples against a design model (additive
//! `sigma_max(G - G0)` and multiplicative `sigma_max((G - G0) G0^-1)`), a CIN over frequency
//! for the chosen bound (default 99.9%), and a fitted W_delta (`uncertainty::weight`).
//!
//! The design model is compared as the controller sees it: sampled (ZOH) at the rig's rate
//! with the rig's computation delay, so the error is model error, not sampling. The CIN
//! learns `log10 e` against `log10 f` (quantiles are equivariant under the monotone log).
//! Its bound is trained at the 0.95 quantile (many exceedances) and calibrated by
//! normalised split-conformal prediction to the target when there are enough calibration
//! samples (`ceil(q / (1 - q))`, 999 for 0.999); otherwise the network is trained at the
//! target directly and the result says it is uncalibrated. A quarter of the runs is held out
//! to measure the coverage of the raw and the calibrated bounds on fresh data.

use crate::context::Study;
use crate::controller::ControllerSpec;
use crate::design::{sampled_model, DesignModel};
use crate::error::{Result, StudyError};
use crate::experiments::{identification_run, REPEATED_RUN_STREAM};
use lti::matrix::{complex_right_divide, complex_sigma_max, CMat};
use lti::StateSpace;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;
use uncertainty::cin::{Cin, CinSpec, Training};
use uncertainty::frf::{closed_loop_frf, Record};
use uncertainty::rbf::Placement;
use uncertainty::weight::{fit_overbound, WeightFit};

/// Allowed numbers of identification runs (a quarter is held out).
pub const RUNS_RANGE: std::ops::RangeInclusive<usize> = 4..=1000;
/// Welch segment length of the FRF estimates (samples).
pub const WELCH_SEGMENT: usize = 4096;

/// Study options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StudyOptions {
    /// Design model.
    pub model: DesignModel,
    /// Identification runs.
    pub runs: usize,
    /// Bound quantile.
    pub quantile: f64,
    /// W_delta order.
    pub order: usize,
    /// CIN neurons.
    pub neurons: usize,
}

impl StudyOptions {
    /// Checks the options; errors name the option.
    pub fn validate(&self) -> Result<()> {
        if !RUNS_RANGE.contains(&self.runs) {
            return Err(StudyError::invalid(
                "runs",
                self.runs,
                format!("{}..={} (a quarter is held out)", RUNS_RANGE.start(), RUNS_RANGE.end()),
            ));
        }
        if !(self.quantile > 0.5 && self.quantile < 1.0) {
            return Err(StudyError::invalid(
                "quantile",
                self.quantile,
                "0.5 < q < 1 (an upper bound)",
            ));
        }
        Ok(())
    }
}

/// One error form's results.
#[derive(Debug, Clone)]
pub struct ErrorBound {
    /// Samples per run (training runs first, held-out last), per frequency.
    pub samples: Vec<Vec<f64>>,
    /// The CIN (on log10 f -> log10 e).
    pub cin: Cin,
    /// The bound on the grid.
    pub bound: Vec<f64>,
    /// Coverage of the raw network on the held-out runs.
    pub raw_coverage: f64,
    /// Coverage of the (calibrated) bound on the held-out runs.
    pub coverage: f64,
    /// The fitted weight.
    pub fit: WeightFit,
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

/// The frequency grid: 5 Hz (two periods per 0.41 s Welch segment) to 1 kHz, without the
/// bins within 5 Hz of the first three rotor harmonics (deterministic 1x components).
pub fn grid(rpm: f64) -> Vec<f64> {
    let h = rpm / 60.0;
    lti::freq::logspace(5f64.log10(), 3.0, 64)
        .into_iter()
        .filter(|f| (1..=3).all(|k| (f - k as f64 * h).abs() > 5.0))
        .collect()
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

fn bound_for(samples: &[Vec<f64>], freqs: &[f64], train_runs: usize, opt: &StudyOptions) -> Result<(ErrorBound, bool)> {
    let pts = |runs: std::ops::Range<usize>| -> (Vec<Vec<f64>>, Vec<f64>) {
        let mut x = Vec::new();
        let mut y = Vec::new();
        for r in runs {
            for (f, e) in freqs.iter().zip(&samples[r]) {
                x.push(vec![f.log10()]);
                y.push(e.max(1e-300).log10());
            }
        }
        (x, y)
    };
    let (x, y) = pts(0..train_runs);
    let (xh, yh) = pts(train_runs..samples.len());
    let needed = (opt.quantile / (1.0 - opt.quantile)).ceil();
    let fraction = (needed + 1.0) / x.len() as f64;
    let calibrated = fraction <= 0.7;
    let placement = Placement {
        neurons: opt.neurons,
        overlap: 1.0,
        seed: 1,
    };
    let spec = if calibrated {
        CinSpec {
            lower_q: None,
            upper_q: Some(0.95_f64.min(opt.quantile)),
            placement,
            training: Training::Batch,
            calibrate: fraction.max(0.3),
            normalised: opt.quantile > 0.95,
            target: Some(opt.quantile),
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
            seed: 2,
        }
    };
    let cin = Cin::train(&x, &y, &spec)?;
    let bound: Vec<f64> = freqs.iter().map(|f| 10f64.powf(cin.bounds(&[f.log10()]).1)).collect();
    let raw_coverage =
        xh.iter().zip(&yh).filter(|(v, t)| **t <= cin.raw_bounds(v).1).count() as f64 / xh.len().max(1) as f64;
    let coverage = cin.coverage(&xh, &yh);
    let fit = fit_overbound(freqs, &bound, opt.order)?;
    Ok((
        ErrorBound {
            samples: samples.to_vec(),
            cin,
            bound,
            raw_coverage,
            coverage,
            fit,
        },
        calibrated,
    ))
}

/// The measured frequency responses of the repeated identification experiment.
#[derive(Debug, Clone)]
pub struct Measurements {
    /// Frequency grid (Hz).
    pub freqs: Vec<f64>,
    /// `G(jw)` per run, per frequency.
    pub frfs: Vec<Vec<CMat>>,
}

/// Runs the identification experiment with `controller` in the loop `runs` times (in
/// parallel; stream [`REPEATED_RUN_STREAM`] + k, so the result does not depend on the thread
/// count) and estimates `G(jw)` from each run; `progress` is called once per run.
pub fn measure(
    study: &Study,
    controller: &ControllerSpec,
    runs: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Measurements> {
    if !RUNS_RANGE.contains(&runs) {
        return Err(StudyError::invalid(
            "runs",
            runs,
            format!("{}..={} (a quarter is held out)", RUNS_RANGE.start(), RUNS_RANGE.end()),
        ));
    }
    let cfg = study.config();
    let dt = cfg.rig.sample_time_s;
    let plant = study.plant()?;
    let freqs = grid(cfg.rig.design_speed_rpm);
    let frfs = (0..runs)
        .into_par_iter()
        .map(|k| -> Result<Vec<CMat>> {
            let run = identification_run(cfg, plant, controller, REPEATED_RUN_STREAM + k as u64)?;
            let rec = Record {
                dt,
                u: &run.u,
                y: &run.y,
                r: &run.excitation,
                nu: run.actuators,
                ny: run.sensors,
            };
            let g = closed_loop_frf(&rec, &freqs, WELCH_SEGMENT)?;
            progress();
            Ok(g)
        })
        .collect::<Result<_>>()?;
    Ok(Measurements { freqs, frfs })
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

/// Error samples, CIN bounds and weights of the measurements against one design model.
pub fn analyse(study: &Study, m: &Measurements, opt: &StudyOptions) -> Result<StudyResult> {
    opt.validate()?;
    let g0d = sampled_model(study, &opt.model.model(study)?)?;
    let e = error_samples(m, &g0d)?;
    let train_runs = m.frfs.len() - m.frfs.len() / 4;
    let (additive, calibrated) = bound_for(&e.additive, &m.freqs, train_runs, opt)?;
    let (multiplicative, _) = bound_for(&e.multiplicative, &m.freqs, train_runs, opt)?;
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

/// Held-out coverage and W_delta excess of one error form (JSON).
#[derive(Debug, Clone, Serialize)]
pub struct FormSummary {
    /// Coverage of the raw 0.95 network on the held-out runs.
    pub raw_coverage_held_out: f64,
    /// Coverage of the bound on the held-out runs.
    pub coverage_held_out: f64,
    /// Mean W_delta excess over the bound (dB).
    pub mean_excess_db: f64,
    /// Largest W_delta excess over the bound (dB).
    pub max_excess_db: f64,
    /// The conformal calibration, if any.
    pub calibration: Option<uncertainty::cin::Calibration>,
}

impl From<&ErrorBound> for FormSummary {
    fn from(b: &ErrorBound) -> Self {
        FormSummary {
            raw_coverage_held_out: b.raw_coverage,
            coverage_held_out: b.coverage,
            mean_excess_db: b.fit.mean_excess_db,
            max_excess_db: b.fit.max_excess_db,
            calibration: b.cin.calibration,
        }
    }
}

/// The study's summary (JSON).
#[derive(Debug, Clone, Serialize)]
pub struct StudySummary {
    /// Design model.
    pub model: DesignModel,
    /// Runs.
    pub runs: usize,
    /// Training runs.
    pub train_runs: usize,
    /// Grid frequencies.
    pub frequencies: usize,
    /// Bound quantile.
    pub quantile: f64,
    /// Whether the bounds are calibrated.
    pub calibrated: bool,
    /// Additive error.
    pub additive: FormSummary,
    /// Multiplicative error.
    pub multiplicative: FormSummary,
}

impl StudySummary {
    /// The summary of `r` made with `opt`.
    pub fn new(r: &StudyResult, opt: &StudyOptions) -> Self {
        StudySummary {
            model: opt.model,
            runs: opt.runs,
            train_runs: r.train_runs,
            frequencies: r.freqs.len(),
            quantile: opt.quantile,
            calibrated: r.calibrated,
            additive: (&r.additive).into(),
            multiplicative: (&r.multiplicative).into(),
        }
    }
}

/// Runs of the identification experiment in the report (30 train the CIN, 10 check it).
pub const REPORT_RUNS: usize = 40;

/// The report's options: 99.9 % bound, W_delta order 3, 12 neurons, against `model`.
pub fn report_options(model: DesignModel) -> StudyOptions {
    StudyOptions {
        model,
        runs: REPORT_RUNS,
        quantile: 0.999,
        order: 3,
        neurons: 12,
    }
}

/// The uncertainty identification against every design model from one set of
/// [`REPORT_RUNS`] measurements (the seed's PID in the loop).
pub fn all_models(study: &Study, progress: &(dyn Fn() + Sync)) -> Result<Vec<(DesignModel, StudyResult)>> {
    let m = measure(study, &ControllerSpec::SeedPid, REPORT_RUNS, progress)?;
    DesignModel::ALL
        .iter()
        .map(|&d| Ok((d, analyse(study, &m, &report_options(d))?)))
        .collect()
}
