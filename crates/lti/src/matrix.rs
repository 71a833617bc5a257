//! Dense matrix helpers: the one home of small matrix utilities used across the workspace
//! (construction from rows, block assembly, norms, checks, conversions to LAPACK buffers).
//!
//! Matrices are `faer::Mat<f64>` throughout; LAPACK calls go through column-major copies
//! with leading dimension equal to the row count ([`to_col_major`] / [`from_col_major`]).

use crate::error::{LtiError, Result};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Builds a matrix from row-major nested rows; every row must have the same length.
pub fn from_rows(what: &str, rows: &[Vec<f64>]) -> Result<Mat<f64>> {
    let r = rows.len();
    let c = rows.first().map_or(0, |x| x.len());
    for (i, row) in rows.iter().enumerate() {
        if row.len() != c {
            return Err(LtiError::dims(
                format!("{what} row {i}"),
                format!("{c} columns"),
                format!("{} columns", row.len()),
            ));
        }
    }
    Ok(Mat::from_fn(r, c, |i, j| rows[i][j]))
}

/// Converts a matrix to row-major nested rows (the JSON layout of this project).
pub fn to_rows(m: MatRef<'_, f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// Column-major copy with leading dimension `nrows` (for LAPACK).
pub fn to_col_major(m: MatRef<'_, f64>) -> Vec<f64> {
    let (r, c) = (m.nrows(), m.ncols());
    let mut v = Vec::with_capacity(r * c);
    for j in 0..c {
        for i in 0..r {
            v.push(m[(i, j)]);
        }
    }
    v
}

/// Row-major copy (for allocation-free stepping kernels).
pub fn to_row_major(m: MatRef<'_, f64>) -> Vec<f64> {
    let (r, c) = (m.nrows(), m.ncols());
    let mut v = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            v.push(m[(i, j)]);
        }
    }
    v
}

/// Matrix from a column-major buffer with leading dimension `ld >= rows`.
pub fn from_col_major(rows: usize, cols: usize, ld: usize, data: &[f64]) -> Mat<f64> {
    Mat::from_fn(rows, cols, |i, j| data[i + j * ld])
}

/// Scalar factor for `matrix * scale(k)` (re-export of faer's `Scale`).
pub type ScaleFactor = faer::Scale<f64>;

/// `Scale(k)`, so callers need not depend on faer for scalar products.
pub fn scale(k: f64) -> ScaleFactor {
    faer::Scale(k)
}

/// Identity of order `n`.
pub fn eye(n: usize) -> Mat<f64> {
    Mat::identity(n, n)
}

/// Zero matrix.
pub fn zeros(r: usize, c: usize) -> Mat<f64> {
    Mat::zeros(r, c)
}

/// Diagonal matrix from entries.
pub fn diag(d: &[f64]) -> Mat<f64> {
    Mat::from_fn(d.len(), d.len(), |i, j| if i == j { d[i] } else { 0.0 })
}

