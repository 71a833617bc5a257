//! The seed's measurements as calibration targets, and the rig's values for them.

use crate::config::RigConfig;
use crate::error::Result;
use serde::Serialize;

/// Seed Eq. (2.22): the identified bending pair |lambda| (rad/s) and its damping ratio.
pub const SEED_BENDING_RAD_S: f64 = 670.0;
/// Seed Eq. (2.22): zeta of the bending pair, 30.8 / 670.
pub const SEED_BENDING_ZETA: f64 = 30.8 / 670.0;
/// Seed Eq. (2.22): the unstable real poles (rad/s).
pub const SEED_UNSTABLE_RAD_S: [f64; 3] = [323.0, 324.0, 332.0];
/// Seed Eq. (2.22): the stable real poles' magnitudes (rad/s).
pub const SEED_STABLE_RAD_S: [f64; 3] = [315.0, 317.0, 325.0];
/// Seed Table 2.2: the SysId actuator frequency (Hz).
pub const SEED_SYSID_ACTUATOR_HZ: f64 = 52.8;
/// Seed Table 2.1: the impact test's first three free-free bending frequencies (Hz) and the
/// tolerances of the FE fit.
pub const IMPACT_TEST: [(f64, f64); 3] = [(107.5, 0.03), (293.0, 0.08), (527.5, 0.15)];
/// The rotor's mass (kg, seed Sec. 2.1) and the tolerance the calibration keeps.
pub const MASS: (f64, f64) = (1.54, 0.05);

/// Tolerances of the issue: bending |lambda| within 5 %, zeta within 3-6 %, the unstable poles
/// within 10 % of 315-332 rad/s, the actuator frequency within 5 % of 52.8 Hz.
pub const BENDING_TOL: f64 = 0.05;
/// Allowed zeta of the identified bending pair.
pub const BENDING_ZETA_RANGE: (f64, f64) = (0.03, 0.06);
/// Allowed unstable poles (rad/s): 10 % below 315 to 10 % above 332.
pub const UNSTABLE_RANGE: (f64, f64) = (315.0 * 0.9, 332.0 * 1.1);
/// Allowed actuator frequency (Hz).
pub const ACTUATOR_RANGE_HZ: (f64, f64) = (SEED_SYSID_ACTUATOR_HZ * 0.95, SEED_SYSID_ACTUATOR_HZ * 1.05);

/// A lightly damped pole pair: |lambda| (rad/s) and zeta.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pair {
    /// |lambda| (rad/s).
    pub magnitude_rad_s: f64,
    /// Damping ratio.
    pub zeta: f64,
}

/// The natural frequencies a calibration target is about, from a model's poles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Signature {
    /// Unstable poles' magnitudes (rad/s), ascending.
    pub unstable_rad_s: Vec<f64>,
    /// Lightly damped pairs below 2 kHz (zeta < 0.2, upper half plane), ascending.
    pub pairs: Vec<Pair>,
}

impl Signature {
    /// The signature of a model's poles.
    pub fn of(poles: &[lti::Complex64]) -> Self {
        let mut unstable_rad_s: Vec<f64> = poles
            .iter()
            .filter(|z| z.re > 1e-6 * z.norm())
            .map(|z| z.norm())
            .collect();
        unstable_rad_s.sort_by(f64::total_cmp);
        let mut pairs: Vec<Pair> = poles
            .iter()
            .filter(|z| z.im > 1e-6 * z.norm() && -z.re < 0.2 * z.norm() && z.re <= 1e-6 * z.norm())
            .filter(|z| z.norm() < 2.0 * std::f64::consts::PI * 2000.0)
            .map(|z| Pair {
                magnitude_rad_s: z.norm(),
                zeta: -z.re / z.norm(),
            })
            .collect();
        pairs.sort_by(|a, b| a.magnitude_rad_s.total_cmp(&b.magnitude_rad_s));
        Signature { unstable_rad_s, pairs }
    }

    /// The actuator frequency (Hz): the lowest unstable pole.
    pub fn actuator_hz(&self) -> Option<f64> {
        self.unstable_rad_s.first().map(|w| w / (2.0 * std::f64::consts::PI))
    }

    /// The lightly damped pair nearest the seed's 670 rad/s.
    pub fn bending(&self) -> Option<Pair> {
        self.pairs.iter().copied().min_by(|a, b| {
            (a.magnitude_rad_s - SEED_BENDING_RAD_S)
                .abs()
                .total_cmp(&(b.magnitude_rad_s - SEED_BENDING_RAD_S).abs())
        })
    }
}

