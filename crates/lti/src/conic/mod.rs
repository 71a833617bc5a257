//! The one front end to clarabel for the workspace's linear and semidefinite programs
//! (quantile regression and W_delta fitting in `uncertainty`, LMIs in `synthesis`).
//!
//! A program is clarabel's standard form `minimise c^T x  subject to  b - A x in K`, `K` a
//! product of zero, nonnegative and PSD-triangle cones (Goulart & Chen, "Clarabel: an
//! interior-point solver for conic programs with quadratic objectives", 2024). Rows are added
//! block by block, one cone per block. A PSD block of size `n` has `n (n + 1) / 2` rows in
//! clarabel's order: the upper triangle column by column, off-diagonal entries scaled by
//! `sqrt 2` ([`psd_row`] and [`PSD_OFF_DIAGONAL_SCALE`]).
//!
//! The result is a [`ConicOutcome`] the caller must look at: a solution at full accuracy, an
//! inexact one (reduced accuracy, iteration or time limit, numerical trouble) with the last
//! iterate and its residuals, or an infeasibility certificate. Nothing inexact passes as
//! solved.

use crate::error::{LtiError, Result};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, PSDTriangleConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};

mod outcome;
pub use outcome::{ConicOutcome, ConicSolution, Inexact, Infeasibility};

/// Environment variable that turns on one stderr line per solve (see [`ConicProgram::solve`]).
pub const TRACE_VAR: &str = "AMB_CONIC_TRACE";

/// Scale of the off-diagonal entries of a PSD-triangle block (clarabel's `svec`).
pub const PSD_OFF_DIAGONAL_SCALE: f64 = std::f64::consts::SQRT_2;

/// Row of entry `(i, j)`, `i <= j`, inside a PSD-triangle block (upper triangle by columns).
pub fn psd_row(i: usize, j: usize) -> usize {
    debug_assert!(i <= j);
    j * (j + 1) / 2 + i
}

/// A cone of one block of rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cone {
    /// `b - A x = 0` (rows).
    Zero(usize),
    /// `b - A x >= 0` (rows).
    Nonnegative(usize),
    /// `svec^-1(b - A x)` positive semidefinite, of this matrix size.
    PsdTriangle(usize),
}

impl Cone {
    /// Rows the cone occupies.
    pub fn rows(&self) -> usize {
        match *self {
            Cone::Zero(n) | Cone::Nonnegative(n) => n,
            Cone::PsdTriangle(n) => n * (n + 1) / 2,
        }
    }
}

/// Solver settings (clarabel's defaults where not set here).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConicSettings {
    /// Iteration limit.
    pub max_iter: u32,
    /// Absolute and relative duality-gap tolerance.
    pub tol_gap: f64,
    /// Feasibility tolerance.
    pub tol_feas: f64,
    /// clarabel's Ruiz equilibration; off when the caller has already chosen well-conditioned
    /// coordinates that the equilibration would undo.
    pub equilibrate: bool,
    /// clarabel's static regularisation constant of the KKT system (its default 1e-8).
    pub static_regularization: f64,
}

/// clarabel's default static regularisation constant.
pub const DEFAULT_STATIC_REGULARIZATION: f64 = 1e-8;

impl Default for ConicSettings {
    fn default() -> Self {
        ConicSettings {
            max_iter: 200,
            tol_gap: 1e-8,
            tol_feas: 1e-8,
            equilibrate: true,
            static_regularization: DEFAULT_STATIC_REGULARIZATION,
        }
    }
}

/// A conic program under construction.
#[derive(Debug, Clone, Default)]
pub struct ConicProgram {
    objective: Vec<f64>,
    /// Columns of `A`: `(row, value)` per variable, duplicates summed at assembly.
    cols: Vec<Vec<(usize, f64)>>,
    b: Vec<f64>,
    cones: Vec<Cone>,
}

impl ConicProgram {
    /// A program in `nvars` variables with objective `c^T x` (`c` zero-padded to `nvars`).
    pub fn new(nvars: usize) -> Self {
        ConicProgram {
            objective: vec![0.0; nvars],
            cols: vec![Vec::new(); nvars],
            b: Vec::new(),
            cones: Vec::new(),
        }
    }

    /// Variables.
    pub fn nvars(&self) -> usize {
        self.objective.len()
    }

    /// Rows so far.
    pub fn nrows(&self) -> usize {
        self.b.len()
    }

    /// Adds a variable (objective coefficient `c`) and returns its index.
    pub fn add_var(&mut self, c: f64) -> usize {
        self.objective.push(c);
        self.cols.push(Vec::new());
        self.objective.len() - 1
    }

    /// Sets the objective coefficient of variable `v`.
    pub fn set_objective(&mut self, v: usize, c: f64) -> Result<()> {
        self.check_var(v)?;
        self.objective[v] = c;
        Ok(())
    }

