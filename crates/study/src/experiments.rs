//! The experiments of the seed on the rig: the identification experiment (Sec. 2.3), speed
//! sweeps with and without the test mass (Sec. 3.3, Table 3.1), single runs, and their
//! typed summaries.

use crate::config::RigConfig;
use crate::controller::ControllerSpec;
use crate::error::{Result, StudyError};
use rig::metrics::{peak_radius, rms_current, sse_per_cycle, IsoZone};
use rig::plant::RigPlant;
use rig::profile::{rig_unbalance, SpeedProfile};
use rig::sim::{RunResult, RunSpec, Simulator};
use rig::sweep::{sweep, SpeedPoint, SweepSpec};
use serde::Serialize;
use std::path::Path;

/// Identification experiment: excitation amplitude (A). 0.05 A of uniform noise moves the
/// rotor by a few um at 6 krpm, well inside the 250 um clearance, while dominating the sensor
/// noise (0.1 um) across the band the eighth-order model covers.
pub const ID_EXCITATION_A: f64 = 0.05;
/// Excitation amplitude (A) of the update loop's identification runs with an intelligent
/// controller in the loop (seed Sec. 5.4). Three times [`ID_EXCITATION_A`]: the intelligent
/// controllers' loop gain is high around the first bending modes (110-140 Hz), where 0.05 A
/// left the closed-loop FRF noise-dominated (run samples from -48 to -83 dB against an exact
/// error of -84 dB). Measured on the analytic model, location-scale bound: with 0.05 A the
/// first update moved the bound 38.7 dB and its redesign was unstable on the rig; with 0.15 A
/// every redesign is stable (worst peaks 18.3, 11.1, 11.6 dB) and the third update moves the
/// bound 2.2 dB. 0.15 A is a tenth of the 1.61 A bias current.
pub const UPDATE_EXCITATION_A: f64 = 0.15;
/// Length of the identification record (s).
pub const ID_DURATION_S: f64 = 3.0;
/// Noise stream of the identification data set (the uncertainty study's repeated runs use
/// streams from [`REPEATED_RUN_STREAM`] on).
pub const ID_STREAM: u64 = 1000;
/// First noise stream of the repeated identification runs (stream `REPEATED_RUN_STREAM + k`).
pub const REPEATED_RUN_STREAM: u64 = 2000;
/// Samples of the identification record used for estimation; the rest validate.
pub const ID_ESTIMATION_SAMPLES: usize = 20_000;
/// Speed step of the seed's sweeps (rpm).
pub const SWEEP_STEP_RPM: f64 = 500.0;
/// Settling time before recording at each sweep speed (s).
pub const SWEEP_SETTLE_S: f64 = 0.5;
/// Rotor cycles recorded per sweep speed.
pub const SWEEP_CYCLES: usize = 20;

/// The rig's simulator for a config.
pub fn simulator<'a>(cfg: &'a RigConfig, plant: &'a RigPlant) -> Result<Simulator<'a>> {
    Ok(Simulator::new(
        plant,
        &cfg.virtual_rig,
        cfg.rig.sample_time_s,
        cfg.rig.max_speed_rpm,
    )?)
}

/// The identification experiment (seed Sec. 2.3) with `controller` in the loop: constant
/// design speed, uniform excitation on every control current, noise stream `stream`. The
/// same stream gives the same record, bit for bit. Errors when the rotor does not levitate
/// throughout.
pub fn identification_run(
    cfg: &RigConfig,
    plant: &RigPlant,
    controller: &ControllerSpec,
    stream: u64,
) -> Result<RunResult> {
    identification_run_excited(cfg, plant, controller, stream, ID_EXCITATION_A)
}

