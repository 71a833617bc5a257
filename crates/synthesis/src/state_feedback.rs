//! State-feedback H-infinity by LMI, for one plant (LTI) or for the vertices of a polytope
//! with one common Lyapunov matrix (quadratic H-infinity performance, Boyd, El Ghaoui, Feron
//! & Balakrishnan, *Linear Matrix Inequalities in System and Control Theory*, SIAM 1994,
//! Sec. 7.5 and 5.1.2): find `Y > 0`, `W` with, at every vertex `i`,
//! `M_i = [[He(A_i Y + B2_i W), B1_i, (C1_i Y + D12_i W)^T], [*, -g I, D11_i^T], [*, *, -g I]] < 0`;
//! the one gain `K = W Y^-1` then keeps `||T_zw|| < g` for every plant in the convex hull
//! (frozen), and for the speed varying arbitrarily fast inside it (one quadratic Lyapunov
//! function `x^T Y^-1 x`). No assumption on `D12`, `D11` is needed.
//!
//! The LMIs solved are the reduced form: the Schur complement of the `-g I` block of `w`
//! turns `M_i < 0` into `[[He(A Y + B2 W) + B1 B1^T / g, (C1 Y + D12 W)^T + B1 D11^T / g],
//! [*, D11 D11^T / g - g I]] < 0`; times `g`, with `Ŷ = g Y`, `Ŵ = g W`, it is
//! `R_i = [[He(A Ŷ + B2 Ŵ) + B1 B1^T, (C1 Ŷ + D12 Ŵ)^T + B1 D11^T], [*, D11 D11^T - g^2 I]] < 0`,
//! linear in `Ŷ`, `Ŵ` and `g^2`, with the same gain `K = Ŵ Ŷ^-1`. Each LMI is `n + p1` instead
//! of `n + m1 + p1` rows (32 instead of 36 on p1: the dense KKT blocks of the interior point
//! method shrink from 666 to 528 rows, and a solve from 0.66 to 0.51 s).
//!
//! Conditioning is done by amb, the same transformation for every vertex so the common `Y`
//! stays common (`crate::lmi::condition`: control scaling, time scaling, state balancing on
//! the vertices' mean), then the states are rescaled by the LQR solution (`optimal_gamma`).
//! Without conditioning a general front end stops at 2.83 on the seed plant whose optimum is
//! 0.75188 (issue 17).

use crate::certificate::{certify, Certificate};
use crate::error::{Result, SynthesisError};
use crate::plant::{Blocks, GeneralizedPlant};
use crate::sdp::{Lmi, Sdp};
use lti::conic::{ConicOutcome, Inexact};
use lti::matrix::{eye, solve};
use lti::{Mat, StateSpace, TimeDomain};

/// A certified state-feedback H-infinity gain `u = K x`, common to all vertices.
#[derive(Debug, Clone)]
pub struct StateFeedback {
    /// The gain (`m2 x n`), in the plants' own state coordinates.
    pub k: Mat<f64>,
    /// Optimal gamma of the (common-Lyapunov) LMIs.
    pub gamma_opt: f64,
    /// Gamma the gain was computed at, `gamma_opt (1 + suboptimality)`.
    pub gamma: f64,
    /// One closed-loop certificate per vertex (`A + B2 K`, `B1`, `C1 + D12 K`, `D11`),
    /// computed on the original plant.
    pub certificates: Vec<Certificate>,
    /// How the gain was obtained.
    pub route: GainRoute,
}

/// How the state-feedback gain is obtained once the optimal gamma is known.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GainRoute {
    /// The gamma-minimising solve's own `W Y^-1` when it certifies within
    /// `gamma_opt (1 + suboptimality)` on every vertex, else a gain solve (the default).
    MinimiserFirst,
    /// Always a second SDP at a fixed gamma with a well-conditioned `Y`.
    GainSolve,
}

impl StateFeedback {
    /// The largest certified closed-loop norm over the vertices.
    pub fn worst_norm(&self) -> f64 {
        self.certificates.iter().map(|c| c.norm).fold(0.0, f64::max)
    }
}

/// Smallest suboptimality used (the gain is computed strictly inside the feasible set).
pub const MIN_SUBOPTIMALITY: f64 = 1e-6;

