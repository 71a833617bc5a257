//! Calibration of the virtual rig to what the seed measured on the real MBRotor.
//!
//! The seed gives no drawing. The reconstruction in `rigs/mbrotor.toml` was first fitted to
//! the analytic model's rigid-body parameters and the free-free impact test only
//! ([`DRAWING`]); levitated, that rotor does not behave like the seed's rig. This module
//! fits the physical parameters that the levitated dynamics depend on to the seed's
//! levitated measurements, keeping the impact test:
//!
//! - Eq. (2.22), identified at 6.0 krpm: a bending pair at |lambda| = 670 rad/s with
//!   zeta about 4.6 %, unstable real poles 323 / 324 / 332 rad/s;
//! - Table 2.2: the identified actuator frequency 52.8 Hz;
//! - Table 2.1: free-free 107.5 / 293 / 527.5 Hz (tolerances 3 / 8 / 15 %);
//! - the rotor mass 1.54 kg (within 5 %).
//!
//! The fit works on the rig's exact linearisation (fast); [`crate::identification`] then
//! checks the targets through amb's own identification pipeline.

pub mod fit;
pub mod targets;

use crate::config::RigConfig;
use crate::error::{Result, StudyError};
use serde::Serialize;

/// What the calibration moves, with the allowed physical ranges.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Parameters {
    /// Effective air gap of both AMBs relative to the data sheet's 0.5 mm: the linearised
    /// constants scale as `ks ~ g^-3`, `ki ~ g^-2` (bias flux at a fixed bias current;
    /// Schweitzer & Maslen, *Magnetic Bearings*, 2009, Eq. 2.30). Range 0.9-1.3: lamination
    /// stack and journal tolerances, coating, sensor-target offset.
    pub air_gap_factor: f64,
    /// Centre of actuator A and its journal (m from the left end); sensor A stays 20 mm
    /// outboard.
    pub actuator_a_m: f64,
    /// Centre of actuator B and its journal (m); sensor B stays 20 mm outboard.
    pub actuator_b_m: f64,
    /// Outer diameter of both journals (laminations) (m). Range 25-50 mm.
    pub journal_od_m: f64,
    /// Disk 1 position (m) and outer diameter (m).
    pub disk1: (f64, f64),
    /// Disk 2 (the balancing disk) position (m) and outer diameter (m).
    pub disk2: (f64, f64),
    /// Radial stiffness of the drive coupling at the driven end (N/m). Range 1e3-5e4: flexible
    /// beam and jaw couplings of this size.
    pub coupling_n_per_m: f64,
    /// Damping ratio of the first flexible mode pair. Range 0.5-10 %.
    pub bending_damping: f64,
}

/// The reconstruction before calibration (rigs/mbrotor.toml as fitted to the analytic model
/// and the impact test): data-sheet air gap, bearings at 103.4 / 426.4 mm, disks at 188.1
/// (59.3 mm) and 380.8 mm (46.1 mm), the seed's kc = 2.6e3 N/m, 2 % on every flexible mode.
pub const DRAWING: Parameters = Parameters {
    air_gap_factor: 1.0,
    actuator_a_m: 0.10340,
    actuator_b_m: 0.42640,
    journal_od_m: 0.03695,
    disk1: (0.18813, 0.05930),
    disk2: (0.38079, 0.04613),
    coupling_n_per_m: 2.6e3,
    bending_damping: 0.02,
};

/// The seed's data-sheet AMB constants (Sec. 2.1), the values at `air_gap_factor = 1`.
const KS_SEED: f64 = -96.5e3;
const KI_SEED: f64 = 29.9;
/// The seed's PID as an equivalent bearing (rigs/mbrotor.toml [[fe.bearings]]): 4350 A/m of
/// proportional and 9 A s/m of derivative action per axis.
const PID_P_A_PER_M: f64 = 4350.0;
const PID_D_A_S_PER_M: f64 = 9.0;
/// Sensors sit this far outboard of their actuators (m).
const SENSOR_OUTBOARD_M: f64 = 0.020;
/// Journal length (m) and disk width (m) of the reconstruction.
const JOURNAL_M: f64 = 0.02878;
const DISK_WIDTH_M: f64 = 0.0254;

