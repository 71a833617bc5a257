//! The one error type of the `uncertainty` crate.

use thiserror::Error;

/// Errors of the RBF networks, CINs and weight fitting.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum UncertaintyError {
    /// A parameter outside its range.
    #[error("invalid {field} = {value}: allowed {allowed}")]
    InvalidParameter {
        /// Name of the parameter.
        field: String,
        /// The value given.
        value: String,
        /// The allowed range.
        allowed: String,
    },
    /// Too few samples for what was asked.
    #[error("not enough data: {what}: need at least {needed} samples, have {have}")]
    NotEnoughData {
        /// What needed them.
        what: String,
        /// Samples needed.
        needed: usize,
        /// Samples available.
        have: usize,
    },
    /// Input data unusable (NaN, constant input, mismatched lengths).
    #[error("bad data: {what}")]
    BadData {
        /// What is wrong.
        what: String,
    },
    /// The LP / QP solver did not reach an optimum.
    #[error("solver failed: {what}: {status}")]
    Solver {
        /// Which problem.
        what: String,
        /// The solver's status.
        status: String,
    },
    /// A linear-systems failure underneath.
    #[error(transparent)]
    Lti(#[from] lti::LtiError),
}

/// Result alias for `uncertainty`.
pub type Result<T> = std::result::Result<T, UncertaintyError>;