/// [`identification_run`] with excitation amplitude `excitation_a` (A).
pub fn identification_run_excited(
    cfg: &RigConfig,
    plant: &RigPlant,
    controller: &ControllerSpec,
    stream: u64,
    excitation_a: f64,
) -> Result<RunResult> {
    let sim = simulator(cfg, plant)?;
    let spec = RunSpec {
        profile: SpeedProfile::Constant(cfg.rig.design_speed_rpm),
        duration_s: ID_DURATION_S,
        unbalance: rig_unbalance(&cfg.fe, &cfg.virtual_rig, plant.mass_kg, 0.0)?,
        excitation_a,
        stream,
    };
    let mut k = controller.factory(cfg)?()?;
    let run = sim.run(k.as_mut(), &spec)?;
    if !run.levitated() {
        let reason = match (&run.stop, run.touchdowns.first()) {
            (Some(stop), _) => format!("stopped: {stop}"),
            (None, Some(t)) => format!("touched down at t = {:.4} s at bearing {}", t.t_s, t.actuator),
            (None, None) => "did not levitate".into(),
        };
        return Err(StudyError::Experiment {
            what: format!(
                "identification experiment (stream {stream}) with the {}",
                controller.label()
            ),
            reason,
        });
    }
    Ok(run)
}

/// The seed's sweep (0 to the rig's top speed in 500 rpm steps, 0.5 s settling, 20 cycles)
/// with a test mass of `test_mass_g` grams on the balancing disk (0 = residual unbalance
/// only).
pub fn seed_sweep(cfg: &RigConfig, plant: &RigPlant, test_mass_g: f64) -> Result<SweepSpec> {
    Ok(SweepSpec {
        speeds_rpm: SweepSpec::speeds(0.0, cfg.rig.max_speed_rpm, SWEEP_STEP_RPM)?,
        settle_s: SWEEP_SETTLE_S,
        cycles: SWEEP_CYCLES,
        unbalance: rig_unbalance(&cfg.fe, &cfg.virtual_rig, plant.mass_kg, test_mass_g)?,
    })
}

/// Runs a sweep; `progress` is called once per finished speed (from any thread).
pub fn run_sweep(
    cfg: &RigConfig,
    plant: &RigPlant,
    controller: &ControllerSpec,
    spec: &SweepSpec,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SpeedPoint>> {
    let sim = simulator(cfg, plant)?;
    let make = controller.factory(cfg)?;
    Ok(sweep(&sim, make.as_ref(), spec, progress)?)
}

/// One speed of a sweep, as written to JSON.
#[derive(Debug, Clone, Serialize)]
pub struct SpeedRow {
    /// Speed (rpm).
    pub rpm: f64,
    /// SSE per cycle per bearing (m^2).
    pub sse_per_bearing_m2: Option<Vec<f64>>,
    /// Sum over bearings (m^2).
    pub sse_sum_m2: Option<f64>,
    /// Peak radial displacement (m).
    pub peak_radius_m: f64,
    /// ISO 14839-2 zone.
    pub iso_14839_2_zone: IsoZone,
    /// RMS control current (A).
    pub rms_current_a: f64,
    /// Touchdown events.
    pub touchdowns: usize,
    /// Why the run stopped early, if it did.
    pub stopped: Option<String>,
}

/// The JSON rows of a sweep.
pub fn sweep_rows(points: &[SpeedPoint]) -> Vec<SpeedRow> {
    points
        .iter()
        .map(|p| SpeedRow {
            rpm: p.rpm,
            sse_per_bearing_m2: p.sse_per_bearing.clone(),
            sse_sum_m2: p.sse_sum,
            peak_radius_m: p.peak_radius_m,
            iso_14839_2_zone: p.zone,
            rms_current_a: p.rms_current_a,
            touchdowns: p.touchdowns,
            stopped: p.stop.map(|s| s.to_string()),
        })
        .collect()
}

/// A touchdown event of a run summary.
#[derive(Debug, Clone, Serialize)]
pub struct TouchdownRow {
    /// Time (s).
    pub t_s: f64,
    /// Bearing index.
    pub actuator: usize,
    /// Radius at contact (m).
    pub peak_radius_m: f64,
}

/// The metrics of one run (over its second half, after the start transient).
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Speed at the start (rpm).
    pub from_rpm: f64,
    /// Speed at the end (rpm).
    pub to_rpm: f64,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Logged samples.
    pub samples: usize,
    /// Touchdown events.
    pub touchdowns: Vec<TouchdownRow>,
    /// Control periods in contact.
    pub contact_samples: usize,
    /// Why the run stopped early.
    pub stopped: Option<String>,
    /// SSE per cycle per bearing (m^2; constant-speed runs only).
    pub sse_per_cycle_m2: Option<Vec<f64>>,
    /// Their sum (m^2).
    pub sse_per_cycle_sum_m2: Option<f64>,
    /// Peak radial displacement (m).
    pub peak_radius_m: f64,
    /// ISO 14839-2 zone of the peak against the touchdown clearance (D after a stop).
    pub iso_14839_2_zone: IsoZone,
    /// RMS control current (A).
    pub rms_current_a: f64,
    /// Hash of the rig config the run used.
    pub config_hash: String,
}

