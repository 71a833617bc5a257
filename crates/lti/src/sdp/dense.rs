//! Dense helpers of the interior-point iteration: inner products, symmetric parts, Cholesky
//! inverses, steps to the cone boundary, and the factorisation of the Schur complement.

use super::ops::mul3;
use crate::lapack::Cholesky;
use crate::matrix::symmetrize;
use crate::Mat;
use faer::linalg::solvers::Solve;
use faer::{Par, Side};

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
    let w = symmetrize(mul3(linv.as_ref(), d.as_ref(), linv.transpose()).as_ref());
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

/// The factorisation of the Schur complement, kept across iterations so that its buffer
/// is reused.
pub(super) struct SchurFactor {
    cholesky: Cholesky,
    /// Bunch-Kaufman `L B L^T`, used when rounding has made the (positive semidefinite in
    /// exact arithmetic, ill-conditioned near the optimum) matrix numerically indefinite
    /// even with the shift, as SDPT3 falls back from Cholesky.
    symmetric: Option<faer::linalg::solvers::Lblt<f64>>,
    /// Whether a Schur complement has needed the diagonal shift: the later (worse
    /// conditioned) ones are shifted from the start, which saves a failing factorisation per
    /// iteration.
    shifted: bool,
}

impl SchurFactor {
    /// No factorisation yet.
    pub(super) fn new() -> Self {
        SchurFactor {
            cholesky: Cholesky::empty(),
            symmetric: None,
            shifted: false,
        }
    }

    /// Factors `schur`: Cholesky (LAPACK's, blocked); when it fails, Cholesky of the
    /// complement shifted by [`SHIFT`] times its largest diagonal entry; then Bunch-Kaufman.
    pub(super) fn factor(&mut self, schur: &Mat<f64>) {
        self.symmetric = None;
        if !self.shifted {
            if self.cholesky.refactor(schur.as_ref(), 0.0) {
                return;
            }
            self.shifted = true;
        }
        let dmax = (0..schur.nrows()).map(|i| schur[(i, i)].abs()).fold(0.0, f64::max);
        if !self.cholesky.refactor(schur.as_ref(), SHIFT * dmax) {
            self.symmetric = Some(schur.lblt(Side::Lower));
        }
    }

    /// Solves with the last factorisation, in place.
    pub(super) fn solve_in_place(&self, b: &mut [f64]) {
        match &self.symmetric {
            None => self.cholesky.solve_in_place(b),
            Some(l) => {
                // The rare fallback allocates: Bunch-Kaufman's own factorisation does anyway.
                let x = l.solve(Mat::from_fn(b.len(), 1, |i, _| b[i]));
                b.iter_mut().enumerate().for_each(|(i, v)| *v = x[(i, 0)]);
            }
        }
    }
}
