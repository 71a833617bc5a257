//! A primal-dual interior-point method for linear matrix inequalities given in factored form,
//! the structured alternative to clarabel ([`crate::conic`]) for the LMIs of H-infinity and
//! LPV synthesis.
//!
//! The program is `minimise c^T x` subject to block LMIs `S_k(x) = F_k0 + sum_v x_v F_kv >= 0`
//! and scalar inequalities `g_i^T x <= h_i`. Each block is a constant plus
//! [`FactoredTerm`]s `k sum_(a,b,v) x_v (P e_a e_b^T Q^T + Q e_b e_a^T P^T)`: the form in which
//! control LMIs arrive (`L V R + (L V R)^T` for a matrix variable `V`). The Schur complement
//! of the Newton system is assembled from the factors `P, Q` term pair by term pair (products
//! of size `r x n x r`), never from the `n^2`-entry matrices `F_kv`, as in the
//! structure-exploiting LMI solvers of Vandenberghe, Balakrishnan, Wallin, Hansson & Roh
//! ("Interior-point algorithms for semidefinite programming problems derived from the KYP
//! lemma", in *Positive Polynomials in Control*, 2005) and Gahinet & Nemirovski's LMI Lab.
//!
//! The iteration (`ipm`) is the infeasible primal-dual path-following method with the HKM
//! search direction (Helmberg, Rendl, Vanderbei & Wolkowicz, SIAM J. Optim. 6, 1996; Kojima,
//! Shindoh & Hara, SIAM J. Optim. 7, 1997; Monteiro, SIAM J. Optim. 7, 1997) and Mehrotra's
//! predictor-corrector, with the starting point and step rules of SDPT3 (Toh, Todd &
//! Tütüncü, Optim. Methods Softw. 11, 1999). Outcomes are [`ConicOutcome`]s, as clarabel's.

mod dense;
mod ipm;
mod ops;
mod point;
mod schur;

use crate::conic::ConicOutcome;
use crate::error::{LtiError, Result};
use crate::Mat;

/// `k sum_(a,b,v) x_v (P e_a e_b^T Q^T + Q e_b e_a^T P^T)` inside one LMI block: `P`
/// (`n x r1`) and `Q` (`n x r2`) with `n` the block size; `entries` `(a, b, v)` place the
/// scalar variable `x_v` at `(a, b)` of the `r1 x r2` variable matrix (a symmetric matrix
/// variable lists both `(a, b)` and `(b, a)`).
#[derive(Debug, Clone)]
pub struct FactoredTerm {
    /// Left factor, `n x r1`.
    pub p: Mat<f64>,
    /// Right factor, `n x r2`.
    pub q: Mat<f64>,
    /// Coefficient.
    pub k: f64,
    /// `(a, b, v)`: row `a < r1`, column `b < r2`, variable `v`.
    pub entries: Vec<(usize, usize, usize)>,
}

/// One LMI `F0 + sum of terms >= 0` of size `constant.nrows()`.
#[derive(Debug, Clone)]
pub struct LmiBlock {
    /// `F0`, symmetric.
    pub constant: Mat<f64>,
    /// The variable terms.
    pub terms: Vec<FactoredTerm>,
}

/// A scalar inequality `sum g_i x_i <= h`.
#[derive(Debug, Clone)]
pub struct LinearRow {
    /// `(variable, coefficient)`.
    pub g: Vec<(usize, f64)>,
    /// Right-hand side.
    pub h: f64,
}

/// Settings of the interior-point iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IpmSettings {
    /// Iteration limit.
    pub max_iter: u32,
    /// Relative duality-gap tolerance.
    pub tol_gap: f64,
    /// Relative feasibility tolerance (primal and dual).
    pub tol_feas: f64,
}

impl Default for IpmSettings {
    fn default() -> Self {
        IpmSettings {
            max_iter: 100,
            tol_gap: 1e-9,
            tol_feas: 1e-9,
        }
    }
}

