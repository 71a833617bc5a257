//! Speed profiles and unbalance forces.
//!
//! A profile is piecewise linear in rpm over time (constant, a ramp, or any table of
//! `(t, rpm)` points; constant before the first and after the last point). The unbalance
//! phase is the integral of the speed, `theta(t) = theta0 + int_0^t Omega`, so ramps keep the
//! phase right; the force of a mass `m` at radius `e` is the centrifugal plus the tangential
//! (angular-acceleration) term, `f = m e (Omega^2 [cos, sin] - alpha [-sin, cos])`.
//! Residual unbalance follows ISO 21940-11 (formerly ISO 1940-1): the permissible residual
//! unbalance of grade `G` (mm/s) for a rotor of mass `m` at maximum service speed `Omega`
//! is `U = m G / Omega` (kg m), shared equally by the correction planes (the disks).

use crate::error::{Result, RigError};

/// Rotor speed over time.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedProfile {
    /// One speed (rpm).
    Constant(f64),
    /// Piecewise linear through `(t_s, rpm)` points with increasing times.
    Table(Vec<(f64, f64)>),
}

impl SpeedProfile {
    /// A linear ramp from `from_rpm` at `t = 0` to `to_rpm` at `duration_s`.
    pub fn ramp(from_rpm: f64, to_rpm: f64, duration_s: f64) -> Result<Self> {
        let p = SpeedProfile::Table(vec![(0.0, from_rpm), (duration_s, to_rpm)]);
        p.validate(f64::INFINITY)?;
        Ok(p)
    }

    /// Checks times increase and speeds lie in `0..=max_rpm`.
    pub fn validate(&self, max_rpm: f64) -> Result<()> {
        let bad = |f: String, v: f64, a: String| {
            Err(RigError::InvalidParameter {
                field: f,
                value: v.to_string(),
                allowed: a,
            })
        };
        let check = |i: usize, rpm: f64| {
            if rpm.is_finite() && rpm >= 0.0 && rpm <= max_rpm {
                Ok(())
            } else {
                bad(
                    format!("speed profile point {i} rpm"),
                    rpm,
                    format!("0 to {max_rpm} rpm"),
                )
            }
        };
        match self {
            SpeedProfile::Constant(rpm) => check(0, *rpm),
            SpeedProfile::Table(pts) => {
                if pts.is_empty() {
                    return bad("speed profile".into(), 0.0, "at least one (t, rpm) point".into());
                }
                for (i, &(t, rpm)) in pts.iter().enumerate() {
                    check(i, rpm)?;
                    if !t.is_finite() || (i > 0 && t <= pts[i - 1].0) {
                        return bad(
                            format!("speed profile point {i} time"),
                            t,
                            "finite and increasing".into(),
                        );
                    }
                }
                Ok(())
            }
        }
    }

    /// Speed (rpm) at time `t`.
    pub fn rpm(&self, t: f64) -> f64 {
        match self {
            SpeedProfile::Constant(rpm) => *rpm,
            SpeedProfile::Table(pts) => {
                let k = pts.partition_point(|p| p.0 <= t);
                if k == 0 {
                    pts[0].1
                } else if k == pts.len() {
                    pts[k - 1].1
                } else {
                    let ((t0, r0), (t1, r1)) = (pts[k - 1], pts[k]);
                    r0 + (r1 - r0) * (t - t0) / (t1 - t0)
                }
            }
        }
    }

    /// Largest rate of change of the speed (rad/s^2; 0 for a constant speed): the steepest
    /// segment of the table.
    pub fn max_rate_rad_s2(&self) -> f64 {
        match self {
            SpeedProfile::Constant(_) => 0.0,
            SpeedProfile::Table(pts) => pts
                .windows(2)
                .map(|w| rotor::rpm_to_rad_s((w[1].1 - w[0].1).abs()) / (w[1].0 - w[0].0))
                .fold(0.0, f64::max),
        }
    }

