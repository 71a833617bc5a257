//! The infeasible primal-dual path-following iteration with the HKM direction and Mehrotra's
//! predictor-corrector (Toh, Todd & Tütüncü 1999, SDPT3, Sec. 2-3, in the dual form).
//!
//! Program `min c^T x` s.t. `S_k = F_k(x) >= 0`, `s = h - G x >= 0`; multipliers `L_k >= 0`
//! (matrices) and `l >= 0`. Residuals: `r_d = c - A(L) + G^T l` (stationarity, `A(L)_v =
//! sum_k <F_kv, L_k>`), `R_k = F_k(x) - S_k`, `r_s = h - G x - s`. Newton step with the HKM
//! linearisation `dL = sigma mu S^-1 - L - sym(L dS S^-1)`: the Schur system
//! `(M + G^T D G) dx = A(W) - G^T w - r_d` with `M_vw = tr(F_v L F_w S^-1)`,
//! `W = sigma mu S^-1 - L - sym(L R S^-1)`, `D = diag(l / s)`,
//! `w = sigma mu / s - l - l r_s / s` (plus the second-order terms in the corrector).

use super::dense::{chol_inverse, inner, max_step, max_step_lp, SchurFactor};
use super::ops::{self, mul, mul3};
use super::point::{start, Point};
use super::schur::SchurAssembly;
use super::{IpmSettings, LmiProgram};
use crate::conic::{ConicOutcome, ConicSolution, Inexact, Infeasibility};
use crate::error::Result;
use crate::matrix::{norm_fro, symmetrize};
use crate::Mat;

/// Reduced tolerances for reporting a stalled solve's best iterate as `ReducedAccuracy`:
/// clarabel's for its `AlmostSolved` (relative gap 5e-5, feasibility 1e-4), so that callers
/// accept the same. Measured on p1's projected LMIs: the best iterate stops at a relative gap
/// of 2e-6 to 2e-5, stationarity 4e-7 to 4e-5 (the Schur complement's rounding near the
/// optimum), gamma 1e-6 from the Riccati optimum.
const REDUCED_GAP: f64 = 5e-5;
/// See [`REDUCED_GAP`].
const REDUCED_FEAS: f64 = 1e-4;

/// Most iterative-refinement steps per Schur solve.
const REFINEMENTS: usize = 6;

/// Short-step iterations without halving the best merit before the iteration counts as
/// stalled.
const STALL: u32 = 8;

/// Residuals and measures at a point.
struct Status {
    r_d: Vec<f64>,
    r: Vec<Mat<f64>>,
    r_s: Vec<f64>,
    pobj: f64,
    dobj: f64,
    mu: f64,
    relgap: f64,
    /// Complementarity gap relative to the objectives.
    compgap: f64,
    /// Stationarity residual, relative.
    pinf: f64,
    /// Feasibility of `x`, relative.
    dinf: f64,
}

struct Solver<'a> {
    p: &'a LmiProgram,
    m: usize,
    barrier: f64,
    norm_c: f64,
    norm_data: f64,
}

/// What every iteration reuses: the Schur complement (m x m), its assembly's partial sums
/// and its factorisation.
struct Workspace {
    schur: Mat<f64>,
    assembly: SchurAssembly,
    factor: SchurFactor,
}

