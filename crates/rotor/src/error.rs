//! The one error type of the `rotor` crate.

use thiserror::Error;

/// Errors of rotor models.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RotorError {
    /// A parameter outside its physical range.
    #[error("invalid {field} = {value}: allowed {allowed}")]
    InvalidParameter {
        /// Config path of the parameter, e.g. `analytic.mass_kg`.
        field: String,
        /// The value given.
        value: String,
        /// The allowed range.
        allowed: String,
    },
    /// A name (material, ...) that is not defined.
    #[error("{field}: unknown name \"{name}\" (known: {known})")]
    UnknownName {
        /// Where the name was used.
        field: String,
        /// The name.
        name: String,
        /// The defined names.
        known: String,
    },
    /// The request does not fit the model (e.g. supported modes of an unconstrained rotor).
    #[error("{what}: {reason}")]
    Unsupported {
        /// The operation.
        what: String,
        /// Why not.
        reason: String,
    },
    /// A linear-algebra failure underneath.
    #[error(transparent)]
    Lti(#[from] lti::LtiError),
}

/// Result alias for `rotor`.
pub type Result<T> = std::result::Result<T, RotorError>;

pub(crate) fn check_range(field: &str, value: f64, lo: f64, hi: f64, allowed: &str) -> Result<()> {
    if !(value.is_finite() && value >= lo && value <= hi) {
        return Err(RotorError::InvalidParameter {
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        });
    }
    Ok(())
}
