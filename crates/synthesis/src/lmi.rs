//! H-infinity synthesis by linear matrix inequalities, solved by clarabel.
//!
//! Output feedback: the bounded real lemma for the closed loop (Gahinet & Apkarian, "A
//! linear matrix inequality approach to H-infinity control", Int. J. Robust Nonlinear
//! Control 4, 1994) in the linearising change of variables of Scherer, Gahinet & Chilali
//! ("Multiobjective output-feedback control via LMI optimization", IEEE TAC 42, 1997,
//! Sec. IV): variables `X, Y, A^, B^, C^, D^`, one LMI
//! `[[He(AY + B2 C^), *, *, *], [A^ + (A + B2 D^ C2)^T, He(XA + B^ C2), *, *],
//!   [(B1 + B2 D^ D21)^T, (X B1 + B^ D21)^T, -gI, *], [C1 Y + D12 C^, C1 + D12 D^ C2,
//!   D11 + D12 D^ D21, -gI]] < 0` and `[[Y, I], [I, X]] > 0`; no rank assumption on `D12`,
//! `D21` is needed. The controller follows from `N M^T = I - X Y` (SGC Eq. (29)).
//! State feedback: `[[He(AY + B2 W), B1, (C1 Y + D12 W)^T], [*, -gI, D11^T], [*, *, -gI]] < 0`,
//! `Y > 0`, `K = W Y^-1` (Boyd, El Ghaoui, Feron & Balakrishnan, *Linear Matrix Inequalities
//! in System and Control Theory*, SIAM 1994, Sec. 7.5).
//!
//! Conditioning (the AMB plant's time constants span 1 to 3e5 rad/s): controls and
//! measurements are scaled to unit-norm columns of `D12` and rows of `D21`, time
//! is scaled by `omega0` (geometric mean of the extreme pole magnitudes: `s = omega0 s'`,
//! `A' = A / omega0`, `B' = B / sqrt(omega0)`, `C' = C / sqrt(omega0)`, norm unchanged), and
//! the states are balanced (`lti::StateSpace::balance_states`). The optimal gamma is found
//! first by the projected LMIs (minimise gamma), re-solved in coordinates that balance the
//! previous round's `R` and `S` against each other (`optimal_gamma`; clarabel's own
//! equilibration is off for these SDPs, as it would rescale `R` and `S` again); the controller
//! is then computed at `gamma_opt (1 + suboptimality)` maximising the margin `t` in
//! `[[Y, I], [I, X]] >= t I` under `X, Y <= kappa I`, which keeps `I - X Y` well conditioned.
//! Every controller is certified on the original plant.

use crate::certificate::{certify, Certificate};
use crate::error::{Result, SynthesisError};
use crate::options::{HinfOptions, HinfSynthesis, Method};
use crate::plant::{Blocks, GeneralizedPlant};
use crate::sdp::{Lmi, Sdp, Var};
use faer::Scale;
use lti::conic::{ConicOutcome, Inexact};
use lti::connect::{feedback, FeedbackSign};
use lti::matrix::{eye, solve, stack_cols};
use lti::{Mat, StateSpace, TimeDomain};

/// A plant prepared for the LMI solver and the maps back.
struct Conditioned {
    blocks: Blocks,
    /// `D22` in scaled coordinates (loop-shifted back afterwards).
    d22: Mat<f64>,
    omega0: f64,
    u_scale: Vec<f64>,
    y_scale: Vec<f64>,
}

