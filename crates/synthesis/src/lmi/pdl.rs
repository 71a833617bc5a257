//! Parameter-dependent Lyapunov synthesis with a rate bound on a parameter grid (Wu, Yang,
//! Packard & Becker, "Induced L2-norm control for LPV systems with bounded parameter
//! variation rates", Int. J. Robust Nonlinear Control 6, 1996, Thm 3.3, in the projected
//! form of Gahinet & Apkarian 1994), on conditioned blocks.
//!
//! Basis functions: `X(l) = X0 + l X1` (`l in [0, 1]` the range coordinate of the parameter)
//! and `Y` constant. With `Y` constant and the controller coordinates' `M` constant the rate
//! terms cancel from the controller (Apkarian & Adams 1998, Sec. III), so the controller
//! needs the parameter, not its rate; the rate enters the `X` inequality only, as `+ dX/dt`.
//! For `|dl/dt| <= rho` that term, `(dl/dt) X1`, is bounded by `rho Q` with `Q >= X1`,
//! `Q >= -X1` (both signs of the rate in one inequality, so one controller serves both).
//! Inequalities: the dual projected LMI with `X(l_k)` and `+ rho Q` at every grid point `l_k`,
//! the primal one at the two end points (affine in `l` with `Y` constant, so they hold on the
//! whole range), and `[[Y, I], [I, X(l)]] >= 0` at the end points (affine too).
//!
//! The controller at each grid point then follows from the full SGC 1997 LMI with `X(l_k)`,
//! `Y` and `rho Q` fixed (feasible by the projection lemma), its variables the smallest that
//! keep half the projected margin ([`grid_controllers`]); it is recovered with one `M` for
//! all grid points.

use super::controller::{fixed_split, recover};
use super::gamma::{null_bases, projected_forms, sym_eig};
use super::settings::{REGULARIZATIONS, SCALE_ROOM};
use crate::error::{Result, SynthesisError};
use crate::plant::Blocks;
use crate::sdp::{Backend, Lmi, Sdp, Var};
use lti::conic::{ConicOutcome, Inexact};
use lti::matrix::eye;
use lti::{Mat, StateSpace};
use rayon::prelude::*;

/// The Lyapunov variables of a rate-bounded design.
#[derive(Debug, Clone)]
pub(crate) struct Lyapunov {
    /// `X(l) = x0 + l x1`.
    pub x0: Mat<f64>,
    /// See `x0`.
    pub x1: Mat<f64>,
    /// `Y` (constant).
    pub y: Mat<f64>,
    /// `Q >= +-X1`, the bound on the rate term.
    pub q: Mat<f64>,
    /// The margin `t` of the inequalities (0 for the minimal-gamma solution).
    pub margin: f64,
}

impl Lyapunov {
    /// A constant `X` (no rate term).
    pub fn constant(x: Mat<f64>, y: Mat<f64>) -> Self {
        let n = x.nrows();
        Lyapunov {
            x0: x,
            x1: Mat::zeros(n, n),
            y,
            q: Mat::zeros(n, n),
            margin: 0.0,
        }
    }

    /// `X(l)`.
    pub fn x_at(&self, l: f64) -> Mat<f64> {
        &self.x0 + &self.x1 * faer::Scale(l)
    }
}

/// The grid problem: conditioned blocks at the grid coordinates and the rate bound `rho` on
/// `|dl/dt|` in the conditioned time; `None`: a constant `X` (the polytopic design of
/// Apkarian, Gahinet & Becker 1995, any rate).
pub(crate) struct GridProblem<'a> {
    /// Blocks at the grid points (the same `B2, C2, D12, D21`, `D22 = 0`).
    pub grid: &'a [Blocks],
    /// The grid coordinates `l_k`, increasing from 0 to 1.
    pub coords: &'a [f64],
    /// `|dl/dt| <= rho`, or `None` for a constant `X`.
    pub rho: Option<f64>,
}

