//! Complex matrices: the workspace's complex type and its singular values and solves.

use super::solve::pivot_ratio;
use crate::error::{LtiError, Result};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// The one complex-matrix type of the workspace (frequency responses, FRF estimates):
/// faer's dense matrix of `Complex64` (`faer::c64` is `num_complex::Complex<f64>`).
pub type CMat = Mat<Complex64>;

/// Singular values of a complex matrix, non-increasing.
pub fn complex_singular_values(m: MatRef<'_, Complex64>) -> Result<Vec<f64>> {
    if m.nrows() == 0 || m.ncols() == 0 {
        return Ok(vec![]);
    }
    m.singular_values().map_err(|_| LtiError::Decomposition {
        what: "complex SVD".into(),
    })
}

/// Largest singular value of a complex matrix (0 for an empty one): by the Gram matrix and
/// Jacobi when its shorter side is at most [`crate::hermitian::MAX_GRAM`], else by the SVD.
pub fn complex_sigma_max(m: MatRef<'_, Complex64>) -> Result<f64> {
    if let Some(s) = crate::hermitian::sigma_max_small(m) {
        return Ok(s);
    }
    Ok(complex_singular_values(m)?.first().copied().unwrap_or(0.0))
}

/// Solves `A X = B` for complex matrices by LU with partial pivoting; errors when `A` is
/// numerically singular (pivot ratio below `n * eps`, as [`crate::matrix::solve()`]).
pub fn complex_solve(what: &str, a: MatRef<'_, Complex64>, b: MatRef<'_, Complex64>) -> Result<CMat> {
    use faer::linalg::solvers::Solve;
    if a.nrows() != a.ncols() {
        return Err(LtiError::NotSquare {
            what: what.to_string(),
            rows: a.nrows(),
            cols: a.ncols(),
        });
    }
    if a.nrows() != b.nrows() {
        return Err(LtiError::dims(
            format!("{what} right-hand side rows"),
            a.nrows(),
            b.nrows(),
        ));
    }
    let n = a.nrows();
    for j in 0..n {
        for i in 0..n {
            let z = a[(i, j)];
            if !(z.re.is_finite() && z.im.is_finite()) {
                return Err(LtiError::NonFinite {
                    what: what.to_string(),
                    row: i,
                    col: j,
                });
            }
        }
    }
    if n == 0 {
        return Ok(Mat::zeros(0, b.ncols()));
    }
    let lu = a.partial_piv_lu();
    pivot_ratio(what, (0..n).map(|i| lu.U()[(i, i)].norm()))?;
    Ok(lu.solve(b))
}

/// `X = A B^-1` for complex `A` (p x n) and square `B` (n x n): `B^T X^T = A^T`.
pub fn complex_right_divide(what: &str, a: MatRef<'_, Complex64>, b: MatRef<'_, Complex64>) -> Result<CMat> {
    Ok(complex_solve(what, b.transpose(), a.transpose())?
        .transpose()
        .to_owned())
}