fn condition(plant: &GeneralizedPlant) -> Result<Conditioned> {
    if !plant.system().domain().is_continuous() {
        return Err(SynthesisError::assumption(
            crate::error::Assumption::ContinuousTime,
            "the plant has a sample time",
        ));
    }
    let b = plant.blocks();
    let (n, m1, m2, p1, p2) = b.dims();
    // Unit-norm columns of D12 and rows of D21 (the feedthroughs set the size of u and y in
    // the cost); where a column / row of D is zero (allowed here), of [B2; D12] / [C2, D21].
    let dcol = |j: usize| (0..p1).map(|i| b.d12[(i, j)].powi(2)).sum::<f64>().sqrt();
    let drow = |i: usize| (0..m1).map(|j| b.d21[(i, j)].powi(2)).sum::<f64>().sqrt();
    let colnorm = |j: usize| {
        if dcol(j) > 0.0 {
            dcol(j)
        } else {
            (0..n).map(|i| b.b2[(i, j)].powi(2)).sum::<f64>().sqrt()
        }
    };
    let rownorm = |i: usize| {
        if drow(i) > 0.0 {
            drow(i)
        } else {
            (0..n).map(|j| b.c2[(i, j)].powi(2)).sum::<f64>().sqrt()
        }
    };
    let u_scale: Vec<f64> = (0..m2)
        .map(|j| {
            let c = colnorm(j);
            if c > 0.0 {
                1.0 / c
            } else {
                1.0
            }
        })
        .collect();
    let y_scale: Vec<f64> = (0..p2)
        .map(|i| {
            let r = rownorm(i);
            if r > 0.0 {
                1.0 / r
            } else {
                1.0
            }
        })
        .collect();
    let su = lti::matrix::diag(&u_scale);
    let sy = lti::matrix::diag(&y_scale);
    let mags: Vec<f64> = lti::eig::eigenvalues(b.a.as_ref())?
        .iter()
        .map(|z| z.norm())
        .filter(|&w| w > 0.0)
        .collect();
    let omega0 = if mags.is_empty() {
        1.0
    } else {
        (mags.iter().cloned().fold(f64::INFINITY, f64::min) * mags.iter().cloned().fold(0.0, f64::max)).sqrt()
    };
    let (ka, kb) = (1.0 / omega0, 1.0 / omega0.sqrt());
    let scaled = Blocks {
        a: &b.a * Scale(ka),
        b1: &b.b1 * Scale(kb),
        b2: &b.b2 * &su * Scale(kb),
        c1: &b.c1 * Scale(kb),
        c2: &sy * &b.c2 * Scale(kb),
        d11: b.d11.clone(),
        d12: &b.d12 * &su,
        d21: &sy * &b.d21,
        d22: Mat::zeros(p2, m2),
    };
    let d22 = &sy * &b.d22 * &su;
    let gp = GeneralizedPlant::from_blocks(scaled, TimeDomain::Continuous)?;
    let (bal, _) = gp.system().balance_states()?;
    let blocks = GeneralizedPlant::new(bal, p2, m2)?.blocks();
    Ok(Conditioned {
        blocks,
        d22,
        omega0,
        u_scale,
        y_scale,
    })
}

/// Controller of the conditioned plant back to the original: loop shift for `D22`, time
/// scaling `K(s) = K'(s / omega0)`, control / measurement scalings.
fn uncondition(c: &Conditioned, k: &StateSpace) -> Result<StateSpace> {
    let k = if c.d22.norm_max() == 0.0 {
        k.clone()
    } else {
        feedback(k, &StateSpace::gain(c.d22.clone(), k.domain())?, FeedbackSign::Negative)?
    };
    let (a, b, cc, d) = k.into_parts();
    let w = c.omega0;
    let su = lti::matrix::diag(&c.u_scale);
    let sy = lti::matrix::diag(&c.y_scale);
    Ok(StateSpace::continuous(
        &a * Scale(w),
        &b * &sy * Scale(w.sqrt()),
        &su * &cc * Scale(w.sqrt()),
        &su * &d * &sy,
    )?)
}

/// Variables of the output-feedback LMI.
struct OfVars {
    x: Var,
    y: Var,
    ah: Var,
    bh: Var,
    ch: Var,
    dh: Var,
    gamma: usize,
}

