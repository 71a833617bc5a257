//! The rate-bounded bounded real lemma of a scheduled closed loop checked at the returned
//! point ([`crate::lmi::pdl`]), independently of the LMI variables it was solved in.

use super::gamma::sym_eig;
use super::pdl::{GridProblem, Lyapunov};
use crate::error::Result;
use lti::matrix::eye;
use lti::{Mat, StateSpace};

/// The rate-bounded bounded real lemma of the closed loop at each grid point, checked at the
/// returned point independently of the SGC variables: with `P(l) = [[X, N], [N^T, -N^T Y
/// M^-T]]` (from `P [[Y, I], [M^T, 0]] = [[I, X], [0, N^T]]`) and its derivative `P'` in `l`,
/// `[[Acl^T P + P Acl + r P', P Bcl, Ccl^T], [*, -gI, Dcl^T], [*, *, -gI]] < 0` for
/// `r = +-rho`, and `P > 0`. Returns the largest eigenvalue of those inequalities (`-P` for
/// the last) after the diagonal congruence scaling of [`scaled_largest_eigenvalue`] (negative:
/// they hold).
pub(crate) fn check_lemma(
    p: &GridProblem,
    lyap: &Lyapunov,
    mit: &Mat<f64>,
    ks: &[StateSpace],
    gamma: f64,
) -> Result<f64> {
    let mut worst = f64::NEG_INFINITY;
    for ((b, &l), k) in p.grid.iter().zip(p.coords).zip(ks) {
        let (n, m1, _, p1, _) = b.dims();
        let x = lyap.x_at(l);
        let y = &lyap.y;
        let nmat = (eye(n) - &x * y) * mit;
        let w = -(nmat.transpose() * y * mit);
        let dn = -(&lyap.x1 * y * mit);
        let dw = -(dn.transpose() * y * mit);
        let pm = lti::matrix::block(&[
            vec![Some(x.as_ref()), Some(nmat.as_ref())],
            vec![Some(nmat.transpose()), Some(w.as_ref())],
        ])?;
        let dp = lti::matrix::block(&[
            vec![Some(lyap.x1.as_ref()), Some(dn.as_ref())],
            vec![Some(dn.transpose()), Some(dw.as_ref())],
        ])?;
        let (ak, bk, ck, dk) = (k.a(), k.b(), k.c(), k.d());
        let acl = lti::matrix::block(&[
            vec![Some((&b.a + &b.b2 * dk * &b.c2).as_ref()), Some((&b.b2 * ck).as_ref())],
            vec![Some((bk * &b.c2).as_ref()), Some(ak.as_ref())],
        ])?;
        let bcl = lti::matrix::stack_rows((&b.b1 + &b.b2 * dk * &b.d21).as_ref(), (bk * &b.d21).as_ref());
        let ccl = lti::matrix::stack_cols((&b.c1 + &b.d12 * dk * &b.c2).as_ref(), (&b.d12 * ck).as_ref());
        let dcl = &b.d11 + &b.d12 * dk * &b.d21;
        worst = worst.max(scaled_largest_eigenvalue(&-&pm)?);
        let rho = p.rho.unwrap_or(0.0);
        for r in [-rho, rho] {
            let pa = &pm * &acl;
            let top = &pa + pa.transpose() + &dp * faer::Scale(r);
            let pb = &pm * &bcl;
            let gi = eye(m1) * faer::Scale(-gamma);
            let go = eye(p1) * faer::Scale(-gamma);
            let lm = lti::matrix::block(&[
                vec![Some(top.as_ref()), Some(pb.as_ref()), Some(ccl.transpose())],
                vec![Some(pb.transpose()), Some(gi.as_ref()), Some(dcl.transpose())],
                vec![Some(ccl.as_ref()), Some(dcl.as_ref()), Some(go.as_ref())],
            ])?;
            worst = worst.max(scaled_largest_eigenvalue(&lm)?);
        }
    }
    Ok(worst)
}

/// The largest eigenvalue of `D^-1/2 L D^-1/2`, `D = |diag L|`: a congruence, so negative
/// exactly when `L` is negative definite, and on the scale of `-1` (the diagonal's) however
/// widely the entries of `L` range (the Lyapunov matrices of a badly scaled plant span many
/// decades; the largest eigenvalue relative to the norm would then sit at rounding level).
fn scaled_largest_eigenvalue(l: &Mat<f64>) -> Result<f64> {
    let n = l.nrows();
    let d: Vec<f64> = (0..n).map(|i| l[(i, i)].abs().max(f64::MIN_POSITIVE).sqrt()).collect();
    let scaled = Mat::from_fn(n, n, |i, j| l[(i, j)] / (d[i] * d[j]));
    Ok(sym_eig(&scaled)?.0.into_iter().fold(f64::NEG_INFINITY, f64::max))
}