/// A fixed-gamma program: the gamma, the minimal-gamma solution it starts from and the cap on
/// `X(l), Y` ([`CAPS`](super::settings::CAPS)).
pub(crate) struct FixedGamma<'a> {
    /// The gamma.
    pub gamma: f64,
    /// The minimal-gamma solution.
    pub reference: &'a Lyapunov,
    /// The cap on the bound of `X(l), Y`.
    pub cap: f64,
}

/// The projected inequalities, gamma minimised (`fixed: None`) or fixed: then the margin
/// `t` on every inequality is maximised with `X(l), Y <= kappa I`, `kappa` [`SCALE_ROOM`]
/// times the largest eigenvalue of the minimal-gamma solution's, at most the cap. Solved by
/// `backend` alone (the structured method without clarabel's re-solve: the caller chooses the
/// order; clarabel with the regularisations of [`REGULARIZATIONS`]). Returns `(gamma,
/// Lyapunov)`; `None` when infeasible.
pub(crate) fn projected(
    p: &GridProblem,
    fixed: Option<&FixedGamma>,
    backend: Backend,
) -> Result<Option<(f64, Lyapunov)>> {
    if backend == Backend::Structured {
        return projected_with(p, fixed, backend, REGULARIZATIONS[0]);
    }
    let mut outcome = Ok(None);
    for reg in REGULARIZATIONS {
        outcome = projected_with(p, fixed, backend, reg);
        if matches!(outcome, Ok(Some(_))) {
            break;
        }
    }
    outcome
}