/// Adds the SGC 1997 H-infinity LMI (as `-M - eps I >= 0`) and `[[Y, I], [I, X]] - t I >= 0`.
fn output_feedback_program(b: &Blocks, eps: f64) -> (Sdp, OfVars, Option<usize>) {
    let (n, m1, m2, p1, p2) = b.dims();
    let mut sdp = Sdp::new();
    let v = OfVars {
        x: sdp.sym(n),
        y: sdp.sym(n),
        ah: sdp.full(n, n),
        bh: sdp.full(n, p2),
        ch: sdp.full(m2, n),
        dh: sdp.full(m2, p2),
        gamma: sdp.scalar(),
    };
    let (r0, r1, r2, r3) = (0, n, 2 * n, 2 * n + m1);
    let size = 2 * n + m1 + p1;
    let mut l = Lmi::new(size);
    let k = -1.0; // the PSD matrix is -M
                  // (0,0): A Y + Y A^T + B2 C^ + C^^T B2^T
    l.term((r0, r0), Some(b.a.as_ref()), v.y, None, k, true);
    l.term((r0, r0), Some(b.b2.as_ref()), v.ch, None, k, true);
    // (1,0) = A^ + (A + B2 D^ C2)^T, written as A^ at (1,0) and A + B2 D^ C2 at (0,1).
    l.term((r1, r0), None, v.ah, None, k, true);
    l.constant(r0, r1, b.a.as_ref(), k, true);
    l.term((r0, r1), Some(b.b2.as_ref()), v.dh, Some(b.c2.as_ref()), k, true);
    // (1,1): X A + A^T X + B^ C2 + C2^T B^^T
    l.term((r1, r1), None, v.x, Some(b.a.as_ref()), k, true);
    l.term((r1, r1), None, v.bh, Some(b.c2.as_ref()), k, true);
    // (0,2) = B1 + B2 D^ D21; (1,2) = X B1 + B^ D21
    l.constant(r0, r2, b.b1.as_ref(), k, true);
    l.term((r0, r2), Some(b.b2.as_ref()), v.dh, Some(b.d21.as_ref()), k, true);
    l.term((r1, r2), None, v.x, Some(b.b1.as_ref()), k, true);
    l.term((r1, r2), None, v.bh, Some(b.d21.as_ref()), k, true);
    // (3,0) = C1 Y + D12 C^; (3,1) = C1 + D12 D^ C2; (3,2) = D11 + D12 D^ D21
    l.term((r3, r0), Some(b.c1.as_ref()), v.y, None, k, true);
    l.term((r3, r0), Some(b.d12.as_ref()), v.ch, None, k, true);
    l.constant(r3, r1, b.c1.as_ref(), k, true);
    l.term((r3, r1), Some(b.d12.as_ref()), v.dh, Some(b.c2.as_ref()), k, true);
    l.constant(r3, r2, b.d11.as_ref(), k, true);
    l.term((r3, r2), Some(b.d12.as_ref()), v.dh, Some(b.d21.as_ref()), k, true);
    // -gamma I on (2,2) and (3,3): in -M it is +gamma I.
    l.scalar_identity(r2, m1 + p1, v.gamma, 1.0);
    l.constant(0, 0, eye(size).as_ref(), -eps, false);
    sdp.add(l);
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

/// Orthonormal basis of the null space of `m` (SVD; singular values below `1e-12 sigma_max`
/// count as zero).
fn null_basis(m: &Mat<f64>) -> Result<Mat<f64>> {
    let svd = m.as_ref().svd().map_err(|_| lti::LtiError::Decomposition {
        what: "SVD for a null space".into(),
    })?;
    let s = svd.S().column_vector();
    let smax = if s.nrows() > 0 { s[0] } else { 0.0 };
    let r = (0..s.nrows())
        .filter(|&i| s[i] > 1e-12 * smax.max(f64::MIN_POSITIVE))
        .count();
    let nc = m.ncols();
    Ok(svd.V().submatrix(0, r, nc, nc - r).to_owned())
}

/// Minimal gamma of the conditioned plant from the projected LMIs of Gahinet & Apkarian
/// (1994, Thm 4.3), variables `R (= Y), S (= X)` and gamma only:
/// `N_R^T [[A R + R A^T, R C1^T, B1], [C1 R, -gI, D11], [B1^T, D11^T, -gI]] N_R < 0` with
/// `N_R = diag(ker [B2^T, D12^T], I)`, the dual inequality on `ker [C2, D21]`, and
/// `[[R, I], [I, S]] >= 0`. Eliminating the controller variables removes the free directions
/// that stall an interior-point method near the optimum. Returns `(primal, dual)` objectives.
/// Objectives of one projected-LMI round and whether it converged.
struct Round {
    primal: f64,
    dual: f64,
    converged: bool,
}

fn projected_gamma(b: &Blocks) -> Result<(Round, Mat<f64>, Mat<f64>)> {
    let (n, m1, _, p1, _) = b.dims();
    let mut sdp = Sdp::new();
    // The coordinates are chosen by `optimal_gamma` (contragredient balancing of R and S);
    // clarabel's equilibration rescales R and S unevenly again. Measured on p1: 2.40082 without
    // it, 2.40223 with it (Riccati 2.39982).
    sdp.equilibrate = false;
    let r = sdp.sym(n);
    let s = sdp.sym(n);
    let g = sdp.scalar();
    sdp.c[g] = 1.0;
    // Primal inequality on ker [B2^T, D12^T] (the (x, z) rows), then its dual on ker [C2, D21].
    let nr = null_basis(&stack_cols(b.b2.transpose(), b.d12.transpose()))?;
    let ns = null_basis(&stack_cols(b.c2.as_ref(), b.d21.as_ref()))?;
    for (basis, var, a, bin, cout, d, nin) in [
        (
            &nr,
            r,
            b.a.clone(),
            b.c1.transpose().to_owned(),
            b.b1.clone(),
            b.d11.transpose().to_owned(),
            p1,
        ),
        (
            &ns,
            s,
            b.a.transpose().to_owned(),
            b.b1.clone(),
            b.c1.transpose().to_owned(),
            b.d11.clone(),
            m1,
        ),
    ] {
        // Generic form: N^T [[a V + V a^T, V bin, cout], [bin^T V, -gI, d^T], [cout^T, d, -gI]] N
        // with N = diag(basis, I); basis splits into the state part nx and the nin part nz.
        let k = basis.ncols();
        let nout = cout.ncols();
        let nx = basis.as_ref().subrows(0, n).to_owned();
        let nz = basis.as_ref().subrows(n, nin).to_owned();
        let mut l = Lmi::new(k + nout);
        let nxt_a = nx.transpose() * &a;
        l.term((0, 0), Some(nxt_a.as_ref()), var, Some(nx.as_ref()), -1.0, true);
        let nzt_bint = nz.transpose() * bin.transpose();
        l.term((0, 0), Some(nzt_bint.as_ref()), var, Some(nx.as_ref()), -1.0, true);
        l.scalar_matrix(0, 0, g, (nz.transpose() * &nz).as_ref(), 1.0, false);
        let off = nx.transpose() * &cout + nz.transpose() * d.transpose();
        l.constant(0, k, off.as_ref(), -1.0, true);
        l.scalar_identity(k, nout, g, 1.0);
        sdp.add(l);
    }
    let mut c = Lmi::new(2 * n);
    c.term((0, 0), None, r, None, 1.0, false);
    c.term((n, n), None, s, None, 1.0, false);
    c.constant(n, 0, eye(n).as_ref(), 1.0, true);
    sdp.add(c);
    let what = "H-infinity LMI (projected), minimal gamma";
    let (sol, converged) = match sdp.solve(what)? {
        ConicOutcome::Solved(sol) => (sol, true),
        // Reduced accuracy counts as a converged round: the gamma found is only a target for
        // the controller SDP, whose result is certified independently on the plant.
        ConicOutcome::Inexact {
            solution,
            reason: Inexact::ReducedAccuracy,
        } => (solution, true),
        // Iteration limit or numerical stall: the last iterate still gives coordinates for the
        // next balancing round, but its gamma is not used.
        ConicOutcome::Inexact { solution, .. } => (solution, false),
        other @ ConicOutcome::Infeasible { .. } => {
            return Err(SynthesisError::Solver {
                what: what.into(),
                status: other.status_text(),
            })
        }
    };
    let (rv, sv) = (r.value(&sol.x), s.value(&sol.x));
    Ok((
        Round {
            primal: sol.primal_objective,
            dual: sol.dual_objective,
            converged,
        },
        rv,
        sv,
    ))
}

/// Symmetric eigendecomposition `M = U diag(l) U^T`.
fn sym_eig(m: &Mat<f64>) -> Result<(Vec<f64>, Mat<f64>)> {
    let e = lti::matrix::symmetrize(m.as_ref())
        .as_ref()
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|_| lti::LtiError::Decomposition {
            what: "symmetric eigendecomposition".into(),
        })?;
    let n = m.nrows();
    Ok(((0..n).map(|i| e.S().column_vector()[i]).collect(), e.U().to_owned()))
}

