//! Metrics of a run: SSE per rotor cycle (seed Eq. 3.3), peak radial displacement and its
//! ISO 14839-2 zone, RMS control current, and the orbit of the last cycles.
//!
//! ISO 14839-2:2004 (vibration of rotating machinery with AMBs, evaluation) grades the
//! maximum radial displacement at the sensors against the minimum clearance `C_min`
//! (here the touchdown-bearing clearance): zone A below 0.3 `C_min`, B below 0.4 `C_min`,
//! C below 0.5 `C_min`, D beyond (limits as recalled from the standard's Table 1; the
//! thresholds are constants below, so a user with the standard at hand can check them).

use crate::sim::RunResult;
use serde::{Deserialize, Serialize};

/// Zone boundaries of ISO 14839-2 as fractions of the minimum clearance.
pub const ISO_14839_2_LIMITS: [f64; 3] = [0.3, 0.4, 0.5];

/// ISO 14839-2 evaluation zone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum IsoZone {
    /// Newly commissioned machines.
    A,
    /// Unrestricted long-term operation.
    B,
    /// Restricted operation.
    C,
    /// Damage may occur.
    D,
}

impl IsoZone {
    /// The zone of a peak displacement against the minimum clearance.
    pub fn of(peak_m: f64, clearance_m: f64) -> Self {
        let f = peak_m / clearance_m;
        if !(f < ISO_14839_2_LIMITS[2]) {
            IsoZone::D
        } else if f >= ISO_14839_2_LIMITS[1] {
            IsoZone::C
        } else if f >= ISO_14839_2_LIMITS[0] {
            IsoZone::B
        } else {
            IsoZone::A
        }
    }
}

/// Samples per rotor cycle at `rpm` for sample time `dt` (None at standstill).
pub fn samples_per_cycle(rpm: f64, dt: f64) -> Option<usize> {
    if !(rpm > 0.0) {
        return None;
    }
    let n = (60.0 / (rpm * dt)).round() as usize;
    (n > 0).then_some(n)
}

/// SSE per rotor cycle, seed Eq. (3.3): `SSE = sum_{k=1..N} (r_d - r_m(kT))^2` with
/// `r_d = 0`, `r_m` the radial distance from the bearing centre at each sensor and `N` the
/// samples of one cycle; averaged over the last `cycles` complete cycles. Returns one value
/// per sensor (bearing) plus their sum (m^2); None if the run stopped early or is too short.
pub fn sse_per_cycle(run: &RunResult, rpm: f64, cycles: usize) -> Option<(Vec<f64>, f64)> {
    let n = samples_per_cycle(rpm, run.dt)?;
    let total = n * cycles;
    let samples = run.samples();
    if cycles == 0 || samples < total || run.stop.is_some() {
        return None;
    }
    let ns = run.sensors / 2;
    let tail = &run.y[(samples - total) * run.sensors..];
    let per: Vec<f64> = (0..ns)
        .map(|s| {
            tail.chunks_exact(run.sensors)
                .map(|y| y[s] * y[s] + y[ns + s] * y[ns + s])
                .sum::<f64>()
                / cycles as f64
        })
        .collect();
    let sum = per.iter().sum();
    Some((per, sum))
}

/// Largest radial displacement at any sensor over samples `from..` (m).
pub fn peak_radius(run: &RunResult, from: usize) -> f64 {
    let ns = run.sensors / 2;
    run.y.chunks_exact(run.sensors.max(1)).skip(from).fold(0.0f64, |m, y| {
        (0..ns).fold(m, |m, s| m.max((y[s] * y[s] + y[ns + s] * y[ns + s]).sqrt()))
    })
}

/// RMS of the control currents over samples `from..` (A), all channels together.
pub fn rms_current(run: &RunResult, from: usize) -> f64 {
    let tail = run.u.get(from * run.actuators..).unwrap_or(&[]);
    if tail.is_empty() {
        return 0.0;
    }
    (tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64).sqrt()
}

/// The orbit `(x, y)` per sensor over the last `samples` samples (m).
pub fn orbit(run: &RunResult, samples: usize) -> Vec<Vec<(f64, f64)>> {
    let ns = run.sensors / 2;
    let total = run.samples();
    let from = total.saturating_sub(samples);
    (0..ns)
        .map(|s| {
            run.y
                .chunks_exact(run.sensors)
                .skip(from)
                .map(|y| (y[s], y[ns + s]))
                .collect()
        })
        .collect()
}
