//! The one error type of the `lti` crate.

use thiserror::Error;

/// Everything that can go wrong in `lti`, with the offending item named.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LtiError {
    /// Two operands whose shapes must agree do not.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which operand or relation is wrong, e.g. "B rows vs A".
        what: String,
        /// What was expected, as text ("4x4", "3 rows", ...).
        expected: String,
        /// What was found.
        found: String,
    },
    /// A matrix that must be square is not.
    #[error("{what} must be square, found {rows}x{cols}")]
    NotSquare {
        /// Name of the matrix.
        what: String,
        /// Row count found.
        rows: usize,
        /// Column count found.
        cols: usize,
    },
    /// A NaN or infinite entry where finite numbers are required.
    #[error("{what} has a non-finite entry (NaN or inf) at ({row}, {col})")]
    NonFinite {
        /// Name of the matrix.
        what: String,
        /// Row of the first bad entry.
        row: usize,
        /// Column of the first bad entry.
        col: usize,
    },
    /// Input data beyond the range the computations are done in (`range`).
    #[error(
        "{what} = {value:e} is out of the range amb computes in (zero or 1e-100 <= |x| <= 1e100, \
         so that products of entries neither overflow nor underflow): rescale the units"
    )]
    OutOfRange {
        /// The entry or number.
        what: String,
        /// Its value.
        value: f64,
    },
    /// A numeric argument outside its allowed range.
    #[error("invalid {what} = {value}: allowed {allowed}")]
    InvalidArgument {
        /// Name of the argument.
        what: String,
        /// The value given, as text.
        value: String,
        /// The allowed range, as text.
        allowed: String,
    },
    /// The operation needs an asymptotically stable system.
    #[error("{what} requires a stable system, but it has a pole with {detail}")]
    NotStable {
        /// The operation.
        what: String,
        /// Which pole violates stability.
        detail: String,
    },
    /// Continuous and discrete systems, or discrete systems with different sample times, mixed.
    #[error("sample times do not match in {what}: {left} vs {right}")]
    SampleTimeMismatch {
        /// The operation.
        what: String,
        /// Left operand's time domain.
        left: String,
        /// Right operand's time domain.
        right: String,
    },
    /// The operation is defined for the other time domain only.
    #[error("{what} needs a {needed} system")]
    WrongTimeDomain {
        /// The operation.
        what: String,
        /// "continuous" or "discrete".
        needed: &'static str,
    },
    /// A matrix that must be invertible is (numerically) singular.
    #[error("{what} is singular (reciprocal condition about {rcond:.3e})")]
    Singular {
        /// What was being inverted.
        what: String,
        /// Estimated reciprocal condition number.
        rcond: f64,
    },
    /// A Riccati equation has no stabilising solution.
    #[error("{equation} has no stabilising solution: {reason}")]
    NoStabilizingSolution {
        /// "CARE" or "DARE".
        equation: &'static str,
        /// Why (eigenvalues on the stability boundary, singular U11, ...).
        reason: String,
    },
    /// A Lyapunov/Sylvester equation is singular (eigenvalues summing to zero).
    #[error("{equation} is singular or nearly so: {reason}")]
    SingularEquation {
        /// Which equation.
        equation: &'static str,
        /// Details.
        reason: String,
    },
    /// An iteration did not converge.
    #[error("{what} did not converge after {iterations} iterations")]
    NoConvergence {
        /// The algorithm.
        what: String,
        /// How many iterations were done.
        iterations: usize,
    },
    /// A LAPACK routine reported failure.
    #[error("LAPACK {routine} failed with info = {info}")]
    Lapack {
        /// Routine name.
        routine: &'static str,
        /// Its INFO output.
        info: i32,
    },
    /// faer's decomposition failed to converge.
    #[error("{what}: decomposition failed to converge")]
    Decomposition {
        /// Which decomposition.
        what: String,
    },
    /// A conic program (LP/SDP) did not reach a usable solution.
    #[error("{what}: the conic solver {status}")]
    Solver {
        /// The program.
        what: String,
        /// What the solver reported.
        status: String,
    },
}

/// Result alias for `lti`.
pub type Result<T> = std::result::Result<T, LtiError>;

impl LtiError {
    /// Shorthand for a [`LtiError::DimensionMismatch`].
    pub fn dims(what: impl Into<String>, expected: impl ToString, found: impl ToString) -> Self {
        LtiError::DimensionMismatch {
            what: what.into(),
            expected: expected.to_string(),
            found: found.to_string(),
        }
    }

    /// Shorthand for a [`LtiError::InvalidArgument`].
    pub fn invalid(what: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        LtiError::InvalidArgument {
            what: what.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}
