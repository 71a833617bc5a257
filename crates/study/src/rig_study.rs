//! The virtual rig (seed Sec. 2.3, 3.3): the seed's PID on the rig's sampled linearisation
//! over speed, its sweeps 0-10 krpm without and with the 1 g test mass, the identification
//! data set and the rig's true linearisation at the design speed.

use crate::context::Study;
use crate::controller::ControllerSpec;
use crate::error::Result;
use crate::experiments::{run_sweep, seed_sweep};
use crate::nominal::rig_loop_plant;
use lti::StateSpace;
use rig::sweep::SpeedPoint;

/// Speeds of the linear stability table of the PID (rpm).
pub const PID_CHECK_RPM: [f64; 6] = [0.0, 2500.0, 5000.0, 6000.0, 7500.0, 10000.0];
/// The seed's test mass (g).
pub const TEST_MASS_G: f64 = 1.0;

/// The rig study's results.
#[derive(Debug, Clone)]
pub struct RigStudy {
    /// Largest closed-loop |z| of the PID on the sampled linearisation, per speed.
    pub pid_spectral_radius: Vec<(f64, f64)>,
    /// The PID sweep without test mass.
    pub pid_sweep: Vec<SpeedPoint>,
    /// The PID sweep with the 1 g test mass.
    pub pid_sweep_test_mass: Vec<SpeedPoint>,
    /// The rig's true linearisation at the design speed (continuous).
    pub truth: StateSpace,
}

impl RigStudy {
    /// Whether both sweeps levitated at every speed.
    pub fn all_levitated(&self) -> bool {
        self.pid_sweep
            .iter()
            .chain(&self.pid_sweep_test_mass)
            .all(|p| p.stop.is_none() && p.touchdowns == 0)
    }

    /// Largest PID spectral radius over the checked speeds.
    pub fn worst_pid_radius(&self) -> f64 {
        self.pid_spectral_radius.iter().map(|r| r.1).fold(0.0, f64::max)
    }
}

/// Runs the rig study; `progress(label)` is called when each sweep starts and `tick` once
/// per finished speed.
pub fn run(study: &Study, progress: &dyn Fn(&str), tick: &(dyn Fn() + Sync)) -> Result<RigStudy> {
    let cfg = study.config();
    let plant = study.plant()?;
    let pid = ControllerSpec::SeedPid.state_space(cfg)?;
    let pid_spectral_radius = PID_CHECK_RPM
        .iter()
        .map(|&rpm| {
            let cl = lti::connect::feedback(&rig_loop_plant(study, rpm)?, &pid, lti::connect::FeedbackSign::Positive)?;
            Ok((rpm, lti::analysis::spectral_abscissa(&cl)?.unwrap_or(0.0)))
        })
        .collect::<Result<_>>()?;
    progress("PID sweep");
    let pid_sweep = run_sweep(
        cfg,
        plant,
        &ControllerSpec::SeedPid,
        &seed_sweep(cfg, plant, 0.0)?,
        tick,
    )?;
    progress("PID sweep, 1 g test mass");
    let pid_sweep_test_mass = run_sweep(
        cfg,
        plant,
        &ControllerSpec::SeedPid,
        &seed_sweep(cfg, plant, TEST_MASS_G)?,
        tick,
    )?;
    study.identification_run()?;
    Ok(RigStudy {
        pid_spectral_radius,
        pid_sweep,
        pid_sweep_test_mass,
        truth: plant.linearisation(cfg.design_speed_rad_s())?,
    })
}

/// The speeds the seed's Sec. 3.3 findings are about, computed from the rig: its actuator
/// frequency (lowest unstable pole of the linearisation at the design speed) as a speed, and
/// the lowest critical speed of its first bending mode (Campbell diagram of the rig's rotor on
/// the PID-equivalent bearings, 0 to the top speed in 100 rpm steps).
pub fn speeds_of_interest(study: &Study) -> Result<crate::findings::SpeedsOfInterest> {
    let cfg = study.config();
    let truth = study.plant()?.linearisation(cfg.design_speed_rad_s())?;
    let lowest = lti::analysis::poles(&truth)?
        .iter()
        .filter(|z| z.re > 1e-6 * z.norm())
        .map(|z| z.norm())
        .fold(f64::INFINITY, f64::min);
    let rotor = rotor::fe::FeRotor::with_elements(&cfg.fe, cfg.virtual_rig.fe_elements)?;
    let steps = (cfg.rig.max_speed_rpm / 100.0).round() as usize + 1;
    let speeds: Vec<f64> = (0..steps).map(|k| 100.0 * k as f64).collect();
    let c = rotor::modal::campbell(
        &rotor,
        &speeds,
        rotor::modal::CampbellOptions {
            modes: 8,
            basis_modes: Some(40),
        },
    )?;
    // The first bending mode: the modes whose standstill frequency lies within 25 % of the
    // rotor's first free-free bending frequency (the supports shift it a little; the rigid-body
    // modes on the bearings lie far below, some of them overdamped and not in the diagram).
    let ff = rotor::modal::free_free_hz(&rotor)?
        .into_iter()
        .find(|&f| f > 1.0)
        .unwrap_or(f64::NAN);
    let is_bending = |mode: usize| {
        c.modes
            .first()
            .and_then(|m| m.get(mode))
            .is_some_and(|m| (m.frequency_hz - ff).abs() < 0.25 * ff)
    };
    let bending = c
        .critical_speeds
        .iter()
        .filter(|s| is_bending(s.mode))
        .map(|s| s.speed_rpm)
        .fold(f64::INFINITY, f64::min);
    Ok(crate::findings::SpeedsOfInterest {
        design_rpm: cfg.rig.design_speed_rpm,
        actuator_rpm: if lowest.is_finite() {
            60.0 * lowest / (2.0 * std::f64::consts::PI)
        } else {
            f64::NAN
        },
        bending_rpm: if bending.is_finite() { bending } else { f64::NAN },
    })
}
