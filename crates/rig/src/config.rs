//! `[virtual_rig]` and `[as_built]`: what the simulated rig adds to the design models, and how
//! the rig "as built" deviates from the nominal rig file. Seed Sec. 2.3 gives the sample time
//! and the PID; the rest are typical values of a small AMB test rig, documented per field.

use crate::error::{Result, RigError};
use serde::{Deserialize, Serialize};

/// Parameters of the virtual rig.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VirtualRigConfig {
    /// Target shaft elements of the fine FE mesh (the design model uses fewer).
    pub fe_elements: usize,
    /// Keep structural modes up to this frequency (Hz).
    pub max_mode_hz: f64,
    /// Modal damping ratio of the flexible modes (those not in `bending_damping`).
    pub modal_damping: f64,
    /// Damping ratio of the lowest flexible mode pairs (x and y planes), in ascending order of
    /// frequency; pairs beyond the list get `modal_damping`. Empty: all get `modal_damping`.
    #[serde(default)]
    pub bending_damping: Vec<f64>,
    /// Nominal AMB air gap g0 (m); with the [[fe.actuators]] ks and ki it fixes the bias.
    pub air_gap_m: f64,
    /// Coil current limit as a multiple of twice the bias current.
    pub coil_limit_factor: f64,
    /// Current amplifier bandwidth (Hz).
    pub amplifier_bandwidth_hz: f64,
    /// Control-current saturation (A).
    pub amplifier_limit_a: f64,
    /// Cut-off of the sensors' second-order Butterworth anti-alias filter (Hz).
    pub anti_alias_hz: f64,
    /// Amplitude of the sensors' once-per-revolution runout (m).
    pub runout_m: f64,
    /// Radial clearance of the touchdown bearings (m), below the air gap; they sit at the
    /// actuators.
    pub touchdown_clearance_m: f64,
    /// Contact stiffness of a touchdown bearing (N/m).
    pub contact_stiffness_n_per_m: f64,
    /// Contact damping of a touchdown bearing (N s/m).
    pub contact_damping_n_s_per_m: f64,
    /// Coulomb friction coefficient between journal and touchdown bearing. (At 0.2 the
    /// uncontrolled rotor at 3 krpm is driven into a backward dry-friction whirl that ends
    /// on a magnet pole: the run stops as diverged; 0.1 is steel on a lubricated race.)
    pub contact_friction: f64,
    /// Journal radius at the touchdown bearing (m), for the friction's surface speed.
    pub journal_radius_m: f64,
    /// Residual unbalance grade G (mm/s, ISO 21940-11), spread over the disks.
    pub unbalance_grade_mm_s: f64,
    /// Maximum service speed the grade refers to (rpm).
    pub unbalance_service_speed_rpm: f64,
    /// Name of the balancing disk (in [[fe.disks]]) that carries test masses.
    pub balancing_disk: String,
    /// Radius at which a test mass sits on the balancing disk (m).
    pub test_mass_radius_m: f64,
    /// Integration substeps per control period.
    pub substeps: usize,
    /// Substeps per control period while a journal is near its touchdown bearing (radius
    /// above 80% of the clearance): the stiff contact needs the shorter step.
    pub contact_substeps: usize,
    /// Width of the speed bins on ramps (rpm): the linear part is discretised exactly at the
    /// bin centres, the gyroscopic remainder (speed minus bin centre) is stepped.
    pub speed_bin_rpm: f64,
    /// Samples of computation delay between measurement and applied command.
    pub delay_samples: usize,
    /// Sensor noise standard deviation (m).
    pub sensor_noise_m: f64,
    /// ADC resolution (m per count); 0 disables quantisation.
    pub adc_resolution_m: f64,
    /// Gravity (m/s^2) on the vertical (y) axis.
    pub gravity_m_s2: f64,
    /// Seed of the noise generator and of the residual-unbalance phases.
    pub seed: u64,
}

impl Default for VirtualRigConfig {
    fn default() -> Self {
        VirtualRigConfig {
            fe_elements: 96,
            max_mode_hz: 5000.0,
            modal_damping: 0.02,
            bending_damping: Vec::new(),
            air_gap_m: 5e-4,
            coil_limit_factor: 1.5,
            amplifier_bandwidth_hz: 1000.0,
            amplifier_limit_a: 3.0,
            anti_alias_hz: 5000.0,
            runout_m: 1e-6,
            touchdown_clearance_m: 2.5e-4,
            contact_stiffness_n_per_m: 2e7,
            contact_damping_n_s_per_m: 200.0,
            contact_friction: 0.1,
            journal_radius_m: 4.7e-3,
            unbalance_grade_mm_s: 2.5,
            unbalance_service_speed_rpm: 10000.0,
            balancing_disk: "disk 2".into(),
            test_mass_radius_m: 0.02,
            substeps: 2,
            contact_substeps: 20,
            speed_bin_rpm: 500.0,
            delay_samples: 1,
            sensor_noise_m: 1e-7,
            adc_resolution_m: 1e-8,
            gravity_m_s2: 9.81,
            seed: 1,
        }
    }
}

