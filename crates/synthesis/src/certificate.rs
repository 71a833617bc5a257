//! Independent certificates of a closed loop: the lower LFT `F_l(P, K)` is rebuilt from the
//! original (unscaled, unnormalised) plant, its poles computed (`dgeev`) and its H-infinity
//! norm evaluated by `lti::norms::hinf_norm` (Bruinsma & Steinbuch 1990). Nothing of the
//! synthesis (scalings, Riccati solutions, LMI multipliers) is reused, so a wrong formula or a
//! badly conditioned controller cannot certify itself.

use crate::error::{Result, SynthesisError};
use crate::plant::GeneralizedPlant;
use lti::analysis::poles;
use lti::norms::linf_norm;
use lti::StateSpace;
use serde::{Deserialize, Serialize};

/// The evidence that a controller achieves its gamma.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// The bound the controller was designed for.
    pub gamma: f64,
    /// `||F_l(P, K)||_inf`, computed independently.
    pub norm: f64,
    /// Frequency of the peak (rad/s); `None` when the peak is at infinite frequency or the
    /// norm could not be evaluated.
    pub peak_rad_s: Option<f64>,
    /// Largest real part of the closed-loop poles (must be negative; `-f64::MAX` for a
    /// static loop).
    pub spectral_abscissa: f64,
    /// Closed-loop order.
    pub order: usize,
}

/// Default relative tolerance of the certificate: `norm <= gamma (1 + tol)`. The norm is
/// accurate to 2e-9 (`lti::norms::HINF_TOL`); 1e-6 leaves room for the rounding of a
/// controller built at a gamma within 1e-4 of the optimum.
pub const CERTIFICATE_TOL: f64 = 1e-6;

/// Certifies `K` on `P`: closed loop asymptotically stable and `||F_l(P, K)||_inf <=
/// gamma (1 + tol)`. Errors with [`SynthesisError::CertificateFailed`] otherwise.
pub fn certify(plant: &GeneralizedPlant, k: &StateSpace, gamma: f64, tol: f64) -> Result<Certificate> {
    let cert = evaluate(plant, k, gamma)?;
    if cert.norm.is_infinite() && cert.spectral_abscissa < 0.0 {
        let cl = plant.closed_loop(k)?;
        let e = linf_norm(&cl).err().map(|e| e.to_string()).unwrap_or_default();
        return Err(SynthesisError::CertificateFailed {
            reason: format!("the closed-loop norm could not be evaluated: {e}"),
        });
    }
    if !(cert.spectral_abscissa < 0.0) {
        return Err(SynthesisError::CertificateFailed {
            reason: format!("closed loop unstable: spectral abscissa {:.6e}", cert.spectral_abscissa),
        });
    }
    if !(cert.norm <= gamma * (1.0 + tol)) {
        return Err(SynthesisError::CertificateFailed {
            reason: format!(
                "||F_l(P, K)||_inf = {:.9e} exceeds gamma = {:.9e} (1 + {tol:.1e})",
                cert.norm, gamma
            ),
        });
    }
    Ok(cert)
}

/// The certificate's numbers without the pass/fail decision (`norm` is the L-infinity norm
/// when the loop is unstable, infinite when a pole is on the axis).
pub fn evaluate(plant: &GeneralizedPlant, k: &StateSpace, gamma: f64) -> Result<Certificate> {
    let cl = plant.closed_loop(k)?;
    let pl = poles(&cl)?;
    let spectral_abscissa = pl.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    let (norm, peak_rad_s) = match linf_norm(&cl) {
        Ok(p) => (p.norm, p.peak_rad_s.is_finite().then_some(p.peak_rad_s)),
        Err(_) => (f64::INFINITY, None),
    };
    Ok(Certificate {
        gamma,
        norm,
        peak_rad_s,
        spectral_abscissa: if pl.is_empty() { -f64::MAX } else { spectral_abscissa },
        order: cl.order(),
    })
}