/// Assembles a block matrix from a grid of blocks. `None` is a zero block whose size is
/// taken from the other blocks of its row and column. Sizes are checked.
pub fn block(grid: &[Vec<Option<MatRef<'_, f64>>>]) -> Result<Mat<f64>> {
    let nr = grid.len();
    let nc = grid.first().map_or(0, |r| r.len());
    let mut heights = vec![None::<usize>; nr];
    let mut widths = vec![None::<usize>; nc];
    for (i, row) in grid.iter().enumerate() {
        if row.len() != nc {
            return Err(LtiError::dims(
                format!("block row {i}"),
                format!("{nc} blocks"),
                format!("{} blocks", row.len()),
            ));
        }
        for (j, b) in row.iter().enumerate() {
            if let Some(b) = b {
                for (slot, val, name) in [
                    (&mut heights[i], b.nrows(), "rows"),
                    (&mut widths[j], b.ncols(), "cols"),
                ] {
                    match slot {
                        None => *slot = Some(val),
                        Some(v) if *v != val => {
                            return Err(LtiError::dims(format!("block ({i},{j}) {name}"), *v, val));
                        }
                        _ => {}
                    }
                }
            }
        }
    }
    let h: Vec<usize> = heights.iter().map(|x| x.unwrap_or(0)).collect();
    let w: Vec<usize> = widths.iter().map(|x| x.unwrap_or(0)).collect();
    let mut out = Mat::zeros(h.iter().sum(), w.iter().sum());
    let mut r0 = 0;
    for (i, row) in grid.iter().enumerate() {
        let mut c0 = 0;
        for (j, b) in row.iter().enumerate() {
            if let Some(b) = b {
                out.as_mut().submatrix_mut(r0, c0, h[i], w[j]).copy_from(b);
            }
            c0 += w[j];
        }
        r0 += h[i];
    }
    Ok(out)
}

/// Block-diagonal matrix.
pub fn block_diag(blocks: &[MatRef<'_, f64>]) -> Mat<f64> {
    let r: usize = blocks.iter().map(|b| b.nrows()).sum();
    let c: usize = blocks.iter().map(|b| b.ncols()).sum();
    let mut out = Mat::zeros(r, c);
    let (mut r0, mut c0) = (0, 0);
    for b in blocks {
        out.as_mut().submatrix_mut(r0, c0, b.nrows(), b.ncols()).copy_from(b);
        r0 += b.nrows();
        c0 += b.ncols();
    }
    out
}

/// `[X; Y]` (the wider operand sets the column count; the other is zero-padded, which
/// only matters for zero-width blocks of empty systems).
pub fn stack_rows(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> Mat<f64> {
    let c = x.ncols().max(y.ncols());
    let mut out = Mat::zeros(x.nrows() + y.nrows(), c);
    out.as_mut().submatrix_mut(0, 0, x.nrows(), x.ncols()).copy_from(x);
    out.as_mut()
        .submatrix_mut(x.nrows(), 0, y.nrows(), y.ncols())
        .copy_from(y);
    out
}

/// `[X, Y]` (the taller operand sets the row count, as in [`stack_rows`]).
pub fn stack_cols(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> Mat<f64> {
    let r = x.nrows().max(y.nrows());
    let mut out = Mat::zeros(r, x.ncols() + y.ncols());
    out.as_mut().submatrix_mut(0, 0, x.nrows(), x.ncols()).copy_from(x);
    out.as_mut()
        .submatrix_mut(0, x.ncols(), y.nrows(), y.ncols())
        .copy_from(y);
    out
}

/// `M[r.., c..] += X` (the block must fit).
pub fn add_block(m: &mut Mat<f64>, r: usize, c: usize, x: MatRef<'_, f64>) {
    let mut s = m.as_mut().submatrix_mut(r, c, x.nrows(), x.ncols());
    s += x;
}

/// Frobenius norm.
pub fn norm_fro(m: MatRef<'_, f64>) -> f64 {
    m.norm_l2()
}

/// Induced 1-norm (max column sum).
pub fn norm_1(m: MatRef<'_, f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Largest absolute entry.
pub fn norm_max(m: MatRef<'_, f64>) -> f64 {
    m.norm_max()
}

/// `(M + M^T)/2`.
pub fn symmetrize(m: MatRef<'_, f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| 0.5 * (m[(i, j)] + m[(j, i)]))
}

/// Checks that every entry is finite.
pub fn check_finite(what: &str, m: MatRef<'_, f64>) -> Result<()> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(LtiError::NonFinite {
                    what: what.to_string(),
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

/// Checks that a matrix is square.
pub fn check_square(what: &str, m: MatRef<'_, f64>) -> Result<()> {
    if m.nrows() != m.ncols() {
        return Err(LtiError::NotSquare {
            what: what.to_string(),
            rows: m.nrows(),
            cols: m.ncols(),
        });
    }
    Ok(())
}

/// Checks a matrix has the given shape.
pub fn check_shape(what: &str, m: MatRef<'_, f64>, rows: usize, cols: usize) -> Result<()> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(LtiError::dims(
            what,
            format!("{rows}x{cols}"),
            format!("{}x{}", m.nrows(), m.ncols()),
        ));
    }
    Ok(())
}

/// The pivot ratio `min |U_ii| / max |U_ii|` of an LU factorisation, a cheap lower-bound
/// indicator of 1/cond that never lets a NaN through; an error when it is below `n eps`.
fn pivot_ratio(what: &str, pivots: impl ExactSizeIterator<Item = f64>) -> Result<f64> {
    let n = pivots.len();
    let (umin, umax) = pivots.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let rcond = if umax > 0.0 { umin / umax } else { 0.0 };
    if !(rcond > n as f64 * f64::EPSILON) {
        return Err(LtiError::Singular {
            what: what.to_string(),
            rcond,
        });
    }
    Ok(rcond)
}

/// Solves `A X = B` by LU with partial pivoting; errors when `A` is numerically singular
/// (pivot ratio min|U_ii| / max|U_ii| below `n * eps`, a cheap lower-bound indicator of
/// 1/cond that never lets a NaN through).
pub fn solve(what: &str, a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Result<Mat<f64>> {
    use faer::linalg::solvers::Solve;
    check_square(what, a)?;
    if a.nrows() != b.nrows() {
        return Err(LtiError::dims(
            format!("{what} right-hand side rows"),
            a.nrows(),
            b.nrows(),
        ));
    }
    let n = a.nrows();
    if n == 0 {
        return Ok(Mat::zeros(0, b.ncols()));
    }
    let lu = a.partial_piv_lu();
    let rcond = pivot_ratio(what, (0..n).map(|i| lu.U()[(i, i)].abs()))?;
    let x = lu.solve(b);
    if !x.norm_max().is_finite() {
        return Err(LtiError::Singular {
            what: what.to_string(),
            rcond,
        });
    }
    Ok(x)
}

/// Least-squares solution of `A X ~ B` (`A` tall, full column rank) by Householder QR
/// (Golub & Van Loan, 4th ed., Sec. 5.3.3; never the normal equations). Errors when
/// `min |R_ii| / max |R_ii|` is below `1e-12`, a cheap indicator of rank deficiency.
pub fn least_squares(what: &str, a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Result<Mat<f64>> {
    use faer::linalg::solvers::SolveLstsq;
    if a.nrows() != b.nrows() {
        return Err(LtiError::dims(
            format!("{what} right-hand side rows"),
            a.nrows(),
            b.nrows(),
        ));
    }
    if a.nrows() < a.ncols() {
        return Err(LtiError::invalid(
            what,
            format!("{} x {}", a.nrows(), a.ncols()),
            "at least as many rows as columns",
        ));
    }
    check_finite(what, a)?;
    check_finite(what, b)?;
    let qr = a.qr();
    let r = qr.R();
    let n = a.ncols();
    let (mut rmin, mut rmax) = (f64::INFINITY, 0.0f64);
    for i in 0..n {
        let v = r[(i, i)].abs();
        rmin = rmin.min(v);
        rmax = rmax.max(v);
    }
    let rcond = if rmax > 0.0 { rmin / rmax } else { 0.0 };
    if !(rcond > 1e-12) {
        return Err(LtiError::Singular {
            what: what.to_string(),
            rcond,
        });
    }
    Ok(qr.solve_lstsq(b))
}

/// Inverse of a square matrix (errors when singular).
pub fn inverse(what: &str, a: MatRef<'_, f64>) -> Result<Mat<f64>> {
    solve(what, a, eye(a.nrows()).as_ref())
}

/// Singular values, non-increasing.
pub fn singular_values(m: MatRef<'_, f64>) -> Result<Vec<f64>> {
    if m.nrows() == 0 || m.ncols() == 0 {
        return Ok(vec![]);
    }
    m.singular_values()
        .map_err(|_| LtiError::Decomposition { what: "SVD".into() })
}

/// Numerical rank by SVD with relative tolerance `tol` (of the largest singular value).
pub fn rank(m: MatRef<'_, f64>, tol: f64) -> Result<usize> {
    let s = singular_values(m)?;
    let smax = s.first().copied().unwrap_or(0.0);
    Ok(s.iter().filter(|&&x| x > tol * smax.max(f64::MIN_POSITIVE)).count())
}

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
/// numerically singular (pivot ratio below `n * eps`, as [`solve`]).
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

/// Symmetric generalized eigenproblem `K v = lambda M v` (`M` symmetric positive definite,
/// `K` symmetric, possibly indefinite): eigenvalues ascending and `M`-orthonormal eigenvectors
/// (`V^T M V = I`, `V^T K V = diag(lambda)`).
///
/// Structural problems have spectra spanning many decades, and the plain Cholesky reduction
/// `L^-1 K L^-T` resolves the low end only to `eps * lambda_max`. This routine uses the
/// shift-invert reduction instead: with `K + sigma M = R R^T` positive definite, the
/// eigenvalues `mu` of `R^-1 M R^-T` give `lambda = 1/mu - sigma`, so the low modes (the ones
/// structural dynamics needs) are resolved to `eps * (lambda + sigma)` and the highest ones
/// lose accuracy instead (Ericsson & Ruhe, Math. Comp. 35, 1980; Golub & Van Loan, 4th ed.,
/// Sec. 8.7.2). `sigma` starts at `1e-4 ||K|| / ||M||` and grows until `K + sigma M` factors.
pub fn symmetric_generalized_eigen(k: MatRef<'_, f64>, m: MatRef<'_, f64>) -> Result<(Vec<f64>, Mat<f64>)> {
    use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
    check_square("K", k)?;
    check_shape("M", m, k.nrows(), k.nrows())?;
    check_finite("K", k)?;
    check_finite("M", m)?;
    let n = k.nrows();
    if n == 0 {
        return Ok((vec![], Mat::zeros(0, 0)));
    }
    m.llt(faer::Side::Lower).map_err(|_| {
        LtiError::invalid(
            "mass matrix M",
            "not positive definite",
            "a symmetric positive definite matrix",
        )
    })?;
    let mut sigma = 1e-4 * norm_max(k) / norm_max(m);
    let mut factor = None;
    for _ in 0..60 {
        let shifted = symmetrize((k + m * faer::Scale(sigma)).as_ref());
        if let Ok(llt) = shifted.as_ref().llt(faer::Side::Lower) {
            factor = Some(llt.L().to_owned());
            break;
        }
        sigma *= 4.0;
    }
    let r = factor.ok_or_else(|| {
        LtiError::invalid(
            "K + sigma M",
            "never positive definite",
            "a shift making K + sigma M definite",
        )
    })?;
    // S = R^-1 M R^-T
    let mut y = m.to_owned();
    solve_lower_triangular_in_place(r.as_ref(), y.as_mut(), faer::Par::Seq);
    let mut s = y.transpose().to_owned();
    solve_lower_triangular_in_place(r.as_ref(), s.as_mut(), faer::Par::Seq);
    let s = symmetrize(s.as_ref());
    let e = s
        .as_ref()
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|_| LtiError::Decomposition {
            what: "symmetric eigendecomposition".into(),
        })?;
    // mu ascending -> lambda descending: reverse.
    let mu: Vec<f64> = (0..n).rev().map(|i| e.S().column_vector()[i]).collect();
    let mut w = Mat::from_fn(n, n, |i, j| e.U()[(i, n - 1 - j)]);
    // V = R^-T W, then M-normalise (v^T M v = mu before scaling).
    solve_upper_triangular_in_place(r.transpose(), w.as_mut(), faer::Par::Seq);
    let mut lam = Vec::with_capacity(n);
    for j in 0..n {
        let mj = mu[j].max(f64::MIN_POSITIVE);
        lam.push(1.0 / mj - sigma);
        let sc = 1.0 / mj.sqrt();
        for i in 0..n {
            w[(i, j)] *= sc;
        }
    }
    Ok((lam, w))
}
