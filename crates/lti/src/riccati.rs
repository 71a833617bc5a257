//! Algebraic Riccati equations by ordered Schur decomposition (Laub's method).
//!
//! CARE: `A^T X + X A - X G X + Q = 0` with `G = B R^-1 B^T` (Laub, "A Schur method for
//! solving algebraic Riccati equations", IEEE TAC 24, 1979): the stable invariant subspace
//! `[U1; U2]` of the Hamiltonian `H = [[A, -G], [-Q, -A^T]]` gives `X = U2 U1^-1`.
//! DARE: `A^T X A - X - A^T X B (R + B^T X B)^-1 B^T X A + Q = 0`, from the stable deflating
//! subspace of the symplectic pencil `[[A, 0], [-Q, I]] - z [[I, G], [0, A^T]]` by ordered QZ
//! (Arnold & Laub, Proc. IEEE 72, 1984). `R` may be indefinite (H-infinity Riccati
//! equations), only invertible. Both solvers balance the Hamiltonian / pencil by a diagonal
//! similarity (LAPACK `dgebal`, scaling only) before the Schur step.

use crate::error::{LtiError, Result};
use crate::lapack::{balance_scaling, ordered_qz, ordered_schur};
use crate::matrix::{block, check_finite, check_shape, check_square, eye, norm_fro, solve, symmetrize};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Solution of an algebraic Riccati equation.
#[derive(Debug, Clone)]
pub struct RiccatiSolution {
    /// The stabilising solution `X` (symmetric).
    pub x: Mat<f64>,
    /// Relative residual `||Res||_F / (sum of the Frobenius norms of its terms)`.
    pub residual: f64,
    /// Closed-loop eigenvalues (`A - G X` for CARE, `A - B K` for DARE).
    pub closed_loop_eigenvalues: Vec<Complex64>,
    /// Feedback gain `K = R^-1 B^T X` (CARE) or `(R + B^T X B)^-1 B^T X A` (DARE); empty
    /// when the equation was given in `G` form.
    pub gain: Mat<f64>,
}

