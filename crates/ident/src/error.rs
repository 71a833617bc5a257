//! The one error type of the `ident` crate.

use thiserror::Error;

/// Errors of identification and validation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IdentError {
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
    /// Signal or model dimensions disagree.
    #[error("dimension mismatch: {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which dimension.
        what: String,
        /// Expected.
        expected: usize,
        /// Found.
        found: usize,
    },
    /// Too few samples for the requested model.
    #[error("not enough data: {what}: need at least {needed} samples, have {have}")]
    NotEnoughData {
        /// What needed them.
        what: String,
        /// Samples needed.
        needed: usize,
        /// Samples available.
        have: usize,
    },
    /// A CSV cell or line that cannot be used.
    #[error("CSV line {line}, column {column}: {reason}")]
    Csv {
        /// 1-based line number in the file.
        line: usize,
        /// Column name (or number).
        column: String,
        /// What is wrong.
        reason: String,
    },
    /// A MAT log that cannot be used: the variable and why.
    #[error("MAT log variable {variable}: {reason}")]
    MatLog {
        /// The variable (`t`, `u`, `y`, `r` or the file).
        variable: String,
        /// What is wrong.
        reason: String,
    },
    /// The regression is rank deficient (e.g. no excitation).
    #[error("rank-deficient regression: {what}")]
    RankDeficient {
        /// Which regression and why.
        what: String,
    },
    /// A linear-systems failure underneath.
    #[error(transparent)]
    Lti(#[from] lti::LtiError),
}

/// Result alias for `ident`.
pub type Result<T> = std::result::Result<T, IdentError>;
