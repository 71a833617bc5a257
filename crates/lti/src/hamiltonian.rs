//! Eigenvalues of a real Hamiltonian matrix `H = [[A, G], [Q, -A^T]]` (`G`, `Q` symmetric)
//! by Van Loan's square-reduced method.
//!
//! Van Loan, "A symplectic method for approximating all the eigenvalues of a Hamiltonian
//! matrix", Linear Algebra Appl. 61 (1984) 233-251: `W = H^2` is skew-Hamiltonian; a
//! symplectic orthogonal similarity (Householder reflectors `diag(P, P)` and symplectic
//! Givens rotations in the planes `(k, n + k)`, Paige & Van Loan 1981) brings it to
//! `[[M, N], [0, M^T]]` with `M` upper Hessenberg, and the eigenvalues of `H` are
//! `+-sqrt(mu)` for the `n` eigenvalues `mu` of `M`. One Hessenberg QR of order `n` replaces
//! the general one of order `2n`: about 40 n^3 flops against about 100 n^3.
//!
//! What the structure buys and costs:
//! - `M` is real, so a simple negative real `mu` stays real under rounding: an eigenvalue of
//!   `H` on the imaginary axis is computed on it exactly, which a general eigensolver does
//!   not guarantee (`-omega^2` comes out of `M` real, `+-j omega` of `H` exactly imaginary).
//! - `mu` carries an absolute error of order `eps ||H||^2`, so `lambda` carries
//!   `eps ||H||^2 / |lambda|` (Van Loan 1984, section 4): eigenvalues much smaller than
//!   `||H||` lose up to half their digits. Callers balance `A` first and treat a `mu` that
//!   is negative or nearly so, and nearly real, as a candidate on the axis.

use crate::error::{LtiError, Result};
use crate::lapack::hessenberg_eigenvalues;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use num_complex::Complex64;

/// Workspace of the square-reduced method for Hamiltonians of one order `2n`; reused across
/// calls, so a repeated eigenvalue problem (the H-infinity norm's gamma iteration) allocates
/// only the returned eigenvalues.
#[derive(Debug, Clone)]
pub struct SquareReduced {
    n: usize,
    w: Vec<f64>,  // W = H^2, column-major 2n x 2n
    v: Vec<f64>,  // Householder vector
    y: Vec<f64>,  // W v for the right-hand application
    ag: Vec<f64>, // A G, then Q A (n x n)
}

impl SquareReduced {
    /// Workspace for Hamiltonians of order `2n`.
    pub fn new(n: usize) -> Self {
        SquareReduced {
            n,
            w: vec![0.0; 4 * n * n],
            v: vec![0.0; n],
            y: vec![0.0; 2 * n],
            ag: vec![0.0; n * n],
        }
    }

    /// The `n` eigenvalues `mu` of `H^2` restricted to one copy (`M`): each is `lambda^2` for a
    /// pair `+-lambda` of eigenvalues of `H = [[a, g], [q, -a^T]]`. `g` and `q` must be
    /// symmetric (only their symmetry is used, not checked beyond the dimensions).
    pub fn squared_eigenvalues(
        &mut self,
        a: MatRef<'_, f64>,
        g: MatRef<'_, f64>,
        q: MatRef<'_, f64>,
    ) -> Result<Vec<Complex64>> {
        let n = self.n;
        for (what, m) in [("Hamiltonian A", a), ("Hamiltonian G", g), ("Hamiltonian Q", q)] {
            if m.nrows() != n || m.ncols() != n {
                return Err(LtiError::dims(what, n, m.nrows().max(m.ncols())));
            }
        }
        if n == 0 {
            return Ok(vec![]);
        }
        self.square(a, g, q);
        crate::matrix::check_finite(
            "Hamiltonian matrix squared",
            MatRef::from_column_major_slice(&self.w, 2 * n, 2 * n),
        )?;
        self.reduce();
        let nn = 2 * n;
        hessenberg_eigenvalues(&mut self.w, n, nn)
    }

    /// `W = H^2 = [[A^2 + G Q, A G - (A G)^T], [Q A - (Q A)^T, (A^2 + G Q)^T]]`.
    fn square(&mut self, a: MatRef<'_, f64>, g: MatRef<'_, f64>, q: MatRef<'_, f64>) {
        let n = self.n;
        let nn = 2 * n;
        let mut w = MatMut::from_column_major_slice_mut(&mut self.w, nn, nn);
        {
            let mut w11 = w.as_mut().submatrix_mut(0, 0, n, n);
            matmul(w11.as_mut(), Accum::Replace, a, a, 1.0, Par::Seq);
            matmul(w11.as_mut(), Accum::Add, g, q, 1.0, Par::Seq);
        }
        for (lhs, rhs, row0, col0) in [(a, g, 0, n), (q, a, n, 0)] {
            let mut t = MatMut::from_column_major_slice_mut(&mut self.ag, n, n);
            matmul(t.as_mut(), Accum::Replace, lhs, rhs, 1.0, Par::Seq);
            for j in 0..n {
                for i in 0..n {
                    w[(row0 + i, col0 + j)] = t[(i, j)] - t[(j, i)];
                }
            }
        }
        for j in 0..n {
            for i in 0..n {
                w[(n + i, n + j)] = w[(j, i)];
            }
        }
    }

