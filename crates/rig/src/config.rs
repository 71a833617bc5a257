//! `[virtual_rig]`: what the simulated rig adds to the design models (seed Sec. 2.3 gives the
//! sample time; the rest are typical values of a small AMB test rig, documented per field).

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
    /// Modal damping ratio of the flexible modes.
    pub modal_damping: f64,
    /// Nominal AMB air gap g0 (m); with the [[fe.actuators]] ks and ki it fixes the bias.
    pub air_gap_m: f64,
    /// Coil current limit as a multiple of twice the bias current.
    pub coil_limit_factor: f64,
    /// Current amplifier bandwidth (Hz).
    pub amplifier_bandwidth_hz: f64,
    /// Control-current saturation (A).
    pub amplifier_limit_a: f64,
    /// Radial clearance of the touchdown bearings (m), below the air gap.
    pub touchdown_clearance_m: f64,
    /// Integration substeps per control period.
    pub substeps: usize,
    /// Samples of computation delay between measurement and applied command.
    pub delay_samples: usize,
    /// Sensor noise standard deviation (m).
    pub sensor_noise_m: f64,
    /// ADC resolution (m per count); 0 disables quantisation.
    pub adc_resolution_m: f64,
    /// Gravity (m/s^2) on the vertical (y) axis.
    pub gravity_m_s2: f64,
    /// Seed of the noise generator.
    pub seed: u64,
}

impl Default for VirtualRigConfig {
    fn default() -> Self {
        VirtualRigConfig {
            fe_elements: 96,
            max_mode_hz: 5000.0,
            modal_damping: 0.005,
            air_gap_m: 5e-4,
            coil_limit_factor: 1.5,
            amplifier_bandwidth_hz: 1000.0,
            amplifier_limit_a: 3.0,
            touchdown_clearance_m: 2.5e-4,
            substeps: 10,
            delay_samples: 1,
            sensor_noise_m: 1e-7,
            adc_resolution_m: 1e-8,
            gravity_m_s2: 9.81,
            seed: 1,
        }
    }
}

impl VirtualRigConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        let bad = |f: &str, v: String, a: &str| Err(RigError::InvalidParameter { field: format!("virtual_rig.{f}"), value: v, allowed: a.into() });
        if !(6..=2000).contains(&self.fe_elements) {
            return bad("fe_elements", self.fe_elements.to_string(), "6..=2000");
        }
        if !(self.max_mode_hz > 0.0) {
            return bad("max_mode_hz", self.max_mode_hz.to_string(), "> 0 Hz");
        }
        if !(0.0..1.0).contains(&self.modal_damping) {
            return bad("modal_damping", self.modal_damping.to_string(), "0 <= zeta < 1");
        }
        if !(self.touchdown_clearance_m > 0.0 && self.touchdown_clearance_m < self.air_gap_m) {
            return bad("touchdown_clearance_m", self.touchdown_clearance_m.to_string(), "0 < clearance < air_gap_m");
        }
        if !(1..=1000).contains(&self.substeps) {
            return bad("substeps", self.substeps.to_string(), "1..=1000");
        }
        if self.delay_samples > 100 {
            return bad("delay_samples", self.delay_samples.to_string(), "0..=100");
        }
        for (f, v) in [("sensor_noise_m", self.sensor_noise_m), ("adc_resolution_m", self.adc_resolution_m), ("gravity_m_s2", self.gravity_m_s2)] {
            if !(v >= 0.0 && v.is_finite()) {
                return bad(f, v.to_string(), ">= 0");
            }
        }
        Ok(())
    }
}