/// Contragredient transformation `T` with `T^T S T = T^-1 R T^-T = Sigma` (diagonal), from
/// `R^1/2 S R^1/2 = W Sigma^2 W^T`: `T = R^1/2 W Sigma^-1/2` (Laub, Heath, Paige & Ward,
/// IEEE TAC 32, 1987, the balancing of two Gramians). `None` unless both are positive
/// definite.
fn contragredient(r: &Mat<f64>, s: &Mat<f64>) -> Result<Option<Mat<f64>>> {
    let n = r.nrows();
    let (lr, ur) = sym_eig(r)?;
    if lr.iter().any(|&v| !(v > 0.0)) {
        return Ok(None);
    }
    let rh = Mat::from_fn(n, n, |i, j| {
        (0..n).map(|k| ur[(i, k)] * lr[k].sqrt() * ur[(j, k)]).sum::<f64>()
    });
    let (l2, w) = sym_eig(&(&rh * s * &rh))?;
    if l2.iter().any(|&v| !(v > 0.0)) {
        return Ok(None);
    }
    Ok(Some(Mat::from_fn(n, n, |i, j| {
        (0..n).map(|k| rh[(i, k)] * w[(k, j)]).sum::<f64>() / l2[j].sqrt().sqrt()
    })))
}

/// The optimal gamma by the projected LMIs, re-solved in the coordinates that balance the
/// previous round's `R` and `S` (at most four rounds, until gamma moves by less than 1e-5).
/// Near the optimum `R` and `S` span many decades on a badly scaled plant and the interior-
/// point method stalls; after one contragredient balancing both are close to the identity.
/// Returns `(primal, dual, blocks in the final coordinates)`.
pub(crate) fn optimal_gamma(b: &Blocks) -> Result<(f64, f64, Blocks)> {
    let mut cur = b.clone();
    // (primal, dual, coordinates) of the best converged round.
    let mut best: Option<(f64, f64, Blocks)> = None;
    let mut first: Option<(f64, f64)> = None;
    for _round in 0..5 {
        let (sol, r, s) = projected_gamma(&cur)?;
        let (p, d) = (sol.primal, sol.dual);
        first.get_or_insert((p, d));
        if sol.converged {
            match &best {
                // Worse than the best round: the last balancing overshot; stop there.
                Some((bp, _, _)) if p >= *bp * (1.0 - 1e-5) => break,
                _ => best = Some((p, d, cur.clone())),
            }
        }
        match contragredient(&r, &s)? {
            Some(t) => cur = transform_blocks(&cur, &t)?,
            None => break,
        }
    }
    match best {
        Some(b) => Ok(b),
        None => {
            let (p, _) = first.expect("one round");
            Err(SynthesisError::Solver {
                what: "H-infinity LMI (projected), minimal gamma".into(),
                status: format!("no round converged (last primal objective {p:.6e})"),
            })
        }
    }
}