    /// Paige-Van Loan reduction of the skew-Hamiltonian `W` in place: for each column `k`, a
    /// reflector on the second block's rows `k+1..n`, a symplectic rotation in the plane
    /// `(k+1, n+k+1)`, a reflector on the first block's rows `k+1..n` (Van Loan 1984, Alg. 3.1).
    /// `W21` becomes zero and `W11` upper Hessenberg. 4-wide where the CPU has AVX2 (the
    /// same operations: no fused multiply-add).
    fn reduce(&mut self) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU reports AVX2, the one requirement of `reduce_avx2`, whose body is
            // the safe generic reduction.
            unsafe { self.reduce_avx2() };
            return;
        }
        self.reduce_generic();
    }

    /// [`Self::reduce_generic`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn reduce_avx2(&mut self) {
        self.reduce_generic();
    }

    /// See [`Self::reduce`].
    #[inline(always)]
    fn reduce_generic(&mut self) {
        let n = self.n;
        for k in 0..n.saturating_sub(1) {
            let o = k + 1;
            self.reflect(k, n + o);
            self.rotate(k);
            self.reflect(k, o);
        }
    }

    /// Reflector that zeroes `W[r0+1 .. r0+L, k]` (`L = n - k - 1`, `r0` in either block),
    /// applied as `diag(P, P)` on both sides.
    #[inline(always)]
    fn reflect(&mut self, k: usize, r0: usize) {
        let n = self.n;
        let nn = 2 * n;
        let (o, len) = (k + 1, n - k - 1);
        let tau = {
            let x = &self.w[r0 + k * nn..r0 + k * nn + len];
            reflector(x, &mut self.v[..len])
        };
        if tau == 0.0 {
            return;
        }
        let v = &self.v[..len];
        // Left: rows o.. of both blocks, columns k.. (first-block columns before k are zero
        // in these rows already).
        for j in k..nn {
            let col = &mut self.w[j * nn..(j + 1) * nn];
            for b in [0, n] {
                let seg = &mut col[b + o..b + o + len];
                let s = tau * crate::matrix::dot_interleaved(seg, v);
                for (x, vi) in seg.iter_mut().zip(v) {
                    *x -= s * vi;
                }
            }
        }
        // Right: columns o.. of both blocks, every row.
        for b in [0, n] {
            self.y.iter_mut().for_each(|y| *y = 0.0);
            for (i, vi) in v.iter().enumerate() {
                let col = &self.w[(b + o + i) * nn..(b + o + i + 1) * nn];
                for (y, x) in self.y.iter_mut().zip(col) {
                    *y += x * vi;
                }
            }
            for (i, vi) in v.iter().enumerate() {
                let col = &mut self.w[(b + o + i) * nn..(b + o + i + 1) * nn];
                let t = tau * vi;
                for (x, y) in col.iter_mut().zip(&self.y) {
                    *x -= t * y;
                }
            }
        }
    }

    /// Symplectic rotation in the plane `(k+1, n+k+1)` that zeroes `W[n+k+1, k]`.
    #[inline(always)]
    fn rotate(&mut self, k: usize) {
        let n = self.n;
        let nn = 2 * n;
        let (p, q) = (k + 1, n + k + 1);
        let (x, y) = (self.w[p + k * nn], self.w[q + k * nn]);
        if y == 0.0 {
            return;
        }
        let r = x.hypot(y);
        let (c, s) = (x / r, y / r);
        for j in k..nn {
            let (a, b) = (self.w[p + j * nn], self.w[q + j * nn]);
            self.w[p + j * nn] = c * a + s * b;
            self.w[q + j * nn] = -s * a + c * b;
        }
        let (cp, cq) = (p * nn, q * nn);
        for r in 0..nn {
            let (a, b) = (self.w[cp + r], self.w[cq + r]);
            self.w[cp + r] = c * a + s * b;
            self.w[cq + r] = -s * a + c * b;
        }
    }
}

/// Householder reflector `P = I - tau v v^T` with `P x = beta e_1` (as LAPACK's `dlarfg`);
/// writes `v` (`v[0] = 1`) and returns `tau` (0 when `x[1..]` is already zero).
fn reflector(x: &[f64], v: &mut [f64]) -> f64 {
    let alpha = x[0];
    let scale = x[1..].iter().fold(0.0f64, |m, z| m.max(z.abs()));
    if scale == 0.0 {
        return 0.0;
    }
    let tail = scale * x[1..].iter().map(|z| (z / scale).powi(2)).sum::<f64>().sqrt();
    let beta = -alpha.hypot(tail).copysign(alpha);
    let inv = 1.0 / (alpha - beta);
    v[0] = 1.0;
    for (vi, xi) in v[1..].iter_mut().zip(&x[1..]) {
        *vi = xi * inv;
    }
    (beta - alpha) / beta
}

#[cfg(test)]
mod tests;