    fn check_var(&self, v: usize) -> Result<()> {
        if v >= self.nvars() {
            return Err(LtiError::invalid(
                "conic program variable",
                v,
                format!("< {}", self.nvars()),
            ));
        }
        Ok(())
    }

    /// Adds a block of rows `rhs - A x in cone`; `entries` are `(row in the block, variable,
    /// value of A)` (duplicates are summed); `rhs` has [`Cone::rows`] entries.
    pub fn add_block(&mut self, cone: Cone, entries: &[(usize, usize, f64)], rhs: &[f64]) -> Result<()> {
        let rows = cone.rows();
        if rhs.len() != rows {
            return Err(LtiError::dims("conic block right-hand side", rows, rhs.len()));
        }
        if let Some(v) = rhs.iter().find(|v| !v.is_finite()) {
            return Err(LtiError::invalid("conic block right-hand side", v, "finite values"));
        }
        let base = self.b.len();
        for &(r, v, a) in entries {
            self.check_var(v)?;
            if r >= rows {
                return Err(LtiError::invalid("conic block row", r, format!("< {rows}")));
            }
            if !a.is_finite() {
                return Err(LtiError::invalid("conic block coefficient", a, "finite values"));
            }
            if a != 0.0 {
                self.cols[v].push((base + r, a));
            }
        }
        self.b.extend_from_slice(rhs);
        self.cones.push(cone);
        Ok(())
    }