/// State transformation `x = T x~` of the blocks.
fn transform_blocks(b: &Blocks, t: &Mat<f64>) -> Result<Blocks> {
    let ti = lti::matrix::inverse("state transformation of the LMI conditioning", t.as_ref())?;
    Ok(Blocks {
        a: &ti * &b.a * t,
        b1: &ti * &b.b1,
        b2: &ti * &b.b2,
        c1: &b.c1 * t,
        c2: &b.c2 * t,
        d11: b.d11.clone(),
        d12: b.d12.clone(),
        d21: b.d21.clone(),
        d22: b.d22.clone(),
    })
}

/// The controller at `gamma` with the conditioning objective; `None` when infeasible.
fn controller_at(b: &Blocks, gamma: f64) -> Result<Option<StateSpace>> {
    let (n, _, _, _, _) = b.dims();
    let (mut sdp, v, t) = output_feedback_program(b, 1e-8);
    let t = t.expect("conditioning variable");
    sdp.c[t] = -1.0;
    sdp.leq(vec![(v.gamma, 1.0)], gamma);
    // X, Y <= kappa I keeps the margin t bounded; kappa = 1e6 in the conditioned
    // coordinates (entries of order one) is far above what a well-posed design needs.
    let kappa = 1e6;
    for var in [v.x, v.y] {
        let mut l = Lmi::new(n);
        l.constant(0, 0, eye(n).as_ref(), kappa, false);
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
    let (ah, bh, ch, dh) = (
        v.ah.value(&sol.x),
        v.bh.value(&sol.x),
        v.ch.value(&sol.x),
        v.dh.value(&sol.x),
    );
    Ok(Some(recover(b, &x, &y, &ah, &bh, &ch, &dh)?))
}

/// SGC 1997 Eq. (29): with `N M^T = I - X Y` split by an SVD (`N = U S^1/2`, `M = V S^1/2`),
/// `Dk = D^`, `Ck = (C^ - Dk C2 Y) M^-T`, `Bk = N^-1 (B^ - X B2 Dk)`,
/// `Ak = N^-1 (A^ - X A Y - B^ C2 Y - X B2 C^ + X B2 Dk C2 Y) M^-T`.
fn recover(
    b: &Blocks,
    x: &Mat<f64>,
    y: &Mat<f64>,
    ah: &Mat<f64>,
    bh: &Mat<f64>,
    ch: &Mat<f64>,
    dh: &Mat<f64>,
) -> Result<StateSpace> {
    let n = b.a.nrows();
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
    // N^-1 = S^-1/2 U^T, M^-T = V S^-1/2.
    let ninv = Mat::from_fn(n, n, |i, j| svd.U()[(j, i)] / s[i].sqrt());
    let mit = Mat::from_fn(n, n, |i, j| svd.V()[(i, j)] / s[j].sqrt());
    let dk = dh.clone();
    let ck = (ch - &dk * &b.c2 * y) * &mit;
    let bk = &ninv * (bh - x * &b.b2 * &dk);
    let inner = ah - x * &b.a * y - bh * &b.c2 * y - x * &b.b2 * ch + x * &b.b2 * &dk * &b.c2 * y;
    let ak = &ninv * inner * &mit;
    Ok(StateSpace::continuous(ak, bk, ck, dk)?)
}

pub(crate) fn lmi_synthesis(plant: &GeneralizedPlant, opts: &HinfOptions) -> Result<HinfSynthesis> {
    let mut c = condition(plant)?;
    let (p, d, balanced) = optimal_gamma(&c.blocks)?;
    c.blocks = balanced;
    let (gamma_opt, gamma_lower, design, iterations) = match opts.target_gamma {
        Some(g) => (p, d.min(p), g, 2),
        None => (p, d.min(p), p * (1.0 + opts.suboptimality.max(1e-6)), 2),
    };
    if design < gamma_lower {
        return Err(SynthesisError::InfeasibleGamma {
            requested: design,
            lower: gamma_lower,
            upper: gamma_opt,
        });
    }
    let k = match controller_at(&c.blocks, design)? {
        Some(k) => k,
        None => {
            return Err(SynthesisError::InfeasibleGamma {
                requested: design,
                lower: gamma_lower,
                upper: gamma_opt,
            })
        }
    };
    let k = uncondition(&c, &k)?;
    let certificate: Certificate = certify(plant, &k, design, opts.certificate_tol)?;
    Ok(HinfSynthesis {
        controller: k,
        gamma_opt,
        gamma_lower,
        gamma: design,
        certificate,
        iterations,
        method: Method::Lmi,
    })
}

/// A certified state-feedback H-infinity gain `u = K x`.
#[derive(Debug, Clone)]
pub struct StateFeedback {
    /// The gain (`m2 x n`), in the plant's own state coordinates.
    pub k: Mat<f64>,
    /// Optimal gamma from the SDP (primal objective).
    pub gamma_opt: f64,
    /// Design gamma.
    pub gamma: f64,
    /// Closed-loop certificate (`A + B2 K`, `B1`, `C1 + D12 K`, `D11`).
    pub certificate: Certificate,
}

/// State-feedback H-infinity by LMI: the measurement blocks of `plant` are ignored (the full
/// state is measured). Designs at `gamma_opt (1 + suboptimality)`.
pub fn state_feedback(plant: &GeneralizedPlant, suboptimality: f64, certificate_tol: f64) -> Result<StateFeedback> {
    if !(0.0..=10.0).contains(&suboptimality) {
        return Err(SynthesisError::invalid("suboptimality", suboptimality, "[0, 10]"));
    }
    let c = condition(plant)?;
    let (bal, tscale) = {
        // Recover the state scaling of the conditioning: re-balance the time-scaled plant.
        let b = plant.blocks();
        let w = c.omega0;
        let scaled = Blocks {
            a: &b.a * Scale(1.0 / w),
            b1: &b.b1 * Scale(1.0 / w.sqrt()),
            b2: &b.b2 * lti::matrix::diag(&c.u_scale) * Scale(1.0 / w.sqrt()),
            c1: &b.c1 * Scale(1.0 / w.sqrt()),
            c2: b.c2.clone(),
            d11: b.d11.clone(),
            d12: &b.d12 * lti::matrix::diag(&c.u_scale),
            d21: b.d21.clone(),
            d22: b.d22.clone(),
        };
        let gp = GeneralizedPlant::from_blocks(scaled, TimeDomain::Continuous)?;
        let (s, d) = gp.system().balance_states()?;
        (GeneralizedPlant::new(s, plant.nmeas(), plant.ncon())?.blocks(), d)
    };
    let (n, m1, m2, p1, _) = bal.dims();
    let solve_at = |gamma: Option<f64>| -> Result<(f64, Mat<f64>)> {
        let mut sdp = Sdp::new();
        let y = sdp.sym(n);
        let w = sdp.full(m2, n);
        let g = sdp.scalar();
        let size = n + m1 + p1;
        let mut l = Lmi::new(size);
        l.term((0, 0), Some(bal.a.as_ref()), y, None, -1.0, true);
        l.term((0, 0), Some(bal.b2.as_ref()), w, None, -1.0, true);
        l.constant(0, n, bal.b1.as_ref(), -1.0, true);
        l.term((n + m1, 0), Some(bal.c1.as_ref()), y, None, -1.0, true);
        l.term((n + m1, 0), Some(bal.d12.as_ref()), w, None, -1.0, true);
        l.constant(n + m1, n, bal.d11.as_ref(), -1.0, true);
        l.scalar_identity(n, m1 + p1, g, 1.0);
        let eps = if gamma.is_some() { 1e-8 } else { 0.0 };
        l.constant(0, 0, eye(size).as_ref(), -eps, false);
        sdp.add(l);
        let mut py = Lmi::new(n);
        py.term((0, 0), None, y, None, 1.0, false);
        py.constant(0, 0, eye(n).as_ref(), -1e-9, false);
        sdp.add(py);
        match gamma {
            None => sdp.c[g] = 1.0,
            Some(gm) => {
                sdp.leq(vec![(g, 1.0)], gm);
                // Among the feasible Y, the most positive one (bounded): max trace Y s.t. Y <= I.
                let mut ub = Lmi::new(n);
                ub.constant(0, 0, eye(n).as_ref(), 1e6, false);
                ub.term((0, 0), None, y, None, -1.0, false);
                sdp.add(ub);
                if let Var::Sym { offset, n } = y {
                    for i in 0..n {
                        sdp.c[offset + i * (i + 1) / 2 + i] = -1.0 / n as f64;
                    }
                }
            }
        }
        let what = "state-feedback H-infinity LMI";
        let sol = match sdp.solve(what)? {
            ConicOutcome::Solved(s) => s,
            // Accepted at reduced accuracy: the gain is certified on the plant below.
            ConicOutcome::Inexact {
                solution,
                reason: Inexact::ReducedAccuracy,
            } => solution,
            other => {
                return Err(SynthesisError::Solver {
                    what: what.into(),
                    status: other.status_text(),
                })
            }
        };
        let yv = y.value(&sol.x);
        let wv = w.value(&sol.x);
        // K = W Y^-1  <=>  Y K^T = W^T.
        let kt = solve("Y of the state-feedback LMI", yv.as_ref(), wv.transpose())?;
        Ok((sol.primal_objective, kt.transpose().to_owned()))
    };
    let (gamma_opt, _) = solve_at(None)?;
    let design = gamma_opt * (1.0 + suboptimality.max(1e-6));
    let (_, kb) = solve_at(Some(design))?;
    // Back to the plant's coordinates: x_bal = D^-1 x, u = Su u~  =>  K = Su K~ D^-1.
    let k = Mat::from_fn(m2, n, |i, j| c.u_scale[i] * kb[(i, j)] / tscale[j]);
    let b = plant.blocks();
    let sf = Blocks {
        a: b.a.clone(),
        b1: b.b1.clone(),
        b2: b.b2.clone(),
        c1: b.c1.clone(),
        c2: eye(n),
        d11: b.d11.clone(),
        d12: b.d12.clone(),
        d21: Mat::zeros(n, m1),
        d22: Mat::zeros(n, m2),
    };
    let sfp = GeneralizedPlant::from_blocks(sf, TimeDomain::Continuous)?;
    let certificate = certify(
        &sfp,
        &StateSpace::gain(k.clone(), TimeDomain::Continuous)?,
        design,
        certificate_tol,
    )?;
    Ok(StateFeedback {
        k,
        gamma_opt,
        gamma: design,
        certificate,
    })
}
