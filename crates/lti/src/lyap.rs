//! Lyapunov equations by the Bartels-Stewart method.
//!
//! Continuous: `A X + X A^T + Q = 0`; discrete: `A X A^T - X + Q = 0` (MATLAB `lyap`/`dlyap`
//! conventions). `A` is reduced to real Schur form `A = U T U^T`; the continuous case then
//! calls LAPACK `dtrsyl`, the discrete case a block back-substitution over the 1x1/2x2
//! diagonal blocks of `T` (Bartels & Stewart, CACM 15, 1972; Barraud, IEEE TAC 22, 1977),
//! O(n^3) overall.

use crate::error::{LtiError, Result};
use crate::lapack::{ordered_schur, sylvester_quasi_triangular};
use crate::matrix::{check_finite, check_shape, check_square, norm_fro, symmetrize};
use faer::{Mat, MatRef};

/// A Lyapunov solution with its relative residual
/// `||res||_F / (2 ||A||_F ||X||_F + ||Q||_F)`.
#[derive(Debug, Clone)]
pub struct LyapunovSolution {
    /// The solution `X`.
    pub x: Mat<f64>,
    /// Relative residual.
    pub residual: f64,
}

fn check(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<()> {
    check_square("Lyapunov A", a)?;
    check_shape("Lyapunov Q", q, a.nrows(), a.nrows())?;
    check_finite("Lyapunov A", a)?;
    check_finite("Lyapunov Q", q)
}

/// Solves `A X + X A^T + Q = 0`.
pub fn lyap(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<LyapunovSolution> {
    check(a, q)?;
    let sch = ordered_schur(a, |_| true)?;
    for (i, l1) in sch.eigenvalues.iter().enumerate() {
        for l2 in &sch.eigenvalues[i..] {
            if (l1 + l2).norm() <= 1e3 * f64::EPSILON * (1.0 + norm_fro(a)) {
                return Err(LtiError::SingularEquation {
                    equation: "continuous Lyapunov",
                    reason: format!("eigenvalues {l1} and {l2} of A sum to (nearly) zero"),
                });
            }
        }
    }
    let u = &sch.u;
    let qt = u.transpose() * q * u;
    // T Y + Y T^T = -Q~
    let y = sylvester_quasi_triangular(sch.t.as_ref(), false, sch.t.as_ref(), true, 1, (-qt).as_ref())?;
    let x = symmetrize((u * y * u.transpose()).as_ref());
    let res = a * &x + &x * a.transpose() + q;
    let residual =
        norm_fro(res.as_ref()) / (2.0 * norm_fro(a) * norm_fro(x.as_ref()) + norm_fro(q)).max(f64::MIN_POSITIVE);
    Ok(LyapunovSolution { x, residual })
}

/// Solves `A X A^T - X + Q = 0`.
pub fn dlyap(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<LyapunovSolution> {
    check(a, q)?;
    let sch = ordered_schur(a, |_| true)?;
    for (i, l1) in sch.eigenvalues.iter().enumerate() {
        for l2 in &sch.eigenvalues[i..] {
            if (l1 * l2 - 1.0).norm() <= 1e3 * f64::EPSILON * (1.0 + norm_fro(a).powi(2)) {
                return Err(LtiError::SingularEquation {
                    equation: "discrete Lyapunov",
                    reason: format!("eigenvalues {l1} and {l2} of A have product (nearly) one"),
                });
            }
        }
    }
    let (t, u) = (&sch.t, &sch.u);
    let r = -(u.transpose() * q * u);
    let y = stein_quasi_triangular(t, &r)?;
    let x = symmetrize((u * y * u.transpose()).as_ref());
    let res = a * &x * a.transpose() - &x + q;
    let residual = norm_fro(res.as_ref())
        / (norm_fro(a).powi(2) * norm_fro(x.as_ref()) + norm_fro(x.as_ref()) + norm_fro(q)).max(f64::MIN_POSITIVE);
    Ok(LyapunovSolution { x, residual })
}

/// Diagonal block starts and sizes of a quasi-triangular `T`.
fn blocks(t: &Mat<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        let s = if i + 1 < n && t[(i + 1, i)] != 0.0 { 2 } else { 1 };
        out.push((i, s));
        i += s;
    }
    out
}

/// Solves `T Y T^T - Y = R` for quasi-upper-triangular `T`, column block by column block
/// from the right, each block row from the bottom.
fn stein_quasi_triangular(t: &Mat<f64>, r: &Mat<f64>) -> Result<Mat<f64>> {
    let n = t.nrows();
    let bl = blocks(t);
    let mut y = Mat::<f64>::zeros(n, n);
    for jb in (0..bl.len()).rev() {
        let (j0, js) = bl[jb];
        let jn = j0 + js;
        // V = T (sum_{L>J} Y[:, L] T[J, L]^T): contributions of known columns.
        let w = y.as_ref().subcols(jn, n - jn) * t.as_ref().submatrix(j0, jn, js, n - jn).transpose();
        let v = t * &w;
        let tjj = t.as_ref().submatrix(j0, j0, js, js).to_owned();
        for ib in (0..bl.len()).rev() {
            let (i0, is) = bl[ib];
            let inext = i0 + is;
            // S = sum_{K>I} T[I, K] Y[K, J]
            let s = t.as_ref().submatrix(i0, inext, is, n - inext) * y.as_ref().submatrix(inext, j0, n - inext, js);
            let rhs = r.as_ref().submatrix(i0, j0, is, js) - v.as_ref().submatrix(i0, 0, is, js) - &s * tjj.transpose();
            let tii = t.as_ref().submatrix(i0, i0, is, is);
            // (T_JJ kron T_II - I) vec(Y_IJ) = vec(rhs), column-major vec
            let k = is * js;
            let mut kron = Mat::<f64>::zeros(k, k);
            for a in 0..js {
                for b in 0..js {
                    for c in 0..is {
                        for d in 0..is {
                            kron[(a * is + c, b * is + d)] = tjj[(a, b)] * tii[(c, d)];
                        }
                    }
                }
            }
            for d in 0..k {
                kron[(d, d)] -= 1.0;
            }
            let rv = Mat::from_fn(k, 1, |q, _| rhs[(q % is, q / is)]);
            let sol = crate::matrix::solve("discrete Lyapunov block", kron.as_ref(), rv.as_ref())?;
            for q in 0..k {
                y[(i0 + q % is, j0 + q / is)] = sol[(q, 0)];
            }
        }
    }
    Ok(y)
}