/// The metrics of `run` (made to `spec`) over its second half.
pub fn summarize_run(cfg: &RigConfig, run: &RunResult, spec: &RunSpec) -> RunSummary {
    let samples = run.samples();
    let dt = run.dt;
    let end_rpm = spec.profile.rpm(spec.duration_s);
    let from = samples / 2;
    let cycles = ((samples - from) as f64 * dt * end_rpm / 60.0).floor() as usize;
    let sse = if spec.profile.is_constant() && cycles > 0 {
        sse_per_cycle(run, end_rpm, cycles)
    } else {
        None
    };
    let peak = peak_radius(run, from);
    RunSummary {
        from_rpm: spec.profile.rpm(0.0),
        to_rpm: end_rpm,
        duration_s: spec.duration_s,
        samples,
        touchdowns: run
            .touchdowns
            .iter()
            .map(|t| TouchdownRow {
                t_s: t.t_s,
                actuator: t.actuator,
                peak_radius_m: t.peak_radius_m,
            })
            .collect(),
        contact_samples: run.contact_samples,
        stopped: run.stop.map(|s| s.to_string()),
        sse_per_cycle_m2: sse.as_ref().map(|s| s.0.clone()),
        sse_per_cycle_sum_m2: sse.as_ref().map(|s| s.1),
        peak_radius_m: peak,
        iso_14839_2_zone: if run.stop.is_some() {
            IsoZone::D
        } else {
            IsoZone::of(peak, cfg.virtual_rig.touchdown_clearance_m)
        },
        rms_current_a: rms_current(run, from),
        config_hash: rig::log::config_hash(&cfg.source_text),
    }
}

/// Samples of the orbit plot of a run: three rotor cycles at the end speed (600 samples a
/// cycle when standing still), at most the whole run.
pub fn orbit_plot_samples(run: &RunResult, end_rpm: f64) -> usize {
    rig::metrics::samples_per_cycle(end_rpm, run.dt)
        .unwrap_or(600)
        .min(run.samples())
        * 3
}

/// Reads a speed table: lines `t_s,rpm`, `#` comments, an optional header line; checked as a
/// speed profile.
pub fn read_speed_table(path: &Path) -> Result<SpeedProfile> {
    let text = std::fs::read_to_string(path).map_err(|e| StudyError::file("speed table", path, e))?;
    let mut pts = Vec::new();
    let mut first_data_line = true;
    // Read by the csv crate: quoting, a byte-order mark, `#` comments and blank lines.
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    for rec in rd.records() {
        let rec = rec.map_err(|e| StudyError::file("speed table", path, e.to_string()))?;
        let line = rec.position().map_or(0, |p| {
            let b = (p.byte() as usize).min(text.len());
            text.as_bytes()[..b].iter().filter(|c| **c == b'\n').count() + 1
        });
        let cells: Vec<&str> = rec.iter().collect();
        if cells.iter().all(|c| c.is_empty()) {
            continue;
        }
        let parsed: Option<(f64, f64)> = match cells.as_slice() {
            [t, r] => t.parse().ok().zip(r.parse().ok()),
            _ => None,
        };
        match parsed {
            Some(p) => pts.push(p),
            None if first_data_line => {} // a header
            None => {
                return Err(StudyError::file(
                    "speed table",
                    path,
                    format!(
                        "line {line}: expected `t_s,rpm` (two numbers), found {:?}",
                        cells.join(",")
                    ),
                ))
            }
        }
        first_data_line = false;
    }
    let p = SpeedProfile::Table(pts);
    p.validate(f64::INFINITY)
        .map_err(|e| StudyError::file("speed table", path, e))?;
    Ok(p)
}

