//! Dense helpers of the interior-point iteration: inner products, symmetric parts, Cholesky
//! inverses, steps to the cone boundary, and the factorisation of the Schur complement.

use super::ops::mul3;
use crate::matrix::eye;
use crate::Mat;
use faer::linalg::solvers::Solve;
use faer::{Par, Side};
use std::cell::Cell;

/// Diagonal shift (relative to the largest diagonal entry) of a Schur complement that
/// Cholesky refuses; iterative refinement against the unshifted matrix follows.
const SHIFT: f64 = 1e-9;

/// `<A, B>` (trace of `A^T B`).
pub(super) fn inner(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let mut t = 0.0;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            t += a[(i, j)] * b[(i, j)];
        }
    }
    t
}

pub(super) fn sym(m: Mat<f64>) -> Mat<f64> {
    let n = m.nrows();
    Mat::from_fn(n, n, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]))
}

/// `L^-1` of the Cholesky factor, or `None` when not positive definite.
pub(super) fn chol_inverse(s: &Mat<f64>) -> Option<Mat<f64>> {
    let llt = s.llt(Side::Lower).ok()?;
    let n = s.nrows();
    let mut inv = Mat::zeros(n, n);
    faer::linalg::triangular_inverse::invert_lower_triangular(inv.as_mut(), llt.L(), Par::Seq);
    Some(inv)
}

/// The largest `alpha` (capped at `1e30`) with `X + alpha D >= 0`, from `L^-1` of `X`.
pub(super) fn max_step(linv: &Mat<f64>, d: &Mat<f64>) -> f64 {
    let w = sym(mul3(linv.as_ref(), d.as_ref(), linv.transpose()));
    match w.self_adjoint_eigenvalues(Side::Lower) {
        Ok(e) => {
            let lo = e.iter().cloned().fold(f64::INFINITY, f64::min);
            if lo < 0.0 {
                (-1.0 / lo).min(1e30)
            } else {
                1e30
            }
        }
        Err(_) => 0.0,
    }
}

pub(super) fn max_step_lp(v: &[f64], d: &[f64]) -> f64 {
    v.iter()
        .zip(d)
        .filter(|(_, &dv)| dv < 0.0)
        .map(|(&x, &dv)| -x / dv)
        .fold(1e30, f64::min)
}

/// A factorisation of the Schur complement.
pub(super) enum Factor {
    /// Cholesky (LAPACK's, blocked), when it succeeds.
    Cholesky(crate::lapack::Cholesky),
    /// Bunch-Kaufman `L B L^T` when rounding has made the (positive semidefinite in exact
    /// arithmetic, ill-conditioned near the optimum) matrix numerically indefinite even with
    /// the shift, as SDPT3 falls back from Cholesky.
    Symmetric(faer::linalg::solvers::Lblt<f64>),
}

impl Factor {
    pub(super) fn solve(&self, b: &Mat<f64>) -> Mat<f64> {
        match self {
            Factor::Cholesky(l) => {
                let mut x: Vec<f64> = (0..b.nrows()).map(|i| b[(i, 0)]).collect();
                l.solve_in_place(&mut x);
                Mat::from_fn(b.nrows(), 1, |i, _| x[i])
            }
            Factor::Symmetric(l) => l.solve(b),
        }
    }
}

/// Cholesky of the Schur complement; when it fails, of the complement shifted by
/// [`SHIFT`] times its largest diagonal entry; then Bunch-Kaufman.
///
/// Once a Schur complement has needed the shift, the later (worse conditioned) ones are
/// shifted from the start (`shifted`), which saves a failing factorisation per iteration.
pub(super) fn factor(schur: &Mat<f64>, shifted: &Cell<bool>) -> Factor {
    if !shifted.get() {
        if let Some(l) = crate::lapack::Cholesky::new(schur.as_ref()) {
            return Factor::Cholesky(l);
        }
        shifted.set(true);
    }
    let dmax = (0..schur.nrows()).map(|i| schur[(i, i)].abs()).fold(0.0, f64::max);
    let shifted = schur + eye(schur.nrows()) * faer::Scale(SHIFT * dmax);
    match crate::lapack::Cholesky::new(shifted.as_ref()) {
        Some(l) => Factor::Cholesky(l),
        None => Factor::Symmetric(schur.lblt(Side::Lower)),
    }
}
