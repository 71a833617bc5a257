//! The full output-feedback LMI (Scherer, Gahinet & Chilali 1997) at a fixed gamma and the
//! controller recovered from its solution, for one plant or the vertices of a polytope.

use crate::error::{Result, SynthesisError};
use crate::plant::Blocks;
use crate::sdp::{Lmi, Sdp, Var};
use lti::conic::{ConicOutcome, Inexact};
use lti::matrix::eye;
use lti::{Mat, StateSpace};

/// The largest `X, Y` of a fixed-gamma program, `X, Y <= LYAPUNOV_CAP I`, in the conditioned
/// coordinates (entries of order one; the tight directions of `[[Y, I], [I, X]] >= 0` near 1):
/// far above what a well-posed design needs, and low enough that `I - X Y`, whose condition
/// number grows as `LYAPUNOV_CAP^2` over its smallest singular value, stays invertible in
/// double precision for the controller's recovery (SGC 1997 Eq. (29)).
pub(super) const LYAPUNOV_CAP: f64 = 1e6;

/// The controller variables of one vertex.
#[derive(Clone, Copy)]
struct Hats {
    ah: Var,
    bh: Var,
    ch: Var,
    dh: Var,
}

/// Variables of the output-feedback LMI: `X, Y` common, the controller variables per vertex.
struct OfVars {
    x: Var,
    y: Var,
    hats: Vec<Hats>,
    gamma: usize,
}

/// Adds the SGC 1997 H-infinity LMI (as `-M - eps I >= 0`) at every vertex, with common
/// `X, Y` and the vertex's own `A^, B^, C^, D^` (Apkarian, Gahinet & Becker 1995: with `B2,
/// C2, D12, D21` the same at every vertex, the controller recovered from each vertex's
/// variables is affine in them, so the vertex controllers interpolate), and
/// `[[Y, I], [I, X]] - t I >= 0`.
fn output_feedback_program(vertices: &[Blocks], eps: f64) -> (Sdp, OfVars, Option<usize>) {
    let (n, _, m2, _, p2) = vertices[0].dims();
    let mut sdp = Sdp::new();
    let (x, y) = (sdp.sym(n), sdp.sym(n));
    let hats = vertices
        .iter()
        .map(|_| Hats {
            ah: sdp.full(n, n),
            bh: sdp.full(n, p2),
            ch: sdp.full(m2, n),
            dh: sdp.full(m2, p2),
        })
        .collect();
    let gamma = sdp.scalar();
    let v = OfVars { x, y, hats, gamma };
    for (b, h) in vertices.iter().zip(&v.hats) {
        sdp.add(vertex_lmi(b, &v, h, eps));
    }
    // [[Y, I], [I, X]] - t I >= 0 (t a variable in the conditioning phase, eps otherwise).
    let mut c = Lmi::new(2 * n);
    c.term((0, 0), None, v.y, None, 1.0, false);
    c.term((n, n), None, v.x, None, 1.0, false);
    c.constant(n, 0, eye(n).as_ref(), 1.0, true);
    let t = if eps == 0.0 {
        c.constant(0, 0, eye(2 * n).as_ref(), -1e-9, false);
        None
    } else {
        let t = sdp.scalar();
        c.scalar_identity(0, 2 * n, t, -1.0);
        Some(t)
    };
    sdp.add(c);
    (sdp, v, t)
}

