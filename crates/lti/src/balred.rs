//! Balanced truncation of stable systems (square-root method) with Hankel singular values.
//!
//! Gramians `P`, `Q` from the Lyapunov equations; with `P = Lc Lc^T`, `Q = Lo Lo^T` and the SVD
//! `Lo^T Lc = U S V^T`, the balancing projections are `T = Lc V S^-1/2` and
//! `Ti = S^-1/2 U^T Lo^T` (Laub, Heath, Paige & Ward, IEEE TAC 32, 1987; Tombs & Postlethwaite,
//! IJC 46, 1987). The truncation error satisfies `||G - Gr||_inf <= 2 sum_{k>r} sigma_k`
//! (Glover 1984; Enns 1984).

use crate::analysis::require_stable;
use crate::error::{LtiError, Result};
use crate::lyap::{dlyap, lyap};
use crate::ss::{StateSpace, TimeDomain};
use faer::{Mat, Side};

/// A balanced truncation.
#[derive(Debug, Clone)]
pub struct BalancedTruncation {
    /// The reduced system.
    pub reduced: StateSpace,
    /// All Hankel singular values of the original, non-increasing.
    pub hankel_singular_values: Vec<f64>,
    /// The a-priori bound `2 sum_{k > r} sigma_k` on `||G - Gr||_inf`.
    pub error_bound: f64,
}

/// Hankel singular values of a stable system.
pub fn hankel_singular_values(sys: &StateSpace) -> Result<Vec<f64>> {
    Ok(balance(sys)?.1)
}

fn gram_factor(x: &Mat<f64>) -> Result<Mat<f64>> {
    // Symmetric eigen-factorisation; tiny negative eigenvalues from rounding are clipped.
    let n = x.nrows();
    let e = x.as_ref().self_adjoint_eigen(Side::Lower).map_err(|_| LtiError::Decomposition { what: "Gramian eigendecomposition".into() })?;
    let (u, s) = (e.U(), e.S().column_vector());
    Ok(Mat::from_fn(n, n, |i, j| u[(i, j)] * s[j].max(0.0).sqrt()))
}

/// Returns `(T, hsv, Ti)` with `T` and `Ti` restricted to the non-zero Hankel values.
fn balance(sys: &StateSpace) -> Result<(Mat<f64>, Vec<f64>, Mat<f64>)> {
    require_stable(sys, "balanced truncation")?;
    let (a, b, c) = (sys.a(), sys.b(), sys.c());
    let (p, q) = match sys.domain() {
        TimeDomain::Continuous => (lyap(a.as_ref(), (b * b.transpose()).as_ref())?.x, lyap(a.transpose(), (c.transpose() * c).as_ref())?.x),
        TimeDomain::Discrete(_) => (dlyap(a.as_ref(), (b * b.transpose()).as_ref())?.x, dlyap(a.transpose(), (c.transpose() * c).as_ref())?.x),
    };
    let lc = gram_factor(&p)?;
    let lo = gram_factor(&q)?;
    let m = lo.transpose() * &lc;
    let svd = m.as_ref().svd().map_err(|_| LtiError::Decomposition { what: "balancing SVD".into() })?;
    let s: Vec<f64> = (0..sys.order()).map(|i| svd.S().column_vector()[i]).collect();
    Ok((lc * svd.V(), s, svd.U().transpose() * lo.transpose()))
}