impl Solver<'_> {
    fn g_times(&self, x: &[f64]) -> Vec<f64> {
        self.p
            .linear
            .iter()
            .map(|r| r.g.iter().map(|&(v, g)| g * x[v]).sum())
            .collect()
    }

    fn add_gt(&self, y: &[f64], k: f64, out: &mut [f64]) {
        for (r, yi) in self.p.linear.iter().zip(y) {
            for &(v, g) in &r.g {
                out[v] += k * g * yi;
            }
        }
    }

    fn status(&self, pt: &Point) -> Status {
        let p = self.p;
        let mut r_d = p.objective.clone();
        for (b, l) in p.blocks.iter().zip(&pt.l) {
            let mut a = vec![0.0; self.m];
            ops::add_adjoint(b, l, &mut a);
            r_d.iter_mut().zip(&a).for_each(|(r, a)| *r -= a);
        }
        self.add_gt(&pt.ll, 1.0, &mut r_d);
        let r: Vec<Mat<f64>> = p
            .blocks
            .iter()
            .zip(&pt.s)
            .map(|(b, s)| ops::block_value(b, &pt.x) - s)
            .collect();
        let gx = self.g_times(&pt.x);
        let r_s: Vec<f64> = p
            .linear
            .iter()
            .zip(&gx)
            .zip(&pt.sl)
            .map(|((row, g), s)| row.h - g - s)
            .collect();
        let pobj: f64 = p.objective.iter().zip(&pt.x).map(|(c, x)| c * x).sum();
        let dobj = -p
            .blocks
            .iter()
            .zip(&pt.l)
            .map(|(b, l)| inner(&b.constant, l))
            .sum::<f64>()
            - p.linear.iter().zip(&pt.ll).map(|(r, l)| r.h * l).sum::<f64>();
        let gap = pt.l.iter().zip(&pt.s).map(|(l, s)| inner(l, s)).sum::<f64>()
            + pt.ll.iter().zip(&pt.sl).map(|(a, b)| a * b).sum::<f64>();
        let denom = 1.0 + pobj.abs() + dobj.abs();
        let relgap = ((pobj - dobj).abs() / denom).max(gap / denom);
        let norm2 = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
        let rn = (r.iter().map(|m| norm_fro(m.as_ref()).powi(2)).sum::<f64>() + norm2(&r_s).powi(2)).sqrt();
        Status {
            pinf: norm2(&r_d) / (1.0 + self.norm_c),
            dinf: rn / (1.0 + self.norm_data),
            r_d,
            r,
            r_s,
            pobj,
            dobj,
            mu: gap / self.barrier,
            relgap,
            compgap: gap / denom,
        }
    }
}

/// Solves `p` (validated), after merging its terms that share a factor.
pub(super) fn solve(mut p: LmiProgram, settings: &IpmSettings) -> Result<ConicOutcome> {
    for b in &mut p.blocks {
        b.terms = ops::merge_terms(std::mem::take(&mut b.terms));
    }
    let p = &p;
    let m = p.objective.len();
    let norm2 = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
    let norm_data = (p
        .blocks
        .iter()
        .map(|b| norm_fro(b.constant.as_ref()).powi(2))
        .sum::<f64>()
        + p.linear.iter().map(|r| r.h * r.h).sum::<f64>())
    .sqrt();
    let barrier = p.blocks.iter().map(|b| b.constant.nrows()).sum::<usize>() as f64 + p.linear.len() as f64;
    let solver = Solver {
        p,
        m,
        barrier: barrier.max(1.0),
        norm_c: norm2(&p.objective),
        norm_data,
    };
    let mut work = Workspace {
        schur: Mat::zeros(m, m),
        assembly: SchurAssembly::new(&p.blocks, m),
        factor: SchurFactor::new(),
    };
    // AMB_CONIC_TRACE=iterations: one stderr line per iteration (diagnostics only).
    let trace = std::env::var(crate::conic::TRACE_VAR).is_ok_and(|v| v == "iterations");
    let mut pt = start(p);
    let mut last_step = (1.0f64, 1.0f64);
    // The best iterate by the merit max(relative complementarity gap, pinf, dinf), returned
    // when the iteration stalls: near a singular optimum the last iterates only lose accuracy.
    let mut best: Option<(f64, ConicSolution, u32)> = None;
    let mut since_best = 0;
    let mut it = 0;
    let reason = loop {
        let st = solver.status(&pt);
        if trace {
            eprintln!(
                "ipm {it:3} pobj {:.9e} dobj {:.9e} gap {:.2e} comp {:.2e} pinf {:.2e} dinf {:.2e} steps {:.3} {:.3}",
                st.pobj, st.dobj, st.relgap, st.compgap, st.pinf, st.dinf, last_step.0, last_step.1
            );
        }
        let solution = ConicSolution {
            x: pt.x.clone(),
            primal_objective: st.pobj,
            dual_objective: st.dobj,
            primal_residual: st.dinf,
            dual_residual: st.pinf,
            iterations: it,
        };
        if st.relgap <= settings.tol_gap && st.pinf <= settings.tol_feas && st.dinf <= settings.tol_feas {
            return Ok(ConicOutcome::Solved(solution));
        }
        if let Some(kind) = infeasibility(&solver, &pt, &st) {
            return Ok(ConicOutcome::Infeasible { kind, almost: false });
        }
        // Merit: the worst of the three measures against its reduced tolerance.
        let merit = (st.compgap / REDUCED_GAP)
            .max(st.pinf / REDUCED_FEAS)
            .max(st.dinf / REDUCED_FEAS);
        if best.as_ref().is_none_or(|b| merit < 0.5 * b.0) {
            since_best = 0;
        } else if last_step.0.min(last_step.1) < 0.3 {
            // Long steps without halving the merit are progress too (the relative gap of a
            // program whose objectives shrink with the gap stays near one for a while).
            since_best += 1;
        }
        if best.as_ref().is_none_or(|b| merit < b.0) {
            best = Some((merit, solution, it));
        }
        if it >= settings.max_iter {
            break Inexact::MaxIterations;
        }
        // Stalled: steps vanish, or the merit has not halved in STALL short steps.
        if (it > 0 && last_step.0.max(last_step.1) < 1e-9) || since_best >= STALL {
            break Inexact::Numerical;
        }
        match step(&solver, &mut work, &pt, &st) {
            Some((next, steps)) => {
                pt = next;
                last_step = steps;
            }
            None => break Inexact::Numerical,
        }
        it += 1;
    };
    let (merit, mut solution, _) = best.expect("one iterate at least");
    solution.iterations = it;
    Ok(ConicOutcome::Inexact {
        solution,
        reason: if merit <= 1.0 { Inexact::ReducedAccuracy } else { reason },
    })
}

