//! Model reduction: balanced truncation of stable systems (square-root method) with Hankel
//! singular values, balanced singular perturbation, and modal truncation.
//!
//! Gramians `P`, `Q` from the Lyapunov equations; with `P = Lc Lc^T`, `Q = Lo Lo^T` and the SVD
//! `Lo^T Lc = U S V^T`, the balancing projections are `T = Lc V S^-1/2` and
//! `Ti = S^-1/2 U^T Lo^T` (Laub, Heath, Paige & Ward, IEEE TAC 32, 1987; Tombs & Postlethwaite,
//! IJC 46, 1987). The truncation error satisfies `||G - Gr||_inf <= 2 sum_{k>r} sigma_k`
//! (Glover 1984; Enns 1984).
//!
//! Singular perturbation of the balanced realisation (Liu & Anderson, "Singular perturbation
//! approximation of balanced systems", IJC 50, 1989) has the same error bound but matches
//! the steady-state gain instead of the high-frequency gain: the truncated states are set to
//! their equilibrium (`x2' = 0`, or `x2+ = x2` in discrete time) rather than to zero. For
//! structural models, whose discarded stiff modes still carry static flexibility, it keeps
//! the low-frequency response that truncation loses.
//!
//! Modal truncation ([`modal_truncation`]) keeps the unstable modes and the lowest-frequency
//! stable ones, the structural-dynamics choice (keep the modes below a cut-off; Gawronski,
//! *Dynamics and Control of Structures*, 1998, Sec. 6.1). Balanced truncation ranks lightly
//! damped modes by their resonance peak, so on a rotor whose bending modes sit just above
//! the rigid-body band it keeps the bending modes and drops the stable rigid-body poles.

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
    let e = x
        .as_ref()
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| LtiError::Decomposition {
            what: "Gramian eigendecomposition".into(),
        })?;
    let (u, s) = (e.U(), e.S().column_vector());
    Ok(Mat::from_fn(n, n, |i, j| u[(i, j)] * s[j].max(0.0).sqrt()))
}

/// Returns `(T, hsv, Ti)` with `T` and `Ti` restricted to the non-zero Hankel values.
fn balance(sys: &StateSpace) -> Result<(Mat<f64>, Vec<f64>, Mat<f64>)> {
    require_stable(sys, "balanced truncation")?;
    let (a, b, c) = (sys.a(), sys.b(), sys.c());
    let (p, q) = match sys.domain() {
        TimeDomain::Continuous => (
            lyap(a.as_ref(), (b * b.transpose()).as_ref())?.x,
            lyap(a.transpose(), (c.transpose() * c).as_ref())?.x,
        ),
        TimeDomain::Discrete(_) => (
            dlyap(a.as_ref(), (b * b.transpose()).as_ref())?.x,
            dlyap(a.transpose(), (c.transpose() * c).as_ref())?.x,
        ),
    };
    let lc = gram_factor(&p)?;
    let lo = gram_factor(&q)?;
    let m = lo.transpose() * &lc;
    let svd = m.as_ref().svd().map_err(|_| LtiError::Decomposition {
        what: "balancing SVD".into(),
    })?;
    let s: Vec<f64> = (0..sys.order()).map(|i| svd.S().column_vector()[i]).collect();
    Ok((lc * svd.V(), s, svd.U().transpose() * lo.transpose()))
}

/// How the weakly controllable and observable states of a balanced realisation are removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Reduction {
    /// Set them to zero (exact at infinite frequency).
    #[default]
    Truncate,
    /// Set them to their equilibrium (exact at steady state; Liu & Anderson 1989).
    SingularPerturbation,
}

/// Balanced truncation to `order` states (`order <= n`; states whose Hankel singular value
/// is zero cannot be kept).
pub fn balanced_truncation(sys: &StateSpace, order: usize) -> Result<BalancedTruncation> {
    balanced_reduction(sys, order, Reduction::Truncate)
}