fn invalid<T>(field: &str, value: impl ToString, allowed: &str) -> Result<T> {
    Err(RigError::InvalidParameter {
        field: field.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    })
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        invalid(field, v, allowed)
    }
}

impl VirtualRigConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        let f = |name: &str| format!("virtual_rig.{name}");
        if !(6..=rotor::fe::assembly::MAX_ELEMENTS).contains(&self.fe_elements) {
            let allowed = format!("6..={}", rotor::fe::assembly::MAX_ELEMENTS);
            return invalid(&f("fe_elements"), self.fe_elements, &allowed);
        }
        in_range(
            &f("max_mode_hz"),
            self.max_mode_hz,
            1.0,
            1e12,
            "1 Hz to 1e12 Hz (huge = keep every mode of the mesh)",
        )?;
        in_range(&f("modal_damping"), self.modal_damping, 0.0, 0.99, "0 <= zeta < 1")?;
        if self.bending_damping.len() > 20 {
            return invalid(
                &f("bending_damping"),
                self.bending_damping.len(),
                "at most 20 mode pairs",
            );
        }
        for (k, z) in self.bending_damping.iter().enumerate() {
            // 0.5 % (a monolithic steel shaft) to 10 % (heavily damped fits); measured
            // flexible-rotor damping on AMB rigs lies in this range.
            in_range(
                &format!("virtual_rig.bending_damping[{k}]"),
                *z,
                0.005,
                0.10,
                "0.005 <= zeta <= 0.10",
            )?;
        }
        in_range(&f("air_gap_m"), self.air_gap_m, 1e-6, 0.01, "1 um to 10 mm")?;
        in_range(&f("coil_limit_factor"), self.coil_limit_factor, 1.0, 100.0, "1 to 100")?;
        in_range(
            &f("amplifier_bandwidth_hz"),
            self.amplifier_bandwidth_hz,
            1.0,
            1e6,
            "1 Hz to 1 MHz",
        )?;
        in_range(
            &f("amplifier_limit_a"),
            self.amplifier_limit_a,
            1e-3,
            1e3,
            "1 mA to 1 kA",
        )?;
        in_range(&f("anti_alias_hz"), self.anti_alias_hz, 1.0, 1e7, "1 Hz to 10 MHz")?;
        in_range(&f("runout_m"), self.runout_m, 0.0, 1e-3, "0 to 1 mm")?;
        if !(self.touchdown_clearance_m > 0.0 && self.touchdown_clearance_m < self.air_gap_m) {
            return invalid(
                &f("touchdown_clearance_m"),
                self.touchdown_clearance_m,
                "0 < clearance < air_gap_m",
            );
        }
        in_range(
            &f("contact_stiffness_n_per_m"),
            self.contact_stiffness_n_per_m,
            1e3,
            1e10,
            "1e3 to 1e10 N/m",
        )?;
        in_range(
            &f("contact_damping_n_s_per_m"),
            self.contact_damping_n_s_per_m,
            0.0,
            1e6,
            "0 to 1e6 N s/m",
        )?;
        in_range(&f("contact_friction"), self.contact_friction, 0.0, 2.0, "0 to 2")?;
        in_range(
            &f("journal_radius_m"),
            self.journal_radius_m,
            1e-4,
            1.0,
            "0.1 mm to 1 m",
        )?;
        in_range(
            &f("unbalance_grade_mm_s"),
            self.unbalance_grade_mm_s,
            0.0,
            4000.0,
            "0 to 4000 mm/s (ISO grades G0.4 .. G4000)",
        )?;
        in_range(
            &f("unbalance_service_speed_rpm"),
            self.unbalance_service_speed_rpm,
            1.0,
            1e6,
            "1 to 1e6 rpm",
        )?;
        in_range(&f("test_mass_radius_m"), self.test_mass_radius_m, 0.0, 1.0, "0 to 1 m")?;
        if !(1..=1000).contains(&self.substeps) {
            return invalid(&f("substeps"), self.substeps, "1..=1000");
        }
        if !(self.substeps..=1000).contains(&self.contact_substeps) {
            return invalid(&f("contact_substeps"), self.contact_substeps, "substeps..=1000");
        }
        in_range(&f("speed_bin_rpm"), self.speed_bin_rpm, 1.0, 1e5, "1 to 1e5 rpm")?;
        if self.delay_samples > 100 {
            return invalid(&f("delay_samples"), self.delay_samples, "0..=100");
        }
        in_range(&f("sensor_noise_m"), self.sensor_noise_m, 0.0, 1e-3, "0 to 1 mm")?;
        in_range(&f("adc_resolution_m"), self.adc_resolution_m, 0.0, 1e-3, "0 to 1 mm")?;
        in_range(&f("gravity_m_s2"), self.gravity_m_s2, 0.0, 100.0, "0 to 100 m/s^2")?;
        Ok(())
    }
}

