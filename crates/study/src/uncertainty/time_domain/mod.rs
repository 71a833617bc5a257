//! The seed's time-domain route to the model error (Sec. 4.4, Fig. 4.4: "intelligent model
//! error identification using a non-recurrent RBFN"), beside the FRF route of this module on
//! the same identification runs.
//!
//! The model-error signal is `e(t) = y_rig(t) - y_model(t)`: `y_rig` the rig's measured
//! displacements, `y_model` the design model's response to the same excitation with the same
//! controller (the seed PID) in the loop. The design model is open-loop unstable (the
//! bearings' negative stiffness), so it is run in closed loop, sampled as the FRF route sees
//! it (ZOH at the rig's rate, with its computation delay, `crate::design::sampled_model`).
//! The rotor harmonics are removed from the rig's signals first (as in the FRF route: the
//! unbalance response is not model error). The network is non-recurrent (series-parallel,
//! NARX) on the model-error system of seed Fig. 4.1, whose input is the plant input `u` and
//! whose output is `e`: the network's inputs are the measured past `e(t-1..)` and
//! `u(t-1..)` of every channel (both known at `t`: `e` is the measured output less the
//! model's simulated one), never its own past predictions. One CIN per sensor channel
//! bounds `e(t)` two-sidedly: networks at the 0.05 and 0.95 quantiles, calibrated by split
//! conformal prediction (Romano, Patterson & Candes 2019) on runs that did not train them,
//! to the target coverage (default 0.999), and checked on held-out runs. The guarantee is
//! marginal over a sample of a fresh run, under runs exchangeable (samples within a run are
//! correlated, so it holds over runs, not sample by sample).
//!
//! What each route bounds: the FRF route bounds the operator, `sigma_max(G - G0)(jw)` per
//! frequency, whatever the input, which is what the small-gain condition and W_delta need. The
//! time-domain route bounds the error *signal* under this experiment's excitation and controller,
//! one step ahead given the measured past; its networks are static maps of past signals with no
//! frequency response, and turning them into a bound on `|Delta(jw)|` would need a gain bound of
//! the network over all inputs. So the FRF route feeds W_delta; the time-domain route is the seed's
//! identification of the error signal, reported for comparison (coverage on held-out runs, how much
//! of the error the network predicts, cost).

use super::{error_samples, grid, train_bound_cin, training_points, Measurements, StudyOptions};
use super::{harmonics, held_out_coverage, measure::record_frf, BoundModel};
use crate::context::Study;
use crate::controller::ControllerSpec;
use crate::design::sampled_model;
use crate::error::{Result, StudyError};
use crate::experiments::{identification_run, ID_DURATION_S, REPEATED_RUN_STREAM};
mod options;
mod signals;

pub use options::TimeDomainOptions;

use rayon::prelude::*;
use rig::sim::RunResult;
use serde::Serialize;
use signals::{gather, history, points, regressor, signals, RunPoints};
use std::time::Instant;
use uncertainty::cin::{Calibration, Cin, CinSpec, Training};
use uncertainty::conformal::needed_scores;
use uncertainty::rbf::Placement;

/// Runs of the training runs that calibrate the time-domain CIN (the last ones; the others
/// train it): three tenths, at least one.
fn calibration_runs(train_runs: usize) -> usize {
    ((3 * train_runs) / 10).max(1)
}

/// Samples dropped at the start of each run (the rig's and the model's start transients).
pub const SETTLE_S: f64 = 0.1;
/// Quantiles of the two networks before calibration (many exceedances on either side).
pub const NETWORK_QUANTILES: (f64, f64) = (0.05, 0.95);