/// Bound on the Lyapunov variable of the gain solve (`trace Y <= n Y_MAX`), in coordinates centred
/// on the optimum's `Y` (there its eigenvalues are at most O(10)).
const Y_MAX: f64 = 1e3;

fn check_vertices(vertices: &[GeneralizedPlant]) -> Result<()> {
    let first = vertices
        .first()
        .ok_or_else(|| SynthesisError::invalid("vertices", 0, "at least one plant"))?;
    let dims = first.blocks().dims();
    for (i, v) in vertices.iter().enumerate() {
        if !v.system().domain().is_continuous() {
            return Err(SynthesisError::assumption(
                crate::error::Assumption::ContinuousTime,
                format!("vertex {} has a sample time", i + 1),
            ));
        }
        let (n, m1, m2, p1, _) = v.blocks().dims();
        if (n, m1, m2, p1) != (dims.0, dims.1, dims.2, dims.3) {
            return Err(SynthesisError::DimensionMismatch {
                what: format!("vertex {} (states, w, u, z)", i + 1),
                expected: format!("{:?} as vertex 1", (dims.0, dims.1, dims.2, dims.3)),
                found: format!("{:?}", (n, m1, m2, p1)),
            });
        }
    }
    Ok(())
}

/// Gap and feasibility tolerance of the gain solve: at 1e-10 clarabel stops at reduced
/// accuracy on the seed plant after 40-140 iterations.
const SDP_TOL: f64 = 1e-8;

/// Gap and feasibility tolerance of the gamma-minimising solve. Gamma is wanted to 1e-4 or
/// so (it is a square root of the objective, so a relative gap of 1e-7 moves it by 5e-8), and
/// the looser tolerance stops on the central path, further inside the LMIs: on p1 at 1e-8
/// the minimiser's `W Y^-1` gave an unstable loop (`Y` nearly singular), at 1e-7 it is
/// certified within gamma and the gain solve is not needed (29 iterations instead of 36 + 16).
const GAMMA_TOL: f64 = 1e-7;

/// Residual and relative-gap limits for accepting a solve that stopped without progress.
const STALL_TOL: f64 = 1e-7;

/// Whether a stalled solve is good enough: feasible to `STALL_TOL` and, where the objective
/// is the answer (minimising gamma), optimal to it as well; where it only regularises the
/// point (the gain solve at a fixed gamma), feasibility suffices.
fn close_enough(s: &lti::conic::ConicSolution, objective_matters: bool) -> bool {
    let gap = (s.primal_objective - s.dual_objective).abs() / s.primal_objective.abs().max(1.0);
    s.primal_residual <= STALL_TOL && (!objective_matters || (s.dual_residual <= STALL_TOL && gap <= STALL_TOL))
}

