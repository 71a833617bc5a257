//! Real solves, least squares, inverses, singular values and ranks, and the symmetric
//! generalized eigenproblem of structural dynamics.

use super::{check_finite, check_shape, check_square, eye, norm_max, symmetrize};
use crate::error::{LtiError, Result};
use faer::{Mat, MatRef};

/// The pivot ratio `min |U_ii| / max |U_ii|` of an LU factorisation, a cheap lower-bound
/// indicator of 1/cond that never lets a NaN through; an error when it is below `n eps`.
pub(super) fn pivot_ratio(what: &str, pivots: impl ExactSizeIterator<Item = f64>) -> Result<f64> {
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