/// The SGC 1997 LMI of one vertex, as `-M - eps I >= 0`.
fn vertex_lmi(b: &Blocks, v: &OfVars, h: &Hats, eps: f64) -> Lmi {
    let (n, m1, _, p1, _) = b.dims();
    let (r0, r1, r2, r3) = (0, n, 2 * n, 2 * n + m1);
    let size = 2 * n + m1 + p1;
    let mut l = Lmi::new(size);
    let k = -1.0; // the PSD matrix is -M
                  // (0,0): A Y + Y A^T + B2 C^ + C^^T B2^T
    l.term((r0, r0), Some(b.a.as_ref()), v.y, None, k, true);
    l.term((r0, r0), Some(b.b2.as_ref()), h.ch, None, k, true);
    // (1,0) = A^ + (A + B2 D^ C2)^T, written as A^ at (1,0) and A + B2 D^ C2 at (0,1).
    l.term((r1, r0), None, h.ah, None, k, true);
    l.constant(r0, r1, b.a.as_ref(), k, true);
    l.term((r0, r1), Some(b.b2.as_ref()), h.dh, Some(b.c2.as_ref()), k, true);
    // (1,1): X A + A^T X + B^ C2 + C2^T B^^T
    l.term((r1, r1), None, v.x, Some(b.a.as_ref()), k, true);
    l.term((r1, r1), None, h.bh, Some(b.c2.as_ref()), k, true);
    // (0,2) = B1 + B2 D^ D21; (1,2) = X B1 + B^ D21
    l.constant(r0, r2, b.b1.as_ref(), k, true);
    l.term((r0, r2), Some(b.b2.as_ref()), h.dh, Some(b.d21.as_ref()), k, true);
    l.term((r1, r2), None, v.x, Some(b.b1.as_ref()), k, true);
    l.term((r1, r2), None, h.bh, Some(b.d21.as_ref()), k, true);
    // (3,0) = C1 Y + D12 C^; (3,1) = C1 + D12 D^ C2; (3,2) = D11 + D12 D^ D21
    l.term((r3, r0), Some(b.c1.as_ref()), v.y, None, k, true);
    l.term((r3, r0), Some(b.d12.as_ref()), h.ch, None, k, true);
    l.constant(r3, r1, b.c1.as_ref(), k, true);
    l.term((r3, r1), Some(b.d12.as_ref()), h.dh, Some(b.c2.as_ref()), k, true);
    l.constant(r3, r2, b.d11.as_ref(), k, true);
    l.term((r3, r2), Some(b.d12.as_ref()), h.dh, Some(b.d21.as_ref()), k, true);
    // -gamma I on (2,2) and (3,3): in -M it is +gamma I.
    l.scalar_identity(r2, m1 + p1, v.gamma, 1.0);
    l.constant(0, 0, eye(size).as_ref(), -eps, false);
    l
}