/// Solves the vertex LMIs: minimising gamma (`None`), or at a fixed gamma the best
/// conditioned bounded `Y` (max `t` with `t I <= Y`, `trace Y <= n Y_MAX`), which keeps `Y^-1` and the
/// gain moderate.
/// Returns the objective gamma (or the fixed one), `K` and `Y` in the vertices' coordinates.
fn solve_at(vertices: &[Blocks], gamma: Option<f64>) -> Result<(f64, Mat<f64>, Mat<f64>)> {
    let (n, _, m2, p1, _) = vertices[0].dims();
    let mut sdp = Sdp::new();
    sdp.tolerance = if gamma.is_some() { SDP_TOL } else { GAMMA_TOL };
    let y = sdp.sym(n);
    let w = sdp.full(m2, n);
    // g is gamma^2 (the reduced form below is linear in it).
    let g = sdp.scalar();
    let size = n + p1;
    // Strictness margin of the fixed-gamma solve (conditioned coordinates, entries O(1)).
    let eps = if gamma.is_some() { 1e-8 } else { 0.0 };
    for b in vertices {
        // -R >= eps I, R the reduced vertex LMI of the module documentation.
        let mut l = Lmi::new(size);
        l.term((0, 0), Some(b.a.as_ref()), y, None, -1.0, true);
        l.term((0, 0), Some(b.b2.as_ref()), w, None, -1.0, true);
        l.constant(0, 0, (&b.b1 * b.b1.transpose()).as_ref(), -1.0, false);
        l.term((n, 0), Some(b.c1.as_ref()), y, None, -1.0, true);
        l.term((n, 0), Some(b.d12.as_ref()), w, None, -1.0, true);
        l.constant(n, 0, (&b.d11 * b.b1.transpose()).as_ref(), -1.0, true);
        l.constant(n, n, (&b.d11 * b.d11.transpose()).as_ref(), -1.0, false);
        l.scalar_identity(n, p1, g, 1.0);
        l.constant(0, 0, eye(size).as_ref(), -eps, false);
        sdp.add(l);
    }
    // Y >= 0 when minimising gamma; at a fixed gamma Y >= t I, trace Y <= n Y_MAX with the
    // margin t maximised, so that cond(Y) <= n Y_MAX / t and K = W Y^-1 is not spoilt by the
    // solver's residuals in directions where Y is nearly singular.
    let mut py = Lmi::new(n);
    py.term((0, 0), None, y, None, 1.0, false);
    match gamma {
        None => sdp.c[g] = 1.0,
        Some(gm) => {
            let t = sdp.scalar();
            py.scalar_identity(0, n, t, -1.0);
            sdp.leq(vec![(g, 1.0)], gm * gm);
            // trace(Y) <= n Y_MAX bounds every eigenvalue by n Y_MAX: one linear row where
            // `Y <= Y_MAX I` was an n x n PSD block (the gain solve took 35 % longer with it).
            sdp.leq(
                (0..n).filter_map(|i| Some((y.diagonal_index(i)?, 1.0))).collect(),
                n as f64 * Y_MAX,
            );
            sdp.c[t] = -1.0;
        }
    }
    sdp.add(py);
    let what = "state-feedback H-infinity LMI";
    let sol = match sdp.solve(what)? {
        ConicOutcome::Solved(s) => s,
        // Accepted at reduced accuracy, or stopped for lack of progress at a point that is
        // feasible and optimal to tight tolerances: the gain is certified on every vertex
        // afterwards, so an inexact point cannot pass for a good one.
        ConicOutcome::Inexact { solution, reason }
            if reason == Inexact::ReducedAccuracy || close_enough(&solution, gamma.is_none()) =>
        {
            solution
        }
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
    let objective = gamma.unwrap_or_else(|| sol.primal_objective.max(0.0).sqrt());
    Ok((objective, kt.transpose().to_owned(), yv))
}

/// Largest number of gamma-minimising rounds. Measured on p1 (optimum 0.75188, Riccati):
/// 0.75225 after the first (LQR-centred) round in 0.47-0.50 s, 0.751886 after a second one
/// (in coordinates scaled by the first round's `Y`) for 0.36 s more; on the 0 / 1047 rad/s
/// polytope a second round gains nothing. One round meets issue 17's 1e-3 with a factor 2 to
/// spare, at half the time.
const MAX_ROUNDS: usize = 1;
/// Rounds stop when gamma improves by less than this (relative).
const ROUND_TOL: f64 = 1e-5;
/// Diagonal entries of `Y` below this fraction of the largest are lifted to it.
const Y_FLOOR: f64 = 1e-12;

/// The result of the gamma-minimising rounds.
struct Optimum {
    /// Optimal gamma (the best round's).
    gamma: f64,
    /// The best round's gain `W Y^-1`, in the coordinates `x_bal = diag(gain_t) x_r`.
    gain: Mat<f64>,
    /// Scaling of the coordinates `gain` is expressed in.
    gain_t: Vec<f64>,
    /// The vertices in coordinates recentred on the best round's `Y`, for the gain solve.
    recentred: Vec<Blocks>,
    /// Scaling of `recentred` (`x_bal = diag(t) x_r`).
    t: Vec<f64>,
}

/// Minimises gamma, re-solving in coordinates where the previous round's `Y` has a unit
/// diagonal (`x = T x_r`, `T = diag(Y_ii)^(1/2)`) while that still pays ([`MAX_ROUNDS`]).
/// At the optimum `Y` spans many decades on the seed plant (eigenvalues 1e-6 to 1e5 in the
/// balanced coordinates), and the interior point method stops short of the optimum there
/// (0.75502 against 0.75188); in coordinates centred on the LQR solution (round 0) or on a
/// previous round's `Y` it reaches 0.7519. A full `Y^(1/2)` transformation was tried first:
/// it fills `A` with entries up to 1e5 and the next solve fails. The same idea (recentre the
/// Lyapunov variables) is used for output feedback in `crate::lmi::optimal_gamma`.
fn optimal_gamma(vertices: &[Blocks]) -> Result<Optimum> {
    let n = vertices[0].a.nrows();
    // Round 0 in coordinates centred on the LQR solution's inverse (cheap, and close in
    // scale to the optimum's Y): on p1 the first SDP then takes ~20-40 interior-point
    // iterations instead of 142.
    let mut t_total = lqr_scaling(&vertices[0]).unwrap_or_else(|| vec![1.0; n]);
    let mut current: Vec<Blocks> = vertices.iter().map(|b| rescale(b, &t_total)).collect();
    let mut best: Option<(f64, Mat<f64>, Vec<f64>)> = None;
    for _ in 0..MAX_ROUNDS {
        let (g, k, y) = match solve_at(&current, None) {
            Ok(r) => r,
            // A later round that stalls leaves the best earlier one standing.
            Err(_) if best.is_some() => break,
            Err(e) => return Err(e),
        };
        let best_gamma = best.as_ref().map_or(f64::INFINITY, |b| b.0);
        let improved = g < best_gamma * (1.0 - ROUND_TOL);
        if g < best_gamma {
            best = Some((g, k, t_total.clone()));
        }
        if !improved {
            break;
        }
        let Some(t) = diagonal_scaling(&y) else { break };
        current = current.iter().map(|b| rescale(b, &t)).collect();
        for (ti, tt) in t.iter().zip(t_total.iter_mut()) {
            *tt *= ti;
        }
    }
    let (gamma, gain, gain_t) = best.ok_or_else(|| SynthesisError::Solver {
        what: "state-feedback H-infinity LMI".into(),
        status: "no round solved".into(),
    })?;
    Ok(Optimum {
        gamma,
        gain,
        gain_t,
        recentred: current,
        t: t_total,
    })
}

/// `diag(Y_ii)^(1/2)` with small entries lifted ([`Y_FLOOR`]); `None` for a zero diagonal.
fn diagonal_scaling(y: &Mat<f64>) -> Option<Vec<f64>> {
    let n = y.nrows();
    let top = (0..n).map(|i| y[(i, i)]).fold(0.0, f64::max);
    (top > 0.0 && top.is_finite()).then(|| (0..n).map(|i| y[(i, i)].max(top * Y_FLOOR).sqrt()).collect())
}

/// The blocks in coordinates `x = diag(t) x_new`.
fn rescale(b: &Blocks, t: &[f64]) -> Blocks {
    let n = t.len();
    Blocks {
        a: Mat::from_fn(n, n, |i, j| b.a[(i, j)] * t[j] / t[i]),
        b1: Mat::from_fn(n, b.b1.ncols(), |i, j| b.b1[(i, j)] / t[i]),
        b2: Mat::from_fn(n, b.b2.ncols(), |i, j| b.b2[(i, j)] / t[i]),
        c1: Mat::from_fn(b.c1.nrows(), n, |i, j| b.c1[(i, j)] * t[j]),
        ..b.clone()
    }
}

/// The diagonal scaling of `Y_0 = X^-1`, `X` the LQR solution of `A^T X + X A - X B2 R^-1
/// B2^T X + C1^T C1 + q0 I = 0`, `R = D12^T D12 + r0 I` (the small `q0, r0` make the problem
/// well posed when `C1` or `D12` lack rank). `None` when the Riccati equation fails; the
/// rounds then start from the balanced coordinates.
fn lqr_scaling(b: &Blocks) -> Option<Vec<f64>> {
    let n = b.a.nrows();
    let m2 = b.b2.ncols();
    let q = b.c1.transpose() * &b.c1 + eye(n) * faer::Scale(1e-6);
    let r = b.d12.transpose() * &b.d12 + eye(m2) * faer::Scale(1e-6);
    let x = lti::riccati::care(b.a.as_ref(), b.b2.as_ref(), q.as_ref(), r.as_ref())
        .ok()?
        .x;
    let y0 = lti::matrix::inverse("LQR solution", x.as_ref()).ok()?;
    diagonal_scaling(&y0)
}

/// The gain `K_r` found in coordinates `x_c = diag(t) x_r` of the conditioned vertices, as a
/// static controller on the plants' own measurement. The full state is the measurement
/// (`C2 = I`), which the conditioning maps to the diagonal `C2' = diag(c)` of the conditioned
/// states `x_c`; the gain on the conditioned measurement is `K_r T^-1 C2'^-1`, and
/// `uncondition` undoes the control, measurement and time scalings.
fn plant_gain(c: &crate::lmi::Conditioned, kr: &Mat<f64>, t: &[f64]) -> Result<StateSpace> {
    let (m2, n) = (kr.nrows(), kr.ncols());
    let c2 = &c.blocks[0].c2;
    let on_measurement = Mat::from_fn(m2, n, |i, j| kr[(i, j)] / (t[j] * c2[(j, j)]));
    crate::lmi::uncondition(c, &StateSpace::gain(on_measurement, TimeDomain::Continuous)?)
}

/// The closed loop of a vertex under `u = K x` as a generalized plant with the full state
/// measured, for the certificate.
fn full_state_plant(p: &GeneralizedPlant) -> Result<GeneralizedPlant> {
    let b = p.blocks();
    let (n, m1, m2, _, _) = b.dims();
    GeneralizedPlant::from_blocks(
        Blocks {
            c2: eye(n),
            d21: Mat::zeros(n, m1),
            d22: Mat::zeros(n, m2),
            ..b
        },
        TimeDomain::Continuous,
    )
}

/// State-feedback H-infinity on one plant or a polytope (module documentation): the
/// measurement blocks are ignored (the full state is measured). The gain is computed at
/// `gamma_opt (1 + suboptimality)` and certified on every vertex with tolerance
/// `certificate_tol`.
pub fn state_feedback(
    vertices: &[GeneralizedPlant],
    suboptimality: f64,
    certificate_tol: f64,
) -> Result<StateFeedback> {
    state_feedback_by(vertices, suboptimality, certificate_tol, GainRoute::MinimiserFirst)
}

/// [`state_feedback`] with the gain obtained by the given route ([`GainRoute`]).
pub fn state_feedback_by(
    vertices: &[GeneralizedPlant],
    suboptimality: f64,
    certificate_tol: f64,
    route: GainRoute,
) -> Result<StateFeedback> {
    if !(0.0..=10.0).contains(&suboptimality) {
        return Err(SynthesisError::invalid("suboptimality", suboptimality, "[0, 10]"));
    }
    check_vertices(vertices)?;
    let full: Vec<GeneralizedPlant> = vertices.iter().map(full_state_plant).collect::<Result<_>>()?;
    let c = crate::lmi::condition(&full)?;
    let opt = optimal_gamma(&c.blocks)?;
    let gamma_opt = opt.gamma;
    let s = suboptimality.max(MIN_SUBOPTIMALITY);
    let gamma = gamma_opt * (1.0 + s);
    // Fast path: the minimising solve's own gain. The interior point method stops on the
    // central path, strictly inside the LMIs, so `W Y^-1` usually keeps every vertex within
    // gamma_opt (1 + s) (on p1 and the 0 / 1047 rad/s polytope it does, saving the gain
    // solve, about 40 % of the time). It is certified on every vertex like any gain.
    let certified = |kr: &Mat<f64>, t: &[f64]| -> Result<(Mat<f64>, Vec<Certificate>)> {
        let gain = plant_gain(&c, kr, t)?;
        let certificates = full
            .iter()
            .map(|v| certify(v, &gain, gamma, certificate_tol))
            .collect::<Result<Vec<_>>>()?;
        Ok((gain.d().clone(), certificates))
    };
    let fast = match route {
        GainRoute::MinimiserFirst => certified(&opt.gain, &opt.gain_t).ok(),
        GainRoute::GainSolve => None,
    };
    let ((k, certificates), route) = match fast {
        Some(r) => (r, GainRoute::MinimiserFirst),
        None => {
            // The gain solve sits on the boundary of its LMIs (its objective pushes Y's
            // margin until they are tight), so it is solved halfway, at gamma_opt (1 + s / 2):
            // the solver's residuals then cannot lift the certified norm above gamma (on S&P
            // Ex. 2.11 a solve at gamma itself certified 1.5e-4 above it).
            let (_, kr, _) = solve_at(&opt.recentred, Some(gamma_opt * (1.0 + 0.5 * s)))?;
            (certified(&kr, &opt.t)?, GainRoute::GainSolve)
        }
    };
    Ok(StateFeedback {
        k,
        gamma_opt,
        gamma,
        certificates,
        route,
    })
}