fn projected_with(
    p: &GridProblem,
    fixed: Option<&FixedGamma>,
    backend: Backend,
    regularization: f64,
) -> Result<Option<(f64, Lyapunov)>> {
    let gamma = fixed.map(|f| f.gamma);
    let n = p.grid[0].a.nrows();
    let mut sdp = Sdp::new();
    sdp.backend = backend;
    sdp.fallback = false;
    // Coordinates chosen by the caller (balanced on the polytopic optimum), as for the
    // polytopic LMIs (crate::lmi::gamma).
    sdp.equilibrate = false;
    sdp.regularization = regularization;
    // X(l) = (1 - l) X(0) + l X(1): the end-point basis (X0 + l X1 in `Lyapunov`), whose
    // coefficients stay in [0, 1] and whose variables are each bounded below by a coupling
    // inequality (the first-iteration stops seen on the rig's models were cured by the
    // regularisation of REGULARIZATIONS, not by the basis).
    let xa = sdp.sym(n);
    let (xb, y) = match p.rho {
        Some(_) => (sdp.sym(n), sdp.sym(n)),
        None => (xa, sdp.sym(n)),
    };
    let q = p.rho.map(|_| sdp.sym(n));
    let g = sdp.scalar();
    let margin = match gamma {
        None => {
            sdp.c[g] = 1.0;
            None
        }
        Some(gd) => {
            sdp.leq(vec![(g, 1.0)], gd);
            let t = sdp.scalar();
            sdp.c[t] = -1.0;
            Some(t)
        }
    };
    // Q is only bounded below (Q >= +-X1) and enters the X inequalities projected on their
    // null space: its other directions are free, an unbounded optimal face that stalls the
    // interior-point method. A trace weight 1e-8 (gamma is of order one) pins them.
    for i in 0..n {
        if let Some(d) = q.and_then(|q| q.diagonal_index(i)) {
            sdp.c[d] = 1e-8;
        }
    }
    let (nr, ns) = null_bases(&p.grid[0])?;
    let last = p.grid.len() - 1;
    for (k, (b, &l)) in p.grid.iter().zip(p.coords).enumerate() {
        let [primal, dual] = projected_forms(b, &nr, &ns);
        let rate = q.zip(p.rho);
        let x = if rate.is_some() {
            vec![(xa, 1.0 - l), (xb, l)]
        } else {
            vec![(xa, 1.0)]
        };
        sdp.add(dual.lmi(&x, rate, g, margin));
        if k == 0 || k == last {
            sdp.add(primal.lmi(&[(y, 1.0)], None, g, margin));
            sdp.add(coupling(n, y, if k == 0 { xa } else { xb }, margin));
        }
    }
    // Q - X1 >= 0 and Q + X1 >= 0, X1 = X(1) - X(0).
    for sign in [-1.0, 1.0] {
        let Some(q) = q else { break };
        let mut c = Lmi::new(n);
        c.term((0, 0), None, q, None, 1.0, false);
        c.term((0, 0), None, xb, None, sign, false);
        c.term((0, 0), None, xa, None, -sign, false);
        sdp.add(c);
    }
    if let Some(&FixedGamma { reference, cap, .. }) = fixed {
        let largest = |m: &Mat<f64>| -> Result<f64> { Ok(sym_eig(m)?.0.into_iter().fold(0.0, f64::max)) };
        let kappa = (SCALE_ROOM
            * largest(&reference.y)?
                .max(largest(&reference.x_at(0.0))?)
                .max(largest(&reference.x_at(1.0))?))
        .min(cap);
        // Y, X(0) and X(1) (X(l) is affine: below kappa I on the whole range).
        for vs in [vec![(y, 1.0)], vec![(xa, 1.0)], vec![(xb, 1.0)]] {
            let mut l = Lmi::new(n);
            l.constant(0, 0, eye(n).as_ref(), kappa, false);
            for (v, c) in vs {
                l.term((0, 0), None, v, None, -c, false);
            }
            sdp.add(l);
        }
    }
    let what = "H-infinity LMI (parameter-dependent, projected)";
    // Any point with small residuals is a candidate: at a fixed gamma its margin is checked
    // here, and the lemma and the certificates after the controllers are recovered; a
    // minimal gamma from it is only the target of the fixed-gamma program (infeasible
    // there if it was too optimistic).
    let candidates = match fixed {
        None => Candidates::MinimalGamma,
        Some(_) => Candidates::Strict,
    };
    let Some(sol) = solved(&sdp, what, candidates)? else {
        return Ok(None);
    };
    let (x0, x1) = (xa.value(&sol.x), xb.value(&sol.x));
    let lyap = Lyapunov {
        x1: &x1 - &x0,
        x0,
        y: y.value(&sol.x),
        q: q.map_or_else(|| Mat::zeros(n, n), |q| q.value(&sol.x)),
        margin: margin.map_or(0.0, |t| sol.x[t]),
    };
    if let Some(t) = margin {
        if !(sol.x[t] > 0.0) {
            return Ok(None);
        }
    }
    Ok(Some((gamma.unwrap_or(sol.primal_objective), lyap)))
}

/// `[[Y, I], [I, X]] - t I >= 0`.
fn coupling(n: usize, y: Var, x: Var, margin: Option<usize>) -> Lmi {
    let mut c = Lmi::new(2 * n);
    c.term((0, 0), None, y, None, 1.0, false);
    c.term((n, n), None, x, None, 1.0, false);
    c.constant(n, 0, eye(n).as_ref(), 1.0, true);
    if let Some(t) = margin {
        c.scalar_identity(0, 2 * n, t, -1.0);
    }
    c
}

/// The full SGC 1997 LMI of one grid point with `X`, `Y` and the rate term `R` (added to the
/// `X A + A^T X` block) fixed, as `-M - s I >= 0`; variables `A^, B^, C^, D^`, the margin `s`
/// and `b >= |entries of A^, B^, C^, D^|`.
struct ControllerProgram {
    sdp: Sdp,
    hats: [Var; 4],
    margin: usize,
    bound: usize,
}

