//! Speed ramps on the rig (seed Ch. 1 and Ch. 6; issue 17 item 6): the same run-up, 0 to
//! the rig's maximum speed, at several rates, with and without the test mass, for each
//! controller. Interpolated (or switched) gain scheduling is known to lose stability when
//! the scheduling variable moves fast; these runs measure whether it does on this rig, next
//! to an LTI controller that ignores the speed and a scheduled one. The metrics are those of
//! `amb rig run` over the second half of each run (the upper half of the speed range).

use crate::context::Study;
use crate::controller::ControllerSpec;
use crate::error::{Result, StudyError};
use crate::experiments::{run_once, RunRequest};
use rayon::prelude::*;
use rig::metrics::IsoZone;
use rig::profile::SpeedProfile;
use serde::Serialize;

/// Run-up durations (s) of the ramps: 0 -> 10 krpm in 10 s, 2 s (the rig's drive, 524
/// rad/s^2) and 0.5 s (four times faster than the drive can).
pub const RAMP_DURATIONS_S: [f64; 3] = [10.0, 2.0, 0.5];

/// Test masses (g) of the ramps: none and the seed's 1 g.
pub const RAMP_TEST_MASSES_G: [f64; 2] = [0.0, 1.0];

/// One run-up.
#[derive(Debug, Clone, Serialize)]
pub struct RampRun {
    /// Which controller.
    pub controller: String,
    /// Run-up time (s).
    pub duration_s: f64,
    /// Acceleration (rad/s^2).
    pub rate_rad_s2: f64,
    /// Test mass (g).
    pub test_mass_g: f64,
    /// Why the run stopped early (`None`: it ran to the end).
    pub stopped: Option<String>,
    /// Touchdown events.
    pub touchdowns: usize,
    /// Peak radial displacement over the second half (m).
    pub peak_radius_m: f64,
    /// ISO 14839-2 zone of that peak.
    pub zone: IsoZone,
    /// RMS control current over the second half (A).
    pub rms_current_a: f64,
}

impl RampRun {
    /// Levitated to the end without a touchdown.
    pub fn held(&self) -> bool {
        self.stopped.is_none() && self.touchdowns == 0
    }
}

/// Every controller of `controllers` (label, spec) on a run-up from 0 to the rig's maximum
/// speed in each of `durations_s`, with each of `test_masses_g`; the runs are independent
/// and run in parallel (noise stream 0: the same noise for every controller).
pub fn ramp_runs(
    study: &Study,
    controllers: &[(String, ControllerSpec)],
    durations_s: &[f64],
    test_masses_g: &[f64],
) -> Result<Vec<RampRun>> {
    let cfg = study.config();
    let plant = study.plant()?;
    let max = cfg.rig.max_speed_rpm;
    let mut jobs = Vec::new();
    for (label, spec) in controllers {
        for &d in durations_s {
            for &m in test_masses_g {
                jobs.push((label, spec, d, m));
            }
        }
    }
    jobs.par_iter()
        .map(|&(label, spec, d, m)| {
            if !(d > 0.0 && d.is_finite()) {
                return Err(StudyError::invalid("ramp duration", d, "> 0 s, finite"));
            }
            let req = RunRequest {
                profile: SpeedProfile::ramp(0.0, max, d)?,
                duration_s: d,
                test_mass_g: m,
                excitation_a: 0.0,
                stream: 0,
            };
            let (_, _, s) = run_once(cfg, plant, spec, &req)?;
            Ok(RampRun {
                controller: label.clone(),
                duration_s: d,
                rate_rad_s2: rotor::rpm_to_rad_s(max) / d,
                test_mass_g: m,
                stopped: s.stopped,
                touchdowns: s.touchdowns.len(),
                peak_radius_m: s.peak_radius_m,
                zone: s.iso_14839_2_zone,
                rms_current_a: s.rms_current_a,
            })
        })
        .collect()
}