/// A parameter outside its range.
fn out_of_range(name: &'static str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(StudyError::invalid(name, v, format!("{lo} to {hi} {unit}")))
    }
}

impl Parameters {
    /// The parameters of a config.
    pub fn of(cfg: &RigConfig) -> Result<Self> {
        let fe = &cfg.fe;
        let (a, b) = match fe.actuators.as_slice() {
            [a, b] => (a, b),
            _ => {
                return Err(StudyError::invalid(
                    "fe.actuators",
                    fe.actuators.len(),
                    "two AMBs (the MBRotor)",
                ))
            }
        };
        let disk = |k: usize| -> Result<(f64, f64)> {
            let d = fe
                .disks
                .get(k)
                .ok_or_else(|| StudyError::invalid("fe.disks", fe.disks.len(), "two disks"))?;
            Ok((d.position_m, d.annulus.as_ref().map_or(0.0, |a| a.outer_diameter_m)))
        };
        Ok(Parameters {
            air_gap_factor: (KS_SEED / a.ks_n_per_m).cbrt(),
            actuator_a_m: a.position_m,
            actuator_b_m: b.position_m,
            journal_od_m: fe.added_masses.first().map_or(0.0, |j| j.outer_diameter_m),
            disk1: disk(0)?,
            disk2: disk(1)?,
            coupling_n_per_m: fe.coupling.as_ref().map_or(0.0, |c| c.k_n_per_m),
            bending_damping: cfg
                .virtual_rig
                .bending_damping
                .first()
                .copied()
                .unwrap_or(cfg.virtual_rig.modal_damping),
        })
    }

    /// Checks every parameter against its physical range; errors name the field.
    pub fn validate(&self, shaft_m: f64) -> Result<()> {
        out_of_range(
            "air_gap_factor",
            self.air_gap_factor,
            0.9,
            1.3,
            "of the 0.5 mm data-sheet gap",
        )?;
        let half = JOURNAL_M / 2.0;
        let lo = half.max(SENSOR_OUTBOARD_M) + 0.002;
        out_of_range(
            "actuator_a_m",
            self.actuator_a_m,
            lo,
            shaft_m / 2.0,
            "m (journal and sensor on the shaft)",
        )?;
        out_of_range(
            "actuator_b_m",
            self.actuator_b_m,
            shaft_m / 2.0,
            shaft_m - lo,
            "m (journal and sensor on the shaft)",
        )?;
        out_of_range("journal_od_m", self.journal_od_m, 0.025, 0.05, "m")?;
        for (name, (z, od)) in [("disk1", self.disk1), ("disk2", self.disk2)] {
            out_of_range(
                name,
                z,
                DISK_WIDTH_M / 2.0,
                shaft_m - DISK_WIDTH_M / 2.0,
                "m (on the shaft)",
            )?;
            out_of_range(name, od, 0.02, 0.08, "m outer diameter")?;
            for (journal, za) in [("actuator_a_m", self.actuator_a_m), ("actuator_b_m", self.actuator_b_m)] {
                if (z - za).abs() < (DISK_WIDTH_M + JOURNAL_M) / 2.0 {
                    return Err(StudyError::invalid(
                        name,
                        z,
                        format!("a disk position clear of the journal at {journal}"),
                    ));
                }
            }
        }
        out_of_range("coupling_n_per_m", self.coupling_n_per_m, 1e3, 5e4, "N/m")?;
        out_of_range("bending_damping", self.bending_damping, 0.005, 0.10, "(damping ratio)")
    }