/// The time-domain bound of one sensor channel, on the held-out runs.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelBound {
    /// Sensor channel (0-based, the rig's order).
    pub channel: usize,
    /// Fraction of held-out samples inside the calibrated interval.
    pub coverage: f64,
    /// The same for the raw 0.05-0.95 networks.
    pub raw_coverage: f64,
    /// The conformal correction added to each side (um).
    pub correction_um: f64,
    /// Mean width of the calibrated interval (um).
    pub mean_width_um: f64,
    /// Width of the held-out error's own central interval at the coverage (um): the best
    /// constant band, which knows the held-out data.
    pub constant_band_um: f64,
    /// `1 - sum (e - mid)^2 / sum (e - mean e)^2` on the held-out runs, `mid` the interval's
    /// centre: how much of the error signal the network predicts from past signals.
    pub explained_variance: f64,
    /// RMS of the held-out model-error signal (um).
    pub error_rms_um: f64,
}

/// The FRF route on the same runs (additive error, the study's bound), for comparison.
#[derive(Debug, Clone, Serialize)]
pub struct FrfRoute {
    /// Fraction of held-out (run, frequency) samples under the calibrated bound.
    pub coverage: f64,
    /// Whether the bound is conformally calibrated.
    pub calibrated: bool,
    /// Training points (runs x frequencies).
    pub points: usize,
    /// Wall time from the records to the checked bound (s).
    pub seconds: f64,
}

/// A window of one held-out run for the plot (seed Fig. 4.4): the error signal and its
/// bounds on channel 0.
#[derive(Debug, Clone, Serialize)]
pub struct Trace {
    /// Time from the start of the run (s).
    pub t_s: Vec<f64>,
    /// Model-error signal (um).
    pub error_um: Vec<f64>,
    /// Calibrated lower and upper bounds (um).
    pub lower_um: Vec<f64>,
    /// See `lower_um`.
    pub upper_um: Vec<f64>,
}

/// The time-domain route and the FRF route on the same runs.
#[derive(Debug, Clone, Serialize)]
pub struct TimeDomainResult {
    /// Options.
    pub options: TimeDomainOptions,
    /// Runs that trained the networks, calibrated them, and were held out.
    pub runs: (usize, usize, usize),
    /// Network inputs (`L` lags of every output and input channel).
    pub inputs: usize,
    /// Per sensor channel.
    pub channels: Vec<ChannelBound>,
    /// Held-out coverage pooled over the channels.
    pub coverage: f64,
    /// Wall time of the time-domain route from the records to the checked bounds (s).
    pub seconds: f64,
    /// The FRF route on the same runs.
    pub frf: FrfRoute,
    /// Which route feeds W_delta, and why.
    pub feeds_wdelta: &'static str,
    /// A window of the first held-out run, channel 0.
    pub trace: Trace,
}

/// Why the FRF route feeds W_delta (the module documentation says it at length).
pub const FEEDS_WDELTA: &str = "FRF route: it bounds sigma_max(G - G0)(jw) per frequency for any input, \
which the small-gain condition needs; the time-domain route bounds the error signal of this experiment one step ahead \
(no frequency response of the network)";