fn controller_program(b: &Blocks, x: &Mat<f64>, y: &Mat<f64>, rate: &Mat<f64>, gamma: f64) -> ControllerProgram {
    let (n, m1, m2, p1, p2) = b.dims();
    let mut sdp = Sdp::new();
    let (ah, bh, ch, dh) = (sdp.full(n, n), sdp.full(n, p2), sdp.full(m2, n), sdp.full(m2, p2));
    let s = sdp.scalar();
    let bound = sdp.scalar();
    for v in [ah, bh, ch, dh] {
        sdp.bound_entries(v, bound);
    }
    let (r0, r1, r2, r3) = (0, n, 2 * n, 2 * n + m1);
    let size = 2 * n + m1 + p1;
    // The constant part of M.
    let mut m0 = Mat::<f64>::zeros(size, size);
    let mut put = |r: usize, c: usize, v: &Mat<f64>, mirror: bool| {
        lti::matrix::add_block(&mut m0, r, c, v.as_ref());
        if mirror {
            lti::matrix::add_block(&mut m0, c, r, v.transpose());
        }
    };
    let ay = &b.a * y;
    put(r0, r0, &(&ay + ay.transpose()), false);
    put(r0, r1, &b.a, true);
    let xa = x * &b.a;
    put(r1, r1, &(&xa + xa.transpose() + rate), false);
    put(r0, r2, &b.b1, true);
    put(r1, r2, &(x * &b.b1), true);
    put(r3, r0, &(&b.c1 * y), true);
    put(r3, r1, &b.c1, true);
    put(r3, r2, &b.d11, true);
    put(r2, r2, &(eye(m1 + p1) * faer::Scale(-gamma)), false);
    let mut l = Lmi::new(size);
    let k = -1.0;
    l.constant(0, 0, m0.as_ref(), k, false);
    l.term((r0, r0), Some(b.b2.as_ref()), ch, None, k, true);
    l.term((r1, r0), None, ah, None, k, true);
    l.term((r0, r1), Some(b.b2.as_ref()), dh, Some(b.c2.as_ref()), k, true);
    l.term((r1, r1), None, bh, Some(b.c2.as_ref()), k, true);
    l.term((r0, r2), Some(b.b2.as_ref()), dh, Some(b.d21.as_ref()), k, true);
    l.term((r1, r2), None, bh, Some(b.d21.as_ref()), k, true);
    l.term((r3, r0), Some(b.d12.as_ref()), ch, None, k, true);
    l.term((r3, r1), Some(b.d12.as_ref()), dh, Some(b.c2.as_ref()), k, true);
    l.term((r3, r2), Some(b.d12.as_ref()), dh, Some(b.d21.as_ref()), k, true);
    l.scalar_identity(0, size, s, -1.0);
    sdp.add(l);
    ControllerProgram {
        sdp,
        hats: [ah, bh, ch, dh],
        margin: s,
        bound,
    }
}

/// Largest primal and dual residual of an inexact stop whose point is still used as a
/// candidate (measured on the rig's models: clarabel stops "numerical" at 1e-10 residuals
/// near the optimum of the fixed-gamma programs).
const CANDIDATE_RESIDUAL: f64 = 1e-7;

/// Largest dual residual and relative objective gap of an inexact minimal-gamma stop whose
/// primal point (residual below [`CANDIDATE_RESIDUAL`]) is used: its gamma is an upper
/// estimate of the optimum, only the target of the fixed-gamma program, which checks it.
/// clarabel's reduced feasibility tolerance and ten times its reduced gap. Measured on the
/// rig's FE model with its electronics (40 states, 6 points): the structured method's best
/// iterate has primal residual 3e-9, dual 6e-6, gap 1.4e-4 (0.84746 against 0.84732), then
/// stalls; without this, clarabel took minutes on the same program.
const MINIMAL_DUAL: f64 = 1e-4;
/// See [`MINIMAL_DUAL`].
const MINIMAL_GAP: f64 = 5e-4;

/// Which inexact stops [`solved`] uses (their points are checked by the caller).
#[derive(Debug, Clone, Copy)]
enum Candidates {
    /// Primal and dual residuals below [`CANDIDATE_RESIDUAL`].
    Strict,
    /// Also a minimal-gamma point within [`MINIMAL_DUAL`] and [`MINIMAL_GAP`].
    MinimalGamma,
}