/// Balanced reduction of a stable system to `order` states by `method`.
pub fn balanced_reduction(sys: &StateSpace, order: usize, method: Reduction) -> Result<BalancedTruncation> {
    let n = sys.order();
    if order > n {
        return Err(LtiError::invalid("reduced order", order, format!("0..={n}")));
    }
    let (t, s, ti) = balance(sys)?;
    let smax = s.first().copied().unwrap_or(0.0);
    let nonzero = s.iter().filter(|&&x| x > 1e-14 * smax).count();
    if order > nonzero {
        return Err(LtiError::invalid(
            "reduced order",
            order,
            format!("at most the number of nonzero Hankel singular values ({nonzero})"),
        ));
    }
    // The balanced realisation of the minimal part (the zero-HSV states are removed exactly).
    let kept = match method {
        Reduction::Truncate => order,
        Reduction::SingularPerturbation => nonzero,
    };
    let scale: Vec<f64> = s[..kept].iter().map(|x| 1.0 / x.sqrt()).collect();
    let tr = Mat::from_fn(n, kept, |i, j| t[(i, j)] * scale[j]);
    let tir = Mat::from_fn(kept, n, |i, j| ti[(i, j)] * scale[i]);
    let (a, b, c) = (&tir * sys.a() * &tr, &tir * sys.b(), sys.c() * &tr);
    let reduced = if kept == order {
        StateSpace::new(a, b, c, sys.d().clone(), sys.domain())?
    } else {
        singular_perturbation(&a, &b, &c, sys.d(), order, sys.domain())?
    };
    let error_bound = 2.0 * s[order..].iter().sum::<f64>();
    Ok(BalancedTruncation {
        reduced,
        hankel_singular_values: s,
        error_bound,
    })
}

/// Residualises states `order..` of `(a, b, c, d)`: Liu & Anderson 1989, Eq. (2.4)
/// (continuous: `Ar = A11 - A12 A22^-1 A21`, ...) and its discrete form (`A22 - I` in place
/// of `A22`, signs as for `x2 = (I - A22)^-1 (A21 x1 + B2 u)`).
fn singular_perturbation(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    d: &Mat<f64>,
    order: usize,
    domain: TimeDomain,
) -> Result<StateSpace> {
    let n = a.nrows();
    let r = n - order;
    let a11 = a.as_ref().submatrix(0, 0, order, order);
    let a12 = a.as_ref().submatrix(0, order, order, r);
    let a21 = a.as_ref().submatrix(order, 0, r, order);
    let mut a22 = a.as_ref().submatrix(order, order, r, r).to_owned();
    if !domain.is_continuous() {
        for i in 0..r {
            a22[(i, i)] -= 1.0;
        }
    }
    let (b1, b2) = (b.as_ref().subrows(0, order), b.as_ref().subrows(order, r));
    let (c1, c2) = (c.as_ref().subcols(0, order), c.as_ref().subcols(order, r));
    // x2 = -A22~^-1 (A21 x1 + B2 u), A22~ = A22 (continuous) or A22 - I (discrete).
    let rhs = crate::matrix::stack_cols(a21, b2);
    let x2 = crate::matrix::solve("A22 of the residualised states", a22.as_ref(), rhs.as_ref())? * faer::Scale(-1.0);
    let (x2a, x2b) = (x2.as_ref().subcols(0, order), x2.as_ref().subcols(order, b.ncols()));
    StateSpace::new(
        a11.to_owned() + a12 * x2a,
        b1.to_owned() + a12 * x2b,
        c1.to_owned() + c2 * x2a,
        d + c2 * x2b,
        domain,
    )
}

/// Additive stable/unstable decomposition `G = G_u + G_s` (`G_u`: poles with `Re s >= 0`,
/// or `|z| >= 1`; `D` goes to `G_s`), by an ordered Schur form and the Sylvester equation
/// that block-diagonalises it (Safonov, Jonckheere, Verma & Limebeer, IJC 46, 1987).
pub fn stable_unstable_split(sys: &StateSpace) -> Result<(StateSpace, StateSpace)> {
    let continuous = sys.domain().is_continuous();
    spectral_split(sys, |z| if continuous { z.re >= 0.0 } else { z.norm() >= 1.0 })
}