/// Trains, calibrates and checks the bound of channel `ch`.
fn channel_bound(
    ch: usize,
    train: &[RunPoints],
    cal: &[RunPoints],
    held: &[RunPoints],
    opt: &TimeDomainOptions,
) -> Result<(ChannelBound, Cin)> {
    let (x, y) = gather(train, ch, opt.max_train_points);
    let spec = CinSpec {
        lower_q: Some(NETWORK_QUANTILES.0),
        upper_q: Some(NETWORK_QUANTILES.1),
        placement: Placement {
            neurons: opt.neurons.min(x.len() / 4).max(1),
            overlap: 1.0,
            seed: 1 + ch as u64,
        },
        training: Training::Batch,
        calibrate: 0.0,
        normalised: false,
        target: None,
        bands: 1,
        seed: 2,
    };
    let mut cin = Cin::train(&x, &y, &spec)?;
    let (xc, yc) = gather(cal, ch, usize::MAX);
    let scores: Vec<f64> = xc.iter().zip(&yc).map(|(r, v)| cin.score(r, *v)).collect();
    let key: Vec<f64> = xc.iter().map(|r| r[0]).collect();
    let calibration = Calibration::fit(&key, &scores, opt.coverage, false, 1)?;
    let correction = calibration.correction_at(0.0);
    cin.calibration = Some(calibration);
    let (xh, yh) = gather(held, ch, usize::MAX);
    let n = yh.len().max(1) as f64;
    let (mut inside, mut raw, mut width, mut res2) = (0usize, 0usize, 0.0, 0.0);
    for (r, &v) in xh.iter().zip(&yh) {
        let (lo, hi) = cin.bounds(r);
        let (rlo, rhi) = cin.raw_bounds(r);
        inside += usize::from(v >= lo && v <= hi);
        raw += usize::from(v >= rlo && v <= rhi);
        width += hi - lo;
        res2 += (v - 0.5 * (lo + hi)).powi(2);
    }
    let mean = yh.iter().sum::<f64>() / n;
    let var = yh.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
    let mut sorted = yh.clone();
    sorted.sort_by(f64::total_cmp);
    let q = |p: f64| sorted[((p * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1)];
    let tail = 0.5 * (1.0 - opt.coverage);
    Ok((
        ChannelBound {
            channel: ch,
            coverage: inside as f64 / n,
            raw_coverage: raw as f64 / n,
            correction_um: correction,
            mean_width_um: width / n,
            constant_band_um: q(1.0 - tail) - q(tail),
            explained_variance: 1.0 - res2 / var.max(f64::MIN_POSITIVE),
            error_rms_um: (yh.iter().map(|v| v * v).sum::<f64>() / n).sqrt(),
        },
        cin,
    ))
}

/// The FRF route's additive bound on the same records (the single-speed study's CIN and
/// calibration), checked on the same held-out runs.
fn frf_route(study: &Study, records: &[RunResult], train_runs: usize, opt: &TimeDomainOptions) -> Result<FrfRoute> {
    let t0 = Instant::now();
    let cfg = study.config();
    let rpm = cfg.rig.design_speed_rpm;
    let freqs = grid(rpm);
    let table = uncertainty::frf::Harmonics::new(
        records.first().map_or(0, RunResult::samples),
        cfg.rig.sample_time_s,
        &harmonics(rpm),
    );
    let frfs = records
        .par_iter()
        .map(|r| record_frf(r.dt, &table, &r.u, &r.y, &r.excitation, r.actuators, r.sensors, &freqs))
        .collect::<Result<Vec<_>>>()?;
    let m = Measurements {
        freqs,
        frfs,
        simulated: true,
    };
    let g0d = sampled_model(study, &opt.model.electronics_model(study)?)?;
    let samples = error_samples(&m, &g0d)?.additive;
    let sopt = StudyOptions {
        model: opt.model,
        runs: opt.runs,
        quantile: opt.coverage,
        order: None,
        neurons: None,
        bands: super::DEFAULT_BANDS,
        estimator: super::BoundEstimator::Cin,
    };
    let (x, y) = training_points(&samples, &m.freqs, 0..train_runs, &[]);
    let (cin, calibrated) = train_bound_cin(&x, &y, m.freqs.len().div_ceil(2), &sopt)?;
    let (_, coverage) = held_out_coverage(&samples, &m.freqs, train_runs, &BoundModel::Cin(Box::new(cin)), &|f| {
        vec![f.log10()]
    });
    Ok(FrfRoute {
        coverage,
        calibrated,
        points: x.len(),
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Refuses, before any run, options whose calibration runs hold fewer points than the
/// coverage needs (`ceil(q / (1 - q))` scores).
fn check_calibration_points(opt: &TimeDomainOptions, dt: f64) -> Result<()> {
    let steps = (ID_DURATION_S / dt).round() as usize;
    let first = ((SETTLE_S / dt).round() as usize).max(history(opt));
    let per_run = steps.saturating_sub(first).div_ceil(opt.decimation);
    let cal = calibration_runs(opt.runs - opt.runs / 4);
    let needed = needed_scores(opt.coverage);
    if cal * per_run >= needed {
        return Ok(());
    }
    Err(StudyError::invalid(
        "runs",
        opt.runs,
        format!(
            "enough calibration samples for {}: {cal} calibration runs x {per_run} points (--decimation {}) < \
             {needed}; more runs or a smaller --decimation",
            opt.coverage, opt.decimation
        ),
    ))
}

/// Samples of the plotted window (50 ms at 10 kHz).
const TRACE_SAMPLES: usize = 500;

/// Runs the identification experiment `opt.runs` times with the seed PID (the FRF route's
/// streams, so the same data) and compares the two routes on them; `progress` is called once
/// per run.
pub fn run_time_domain(
    study: &Study,
    opt: &TimeDomainOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<TimeDomainResult> {
    opt.validate()?;
    let cfg = study.config();
    let plant = study.plant()?;
    check_calibration_points(opt, cfg.rig.sample_time_s)?;
    let records = (0..opt.runs)
        .into_par_iter()
        .map(|k| -> Result<RunResult> {
            let r = identification_run(cfg, plant, &ControllerSpec::SeedPid, REPEATED_RUN_STREAM + k as u64)?;
            progress();
            Ok(r)
        })
        .collect::<Result<Vec<_>>>()?;
    let train_runs = opt.runs - opt.runs / 4;
    let cal_runs = calibration_runs(train_runs);
    let frf = frf_route(study, &records, train_runs, opt)?;

    let t0 = Instant::now();
    let g0d = sampled_model(study, &opt.model.electronics_model(study)?)?;
    let pid = ControllerSpec::SeedPid.state_space(cfg)?;
    let closed_loop = lti::connect::feedback(&g0d, &pid, lti::connect::FeedbackSign::Positive)?;
    if !lti::analysis::is_stable(&closed_loop)? {
        return Err(StudyError::Experiment {
            what: format!("time-domain model error of the {} model", opt.model.label()),
            reason: "the design model is unstable in closed loop with the seed PID, so it has no response to compare"
                .into(),
        });
    }
    // One table of the harmonics' sinusoids for every record (the runs share their length).
    let h = uncertainty::frf::Harmonics::new(
        records[0].samples(),
        cfg.rig.sample_time_s,
        &harmonics(cfg.rig.design_speed_rpm),
    );
    let (ny, nu) = (records[0].sensors, records[0].actuators);
    let first = (SETTLE_S / cfg.rig.sample_time_s).round() as usize;
    let sig = records
        .par_iter()
        .map(|r| signals(r, &closed_loop, &h))
        .collect::<Result<Vec<_>>>()?;
    let data: Vec<_> = sig.iter().map(|s| points(s, ny, nu, first, opt)).collect();
    let (train, rest) = data.split_at(train_runs - cal_runs);
    let (cal, held) = rest.split_at(cal_runs);
    let fitted = (0..ny)
        .into_par_iter()
        .map(|ch| channel_bound(ch, train, cal, held, opt))
        .collect::<Result<Vec<_>>>()?;
    let seconds = t0.elapsed().as_secs_f64();

    let s = &sig[train_runs];
    let cin = &fitted[0].1;
    let steps = s.e.len() / ny;
    let (mut trace_t, mut e0, mut lo, mut hi) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let start = first.max(history(opt));
    for t in start..(start + TRACE_SAMPLES).min(steps) {
        let (a, b) = cin.bounds(&regressor(s, t, ny, nu, opt));
        trace_t.push(t as f64 * cfg.rig.sample_time_s);
        e0.push(s.e[t * ny]);
        lo.push(a);
        hi.push(b);
    }
    let channels: Vec<ChannelBound> = fitted.into_iter().map(|(c, _)| c).collect();
    let coverage = channels.iter().map(|c| c.coverage).sum::<f64>() / channels.len().max(1) as f64;
    Ok(TimeDomainResult {
        options: *opt,
        runs: (train_runs - cal_runs, cal_runs, opt.runs - train_runs),
        inputs: opt.lags * (ny + nu),
        channels,
        coverage,
        seconds,
        frf,
        feeds_wdelta: FEEDS_WDELTA,
        trace: Trace {
            t_s: trace_t,
            error_um: e0,
            lower_um: lo,
            upper_um: hi,
        },
    })
}