/// A factored-LMI program `min c^T x` s.t. the blocks `>= 0` and the linear rows.
#[derive(Debug, Clone, Default)]
pub struct LmiProgram {
    /// Objective `c` (its length is the number of variables).
    pub objective: Vec<f64>,
    /// LMI blocks.
    pub blocks: Vec<LmiBlock>,
    /// Scalar inequalities.
    pub linear: Vec<LinearRow>,
}

impl LmiProgram {
    /// Checks dimensions, indices and finiteness; `what` names the program.
    pub fn validate(&self, what: &str) -> Result<()> {
        let m = self.objective.len();
        let bad = |field: &str, v: String, allowed: String| LtiError::invalid(format!("{what} {field}"), v, allowed);
        if let Some(c) = self.objective.iter().find(|c| !c.is_finite()) {
            return Err(bad("objective", c.to_string(), "finite values".into()));
        }
        for b in &self.blocks {
            let n = b.constant.nrows();
            crate::matrix::check_square(what, b.constant.as_ref())?;
            crate::matrix::check_finite(what, b.constant.as_ref())?;
            for t in &b.terms {
                if t.p.nrows() != n || t.q.nrows() != n {
                    return Err(LtiError::dims(
                        format!("{what} term factor rows"),
                        n,
                        t.p.nrows().max(t.q.nrows()),
                    ));
                }
                crate::matrix::check_finite(what, t.p.as_ref())?;
                crate::matrix::check_finite(what, t.q.as_ref())?;
                if !t.k.is_finite() {
                    return Err(bad("term coefficient", t.k.to_string(), "finite".into()));
                }
                for &(a, b, v) in &t.entries {
                    if a >= t.p.ncols() || b >= t.q.ncols() || v >= m {
                        return Err(bad(
                            "term entry",
                            format!("({a}, {b}, {v})"),
                            format!("< ({}, {}, {m})", t.p.ncols(), t.q.ncols()),
                        ));
                    }
                }
            }
        }
        for r in &self.linear {
            if !r.h.is_finite() || r.g.iter().any(|&(v, g)| v >= m || !g.is_finite()) {
                return Err(bad(
                    "linear row",
                    format!("{:?} <= {}", r.g, r.h),
                    format!("variables < {m}, finite"),
                ));
            }
        }
        Ok(())
    }

    /// `S_k(x)` of every block.
    pub fn lmi_values(&self, x: &[f64]) -> Vec<Mat<f64>> {
        self.blocks.iter().map(|b| ops::block_value(b, x)).collect()
    }

    /// Solves by the structured interior-point method; `what` names the program in errors
    /// and in the `AMB_CONIC_TRACE` line. The program is consumed: the method merges its
    /// terms in place rather than copying them.
    pub fn solve(self, what: &str, settings: &IpmSettings) -> Result<ConicOutcome> {
        self.validate(what)?;
        let t0 = std::time::Instant::now();
        let size = (
            self.objective.len(),
            self.blocks.len(),
            self.blocks.iter().map(|b| b.constant.nrows()).sum::<usize>(),
            self.linear.len(),
        );
        let out = ipm::solve(self, settings);
        if std::env::var_os(crate::conic::TRACE_VAR).is_some() {
            let (status, it) = match &out {
                Ok(ConicOutcome::Solved(s)) => ("Solved".to_string(), s.iterations),
                Ok(ConicOutcome::Inexact { solution, reason }) => (format!("{reason:?}"), solution.iterations),
                Ok(ConicOutcome::Infeasible { kind, .. }) => (format!("{kind:?} infeasible"), 0),
                Err(e) => (e.to_string(), 0),
            };
            let (vars, blocks, rows, linear) = size;
            eprintln!(
                "structured ipm trace, {what}: {status}, {it} iterations, {vars} variables, {blocks} blocks ({rows} rows), {linear} linear, {:?}",
                t0.elapsed()
            );
        }
        out
    }
}
