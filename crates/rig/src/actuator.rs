//! Differential bias-current radial AMB actuator (one axis). The current amplifier (first-order
//! lag with saturation) is part of the rig's linear part, [`crate::plant::RigPlant::linear_part`].
//!
//! Force law of a pair of opposing electromagnets with bias current `i0`, control current
//! `i`, nominal gap `g0` and rotor displacement `x` toward magnet 1 (Schweitzer & Maslen,
//! *Magnetic Bearings*, 2009, Sec. 2.3, Eq. 2.30):
//! `f = k [ (i0 + i)^2 / (g0 - x)^2 - (i0 - i)^2 / (g0 + x)^2 ]`.
//! At `x = 0, i = 0`: `df/di = 4 k i0 / g0^2 = ki` and `df/dx = 4 k i0^2 / g0^3 = -ks`
//! (the seed's sign convention, `ks < 0`), so `|ks| / ki = i0 / g0` fixes `i0` for a chosen
//! gap and `k = ki g0^2 / (4 i0)`. The coil currents `i0 + i` and `i0 - i` are each clamped
//! to `[0, i_max]`: a coil current can never go negative.

use crate::error::{Result, RigError};
use serde::{Deserialize, Serialize};

/// Physical constants of one actuator axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Electromagnet {
    /// Force constant k (N m^2 / A^2).
    pub k: f64,
    /// Bias current i0 (A).
    pub bias_a: f64,
    /// Nominal air gap g0 (m).
    pub gap_m: f64,
    /// Largest coil current (A).
    pub max_coil_a: f64,
}

impl Electromagnet {
    /// Chooses `i0` and `k` so that the linearisation at centre has the given `ks` (< 0) and
    /// `ki` for the air gap `g0`; the coil limit is `coil_limit_factor * 2 i0`.
    pub fn from_linearisation(ks: f64, ki: f64, gap_m: f64, coil_limit_factor: f64) -> Result<Self> {
        let bad = |f: &str, v: f64, a: &str| RigError::InvalidParameter {
            field: f.into(),
            value: v.to_string(),
            allowed: a.into(),
        };
        if !(ks < 0.0 && ks.is_finite()) {
            return Err(bad("ks_n_per_m", ks, "< 0 (an AMB's negative position stiffness)"));
        }
        if !(ki > 0.0 && ki.is_finite()) {
            return Err(bad("ki_n_per_a", ki, "> 0"));
        }
        if !(gap_m > 0.0 && gap_m < 0.1) {
            return Err(bad("gap_m", gap_m, "0 < g0 < 0.1 m"));
        }
        if !(coil_limit_factor >= 1.0 && coil_limit_factor.is_finite()) {
            return Err(bad("coil_limit_factor", coil_limit_factor, ">= 1"));
        }
        let i0 = gap_m * (-ks) / ki;
        let k = ki * gap_m * gap_m / (4.0 * i0);
        Ok(Electromagnet {
            k,
            bias_a: i0,
            gap_m,
            max_coil_a: coil_limit_factor * 2.0 * i0,
        })
    }

    /// Coil currents `(i0 + i, i0 - i)` clamped to `[0, max]`.
    #[inline]
    pub fn coil_currents(&self, i: f64) -> (f64, f64) {
        (
            (self.bias_a + i).clamp(0.0, self.max_coil_a),
            (self.bias_a - i).clamp(0.0, self.max_coil_a),
        )
    }

    /// Force (N) on the rotor at displacement `x` (m, |x| < g0) for control current `i` (A).
    #[inline]
    pub fn force(&self, x: f64, i: f64) -> f64 {
        let (c1, c2) = self.coil_currents(i);
        self.k * (c1 * c1 / ((self.gap_m - x) * (self.gap_m - x)) - c2 * c2 / ((self.gap_m + x) * (self.gap_m + x)))
    }

    /// Linearisation `(ks, ki)` at centre: `f ~ ki i - ks x`.
    pub fn linearisation(&self) -> (f64, f64) {
        let ki = 4.0 * self.k * self.bias_a / (self.gap_m * self.gap_m);
        let ks = -4.0 * self.k * self.bias_a * self.bias_a / self.gap_m.powi(3);
        (ks, ki)
    }
}
