//! The seed's H-infinity interconnection (Fig. 3.3) and its nominal weights (Fig. 3.4).
//!
//! Error `e = r - y`, control `u = K e`; performance weight `Wp` (low-pass) on `e`, control
//! weight `Win` (high-pass) on `u`, uncertainty weight `W_delta` (high-pass) either on `u`
//! (additive uncertainty, seed Eq. 3.1: `G = G0 + W_delta Delta`, `z3 = W_delta K S r`) or on
//! `G0 u` (multiplicative, Eq. 3.2: `G = G0 (I + W_delta Delta)`, `z3 = W_delta T r`). The
//! generalized plant is wired by signal names (`lti::interconnect`, as MATLAB's `connect`);
//! in the multiplicative form it equals `augw(G0, Wp, Win, W_delta)`. The same scalar weight is used on every channel.
//!
//! Nominal weights (the seed's Fig. 3.4 gives only their shapes; `NominalWeights::default()`):
//! - `Wp(s) = (s / 2 + wb) / (s + wb 1e-2)`, `wb = 2 pi 3 rad/s`: DC gain 100 (1 % tracking
//!   error at low frequency), high-frequency gain 0.5 (sensitivity peak allowed up to 6 dB
//!   times gamma), corner near 3 Hz, far below the rigid-body "actuator frequency" (50-56 Hz,
//!   Table 2.2).
//! - `Win(s) = 1e-5 (s / (2 pi 1e4) + 1) / (s / (2 pi 1e6) + 1)`: 1e-5 per ampere-per-metre, flat
//!   to 10 kHz (the sampling rate), proper through the 1 MHz pole.
//! - `W_delta(s) = (tau s + 0.05) / ((tau / 2) s + 1)`, `tau = 1 / (2 pi 300)`: 5 % model error at
//!   low frequency rising to 200 % above 600 Hz (multiplicative), where the rigid models miss
//!   the bending modes.
//!
//! Why these numbers (measured on the virtual rig, sampled loop 0-10 krpm, all three design
//! models): the open-loop unstable bearing needs `||K S||_inf >= 4 k_s / k_i` (about 1.3e4 A/m per
//! axis of the rigid rotor `k_i / (m s^2 - k_s)`: the inverse of the Hankel singular value of the
//! mirrored unstable part, Glover 1986), so a control weight of 1e-4 at the rigid-body
//! frequencies (p1's) alone forces gamma above 1.2 (2.6-2.9 measured with all three terms) and
//! leaves no robustness; at 1e-5 gamma is 0.91-0.95. Rolling `Win` off anywhere below
//! 10 kHz (zeros tried at 0.1, 0.5, 1, 2, 5 kHz, shelves at 0.2-2 kHz) takes phase lead away
//! at the rig's 280-300, 500 and 830 Hz bending modes, which the seed's PID stabilises by its
//! lead, and destabilises them (max |z| 1.002-1.02); a 20 Hz `Wp` corner (p1's) asks for more
//! bandwidth than the analytic model's controller can deliver robustly (max |z| 1.0047).
//! `NominalWeights::p1()` keeps the weights of `../shared/problems/p1-amb-mixsyn.json`
//! (`wb = 2 pi 20`, `Win = 1e-4 (s / (2 pi 500) + 1) / (s / (2 pi 5e4) + 1)`), on which the
//! Riccati and LMI methods are checked.

use crate::error::{Result, SynthesisError};
use crate::plant::GeneralizedPlant;
use lti::interconnect::{signals, Interconnection};
use lti::weights::{diagonal_weight, tf};
use lti::{StateSpace, TimeDomain};
use serde::{Deserialize, Serialize};

/// A scalar rational weight `num(s) / den(s)` (coefficients highest power first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Weight {
    /// Numerator coefficients.
    pub num: Vec<f64>,
    /// Denominator coefficients.
    pub den: Vec<f64>,
}

/// Where the uncertainty weight acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UncertaintyForm {
    /// `G = G0 + W_delta Delta` (seed Eq. 3.1): `W_delta` weights `u`.
    Additive,
    /// `G = G0 (I + W_delta Delta)` (seed Eq. 3.2): `W_delta` weights `G0 u`.
    Multiplicative,
}

/// The three weights of Fig. 3.3 and the uncertainty form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalWeights {
    /// Performance weight on `e` (low-pass).
    pub wp: Weight,
    /// Control weight on `u` (high-pass).
    pub win: Weight,
    /// Uncertainty weight (high-pass).
    pub wdelta: Weight,
    /// Additive or multiplicative.
    pub form: UncertaintyForm,
}

impl Default for NominalWeights {
    /// The nominal weights of the module documentation.
    fn default() -> Self {
        let two_pi = 2.0 * std::f64::consts::PI;
        Self::with(two_pi * 3.0, 1e-5, two_pi * 1e4, two_pi * 1e6)
    }
}

impl NominalWeights {
    /// The weights of `../shared/problems/p1-amb-mixsyn.json` (module documentation).
    pub fn p1() -> Self {
        let two_pi = 2.0 * std::f64::consts::PI;
        Self::with(two_pi * 20.0, 1e-4, two_pi * 500.0, two_pi * 5e4)
    }

