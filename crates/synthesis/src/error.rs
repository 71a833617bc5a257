//! The one error type of the `synthesis` crate.

use thiserror::Error;

/// A standing assumption of H-infinity output-feedback synthesis (Glover & Doyle 1988,
/// assumptions A1-A4; Zhou, Doyle & Glover 1996, Sec. 17.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Assumption {
    /// (A, B2) stabilisable.
    Stabilisable,
    /// (C2, A) detectable.
    Detectable,
    /// D12 has full column rank.
    D12FullColumnRank,
    /// D21 has full row rank.
    D21FullRowRank,
    /// `[A - jwI, B2; C1, D12]` has full column rank for all real w.
    NoImaginaryAxisZerosP12,
    /// `[A - jwI, B1; C2, D21]` has full row rank for all real w.
    NoImaginaryAxisZerosP21,
    /// The plant is a continuous-time system.
    ContinuousTime,
}

impl std::fmt::Display for Assumption {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Assumption::Stabilisable => "(A, B2) stabilisable",
            Assumption::Detectable => "(C2, A) detectable",
            Assumption::D12FullColumnRank => "D12 has full column rank",
            Assumption::D21FullRowRank => "D21 has full row rank",
            Assumption::NoImaginaryAxisZerosP12 => "P12 = (A, B2, C1, D12) has no zeros on the imaginary axis",
            Assumption::NoImaginaryAxisZerosP21 => "P21 = (A, B1, C2, D21) has no zeros on the imaginary axis",
            Assumption::ContinuousTime => "the generalized plant is continuous-time",
        })
    }
}

/// Everything that can go wrong in synthesis, certification and realisation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SynthesisError {
    /// A standing assumption of the chosen method is violated.
    #[error("assumption violated: {assumption} ({detail})")]
    AssumptionViolated {
        /// Which assumption.
        assumption: Assumption,
        /// The evidence (eigenvalue, singular value, ...).
        detail: String,
    },
    /// Sizes of the generalized plant's blocks do not fit together.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which block.
        what: String,
        /// Expected size.
        expected: String,
        /// Found size.
        found: String,
    },
    /// An option outside its allowed range.
    #[error("invalid {what} = {value}: allowed {allowed}")]
    InvalidArgument {
        /// Option name.
        what: String,
        /// Value given.
        value: String,
        /// Allowed range.
        allowed: String,
    },
    /// No controller achieves the requested gamma; the best bracket of the optimum is given.
    #[error("gamma = {requested:.6e} is not achievable; the optimal gamma lies in [{lower:.6e}, {upper:.6e}]")]
    InfeasibleGamma {
        /// The gamma asked for.
        requested: f64,
        /// Largest gamma proven infeasible (lower bound of the optimum).
        lower: f64,
        /// Smallest gamma proven feasible (upper bound; infinite when none was found).
        upper: f64,
    },
    /// The controller failed its independent check; it is not returned.
    #[error("controller certificate failed: {reason}")]
    CertificateFailed {
        /// What failed (unstable closed-loop pole, norm above gamma, ...).
        reason: String,
    },
    /// The conic solver did not reach an optimal (or feasible) point.
    #[error("SDP solver (clarabel) stopped in {what}: {status}")]
    Solver {
        /// Which problem.
        what: String,
        /// Solver status.
        status: String,
    },
    /// An error from the `lti` toolbox.
    #[error(transparent)]
    Lti(#[from] lti::LtiError),
}

/// Result alias for `synthesis`.
pub type Result<T> = std::result::Result<T, SynthesisError>;

impl SynthesisError {
    /// Shorthand for [`SynthesisError::AssumptionViolated`].
    pub fn assumption(assumption: Assumption, detail: impl Into<String>) -> Self {
        SynthesisError::AssumptionViolated {
            assumption,
            detail: detail.into(),
        }
    }

    /// Shorthand for [`SynthesisError::InvalidArgument`].
    pub fn invalid(what: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        SynthesisError::InvalidArgument {
            what: what.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}
