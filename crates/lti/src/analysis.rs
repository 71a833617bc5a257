//! Structural analysis: poles, transmission zeros (Rosenbrock system pencil), stability,
//! controllability/observability by the orthogonal staircase form, minimal realisation.
//!
//! References: Emami-Naeini & Van Dooren, "Computation of zeros of linear multivariable
//! systems", Automatica 18 (1982); Varga, "Computation of irreducible generalized
//! state-space realizations", Kybernetika 26 (1990) (staircase reduction).

use crate::error::{LtiError, Result};
use crate::lapack;
use crate::matrix::norm_fro;
use crate::ss::StateSpace;
use faer::Mat;
use num_complex::Complex64;

/// Default relative rank tolerance for staircase reductions (MATLAB `minreal` uses sqrt(eps)).
pub const DEFAULT_RANK_TOL: f64 = 1.5e-8;

/// Eigenvalues of `A`.
pub fn poles(sys: &StateSpace) -> Result<Vec<Complex64>> {
    lapack::eigenvalues(sys.a().as_ref())
}

/// Stability margin: the largest real part (continuous) or modulus (discrete) of the poles;
/// `None` for a static system.
pub fn spectral_abscissa(sys: &StateSpace) -> Result<Option<f64>> {
    Ok(abscissa_of(sys, &poles(sys)?))
}

/// The largest real part or modulus of `poles` (of `sys`'s domain).
fn abscissa_of(sys: &StateSpace, poles: &[Complex64]) -> Option<f64> {
    let f = |z: &Complex64| if sys.domain().is_continuous() { z.re } else { z.norm() };
    poles.iter().map(f).reduce(f64::max)
}

/// Whether a spectral abscissa (of `sys`'s domain) is stable: below 0 (continuous) or 1
/// (discrete); a static system (`None`) is.
fn stable_abscissa(sys: &StateSpace, abscissa: Option<f64>) -> bool {
    let lim = if sys.domain().is_continuous() { 0.0 } else { 1.0 };
    abscissa.is_none_or(|m| m < lim)
}

/// Asymptotic stability: all poles with negative real part (continuous) or inside the unit
/// circle (discrete).
pub fn is_stable(sys: &StateSpace) -> Result<bool> {
    Ok(stable_abscissa(sys, spectral_abscissa(sys)?))
}

/// Errors with [`LtiError::NotStable`] unless the system is stable; returns the poles, so
/// that a caller which needs them does not compute them again.
pub fn require_stable(sys: &StateSpace, what: &str) -> Result<Vec<Complex64>> {
    let p = poles(sys)?;
    let abscissa = abscissa_of(sys, &p);
    if !stable_abscissa(sys, abscissa) {
        let m = abscissa.unwrap_or(0.0);
        let detail = if sys.domain().is_continuous() {
            format!("real part {m:.6e} >= 0")
        } else {
            format!("modulus {m:.6} >= 1")
        };
        return Err(LtiError::NotStable {
            what: what.to_string(),
            detail,
        });
    }
    Ok(p)
}

/// Result of a staircase reduction: an orthogonal `Z` whose first `dim` columns span the
/// controllable (or observable) subspace.
#[derive(Debug, Clone)]
pub struct Staircase {
    /// Orthogonal state transformation.
    pub z: Mat<f64>,
    /// Dimension of the controllable (observable) subspace.
    pub dim: usize,
}

/// Controllable subspace of `(A, B)` by the orthogonal staircase algorithm: at each step
/// the SVD of the current input block splits off its range (rank tolerance `tol` relative
/// to `max(||A||, ||B||)`).
pub fn controllable_staircase(a: &Mat<f64>, b: &Mat<f64>, tol: f64) -> Result<Staircase> {
    let n = a.nrows();
    let scale = norm_fro(a.as_ref()).max(norm_fro(b.as_ref())).max(f64::MIN_POSITIVE);
    let mut z = Mat::<f64>::identity(n, n);
    let mut at = a.clone();
    let mut blk = b.clone(); // current block acting on the not-yet-reached part (rows nc..)
    let mut nc = 0;
    while nc < n {
        let rest = n - nc;
        let svd = blk.as_ref().svd().map_err(|_| LtiError::Decomposition {
            what: "staircase SVD".into(),
        })?;
        let s = svd.S().column_vector();
        let r = (0..s.nrows()).filter(|&i| s[i] > tol * scale).count();
        if r == 0 {
            break;
        }
        let u = svd.U().to_owned(); // rest x rest
                                    // Apply the rotation diag(I_nc, U) as a similarity.
        let rows = at.as_ref().subrows(nc, rest).to_owned();
        at.as_mut().subrows_mut(nc, rest).copy_from(u.transpose() * &rows);
        let cols = at.as_ref().subcols(nc, rest).to_owned();
        at.as_mut().subcols_mut(nc, rest).copy_from(&cols * &u);
        let zc = z.as_ref().subcols(nc, rest).to_owned();
        z.as_mut().subcols_mut(nc, rest).copy_from(&zc * &u);
        nc += r;
        if nc == n {
            break;
        }
        blk = at.as_ref().submatrix(nc, nc - r, n - nc, r).to_owned();
    }
    Ok(Staircase { z, dim: nc })
}