    /// `Wp` with corner `wb` (rad/s), `Win = win0 (s / wz + 1) / (s / wp + 1)`, the nominal
    /// `W_delta`, multiplicative form.
    fn with(wb: f64, win0: f64, wz: f64, wp: f64) -> Self {
        let tau = 1.0 / (2.0 * std::f64::consts::PI * 300.0);
        NominalWeights {
            wp: Weight {
                num: vec![0.5, wb],
                den: vec![1.0, wb * 1e-2],
            },
            win: Weight {
                num: vec![win0 / wz, win0],
                den: vec![1.0 / wp, 1.0],
            },
            wdelta: Weight {
                num: vec![tau, 0.05],
                den: vec![tau / 2.0, 1.0],
            },
            form: UncertaintyForm::Multiplicative,
        }
    }

    /// Checks every weight is proper, stable and finite (errors name the weight).
    pub fn validate(&self) -> Result<()> {
        for (name, w) in [("wp", &self.wp), ("win", &self.win), ("wdelta", &self.wdelta)] {
            let sys = self.scalar(name, w)?;
            if let Some(z) = lti::analysis::poles(&sys)?.into_iter().find(|z| z.re >= 0.0) {
                return Err(SynthesisError::invalid(
                    format!("weights.{name}"),
                    format!("pole at {z:.4e}"),
                    "a stable weight (all poles in the open left half-plane)",
                ));
            }
        }
        Ok(())
    }

    fn scalar(&self, name: &str, w: &Weight) -> Result<StateSpace> {
        if w.den.is_empty()
            || w.num.len() > w.den.len()
            || w.num.iter().chain(&w.den).any(|v| !v.is_finite())
            || w.den[0] == 0.0
        {
            return Err(SynthesisError::invalid(
                format!("weights.{name}"),
                format!("num {:?} den {:?}", w.num, w.den),
                "finite coefficients of a proper transfer function (len(num) <= len(den), den[0] != 0)",
            ));
        }
        lti::range::check_slice(&format!("weights.{name}.num"), &w.num)?;
        lti::range::check_slice(&format!("weights.{name}.den"), &w.den)?;
        Ok(tf(&w.num, &w.den, TimeDomain::Continuous)?)
    }

    /// The generalized plant of Fig. 3.3 around `g0` (`ny` outputs, `nu` inputs), wired by
    /// signal names (`lti::interconnect`): inputs `[r; u]`, outputs
    /// `[Wp e; Win u; W_delta (u or G0 u); e]` with `e = r - y`, `y = G0 u`.
    pub fn generalized_plant(&self, g0: &StateSpace) -> Result<GeneralizedPlant> {
        self.validate()?;
        let wdelta = self.scalar("wdelta", &self.wdelta)?;
        self.generalized_plant_with(g0, &wdelta, self.form)
    }

    /// The generalized plant of Fig. 3.3 with `Wp` and `Win` from `self` and the scalar
    /// uncertainty weight `wdelta` (a stable SISO state space, e.g. a CIN-derived W_delta,
    /// seed Fig. 5.1) in `form` in place of `self.wdelta`.
    pub fn generalized_plant_with(
        &self,
        g0: &StateSpace,
        wdelta: &StateSpace,
        form: UncertaintyForm,
    ) -> Result<GeneralizedPlant> {
        self.validate()?;
        if wdelta.inputs() != 1 || wdelta.outputs() != 1 || wdelta.domain() != TimeDomain::Continuous {
            return Err(SynthesisError::invalid(
                "wdelta",
                format!("{}x{} {:?}", wdelta.outputs(), wdelta.inputs(), wdelta.domain()),
                "a continuous-time SISO weight",
            ));
        }
        if let Some(z) = lti::analysis::poles(wdelta)?.into_iter().find(|z| z.re >= 0.0) {
            return Err(SynthesisError::invalid(
                "wdelta",
                format!("pole at {z:.4e}"),
                "a stable weight (all poles in the open left half-plane)",
            ));
        }
        let (ny, nu) = (g0.outputs(), g0.inputs());
        let s = signals;
        let wp = diagonal_weight(&self.scalar("wp", &self.wp)?, ny)?;
        let win = diagonal_weight(&self.scalar("win", &self.win)?, nu)?;
        let (wd_in, wd) = match form {
            UncertaintyForm::Multiplicative => (s("y", ny), diagonal_weight(wdelta, ny)?),
            UncertaintyForm::Additive => (s("u", nu), diagonal_weight(wdelta, nu)?),
        };
        let nz3 = wd.outputs();
        let ic = Interconnection::new()
            .block("G0", g0, &s("u", nu), &s("y", ny))?
            .sum("e", ny, &[("r", 1.0), ("y", -1.0)])?
            .block("Wp", &wp, &s("e", ny), &s("z1", ny))?
            .block("Win", &win, &s("u", nu), &s("z2", nu))?
            .block("W_delta", &wd, &wd_in, &s("z3", nz3))?;
        let inputs = [s("r", ny), s("u", nu)].concat();
        let outputs = [s("z1", ny), s("z2", nu), s("z3", nz3), s("e", ny)].concat();
        GeneralizedPlant::new(ic.build(&inputs, &outputs)?, ny, nu)
    }
}
