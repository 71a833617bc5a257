//! What a conic solve returns: the last iterate, and whether it solved, stopped short (and
//! why) or found the program infeasible. The structured LMI method (`crate::sdp`) returns
//! the same.

use crate::error::{LtiError, Result};

/// The last iterate of a solve.
#[derive(Debug, Clone, PartialEq)]
pub struct ConicSolution {
    /// Primal variables.
    pub x: Vec<f64>,
    /// Primal objective `c^T x`.
    pub primal_objective: f64,
    /// Dual objective.
    pub dual_objective: f64,
    /// Primal residual (clarabel's `r_prim`, scaled).
    pub primal_residual: f64,
    /// Dual residual (clarabel's `r_dual`, scaled).
    pub dual_residual: f64,
    /// Interior-point iterations.
    pub iterations: u32,
}

/// Why a solve stopped short of full accuracy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inexact {
    /// Converged to the reduced tolerances only (clarabel's `AlmostSolved`).
    ReducedAccuracy,
    /// Iteration limit reached.
    MaxIterations,
    /// Time limit reached.
    MaxTime,
    /// Numerical error or no further progress.
    Numerical,
}

/// Which side a solve proved infeasible.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Infeasibility {
    /// No `x` satisfies the constraints.
    Primal,
    /// The objective is unbounded below.
    Dual,
}

/// The outcome of a solve; inexact results are never reported as solved.
#[must_use = "an inexact or infeasible outcome must be handled"]
#[derive(Debug, Clone, PartialEq)]
pub enum ConicOutcome {
    /// Solved to the requested tolerances.
    Solved(ConicSolution),
    /// Stopped early; the last iterate and why.
    Inexact {
        /// The last iterate.
        solution: ConicSolution,
        /// Why it is not a full-accuracy solution.
        reason: Inexact,
    },
    /// An infeasibility certificate (possibly at reduced accuracy: `almost`).
    Infeasible {
        /// Which side.
        kind: Infeasibility,
        /// Certificate at reduced accuracy only.
        almost: bool,
    },
}

impl ConicOutcome {
    /// The solution when solved to full accuracy; otherwise a [`LtiError::Solver`] naming
    /// `what` and the outcome.
    pub fn solved(self, what: &str) -> Result<ConicSolution> {
        match self {
            ConicOutcome::Solved(s) => Ok(s),
            other => Err(LtiError::Solver {
                what: what.to_string(),
                status: other.status_text(),
            }),
        }
    }

    /// The solution when solved, or inexact at reduced accuracy with primal and dual
    /// residuals at most `residual_tol`; otherwise an error naming `what`. For LPs whose
    /// result the caller checks independently afterwards.
    pub fn solved_within(self, what: &str, residual_tol: f64) -> Result<ConicSolution> {
        match self {
            ConicOutcome::Solved(s) => Ok(s),
            ConicOutcome::Inexact {
                solution,
                reason: Inexact::ReducedAccuracy,
            } if solution.primal_residual <= residual_tol && solution.dual_residual <= residual_tol => Ok(solution),
            other => Err(LtiError::Solver {
                what: what.to_string(),
                status: other.status_text(),
            }),
        }
    }

    /// One-line description of the outcome.
    pub fn status_text(&self) -> String {
        match self {
            ConicOutcome::Solved(_) => "solved".into(),
            ConicOutcome::Inexact { solution, reason } => format!(
                "stopped inexact ({reason:?}) after {} iterations, primal residual {:.2e}, dual residual {:.2e}",
                solution.iterations, solution.primal_residual, solution.dual_residual
            ),
            ConicOutcome::Infeasible { kind, almost } => {
                format!("{}{kind:?} infeasible", if *almost { "almost " } else { "" })
            }
        }
    }
}
