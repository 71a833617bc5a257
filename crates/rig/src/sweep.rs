//! Speed sweeps (seed Sec. 3.3: 0 to 10 krpm, Table 3.1 and Figs. 3.5-3.11): one constant-speed
//! run per speed with a settling time, then a given number of recorded rotor cycles; SSE per
//! cycle per bearing (seed Eq. 3.3), peak displacement and ISO 14839-2 zone, RMS current,
//! touchdowns, and the orbit of the recorded cycles.
//!
//! Speeds run in parallel (rayon). Each speed draws its noise from its own stream of the
//! rig's seed, numbered by the speed's index, so the results are identical for any number
//! of threads.

use crate::controller::DiscreteController;
use crate::error::{Result, RigError};
use crate::metrics::{orbit, peak_radius, rms_current, samples_per_cycle, sse_per_cycle, IsoZone};
use crate::profile::{SpeedProfile, Unbalance};
use crate::sim::{RunSpec, Simulator, Stop};
use rayon::prelude::*;

/// What a sweep does.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// Speeds (rpm).
    pub speeds_rpm: Vec<f64>,
    /// Settling time before recording (s).
    pub settle_s: f64,
    /// Rotor cycles recorded per speed (at standstill: the time of one cycle at 1 krpm per
    /// cycle, so the standstill point has a comparable record).
    pub cycles: usize,
    /// Unbalances (residual plus test masses).
    pub unbalance: Vec<Unbalance>,
}

impl SweepSpec {
    /// Speeds `from, from + step, ..` up to `to` inclusive (rpm).
    pub fn speeds(from_rpm: f64, to_rpm: f64, step_rpm: f64) -> Result<Vec<f64>> {
        if !(from_rpm >= 0.0 && to_rpm >= from_rpm && step_rpm > 0.0 && from_rpm.is_finite() && to_rpm.is_finite()) {
            return Err(RigError::InvalidParameter {
                field: "sweep".into(),
                value: format!("from {from_rpm} to {to_rpm} step {step_rpm}"),
                allowed: "0 <= from <= to, step > 0".into(),
            });
        }
        let n = ((to_rpm - from_rpm) / step_rpm + 1e-9).floor() as usize;
        if n > 10_000 {
            return Err(RigError::InvalidParameter {
                field: "sweep.step_rpm".into(),
                value: step_rpm.to_string(),
                allowed: "at most 10000 speeds".into(),
            });
        }
        Ok((0..=n).map(|k| from_rpm + k as f64 * step_rpm).collect())
    }
}

/// The result at one speed.
#[derive(Debug, Clone)]
pub struct SpeedPoint {
    /// Speed (rpm).
    pub rpm: f64,
    /// SSE per cycle per bearing (m^2), seed Eq. (3.3); None at standstill or after a stop.
    pub sse_per_bearing: Option<Vec<f64>>,
    /// Their sum (m^2).
    pub sse_sum: Option<f64>,
    /// Largest radial sensor displacement while recording (m).
    pub peak_radius_m: f64,
    /// ISO 14839-2 zone of the peak against the touchdown clearance.
    pub zone: IsoZone,
    /// RMS control current while recording (A).
    pub rms_current_a: f64,
    /// Touchdown events over the whole run.
    pub touchdowns: usize,
    /// Why the run ended early, if it did.
    pub stop: Option<Stop>,
    /// Recorded orbit per sensor (m).
    pub orbit: Vec<Vec<(f64, f64)>>,
}

/// Runs the sweep; `controller` builds a fresh controller per speed, `progress` is called
/// once per finished speed (from any thread).
pub fn sweep(
    sim: &Simulator<'_>,
    controller: &(dyn Fn() -> Result<Box<dyn DiscreteController>> + Sync),
    spec: &SweepSpec,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SpeedPoint>> {
    if spec.cycles == 0 || !(spec.settle_s >= 0.0 && spec.settle_s <= 600.0) {
        return Err(RigError::InvalidParameter {
            field: "sweep".into(),
            value: format!("settle {} s, {} cycles", spec.settle_s, spec.cycles),
            allowed: "0 <= settle <= 600 s, cycles >= 1".into(),
        });
    }
    let dt = sim.dt();
    let clearance = sim.touchdown_clearance_m();
    spec.speeds_rpm
        .par_iter()
        .enumerate()
        .map(|(idx, &rpm)| {
            let per_cycle = samples_per_cycle(rpm, dt).unwrap_or_else(|| (0.06 / dt).round() as usize);
            let record = per_cycle * spec.cycles;
            let settle = (spec.settle_s / dt).round() as usize;
            let run_spec = RunSpec {
                profile: SpeedProfile::Constant(rpm),
                duration_s: (settle + record) as f64 * dt,
                unbalance: spec.unbalance.clone(),
                excitation_a: 0.0,
                stream: idx as u64,
            };
            let mut k = controller()?;
            let run = sim.run(k.as_mut(), &run_spec)?;
            let from = run.samples().saturating_sub(record);
            let sse = if rpm > 0.0 {
                sse_per_cycle(&run, rpm, spec.cycles)
            } else {
                None
            };
            let peak = peak_radius(&run, from);
            progress();
            Ok(SpeedPoint {
                rpm,
                sse_sum: sse.as_ref().map(|s| s.1),
                sse_per_bearing: sse.map(|s| s.0),
                peak_radius_m: peak,
                zone: if run.stop.is_some() {
                    IsoZone::D
                } else {
                    IsoZone::of(peak, clearance)
                },
                rms_current_a: rms_current(&run, from),
                touchdowns: run.touchdowns.len(),
                stop: run.stop,
                orbit: orbit(&run, record),
            })
        })
        .collect()
}