/// The controller at `gamma` with the conditioning objective, one per vertex in common
/// state coordinates; `None` when infeasible.
pub(crate) fn controller_at(vertices: &[Blocks], gamma: f64) -> Result<Option<Vec<StateSpace>>> {
    let n = vertices[0].a.nrows();
    let (mut sdp, v, t) = output_feedback_program(vertices, 1e-8);
    let t = t.expect("conditioning variable");
    sdp.c[t] = -1.0;
    sdp.leq(vec![(v.gamma, 1.0)], gamma);
    // X, Y <= kappa I keeps the margin t bounded.
    for var in [v.x, v.y] {
        let mut l = Lmi::new(n);
        l.constant(0, 0, eye(n).as_ref(), LYAPUNOV_CAP, false);
        l.term((0, 0), None, var, None, -1.0, false);
        sdp.add(l);
    }
    let what = "H-infinity LMI, controller";
    let sol = match sdp.solve(what)? {
        ConicOutcome::Solved(s) => s,
        // A reduced-accuracy point still gives a controller; it is certified on the plant
        // before anything is returned.
        ConicOutcome::Inexact {
            solution,
            reason: Inexact::ReducedAccuracy,
        } => solution,
        ConicOutcome::Infeasible { .. } => return Ok(None),
        other => {
            return Err(SynthesisError::Solver {
                what: what.into(),
                status: other.status_text(),
            })
        }
    };
    let (x, y) = (v.x.value(&sol.x), v.y.value(&sol.x));
    let split = svd_split(&x, &y)?;
    let ks = vertices
        .iter()
        .zip(&v.hats)
        .map(|(b, h)| {
            let hat = [h.ah, h.bh, h.ch, h.dh].map(|var| var.value(&sol.x));
            recover(b, &x, &y, &hat, &split)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Some(ks))
}

/// The controller's state coordinates: `N^-1` and `M^-T` of a factorisation `N M^T = I - X Y`.
pub(super) struct Split {
    /// `N^-1`.
    pub ninv: Mat<f64>,
    /// `M^-T`.
    pub mit: Mat<f64>,
}

/// `I - X Y = U S V^T`.
struct Defect {
    nm: Mat<f64>,
    u: Mat<f64>,
    s: Vec<f64>,
    v: Mat<f64>,
}

/// `I - X Y` and its SVD, or an error when it is singular (no full-order controller can be
/// recovered).
fn coupling_defect(x: &Mat<f64>, y: &Mat<f64>) -> Result<Defect> {
    let n = x.nrows();
    let nm = eye(n) - x * y;
    let svd = nm.as_ref().svd().map_err(|_| lti::LtiError::Decomposition {
        what: "SVD of I - X Y".into(),
    })?;
    let s: Vec<f64> = (0..n).map(|i| svd.S().column_vector()[i]).collect();
    if s[n - 1] <= 1e-14 * s[0] {
        return Err(SynthesisError::CertificateFailed {
            reason: format!(
                "I - X Y is singular (condition {:.3e}); no full-order controller can be recovered",
                s[0] / s[n - 1].max(f64::MIN_POSITIVE)
            ),
        });
    }
    Ok(Defect {
        u: svd.U().to_owned(),
        v: svd.V().to_owned(),
        nm,
        s,
    })
}

/// The balanced split of SGC 1997: `N = U S^1/2`, `M = V S^1/2` from the SVD
/// `I - X Y = U S V^T`.
pub(super) fn svd_split(x: &Mat<f64>, y: &Mat<f64>) -> Result<Split> {
    let Defect { u, s, v, .. } = coupling_defect(x, y)?;
    let n = s.len();
    // N^-1 = S^-1/2 U^T, M^-T = V S^-1/2.
    Ok(Split {
        ninv: Mat::from_fn(n, n, |i, j| u[(j, i)] / s[i].sqrt()),
        mit: Mat::from_fn(n, n, |i, j| v[(i, j)] / s[j].sqrt()),
    })
}

/// The split with a given constant `M` (as `M^-T`): `N = (I - X Y) M^-T`, so
/// `N^-1 = M^T (I - X Y)^-1`. With `Y` and `M` constant over the parameter, `N' M^T = -X' Y`
/// and the rate terms cancel from the controller (Apkarian & Adams, "Advanced gain-scheduling
/// techniques for uncertain systems", IEEE TCST 6, 1998, Sec. III).
pub(super) fn fixed_split(x: &Mat<f64>, y: &Mat<f64>, mit: &Mat<f64>) -> Result<Split> {
    let nm = coupling_defect(x, y)?.nm;
    let mt = lti::matrix::inverse("M^-T of the controller coordinates", mit.as_ref())?;
    let nm_inv = lti::matrix::inverse("I - X Y", nm.as_ref())?;
    Ok(Split {
        ninv: mt * nm_inv,
        mit: mit.clone(),
    })
}

/// SGC 1997 Eq. (29), in the coordinates `split`: `Dk = D^`, `Ck = (C^ - Dk C2 Y) M^-T`,
/// `Bk = N^-1 (B^ - X B2 Dk)`, `Ak = N^-1 (A^ - X A Y - B^ C2 Y - X B2 C^ + X B2 Dk C2 Y) M^-T`.
/// `hat` is `[A^, B^, C^, D^]`.
pub(super) fn recover(
    b: &Blocks,
    x: &Mat<f64>,
    y: &Mat<f64>,
    hat: &[Mat<f64>; 4],
    split: &Split,
) -> Result<StateSpace> {
    let [ah, bh, ch, dh] = hat;
    let (ninv, mit) = (&split.ninv, &split.mit);
    let dk = dh.clone();
    let ck = (ch - &dk * &b.c2 * y) * mit;
    let bk = ninv * (bh - x * &b.b2 * &dk);
    let inner = ah - x * &b.a * y - bh * &b.c2 * y - x * &b.b2 * ch + x * &b.b2 * &dk * &b.c2 * y;
    let ak = ninv * inner * mit;
    Ok(StateSpace::continuous(ak, bk, ck, dk)?)
}
