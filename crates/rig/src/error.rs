//! The one error type of the `rig` crate.

use thiserror::Error;

/// Errors of the virtual rig.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RigError {
    /// A parameter outside its range.
    #[error("invalid {field} = {value}: allowed {allowed}")]
    InvalidParameter {
        /// Config path of the parameter.
        field: String,
        /// The value given.
        value: String,
        /// The allowed range.
        allowed: String,
    },
    /// Controller and plant dimensions disagree.
    #[error("controller dimension mismatch: {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which dimension.
        what: String,
        /// Expected.
        expected: usize,
        /// Found.
        found: usize,
    },
    /// A linear-systems failure underneath.
    #[error(transparent)]
    Lti(#[from] lti::LtiError),
    /// Writing a log as CSV (the csv crate's message; its error type is neither `Clone` nor
    /// `PartialEq`).
    #[error("writing the CSV log: {0}")]
    Csv(String),
}

/// Result alias for `rig`.
pub type Result<T> = std::result::Result<T, RigError>;