/// Additive decomposition `G = G_1 + G_2` where `G_1` holds the poles for which `select` is
/// true and `G_2` the others and `D` (same method as [`stable_unstable_split`]).
pub fn spectral_split(sys: &StateSpace, select: impl Fn(crate::Complex64) -> bool) -> Result<(StateSpace, StateSpace)> {
    let sch = crate::lapack::ordered_schur(sys.a().as_ref(), select)?;
    let (n, nu) = (sys.order(), sch.n_selected);
    let t = &sch.t;
    let t11 = t.as_ref().submatrix(0, 0, nu, nu);
    let t22 = t.as_ref().submatrix(nu, nu, n - nu, n - nu);
    let t12 = t.as_ref().submatrix(0, nu, nu, n - nu);
    // T11 X - X T22 = -T12 makes [[I, X], [0, I]] block-diagonalise T.
    let x = crate::lapack::sylvester_quasi_triangular(
        t11,
        false,
        t22,
        false,
        -1,
        (t12.to_owned() * faer::Scale(-1.0)).as_ref(),
    )?;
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
    balanced_reduction_unstable(sys, order, Reduction::Truncate)
}

/// [`balanced_reduction`] of the stable part of a possibly unstable system, the unstable
/// part kept exactly.
pub fn balanced_reduction_unstable(sys: &StateSpace, order: usize, method: Reduction) -> Result<BalancedTruncation> {
    let (gu, gs) = stable_unstable_split(sys)?;
    let nu = gu.order();
    if order < nu {
        return Err(LtiError::invalid(
            "reduced order",
            order,
            format!(">= the {nu} unstable poles, which are kept"),
        ));
    }
    let bt = balanced_reduction(&gs, order - nu, method)?;
    let reduced = crate::connect::parallel(&gu, &bt.reduced)?;
    Ok(BalancedTruncation {
        reduced,
        hankel_singular_values: bt.hankel_singular_values,
        error_bound: bt.error_bound,
    })
}

/// Modal truncation to `order` states: every unstable mode is kept, then stable modes in
/// order of increasing natural frequency (`|s|`, or `|ln z| / T` in discrete time), a
/// complex pair as one group; a group that no longer fits is skipped for the next. The kept
/// part is the additive component of [`spectral_split`]; the discarded modes, and `D`, are
/// dropped. Errors if `order` is below the number of unstable poles or cannot be met exactly.
pub fn modal_truncation(sys: &StateSpace, order: usize) -> Result<StateSpace> {
    let ts = sys.domain().sample_time();
    let to_s = |z: crate::Complex64| match ts {
        Some(t) => z.ln() / t,
        None => z,
    };
    let poles = crate::lapack::eigenvalues(sys.a().as_ref())?;
    let n_unstable = poles.iter().filter(|&&z| to_s(z).re >= 0.0).count();
    if order < n_unstable || order > sys.order() {
        return Err(LtiError::invalid(
            "reduced order",
            order,
            format!("{n_unstable}..={} (every unstable pole is kept)", sys.order()),
        ));
    }
    // Stable groups (a real pole, or a pair with Im > 0 standing for both), by frequency.
    let mut groups: Vec<(f64, usize, usize)> = Vec::new(); // (frequency, index, size)
    for (i, &z) in poles.iter().enumerate() {
        let sz = to_s(z);
        if sz.re >= 0.0 || z.im < 0.0 {
            continue;
        }
        groups.push((sz.norm(), i, if z.im > 0.0 { 2 } else { 1 }));
    }
    groups.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut keep = vec![false; poles.len()];
    let mut room = order - n_unstable;
    for &(_, i, size) in &groups {
        if size <= room {
            keep[i] = true;
            room -= size;
        }
    }
    if room > 0 {
        return Err(LtiError::invalid(
            "reduced order",
            order,
            "an order that does not split a complex pair of the lowest-frequency stable modes".to_string(),
        ));
    }
    // Membership of an eigenvalue from the Schur form: its nearest pole in the list (pairs
    // by their upper member).
    let chosen = |z: crate::Complex64| {
        if to_s(z).re >= 0.0 {
            return true;
        }
        let w = if z.im < 0.0 { z.conj() } else { z };
        let nearest = (0..poles.len())
            .filter(|&i| poles[i].im >= 0.0)
            .min_by(|&a, &b| (poles[a] - w).norm().total_cmp(&(poles[b] - w).norm()));
        nearest.is_some_and(|i| keep[i])
    };
    let (kept, _) = spectral_split(sys, chosen)?;
    if kept.order() != order {
        return Err(LtiError::Decomposition {
            what: format!(
                "modal truncation kept {} states instead of {order} (clustered eigenvalues)",
                kept.order()
            ),
        });
    }
    Ok(kept)
}