    /// Lowest and highest speed (rpm).
    pub fn range(&self) -> (f64, f64) {
        match self {
            SpeedProfile::Constant(rpm) => (*rpm, *rpm),
            SpeedProfile::Table(pts) => pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            }),
        }
    }

    /// Whether the speed never changes.
    pub fn is_constant(&self) -> bool {
        let (lo, hi) = self.range();
        lo == hi
    }
}

/// An unbalance: mass times eccentricity (kg m) on a disk, with an angular position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unbalance {
    /// Index into [[fe.disks]].
    pub disk: usize,
    /// m e (kg m).
    pub me_kg_m: f64,
    /// Angle at t = 0 (rad).
    pub phase_rad: f64,
}

impl Unbalance {
    /// A test mass of `grams` at `radius_m` on `disk`.
    pub fn test_mass(disk: usize, grams: f64, radius_m: f64, phase_rad: f64) -> Self {
        Unbalance {
            disk,
            me_kg_m: grams * 1e-3 * radius_m,
            phase_rad,
        }
    }

    /// Force `(fx, fy)` (N) at rotor angle `theta` (rad), speed `omega` (rad/s) and angular
    /// acceleration `alpha` (rad/s^2).
    #[inline]
    pub fn force(&self, theta: f64, omega: f64, alpha: f64) -> (f64, f64) {
        let (s, c) = (theta + self.phase_rad).sin_cos();
        let me = self.me_kg_m;
        (
            me * (omega * omega * c + alpha * s),
            me * (omega * omega * s - alpha * c),
        )
    }
}

/// Residual unbalance of grade `grade_mm_s` for a rotor of `mass_kg` at the maximum service
/// speed `service_rpm`, shared equally by `disks` disks with seeded phases (ISO 21940-11:
/// `U = m G / Omega`).
pub fn residual_unbalance(mass_kg: f64, grade_mm_s: f64, service_rpm: f64, disks: usize, seed: u64) -> Vec<Unbalance> {
    if disks == 0 || grade_mm_s <= 0.0 {
        return Vec::new();
    }
    let u_total = mass_kg * grade_mm_s * 1e-3 / rotor::rpm_to_rad_s(service_rpm);
    let mut rng = lti::rng::Xorshift64::new(seed ^ 0x5eed_ba1a_0ce0_0001);
    (0..disks)
        .map(|d| Unbalance {
            disk: d,
            me_kg_m: u_total / disks as f64,
            phase_rad: 2.0 * std::f64::consts::PI * rng.uniform(),
        })
        .collect()
}

/// The unbalances of a run on the rig: the residual unbalance of `vr`'s grade on every disk
/// plus, if `test_mass_g > 0`, a test mass on the balancing disk at its stated radius
/// (phase 0: the seed's robustness test with 1 g, Ch. 5).
pub fn rig_unbalance(
    fe: &rotor::fe::FeRotorConfig,
    vr: &crate::config::VirtualRigConfig,
    mass_kg: f64,
    test_mass_g: f64,
) -> Result<Vec<Unbalance>> {
    if !(0.0..=1000.0).contains(&test_mass_g) {
        return Err(RigError::InvalidParameter {
            field: "test mass".into(),
            value: format!("{test_mass_g} g"),
            allowed: "0 to 1000 g".into(),
        });
    }
    let mut ub = residual_unbalance(
        mass_kg,
        vr.unbalance_grade_mm_s,
        vr.unbalance_service_speed_rpm,
        fe.disks.len(),
        vr.seed,
    );
    if test_mass_g > 0.0 {
        let disk = fe
            .disks
            .iter()
            .position(|d| d.name == vr.balancing_disk)
            .ok_or_else(|| RigError::InvalidParameter {
                field: "virtual_rig.balancing_disk".into(),
                value: vr.balancing_disk.clone(),
                allowed: format!(
                    "one of the [[fe.disks]] names: {:?}",
                    fe.disks.iter().map(|d| d.name.as_str()).collect::<Vec<_>>()
                ),
            })?;
        ub.push(Unbalance::test_mass(disk, test_mass_g, vr.test_mass_radius_m, 0.0));
    }
    Ok(ub)
}