    /// Solves with clarabel; `what` names the program in errors.
    pub fn solve(&self, what: &str, settings: &ConicSettings) -> Result<ConicOutcome> {
        if let Some(c) = self.objective.iter().find(|c| !c.is_finite()) {
            return Err(LtiError::invalid(format!("{what} objective"), c, "finite values"));
        }
        let (n, m) = (self.nvars(), self.b.len());
        let (mut colptr, mut rowval, mut nzval) = (Vec::with_capacity(n + 1), Vec::new(), Vec::new());
        colptr.push(0);
        for col in &self.cols {
            let mut col = col.clone();
            col.sort_by_key(|e| e.0);
            let mut last = None;
            for (r, v) in col {
                match (last, nzval.last_mut()) {
                    (Some(l), Some(z)) if l == r => *z += v,
                    _ => {
                        rowval.push(r);
                        nzval.push(v);
                        last = Some(r);
                    }
                }
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, n, colptr, rowval, nzval);
        let p = CscMatrix::<f64>::zeros((n, n));
        let cones: Vec<SupportedConeT<f64>> = self
            .cones
            .iter()
            .map(|c| match *c {
                Cone::Zero(k) => ZeroConeT(k),
                Cone::Nonnegative(k) => NonnegativeConeT(k),
                Cone::PsdTriangle(k) => PSDTriangleConeT(k),
            })
            .collect();
        let solver_error = |stage: &str, e: String| LtiError::Solver {
            what: what.to_string(),
            status: format!("{stage}: {e}"),
        };
        let s = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(settings.max_iter)
            .tol_gap_abs(settings.tol_gap)
            .tol_gap_rel(settings.tol_gap)
            .tol_feas(settings.tol_feas)
            .equilibrate_enable(settings.equilibrate)
            .static_regularization_constant(settings.static_regularization)
            .build()
            .map_err(|e| solver_error("settings", format!("{e:?}")))?;
        let mut solver = DefaultSolver::new(&p, &self.objective, &a, &self.b, &cones, s)
            .map_err(|e| solver_error("set-up", format!("{e:?}")))?;
        let t0 = std::time::Instant::now();
        solver.solve();
        // Diagnostics for measuring the LMI syntheses (issue 17, item 5): with
        // AMB_CONIC_TRACE set, one line per solve on stderr (status, iterations, variables,
        // constraint rows, wall time). Off by default; never part of a result.
        if std::env::var_os(TRACE_VAR).is_some() {
            eprintln!(
                "conic trace, {what}: {:?}, {} iterations, {n} variables, {m} rows, {:?}",
                solver.solution.status,
                solver.solution.iterations,
                t0.elapsed()
            );
        }
        let sol = &solver.solution;
        let solution = || ConicSolution {
            x: sol.x.clone(),
            primal_objective: sol.obj_val,
            dual_objective: sol.obj_val_dual,
            primal_residual: sol.r_prim,
            dual_residual: sol.r_dual,
            iterations: sol.iterations,
        };
        let inexact = |reason| ConicOutcome::Inexact {
            solution: solution(),
            reason,
        };
        Ok(match sol.status {
            SolverStatus::Solved => ConicOutcome::Solved(solution()),
            SolverStatus::AlmostSolved => inexact(Inexact::ReducedAccuracy),
            SolverStatus::MaxIterations => inexact(Inexact::MaxIterations),
            SolverStatus::MaxTime => inexact(Inexact::MaxTime),
            SolverStatus::PrimalInfeasible => ConicOutcome::Infeasible {
                kind: Infeasibility::Primal,
                almost: false,
            },
            SolverStatus::DualInfeasible => ConicOutcome::Infeasible {
                kind: Infeasibility::Dual,
                almost: false,
            },
            SolverStatus::AlmostPrimalInfeasible => ConicOutcome::Infeasible {
                kind: Infeasibility::Primal,
                almost: true,
            },
            SolverStatus::AlmostDualInfeasible => ConicOutcome::Infeasible {
                kind: Infeasibility::Dual,
                almost: true,
            },
            SolverStatus::NumericalError
            | SolverStatus::InsufficientProgress
            | SolverStatus::CallbackTerminated
            | SolverStatus::Unsolved => inexact(Inexact::Numerical),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_lp_is_solved_and_infeasible_lp_is_typed() {
        // min -x0 - x1 s.t. x0 + 2 x1 <= 4, 3 x0 + x1 <= 6, x >= 0: optimum (1.6, 1.2), -2.8.
        let mut p = ConicProgram::new(2);
        p.set_objective(0, -1.0).unwrap();
        p.set_objective(1, -1.0).unwrap();
        let rows = [
            (0, 0, 1.0),
            (0, 1, 2.0),
            (1, 0, 3.0),
            (1, 1, 1.0),
            (2, 0, -1.0),
            (3, 1, -1.0),
        ];
        p.add_block(Cone::Nonnegative(4), &rows, &[4.0, 6.0, 0.0, 0.0]).unwrap();
        let s = p
            .solve("test LP", &ConicSettings::default())
            .unwrap()
            .solved("test LP")
            .unwrap();
        assert!((s.x[0] - 1.6).abs() < 1e-6 && (s.x[1] - 1.2).abs() < 1e-6, "{:?}", s.x);
        assert!((s.primal_objective + 2.8).abs() < 1e-6);
        // x0 >= 1 and x0 <= 0: primal infeasible, and `solved` refuses it.
        let mut q = ConicProgram::new(1);
        q.add_block(Cone::Nonnegative(2), &[(0, 0, -1.0), (1, 0, 1.0)], &[-1.0, 0.0])
            .unwrap();
        let out = q.solve("infeasible LP", &ConicSettings::default()).unwrap();
        assert!(
            matches!(
                out,
                ConicOutcome::Infeasible {
                    kind: Infeasibility::Primal,
                    ..
                }
            ),
            "{out:?}"
        );
        let err = out.solved("infeasible LP").unwrap_err().to_string();
        assert!(
            err.contains("infeasible LP") && err.contains("Primal infeasible"),
            "{err}"
        );
    }

    #[test]
    fn iteration_limit_is_inexact_not_solved() {
        let mut p = ConicProgram::new(2);
        p.set_objective(0, 1.0).unwrap();
        // [[x0, 1], [1, x1]] >= 0 with x1 <= 1: min x0 = 1.
        let r = |i, j| psd_row(i, j);
        p.add_block(
            Cone::PsdTriangle(2),
            &[(r(0, 0), 0, -1.0), (r(1, 1), 1, -1.0)],
            &[0.0, PSD_OFF_DIAGONAL_SCALE, 0.0],
        )
        .unwrap();
        p.add_block(Cone::Nonnegative(1), &[(0, 1, 1.0)], &[1.0]).unwrap();
        let full = p
            .solve("psd", &ConicSettings::default())
            .unwrap()
            .solved("psd")
            .unwrap();
        assert!((full.x[0] - 1.0).abs() < 1e-6, "{:?}", full.x);
        let short = p
            .solve(
                "psd",
                &ConicSettings {
                    max_iter: 1,
                    ..Default::default()
                },
            )
            .unwrap();
        assert!(
            matches!(
                short,
                ConicOutcome::Inexact {
                    reason: Inexact::MaxIterations,
                    ..
                }
            ),
            "{short:?}"
        );
        assert!(short.solved("psd").is_err());
    }

    #[test]
    fn bad_blocks_are_refused() {
        let mut p = ConicProgram::new(1);
        assert!(p.add_block(Cone::Zero(1), &[(0, 1, 1.0)], &[0.0]).is_err());
        assert!(p.add_block(Cone::Zero(1), &[(1, 0, 1.0)], &[0.0]).is_err());
        assert!(p.add_block(Cone::Zero(1), &[(0, 0, f64::NAN)], &[0.0]).is_err());
        assert!(p.add_block(Cone::Zero(2), &[], &[0.0]).is_err());
    }
}