/// Dimension of the controllable subspace (rank of the controllability matrix, computed
/// without forming it).
pub fn controllability_rank(sys: &StateSpace, tol: f64) -> Result<usize> {
    Ok(controllable_staircase(sys.a(), sys.b(), tol)?.dim)
}

/// Dimension of the observable subspace.
pub fn observability_rank(sys: &StateSpace, tol: f64) -> Result<usize> {
    Ok(controllable_staircase(&sys.a().transpose().to_owned(), &sys.c().transpose().to_owned(), tol)?.dim)
}

/// Minimal realisation: removes uncontrollable, then unobservable states (orthogonal
/// staircase, so the retained part is well conditioned).
pub fn minimal_realization(sys: &StateSpace, tol: f64) -> Result<StateSpace> {
    let st = controllable_staircase(sys.a(), sys.b(), tol)?;
    let zc = st.z.as_ref().subcols(0, st.dim);
    let a = zc.transpose() * sys.a() * zc;
    let b = zc.transpose() * sys.b();
    let c = sys.c() * zc;
    let so = controllable_staircase(&a.transpose().to_owned(), &c.transpose().to_owned(), tol)?;
    let zo = so.z.as_ref().subcols(0, so.dim);
    StateSpace::new(
        zo.transpose() * &a * zo,
        zo.transpose() * &b,
        &c * zo,
        sys.d().clone(),
        sys.domain(),
    )
}

/// Invariant (transmission) zeros: finite generalized eigenvalues of the Rosenbrock pencil
/// `[[A, B], [C, D]] - lambda [[I, 0], [0, 0]]`.
///
/// Square systems use the pencil directly. For non-square systems the pencil is squared
/// down from both sides with fixed pseudo-random compressions, twice, and the zeros common
/// to both squared-down systems are returned (the generic-rank argument of Davison & Wang,
/// Automatica 10, 1974: compression adds zeros only at random places, which differ between
/// the two compressions). Zeros of systems whose normal rank is below min(p, m) are not
/// defined; such (degenerate) systems return the finite eigenvalues found, which the caller
/// should treat with suspicion.
pub fn transmission_zeros(sys: &StateSpace) -> Result<Vec<Complex64>> {
    let (p, m) = (sys.outputs(), sys.inputs());
    if p == m {
        return square_zeros(sys.a(), sys.b(), sys.c(), sys.d());
    }
    let k = p.min(m);
    let mut rng = crate::rng::Xorshift64::new(0x2545F4914F6CDD1D);
    let mut rnd = |r: usize, c: usize| Mat::from_fn(r, c, |_, _| rng.uniform() - 0.5);
    let mut sets = Vec::new();
    for _ in 0..2 {
        let (b, c, d) = if p > m {
            let w = rnd(k, p);
            (sys.b().clone(), &w * sys.c(), &w * sys.d())
        } else {
            let v = rnd(m, k);
            (sys.b() * &v, sys.c().clone(), sys.d() * &v)
        };
        sets.push(square_zeros(sys.a(), &b, &c, &d)?);
    }
    let scale = 1.0 + norm_fro(sys.a().as_ref());
    let common = sets[0]
        .iter()
        .copied()
        .filter(|z| sets[1].iter().any(|w| (z - w).norm() <= 1e-6 * (scale + z.norm())))
        .collect();
    Ok(common)
}

fn square_zeros(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, d: &Mat<f64>) -> Result<Vec<Complex64>> {
    let (n, m) = (a.nrows(), b.ncols());
    let s = crate::matrix::block(&[
        vec![Some(a.as_ref()), Some(b.as_ref())],
        vec![Some(c.as_ref()), Some(d.as_ref())],
    ])?;
    let mut e = Mat::<f64>::zeros(n + m, n + m);
    for i in 0..n {
        e[(i, i)] = 1.0;
    }
    if n + m == 0 {
        return Ok(vec![]);
    }
    let big = 1e8 * (1.0 + norm_fro(s.as_ref()));
    let ev = lapack::generalized_eigenvalues(s.as_ref(), e.as_ref())?;
    Ok(ev
        .into_iter()
        .filter(|(al, be)| be.abs() > 0.0 && al.norm() <= big * be.abs())
        .map(|(al, be)| al / be)
        .collect())
}