/// `[as_built]`: how the simulated rig deviates from the nominal rig file, so that every
/// design model is wrong by a realistic amount. Factors multiply the nominal value; offsets
/// move a feature along the shaft. The defaults are deliberate, documented errors of the size
/// an AMB engineer meets on a laboratory rig: actuator constants within +-10% (air-gap and
/// lamination tolerances), sensor gains within +-3% (probe calibration on the target
/// material), disks and sensors within a few millimetres of the drawing, a drive coupling
/// 30% stiffer than its catalogue value and an amplifier 10% slower than its data sheet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AsBuilt {
    /// Position-stiffness factor per actuator (in [[fe.actuators]] order).
    pub ks_factor: Vec<f64>,
    /// Current-gain factor per actuator.
    pub ki_factor: Vec<f64>,
    /// Gain per sensor channel `[s1 x, s2 x, .., s1 y, s2 y, ..]`.
    pub sensor_gain: Vec<f64>,
    /// Axial offset per sensor (m).
    pub sensor_offset_m: Vec<f64>,
    /// Axial offset per disk (m).
    pub disk_offset_m: Vec<f64>,
    /// Drive-coupling stiffness factor.
    pub coupling_factor: f64,
    /// Amplifier-bandwidth factor.
    pub amplifier_bandwidth_factor: f64,
}

impl Default for AsBuilt {
    fn default() -> Self {
        AsBuilt {
            ks_factor: vec![1.07, 0.94],
            ki_factor: vec![0.96, 1.05],
            sensor_gain: vec![1.02, 0.99, 1.01, 0.97],
            sensor_offset_m: vec![1.5e-3, -1.0e-3],
            disk_offset_m: vec![2.0e-3, -1.5e-3],
            coupling_factor: 1.3,
            amplifier_bandwidth_factor: 0.9,
        }
    }
}

impl AsBuilt {
    /// The rig exactly as designed (all factors 1, no offsets) for `actuators`, `sensors`
    /// and `disks` features.
    pub fn nominal(actuators: usize, sensors: usize, disks: usize) -> Self {
        AsBuilt {
            ks_factor: vec![1.0; actuators],
            ki_factor: vec![1.0; actuators],
            sensor_gain: vec![1.0; 2 * sensors],
            sensor_offset_m: vec![0.0; sensors],
            disk_offset_m: vec![0.0; disks],
            coupling_factor: 1.0,
            amplifier_bandwidth_factor: 1.0,
        }
    }

    /// Checks the lengths against the rotor's features and every value's range.
    pub fn validate(&self, actuators: usize, sensors: usize, disks: usize) -> Result<()> {
        // (field, values, expected length, min, max, allowed range in words)
        type Check<'a> = (&'a str, &'a Vec<f64>, usize, f64, f64, &'a str);
        let lists: [Check<'_>; 5] = [
            ("ks_factor", &self.ks_factor, actuators, 0.5, 2.0, "0.5 to 2"),
            ("ki_factor", &self.ki_factor, actuators, 0.5, 2.0, "0.5 to 2"),
            ("sensor_gain", &self.sensor_gain, 2 * sensors, 0.5, 2.0, "0.5 to 2"),
            (
                "sensor_offset_m",
                &self.sensor_offset_m,
                sensors,
                -0.05,
                0.05,
                "-0.05 to 0.05 m",
            ),
            (
                "disk_offset_m",
                &self.disk_offset_m,
                disks,
                -0.05,
                0.05,
                "-0.05 to 0.05 m",
            ),
        ];
        for (name, v, n, lo, hi, allowed) in lists {
            if v.len() != n {
                return invalid(
                    &format!("as_built.{name}"),
                    format!("{} entries", v.len()),
                    &format!("exactly {n} entries (one per feature of [fe])"),
                );
            }
            for (i, &x) in v.iter().enumerate() {
                in_range(&format!("as_built.{name}[{i}]"), x, lo, hi, allowed)?;
            }
        }
        in_range("as_built.coupling_factor", self.coupling_factor, 0.0, 10.0, "0 to 10")?;
        in_range(
            "as_built.amplifier_bandwidth_factor",
            self.amplifier_bandwidth_factor,
            0.1,
            10.0,
            "0.1 to 10",
        )?;
        Ok(())
    }
}