/// The rig's values for the targets: its exact linearisation at the design speed, the rotor's
/// free-free frequencies (the rig's fine mesh, nominal geometry) and its mass.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RigValues {
    /// Signature of the exact linearisation at the design speed.
    pub truth: Signature,
    /// The first three free-free bending frequencies (Hz).
    pub free_free_hz: Vec<f64>,
    /// Rotor mass (kg).
    pub mass_kg: f64,
}

/// Measures the rig of `cfg` (no simulation: the exact linearisation and the FE rotor).
pub fn rig_values(cfg: &RigConfig) -> Result<RigValues> {
    let plant = rig::plant::RigPlant::new(&cfg.fe, &cfg.virtual_rig, &cfg.as_built)?;
    let truth = Signature::of(&lti::analysis::poles(&plant.linearisation(cfg.design_speed_rad_s())?)?);
    let rotor = rotor::fe::FeRotor::with_elements(&cfg.fe, cfg.virtual_rig.fe_elements)?;
    let free_free_hz = rotor::modal::free_free_hz(&rotor)?
        .into_iter()
        .filter(|&f| f > 1.0)
        .take(3)
        .collect();
    Ok(RigValues {
        truth,
        free_free_hz,
        mass_kg: rotor.rigid_body().mass,
    })
}

/// One target: what was measured against what is allowed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// The target, in words.
    pub target: String,
    /// The measured value.
    pub measured: f64,
    /// Allowed range.
    pub allowed: (f64, f64),
}

impl Check {
    /// Whether the value is in range.
    pub fn pass(&self) -> bool {
        self.measured >= self.allowed.0 && self.measured <= self.allowed.1
    }

    /// How far outside the range, relative to the nearer end (0 inside).
    pub fn miss(&self) -> f64 {
        if self.measured < self.allowed.0 {
            (self.allowed.0 - self.measured) / self.allowed.0
        } else if self.measured > self.allowed.1 {
            (self.measured - self.allowed.1) / self.allowed.1
        } else if self.measured.is_nan() {
            f64::INFINITY
        } else {
            0.0
        }
    }
}

fn check(target: impl Into<String>, measured: Option<f64>, allowed: (f64, f64)) -> Check {
    Check {
        target: target.into(),
        measured: measured.unwrap_or(f64::NAN),
        allowed,
    }
}

/// The targets on a model's signature (the identified model, or the rig's truth): bending
/// pair, its damping (when `with_damping`), every unstable pole, the actuator frequency.
pub fn signature_checks(what: &str, s: &Signature, with_damping: bool) -> Vec<Check> {
    let b = s.bending();
    let mut v = vec![check(
        format!("{what}: bending pair |lambda| (rad/s), seed Eq. (2.22) 670 +- 5 %"),
        b.map(|p| p.magnitude_rad_s),
        (
            SEED_BENDING_RAD_S * (1.0 - BENDING_TOL),
            SEED_BENDING_RAD_S * (1.0 + BENDING_TOL),
        ),
    )];
    if with_damping {
        v.push(check(
            format!("{what}: bending pair zeta, seed Eq. (2.22) 4.6 %"),
            b.map(|p| p.zeta),
            BENDING_ZETA_RANGE,
        ));
    }
    if s.unstable_rad_s.is_empty() {
        v.push(check(
            format!("{what}: unstable real poles (rad/s)"),
            None,
            UNSTABLE_RANGE,
        ));
    }
    for (k, w) in s.unstable_rad_s.iter().enumerate() {
        v.push(check(
            format!("{what}: unstable pole {} (rad/s), seed 315-332 +- 10 %", k + 1),
            Some(*w),
            UNSTABLE_RANGE,
        ));
    }
    v.push(check(
        format!("{what}: actuator frequency (Hz), seed Table 2.2 52.8 +- 5 %"),
        s.actuator_hz(),
        ACTUATOR_RANGE_HZ,
    ));
    v
}

/// The targets on the rig itself: impact test and mass.
pub fn rig_checks(r: &RigValues) -> Vec<Check> {
    let mut v: Vec<Check> = IMPACT_TEST
        .iter()
        .enumerate()
        .map(|(k, (hz, tol))| {
            check(
                format!(
                    "impact test mode pair {} (Hz), seed Table 2.1 {hz} +- {:.0} %",
                    k + 1,
                    100.0 * tol
                ),
                r.free_free_hz.get(k).copied(),
                (hz * (1.0 - tol), hz * (1.0 + tol)),
            )
        })
        .collect();
    v.push(check(
        "rotor mass (kg), 1.54 +- 5 %",
        Some(r.mass_kg),
        (MASS.0 * (1.0 - MASS.1), MASS.0 * (1.0 + MASS.1)),
    ));
    v
}
