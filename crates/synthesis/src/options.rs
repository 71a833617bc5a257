//! Options and result of H-infinity synthesis, shared by the Riccati and LMI methods.

use crate::certificate::{Certificate, CERTIFICATE_TOL};
use crate::error::{Result, SynthesisError};
use lti::StateSpace;
use serde::{Deserialize, Serialize};

/// Synthesis method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Glover-Doyle two-Riccati formulas with gamma bisection.
    Riccati,
    /// Linear matrix inequalities (Gahinet & Apkarian 1994) solved by clarabel.
    Lmi,
}

/// Options of [`crate::hinfsyn`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfOptions {
    /// Method.
    pub method: Method,
    /// Relative width of the final gamma bracket (default 1e-4).
    pub gamma_tol: f64,
    /// The controller is designed at `gamma_opt (1 + suboptimality)` (default 0.01); with the
    /// Riccati method, a controller that misses its certificate is redesigned at twice the
    /// suboptimality, up to [`CERTIFICATE_RETRIES`] times (the returned `gamma` is the one
    /// certified).
    pub suboptimality: f64,
    /// Design at exactly this gamma instead of the optimum (error with the bracket when it
    /// is not achievable).
    pub target_gamma: Option<f64>,
    /// Relative tolerance of the certificate (default [`CERTIFICATE_TOL`]).
    pub certificate_tol: f64,
}

impl Default for HinfOptions {
    fn default() -> Self {
        HinfOptions {
            method: Method::Riccati,
            gamma_tol: 1e-4,
            suboptimality: 0.01,
            target_gamma: None,
            certificate_tol: CERTIFICATE_TOL,
        }
    }
}

impl HinfOptions {
    /// Checks every option against its allowed range.
    pub fn validate(&self) -> Result<()> {
        if !(self.gamma_tol > 0.0 && self.gamma_tol <= 0.5) {
            return Err(SynthesisError::invalid("gamma_tol", self.gamma_tol, "(0, 0.5]"));
        }
        if !(self.suboptimality >= 0.0 && self.suboptimality <= 10.0) {
            return Err(SynthesisError::invalid("suboptimality", self.suboptimality, "[0, 10]"));
        }
        if let Some(g) = self.target_gamma {
            if !(g > 0.0 && g.is_finite()) {
                return Err(SynthesisError::invalid("target_gamma", g, "a positive finite number"));
            }
        }
        if !(self.certificate_tol >= 0.0 && self.certificate_tol < 1.0) {
            return Err(SynthesisError::invalid(
                "certificate_tol",
                self.certificate_tol,
                "[0, 1)",
            ));
        }
        Ok(())
    }
}

/// A certified H-infinity controller.
#[derive(Debug, Clone)]
pub struct HinfSynthesis {
    /// The controller, `u = K y`.
    pub controller: StateSpace,
    /// Smallest gamma proven achievable (upper end of the final bracket).
    pub gamma_opt: f64,
    /// Largest gamma proven not achievable (lower end of the final bracket).
    pub gamma_lower: f64,
    /// The gamma the controller was designed for.
    pub gamma: f64,
    /// The independent check.
    pub certificate: Certificate,
    /// Existence tests (Riccati pairs or SDP solves) performed.
    pub iterations: usize,
    /// The method used.
    pub method: Method,
}

/// Retries at twice the suboptimality when the central controller misses its certificate
/// (default 1 %: 2, 4, 8 %). Near the optimum the central controller's formulas invert
/// `I - gamma^-2 Y X`, which is badly conditioned on stiff plants (measured: the rig's
/// 60-state linearisation misses its gamma by 1e-3 at 1 %).
pub const CERTIFICATE_RETRIES: usize = 3;