/// Balanced truncation to `order` states (`order <= n`; states whose Hankel singular value
/// is zero cannot be kept).
pub fn balanced_truncation(sys: &StateSpace, order: usize) -> Result<BalancedTruncation> {
    let n = sys.order();
    if order > n {
        return Err(LtiError::invalid("reduced order", order, format!("0..={n}")));
    }
    let (t, s, ti) = balance(sys)?;
    let smax = s.first().copied().unwrap_or(0.0);
    if order > 0 && s[order - 1] <= 1e-14 * smax {
        return Err(LtiError::invalid(
            "reduced order",
            order,
            format!("at most the number of nonzero Hankel singular values ({})", s.iter().filter(|&&x| x > 1e-14 * smax).count()),
        ));
    }
    let scale: Vec<f64> = s[..order].iter().map(|x| 1.0 / x.sqrt()).collect();
    let tr = Mat::from_fn(n, order, |i, j| t[(i, j)] * scale[j]);
    let tir = Mat::from_fn(order, n, |i, j| ti[(i, j)] * scale[i]);
    let reduced = StateSpace::new(&tir * sys.a() * &tr, &tir * sys.b(), sys.c() * &tr, sys.d().clone(), sys.domain())?;
    let error_bound = 2.0 * s[order..].iter().sum::<f64>();
    Ok(BalancedTruncation { reduced, hankel_singular_values: s, error_bound })
}

/// Additive stable/unstable decomposition `G = G_u + G_s` (`G_u`: poles with `Re s >= 0`,
/// or `|z| >= 1`; `D` goes to `G_s`), by an ordered Schur form and the Sylvester equation
/// that block-diagonalises it (Safonov, Jonckheere, Verma & Limebeer, IJC 46, 1987).
pub fn stable_unstable_split(sys: &StateSpace) -> Result<(StateSpace, StateSpace)> {
    let continuous = sys.domain().is_continuous();
    let unstable = |z: crate::Complex64| if continuous { z.re >= 0.0 } else { z.norm() >= 1.0 };
    let sch = crate::lapack::ordered_schur(sys.a().as_ref(), unstable)?;
    let (n, nu) = (sys.order(), sch.n_selected);
    let t = &sch.t;
    let t11 = t.as_ref().submatrix(0, 0, nu, nu);
    let t22 = t.as_ref().submatrix(nu, nu, n - nu, n - nu);
    let t12 = t.as_ref().submatrix(0, nu, nu, n - nu);
    // T11 X - X T22 = -T12 makes [[I, X], [0, I]] block-diagonalise T.
    let x = crate::lapack::sylvester_quasi_triangular(t11, false, t22, false, -1, (t12.to_owned() * faer::Scale(-1.0)).as_ref())?;
    let ub = sch.u.transpose() * sys.b();
    let cu = sys.c() * &sch.u;
    let b1 = ub.as_ref().subrows(0, nu).to_owned() - &x * ub.as_ref().subrows(nu, n - nu);
    let b2 = ub.as_ref().subrows(nu, n - nu).to_owned();
    let c1 = cu.as_ref().subcols(0, nu).to_owned();
    let c2 = cu.as_ref().subcols(nu, n - nu).to_owned() + cu.as_ref().subcols(0, nu) * &x;
    let p = sys.outputs();
    let gu = StateSpace::new(t11.to_owned(), b1, c1, Mat::zeros(p, sys.inputs()), sys.domain())?;
    let gs = StateSpace::new(t22.to_owned(), b2, c2, sys.d().clone(), sys.domain())?;
    Ok((gu, gs))
}

/// Balanced truncation of a possibly unstable system: the unstable part is kept exactly and
/// the stable part is truncated to `order - n_unstable` states (the usual treatment, e.g.
/// MATLAB's `balred`). Errors if `order` is below the number of unstable poles.
pub fn balanced_truncation_unstable(sys: &StateSpace, order: usize) -> Result<BalancedTruncation> {
    let (gu, gs) = stable_unstable_split(sys)?;
    let nu = gu.order();
    if order < nu {
        return Err(LtiError::invalid("reduced order", order, format!(">= the {nu} unstable poles, which are kept")));
    }
    let bt = balanced_truncation(&gs, order - nu)?;
    let reduced = crate::connect::parallel(&gu, &bt.reduced)?;
    Ok(BalancedTruncation { reduced, hankel_singular_values: bt.hankel_singular_values, error_bound: bt.error_bound })
}