/// An infeasibility certificate at the current point, if the iterates show one: the
/// multipliers' objective `-<L, F0> - l^T h` positive and large against `||A(L) - G^T l||`
/// (no `x` satisfies the constraints), or `c^T x` unbounded below.
fn infeasibility(solver: &Solver<'_>, pt: &Point, st: &Status) -> Option<Infeasibility> {
    let scale: f64 =
        pt.l.iter().map(|l| norm_fro(l.as_ref())).sum::<f64>() + pt.ll.iter().map(|a| a.abs()).sum::<f64>();
    let a_minus: f64 = solver
        .p
        .objective
        .iter()
        .zip(&st.r_d)
        .map(|(c, r)| (c - r) * (c - r))
        .sum::<f64>()
        .sqrt();
    if scale > 1e8 && st.dobj > 0.0 && a_minus <= 1e-8 * st.dobj {
        return Some(Infeasibility::Primal);
    }
    let xn = pt.x.iter().map(|a| a.abs()).fold(0.0, f64::max);
    if xn > 1e12 && st.pobj < -1e10 * (1.0 + solver.norm_c) {
        return Some(Infeasibility::Dual);
    }
    None
}

/// One predictor-corrector step; `None` on a failed factorisation.
fn step(solver: &Solver<'_>, work: &mut Workspace, pt: &Point, st: &Status) -> Option<(Point, (f64, f64))> {
    let p = solver.p;
    let m = solver.m;
    let s_linv: Vec<Mat<f64>> = pt.s.iter().map(chol_inverse).collect::<Option<_>>()?;
    let l_linv: Vec<Mat<f64>> = pt.l.iter().map(chol_inverse).collect::<Option<_>>()?;
    let s_inv: Vec<Mat<f64>> = s_linv.iter().map(|li| mul(li.transpose(), li.as_ref())).collect();
    let schur = &mut work.schur;
    work.assembly.assemble(&p.blocks, &pt.l, &s_inv, schur);
    let d: Vec<f64> = pt.ll.iter().zip(&pt.sl).map(|(l, s)| l / s).collect();
    for (row, dk) in p.linear.iter().zip(&d) {
        for &(v, gv) in &row.g {
            for &(w, gw) in &row.g {
                schur[(v, w)] += dk * gv * gw;
            }
        }
    }
    work.factor.factor(schur);
    let (schur, llt) = (&work.schur, &work.factor);
    let direction = |sigma_mu: f64, corr: Option<&Point>| -> Point {
        let w: Vec<Mat<f64>> = (0..p.blocks.len())
            .map(|k| {
                let (l, si) = (&pt.l[k], &s_inv[k]);
                let mut w = si * faer::Scale(sigma_mu)
                    - l
                    - symmetrize(mul3(l.as_ref(), st.r[k].as_ref(), si.as_ref()).as_ref());
                if let Some(c) = corr {
                    w -= symmetrize(mul3(c.l[k].as_ref(), c.s[k].as_ref(), si.as_ref()).as_ref());
                }
                w
            })
            .collect();
        let wl: Vec<f64> = (0..p.linear.len())
            .map(|i| {
                let (l, s) = (pt.ll[i], pt.sl[i]);
                let mut v = sigma_mu / s - l - l * st.r_s[i] / s;
                if let Some(c) = corr {
                    v -= c.ll[i] * c.sl[i] / s;
                }
                v
            })
            .collect();
        let mut rhs: Vec<f64> = st.r_d.iter().map(|r| -r).collect();
        for (b, wk) in p.blocks.iter().zip(&w) {
            ops::add_adjoint(b, wk, &mut rhs);
        }
        solver.add_gt(&wl, -1.0, &mut rhs);
        let mut dx = rhs.clone();
        llt.solve_in_place(&mut dx);
        // Iterative refinement against the unshifted Schur complement, until the residual
        // is at rounding level or stops falling.
        let bn = rhs.iter().map(|a| a * a).sum::<f64>().sqrt();
        let mut last = f64::INFINITY;
        let mut r = vec![0.0; m];
        for _ in 0..REFINEMENTS {
            r.copy_from_slice(&rhs);
            for (j, &xj) in dx.iter().enumerate() {
                let col = schur
                    .col(j)
                    .try_as_col_major()
                    .expect("an owned matrix's columns are contiguous");
                r.iter_mut().zip(col.as_slice()).for_each(|(ri, a)| *ri -= a * xj);
            }
            let rn = r.iter().map(|a| a * a).sum::<f64>().sqrt();
            if rn <= 1e-14 * bn || rn >= 0.5 * last {
                break;
            }
            last = rn;
            llt.solve_in_place(&mut r);
            dx.iter_mut().zip(&r).for_each(|(x, d)| *x += d);
        }
        let mut ds = Vec::new();
        let mut dl = Vec::new();
        for (k, b) in p.blocks.iter().enumerate() {
            let mut fdx = Mat::zeros(b.constant.nrows(), b.constant.nrows());
            ops::add_linear(b, &dx, &mut fdx);
            dl.push(&w[k] - symmetrize(mul3(pt.l[k].as_ref(), fdx.as_ref(), s_inv[k].as_ref()).as_ref()));
            ds.push(fdx + &st.r[k]);
        }
        let gdx = solver.g_times(&dx);
        let dsl: Vec<f64> = st.r_s.iter().zip(&gdx).map(|(r, g)| r - g).collect();
        let dll: Vec<f64> = (0..p.linear.len())
            .map(|i| wl[i] + pt.ll[i] * st.r_s[i] / pt.sl[i] - pt.ll[i] / pt.sl[i] * dsl[i])
            .collect();
        Point {
            x: dx,
            s: ds,
            l: dl,
            sl: dsl,
            ll: dll,
        }
    };
    let lengths = |dir: &Point| -> (f64, f64) {
        let ap = l_linv
            .iter()
            .zip(&dir.l)
            .map(|(li, d)| max_step(li, d))
            .fold(max_step_lp(&pt.ll, &dir.ll), f64::min);
        let ad = s_linv
            .iter()
            .zip(&dir.s)
            .map(|(li, d)| max_step(li, d))
            .fold(max_step_lp(&pt.sl, &dir.sl), f64::min);
        (ap, ad)
    };
    // Predictor (sigma = 0) and Mehrotra's centring parameter from it.
    let pred = direction(0.0, None);
    let (ap, ad) = lengths(&pred);
    let (ap1, ad1) = (ap.min(1.0), ad.min(1.0));
    let gap_aff = (0..p.blocks.len())
        .map(|k| {
            inner(
                &(&pt.l[k] + &pred.l[k] * faer::Scale(ap1)),
                &(&pt.s[k] + &pred.s[k] * faer::Scale(ad1)),
            )
        })
        .sum::<f64>()
        + (0..p.linear.len())
            .map(|i| (pt.ll[i] + ap1 * pred.ll[i]) * (pt.sl[i] + ad1 * pred.sl[i]))
            .sum::<f64>();
    let ratio = (gap_aff / solver.barrier / st.mu).clamp(0.0, 1.0);
    let expon = 1f64.max(3.0 * ap1.min(ad1).powi(2));
    let sigma = ratio.powf(expon).min(1.0);
    let corr = direction(sigma * st.mu, Some(&pred));
    let (ap, ad) = lengths(&corr);
    let tau = 0.9 + 0.09 * ap1.min(ad1);
    let (ap, ad) = ((tau * ap).min(1.0), (tau * ad).min(1.0));
    let mut next = pt.clone();
    next.x.iter_mut().zip(&corr.x).for_each(|(x, d)| *x += ad * d);
    for k in 0..p.blocks.len() {
        next.s[k] = symmetrize((&pt.s[k] + &corr.s[k] * faer::Scale(ad)).as_ref());
        next.l[k] = symmetrize((&pt.l[k] + &corr.l[k] * faer::Scale(ap)).as_ref());
    }
    next.sl.iter_mut().zip(&corr.sl).for_each(|(x, d)| *x += ad * d);
    next.ll.iter_mut().zip(&corr.ll).for_each(|(x, d)| *x += ap * d);
    Some((next, (ap, ad)))
}
