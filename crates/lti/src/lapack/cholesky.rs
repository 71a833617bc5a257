//! The Cholesky factorisation with solves (`dpotrf` + `dpotrs`) of the interior-point
//! method's Schur complements.

use super::n_i32;
use faer::MatRef;

/// A Cholesky factor `A = L L^T` (`dpotrf`, lower, column-major) for repeated solves; its
/// buffer is reused by [`Cholesky::refactor`], so an iteration that factors a matrix of the
/// same size every step allocates once.
pub(crate) struct Cholesky {
    n: i32,
    factor: Vec<f64>,
}

impl Cholesky {
    /// An empty factor (of the 0 x 0 matrix), to be filled by [`Cholesky::refactor`].
    pub(crate) fn empty() -> Self {
        Cholesky {
            n: 0,
            factor: Vec::new(),
        }
    }

    /// Factors `a + shift I` (the lower triangle of a symmetric `a` is read) into this
    /// factor's buffer; `false` when it is not numerically positive definite, and the factor
    /// must not be used until a later call succeeds.
    pub(crate) fn refactor(&mut self, a: MatRef<'_, f64>, shift: f64) -> bool {
        let n = a.nrows();
        self.factor.clear();
        self.factor.resize(n * n, 0.0);
        for j in 0..n {
            let col = &mut self.factor[j * n..(j + 1) * n];
            for i in j..n {
                col[i] = a[(i, j)];
            }
            col[j] += shift;
        }
        self.n = n_i32(n);
        let mut info = 0;
        // SAFETY: dpotrf: factor holds the n x n matrix column-major with leading dimension n;
        // LAPACK writes only inside it, keeps no pointer, and info is checked below.
        unsafe { lapack::dpotrf(b'L', self.n, &mut self.factor, self.n.max(1), &mut info) };
        info == 0
    }

    /// Solves `A x = b` in place (`dpotrs`, one right-hand side of length `n`).
    pub(crate) fn solve_in_place(&self, b: &mut [f64]) {
        assert_eq!(b.len(), self.n as usize, "Cholesky solve: right-hand side length");
        let mut info = 0;
        // SAFETY: dpotrs: the factor from dpotrf (n x n, leading dimension n) and b of n
        // entries (one column, leading dimension n); info is 0 for valid arguments.
        unsafe {
            lapack::dpotrs(
                b'L',
                self.n,
                1,
                &self.factor,
                self.n.max(1),
                b,
                self.n.max(1),
                &mut info,
            )
        };
        debug_assert_eq!(info, 0);
    }
}