/// Longest single run (simulated seconds).
pub const MAX_RUN_S: f64 = 600.0;

/// One run on the rig (`amb rig run`).
#[derive(Debug, Clone, PartialEq)]
pub struct RunRequest {
    /// Speed over time.
    pub profile: SpeedProfile,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Test mass on the balancing disk (g).
    pub test_mass_g: f64,
    /// Uniform excitation on every control current (A).
    pub excitation_a: f64,
    /// Noise stream of the rig's seed: runs with different streams draw independent sensor
    /// noise and excitation, the same stream the same, bit for bit.
    pub stream: u64,
}

impl RunRequest {
    /// A constant speed (`ramp_to_rpm` = None) or a ramp over the run; speeds checked against
    /// the rig's range, errors name the option.
    pub fn speeds(cfg: &RigConfig, speed_rpm: f64, ramp_to_rpm: Option<f64>, duration_s: f64) -> Result<SpeedProfile> {
        cfg.check_speed("speed_rpm", speed_rpm)?;
        Ok(match ramp_to_rpm {
            None => SpeedProfile::Constant(speed_rpm),
            Some(to) => {
                cfg.check_speed("ramp_to_rpm", to)?;
                check_duration(cfg, duration_s)?;
                SpeedProfile::ramp(speed_rpm, to, duration_s)?
            }
        })
    }
}

/// A run lasts at least one sample period and at most [`MAX_RUN_S`].
fn check_duration(cfg: &RigConfig, d: f64) -> Result<()> {
    let dt = cfg.rig.sample_time_s;
    if !(d >= dt && d <= MAX_RUN_S) {
        return Err(StudyError::invalid(
            "duration",
            d,
            format!("one sample period ({dt} s) <= duration <= {MAX_RUN_S} s"),
        ));
    }
    Ok(())
}

/// The options of a run checked by the names the user gave them (the rig checks them again
/// in its own terms).
fn check_run_options(cfg: &RigConfig, req: &RunRequest) -> Result<()> {
    check_duration(cfg, req.duration_s)?;
    if !(0.0..=1000.0).contains(&req.test_mass_g) {
        return Err(StudyError::invalid("imbalance_g", req.test_mass_g, "0 to 1000 g"));
    }
    let limit = cfg.virtual_rig.amplifier_limit_a;
    if !(0.0..=limit).contains(&req.excitation_a) {
        return Err(StudyError::invalid(
            "excitation_a",
            req.excitation_a,
            format!("0 to the amplifier limit virtual_rig.amplifier_limit_a = {limit} A"),
        ));
    }
    Ok(())
}

/// Runs `controller` on the rig as `req` asks; returns the log, the run's spec and its
/// summary.
pub fn run_once(
    cfg: &RigConfig,
    plant: &RigPlant,
    controller: &ControllerSpec,
    req: &RunRequest,
) -> Result<(RunResult, RunSpec, RunSummary)> {
    let (lo, hi) = req.profile.range();
    cfg.check_speed("speed_rpm", lo)?;
    cfg.check_speed("speed_rpm", hi)?;
    check_run_options(cfg, req)?;
    let spec = RunSpec {
        profile: req.profile.clone(),
        duration_s: req.duration_s,
        unbalance: rig_unbalance(&cfg.fe, &cfg.virtual_rig, plant.mass_kg, req.test_mass_g)?,
        excitation_a: req.excitation_a,
        stream: req.stream,
    };
    let sim = simulator(cfg, plant)?;
    let mut k = controller.factory(cfg)?()?;
    let run = sim.run(k.as_mut(), &spec)?;
    let summary = summarize_run(cfg, &run, &spec);
    Ok((run, spec, summary))
}