/// The solution of `sdp`: solved, reduced accuracy or an inexact stop accepted by
/// `candidates`; `None` when infeasible.
fn solved(sdp: &Sdp, what: &str, candidates: Candidates) -> Result<Option<lti::conic::ConicSolution>> {
    let near = |s: &lti::conic::ConicSolution| {
        let gap = (s.primal_objective - s.dual_objective).abs() / s.primal_objective.abs().max(1.0);
        s.primal_residual <= CANDIDATE_RESIDUAL
            && match candidates {
                Candidates::Strict => s.dual_residual <= CANDIDATE_RESIDUAL,
                Candidates::MinimalGamma => s.dual_residual <= MINIMAL_DUAL && gap <= MINIMAL_GAP,
            }
    };
    match sdp.solve(what)? {
        ConicOutcome::Solved(sol) => Ok(Some(sol)),
        ConicOutcome::Inexact {
            solution,
            reason: Inexact::ReducedAccuracy,
        } => Ok(Some(solution)),
        ConicOutcome::Inexact { solution, .. } if near(&solution) => Ok(Some(solution)),
        ConicOutcome::Infeasible { .. } => Ok(None),
        other => Err(SynthesisError::Solver {
            what: what.into(),
            status: other.status_text(),
        }),
    }
}

/// The controller coordinates shared by every grid point, `M^-T`: the balanced split of
/// `I - X Y` at mid-range.
pub(crate) fn coordinates(lyap: &Lyapunov) -> Result<Mat<f64>> {
    Ok(super::controller::svd_split(&lyap.x_at(0.5), &lyap.y)?.mit)
}

/// The controllers at the grid points (conditioned coordinates `mit`, [`coordinates`]) for the
/// Lyapunov variables `lyap` at `gamma`: at each grid point the smallest controller variables
/// (largest entry) with the margin `s >= t / 2` (`t` the projected inequalities' margin),
/// `t / 20` and `t / 200` when that is out of reach. Maximising `s` itself is ill-posed: the
/// largest margin is often approached only as the controller variables grow without bound,
/// and the interior-point method stalls (measured on a levitated mass: "numerical" stops).
pub(crate) fn grid_controllers(
    p: &GridProblem,
    lyap: &Lyapunov,
    mit: &Mat<f64>,
    gamma: f64,
) -> Result<Vec<StateSpace>> {
    let rate = &lyap.q * faer::Scale(p.rho.unwrap_or(0.0));
    p.grid
        .par_iter()
        .zip(p.coords)
        .map(|(b, &l)| {
            let x = lyap.x_at(l);
            let what = "H-infinity LMI (parameter-dependent), controller at a grid point";
            let mut last = String::new();
            let tries = [0.5, 0.05, 0.005]
                .into_iter()
                .flat_map(|f| REGULARIZATIONS.map(|r| (f, r)));
            for (fraction, reg) in tries {
                let mut cp = controller_program(b, &x, &lyap.y, &rate, gamma);
                cp.sdp.regularization = reg;
                cp.sdp.c[cp.bound] = 1.0;
                cp.sdp.leq(vec![(cp.margin, -1.0)], -fraction * lyap.margin);
                match solved(&cp.sdp, what, Candidates::Strict) {
                    Ok(Some(sol)) => {
                        let hat = cp.hats.map(|v| v.value(&sol.x));
                        let split = fixed_split(&x, &lyap.y, mit)?;
                        return recover(b, &x, &lyap.y, &hat, &split);
                    }
                    Ok(None) => last = "infeasible".into(),
                    Err(e) => last = e.to_string(),
                }
            }
            Err(SynthesisError::CertificateFailed {
                reason: format!("{what} at l = {l:.4}: no strict solution ({last})"),
            })
        })
        .collect()
}
