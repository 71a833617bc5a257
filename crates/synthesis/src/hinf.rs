//! H-infinity output-feedback synthesis: the dispatcher between the Riccati method
//! ([`crate::riccati`], with its gamma iteration) and the LMI method ([`crate::lmi`]).

use crate::error::Result;
pub use crate::options::{HinfOptions, HinfSynthesis, Method, CERTIFICATE_RETRIES};
use crate::plant::GeneralizedPlant;

/// Designs a certified H-infinity controller for `plant`.
pub fn hinfsyn(plant: &GeneralizedPlant, opts: &HinfOptions) -> Result<HinfSynthesis> {
    opts.validate()?;
    match opts.method {
        Method::Riccati => crate::riccati::riccati_synthesis(plant, opts),
        Method::Lmi => crate::lmi::lmi_synthesis(plant, opts),
    }
}

/// The controller file written by `amb synth hinf --out` and read by `amb certify`: the
/// continuous controller with its design gammas and certificate.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    /// What produced it.
    pub kind: String,
    /// The controller `u = K y` (continuous time).
    pub controller: lti::StateSpace,
    /// Design gamma (the certificate's bound).
    pub gamma: f64,
    /// Smallest gamma proven achievable by the synthesis.
    pub gamma_opt: f64,
    /// The method.
    pub method: Method,
    /// The certificate computed when the file was written.
    pub certificate: crate::certificate::Certificate,
}

impl From<&HinfSynthesis> for ControllerFile {
    fn from(r: &HinfSynthesis) -> Self {
        ControllerFile {
            kind: "amb H-infinity controller".into(),
            controller: r.controller.clone(),
            gamma: r.gamma,
            gamma_opt: r.gamma_opt,
            method: r.method,
            certificate: r.certificate,
        }
    }
}