    /// `cfg` with these parameters written into `[fe]` and `[virtual_rig]`.
    pub fn apply(&self, cfg: &RigConfig) -> Result<RigConfig> {
        let mut c = cfg.clone();
        self.validate(c.fe.length())?;
        let (ks, ki) = (
            KS_SEED * self.air_gap_factor.powi(-3),
            KI_SEED * self.air_gap_factor.powi(-2),
        );
        let z = [self.actuator_a_m, self.actuator_b_m];
        let fe = &mut c.fe;
        for (k, a) in fe.actuators.iter_mut().enumerate() {
            a.position_m = z[k];
            a.ks_n_per_m = ks;
            a.ki_n_per_a = ki;
        }
        for (k, s) in fe.sensors.iter_mut().enumerate() {
            s.position_m = z[k] + if k == 0 { -SENSOR_OUTBOARD_M } else { SENSOR_OUTBOARD_M };
        }
        for (k, j) in fe.added_masses.iter_mut().enumerate().take(2) {
            j.outer_diameter_m = self.journal_od_m;
            j.start_m = z[k] - JOURNAL_M / 2.0;
            j.end_m = z[k] + JOURNAL_M / 2.0;
        }
        for (k, b) in fe.bearings.iter_mut().enumerate().take(2) {
            b.position_m = z[k];
            b.kxx = ki * PID_P_A_PER_M + ks;
            b.kyy = b.kxx;
            b.cxx = ki * PID_D_A_S_PER_M;
            b.cyy = b.cxx;
        }
        for (d, (pos, od)) in fe.disks.iter_mut().zip([self.disk1, self.disk2]) {
            d.position_m = pos;
            if let Some(a) = d.annulus.as_mut() {
                a.outer_diameter_m = od;
            }
        }
        if let Some(cp) = fe.coupling.as_mut() {
            cp.k_n_per_m = self.coupling_n_per_m;
        }
        let vr = &mut c.virtual_rig;
        if vr.bending_damping.is_empty() {
            vr.bending_damping.push(self.bending_damping);
        } else {
            vr.bending_damping[0] = self.bending_damping;
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::targets::{rig_checks, rig_values, signature_checks, Check, Signature};
    use super::*;
    use lti::Complex64 as C;

    #[test]
    fn parameters_apply_and_read_back() {
        let cfg = RigConfig::load(None).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        // The default rig holds calibrated values, not the drawing's.
        let cal = Parameters::of(&cfg).unwrap();
        assert!(
            cal.air_gap_factor > 1.05 && !close(cal.actuator_b_m, DRAWING.actuator_b_m),
            "{cal:?}"
        );
        let p = Parameters::of(&DRAWING.apply(&cfg).unwrap()).unwrap();
        assert!(
            close(p.air_gap_factor, 1.0) && close(p.actuator_b_m, DRAWING.actuator_b_m),
            "{p:?}"
        );
        assert!(
            close(p.disk2.1, DRAWING.disk2.1) && close(p.journal_od_m, DRAWING.journal_od_m),
            "{p:?}"
        );
        let again = Parameters::of(&p.apply(&cfg).unwrap()).unwrap();
        assert!(close(again.journal_od_m, p.journal_od_m) && close(again.coupling_n_per_m, p.coupling_n_per_m));
        // A larger air gap lowers ks as g^-3 and ki as g^-2.
        let wide = Parameters {
            air_gap_factor: 1.1,
            ..p
        }
        .apply(&cfg)
        .unwrap();
        let a = &wide.fe.actuators[0];
        assert!(
            close(a.ks_n_per_m, -96.5e3 / 1.331) && close(a.ki_n_per_a, 29.9 / 1.21),
            "{a:?}"
        );
        assert!(close(
            wide.fe.sensors[1].position_m,
            wide.fe.actuators[1].position_m + 0.02
        ));
    }

    #[test]
    fn parameters_outside_their_physical_range_name_the_field() {
        let cfg = RigConfig::load(None).unwrap();
        for (bad, field) in [
            (
                Parameters {
                    air_gap_factor: 2.0,
                    ..DRAWING
                },
                "air_gap_factor",
            ),
            (
                Parameters {
                    actuator_b_m: 0.456,
                    ..DRAWING
                },
                "actuator_b_m",
            ),
            (
                Parameters {
                    coupling_n_per_m: 1e7,
                    ..DRAWING
                },
                "coupling_n_per_m",
            ),
            (
                Parameters {
                    disk2: (0.4264, 0.05),
                    ..DRAWING
                },
                "disk2",
            ),
            (
                Parameters {
                    bending_damping: 0.5,
                    ..DRAWING
                },
                "bending_damping",
            ),
        ] {
            match bad.apply(&cfg) {
                Err(StudyError::InvalidArgument { name, .. }) => assert_eq!(name, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }

    /// Seed Eq. (2.22) and Table 2.2 through amb's own pipeline: the identification
    /// experiment at 6 krpm on the calibrated default rig, `ident`'s default identification.
    #[test]
    fn the_calibrated_rig_identifies_like_the_seeds() {
        let study = crate::Study::new(RigConfig::load(None).unwrap());
        let poles = ident::realize::continuous_poles(study.identified().unwrap()).unwrap();
        let checks = signature_checks("identified", &Signature::of(&poles), true);
        let missed: Vec<&Check> = checks.iter().filter(|c| !c.pass()).collect();
        assert!(
            missed.is_empty(),
            "calibration targets missed by the identified model: {missed:#?}"
        );
        // And on the rig's own exact linearisation (no damping target: the identification
        // reads 3-5 % where the rig has 2 %), the impact test and the mass.
        let r = rig_values(study.config()).unwrap();
        let mut all = signature_checks("rig", &r.truth, false);
        all.extend(rig_checks(&r));
        assert!(all.iter().all(Check::pass), "{all:#?}");
    }

    /// The identification keeps the bending mode because the data resolve it: on a rig
    /// whose shaft is 100 times stiffer (bending far above the 1 kHz band of the decimated
    /// data), the same pipeline finds no lightly damped pair near the seed's 670 rad/s.
    #[test]
    fn a_rigid_rig_identifies_without_a_bending_pair() {
        let mut cfg = RigConfig::load(None).unwrap();
        for m in cfg.fe.materials.iter_mut() {
            m.e_pa *= 100.0;
        }
        let study = crate::Study::new(cfg);
        let poles = ident::realize::continuous_poles(study.identified().unwrap()).unwrap();
        let s = Signature::of(&poles);
        assert!(
            s.pairs
                .iter()
                .all(|p| (p.magnitude_rad_s / 670.0 - 1.0).abs() > 0.2 || p.zeta > 0.2),
            "a rigid rotor shows no bending pair near 670 rad/s: {:?}",
            s.pairs
        );
        assert_eq!(s.unstable_rad_s.len(), 4, "{s:?}");
    }

    #[test]
    fn targets_are_checked_on_the_signature() {
        // A model with the seed's Eq. (2.22) poles passes every target; moving the bending
        // pair 10 % up fails exactly that one.
        let seed = |w: f64| {
            let z = 30.8 / 670.0;
            let mut p = vec![
                C::new(-z * w, w * (1.0 - z * z).sqrt()),
                C::new(-z * w, -w * (1.0 - z * z).sqrt()),
            ];
            p.extend([-315.0, -317.0, -325.0, 323.0, 324.0, 332.0].map(|r| C::new(r, 0.0)));
            p
        };
        let ok = signature_checks("seed", &Signature::of(&seed(670.0)), true);
        assert!(ok.iter().all(|c| c.pass()), "{ok:?}");
        let off = signature_checks("seed", &Signature::of(&seed(737.0)), true);
        let missed: Vec<&str> = off.iter().filter(|c| !c.pass()).map(|c| c.target.as_str()).collect();
        assert_eq!(missed.len(), 1, "{missed:?}");
        assert!(
            missed[0].contains("bending pair |lambda|") && off[0].miss() > 0.04,
            "{off:?}"
        );
        // The default rig keeps the impact test and the mass.
        let r = rig_values(&RigConfig::load(None).unwrap()).unwrap();
        assert!(rig_checks(&r).iter().all(|c| c.pass()), "{:?}", rig_checks(&r));
    }
}