fn validate(a: MatRef<'_, f64>, b: MatRef<'_, f64>, q: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Result<()> {
    check_square("Riccati A", a)?;
    let n = a.nrows();
    if b.nrows() != n {
        return Err(LtiError::dims("Riccati B rows", n, b.nrows()));
    }
    check_shape("Riccati Q", q, n, n)?;
    check_shape("Riccati R", r, b.ncols(), b.ncols())?;
    for (w, m) in [("Riccati A", a), ("Riccati B", b), ("Riccati Q", q), ("Riccati R", r)] {
        check_finite(w, m)?;
    }
    for (w, m) in [("Riccati Q", q), ("Riccati R", r)] {
        let asym = norm_fro((m - m.transpose()).as_ref());
        if asym > 1e-10 * norm_fro(m).max(1e-300) {
            return Err(LtiError::invalid(
                format!("{w} symmetry"),
                format!("||M - M^T|| = {asym:.3e}"),
                "a symmetric matrix",
            ));
        }
    }
    Ok(())
}

/// Solves the CARE `A^T X + X A - X B R^-1 B^T X + Q = 0`.
pub fn care(a: MatRef<'_, f64>, b: MatRef<'_, f64>, q: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Result<RiccatiSolution> {
    validate(a, b, q, r)?;
    let rinv_bt = solve("Riccati R", r, b.transpose())?;
    let g = symmetrize((b * &rinv_bt).as_ref());
    let mut sol = care_g(a, g.as_ref(), q)?;
    sol.gain = &rinv_bt * &sol.x;
    Ok(sol)
}

/// Solves `A^T X + X A - X G X + Q = 0` for symmetric (possibly indefinite) `G` and `Q`.
pub fn care_g(a: MatRef<'_, f64>, g: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<RiccatiSolution> {
    check_square("Riccati A", a)?;
    let n = a.nrows();
    check_shape("Riccati G", g, n, n)?;
    check_shape("Riccati Q", q, n, n)?;
    check_finite("Riccati G", g)?;
    check_finite("Riccati Q", q)?;
    if n == 0 {
        return Ok(RiccatiSolution {
            x: Mat::zeros(0, 0),
            residual: 0.0,
            closed_loop_eigenvalues: vec![],
            gain: Mat::zeros(0, 0),
        });
    }
    let h = block(&[
        vec![Some(a), Some((-g.to_owned()).as_ref())],
        vec![
            Some((-q.to_owned()).as_ref()),
            Some((-a.transpose().to_owned()).as_ref()),
        ],
    ])?;
    let d = balance_scaling(h.as_ref())?;
    let hb = Mat::from_fn(2 * n, 2 * n, |i, j| h[(i, j)] * d[j] / d[i]);
    let hnorm = norm_fro(hb.as_ref());
    let sch = ordered_schur(hb.as_ref(), |z| z.re < 0.0)?;
    let axis_tol = 1e-10 * hnorm.max(1.0);
    if let Some(z) = sch.eigenvalues.iter().find(|z| z.re.abs() <= axis_tol) {
        return Err(LtiError::NoStabilizingSolution {
            equation: "CARE",
            reason: format!(
                "the Hamiltonian has an eigenvalue on the imaginary axis ({z:.6e}); e.g. (A, B) not \
                stabilisable or (Q, A) has unobservable modes on the axis"
            ),
        });
    }
    if sch.n_selected != n {
        return Err(LtiError::NoStabilizingSolution {
            equation: "CARE",
            reason: format!("the Hamiltonian has {} stable eigenvalues, {n} needed", sch.n_selected),
        });
    }
    // Undo the balancing: U = D V.
    let u1 = Mat::from_fn(n, n, |i, j| sch.u[(i, j)] * d[i]);
    let u2 = Mat::from_fn(n, n, |i, j| sch.u[(n + i, j)] * d[n + i]);
    let x = subspace_to_solution(&u1, &u2, "CARE")?;
    let res = a.transpose() * &x + &x * a - &x * g * &x + q;
    let denom = 2.0 * norm_fro((&x * a).as_ref()) + norm_fro((&x * g * &x).as_ref()) + norm_fro(q);
    let residual = norm_fro(res.as_ref()) / denom.max(f64::MIN_POSITIVE);
    let cl = crate::lapack::eigenvalues((a - g * &x).as_ref())?;
    Ok(RiccatiSolution {
        x,
        residual,
        closed_loop_eigenvalues: cl,
        gain: Mat::zeros(0, n),
    })
}

/// `X = U2 U1^-1`, symmetrised, with an error when `U1` is singular.
fn subspace_to_solution(u1: &Mat<f64>, u2: &Mat<f64>, equation: &'static str) -> Result<Mat<f64>> {
    // X U1 = U2  <=>  U1^T X^T = U2^T
    let xt = solve("U1", u1.transpose(), u2.transpose()).map_err(|e| LtiError::NoStabilizingSolution {
        equation,
        reason: format!("the stable subspace is not a graph (U1 singular: {e}); no symmetric stabilising solution"),
    })?;
    Ok(symmetrize(xt.transpose()))
}

/// Solves the DARE `A^T X A - X - A^T X B (R + B^T X B)^-1 B^T X A + Q = 0`.
pub fn dare(a: MatRef<'_, f64>, b: MatRef<'_, f64>, q: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Result<RiccatiSolution> {
    validate(a, b, q, r)?;
    let n = a.nrows();
    if n == 0 {
        return Ok(RiccatiSolution {
            x: Mat::zeros(0, 0),
            residual: 0.0,
            closed_loop_eigenvalues: vec![],
            gain: Mat::zeros(b.ncols(), 0),
        });
    }
    let g = symmetrize((b * solve("Riccati R", r, b.transpose())?).as_ref());
    let l = block(&[
        vec![Some(a), None],
        vec![Some((-q.to_owned()).as_ref()), Some(eye(n).as_ref())],
    ])?;
    let m = block(&[
        vec![Some(eye(n).as_ref()), Some(g.as_ref())],
        vec![None, Some(a.transpose())],
    ])?;
    // Balance with the scaling of L + M (a symplectic-pencil-friendly diagonal similarity).
    let d = balance_scaling((&l + &m).as_ref())?;
    let lb = Mat::from_fn(2 * n, 2 * n, |i, j| l[(i, j)] * d[j] / d[i]);
    let mb = Mat::from_fn(2 * n, 2 * n, |i, j| m[(i, j)] * d[j] / d[i]);
    let qz = ordered_qz(lb.as_ref(), mb.as_ref(), |al, be| al.norm() < be.abs())?;
    let tol = 1e-10;
    if let Some((al, be)) = qz
        .eigenvalues
        .iter()
        .find(|(al, be)| (al.norm() - be.abs()).abs() <= tol * (al.norm() + be.abs()))
    {
        return Err(LtiError::NoStabilizingSolution {
            equation: "DARE",
            reason: format!(
                "the symplectic pencil has an eigenvalue on the unit circle ({:.6e})",
                al / be
            ),
        });
    }
    if qz.n_selected != n {
        return Err(LtiError::NoStabilizingSolution {
            equation: "DARE",
            reason: format!(
                "the symplectic pencil has {} stable eigenvalues, {n} needed",
                qz.n_selected
            ),
        });
    }
    let u1 = Mat::from_fn(n, n, |i, j| qz.z[(i, j)] * d[i]);
    let u2 = Mat::from_fn(n, n, |i, j| qz.z[(n + i, j)] * d[n + i]);
    let x = subspace_to_solution(&u1, &u2, "DARE")?;
    let btx = b.transpose() * &x;
    let rr = r + &btx * b;
    let k = solve("R + B^T X B", rr.as_ref(), (&btx * a).as_ref())?;
    let atxa = a.transpose() * &x * a;
    let corr = a.transpose() * btx.transpose() * &k;
    let res = &atxa - &x - &corr + q;
    let denom = norm_fro(atxa.as_ref()) + norm_fro(x.as_ref()) + norm_fro(corr.as_ref()) + norm_fro(q);
    let residual = norm_fro(res.as_ref()) / denom.max(f64::MIN_POSITIVE);
    let cl = crate::lapack::eigenvalues((a - b * &k).as_ref())?;
    Ok(RiccatiSolution {
        x,
        residual,
        closed_loop_eigenvalues: cl,
        gain: k,
    })
}
