//! H-infinity synthesis by linear matrix inequalities, solved by the structured
//! interior-point method of `lti::sdp` (clarabel where it stops short, see `crate::sdp`).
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
//! State feedback (one plant or a polytope) is in [`crate::state_feedback`].
//!
//! Conditioning (`condition`): controls, measurements, time and states scaled. The
//! optimal gamma is found
//! first by the projected LMIs (minimise gamma), re-solved in coordinates that balance the
//! previous round's `R` and `S` against each other (`optimal_gamma`; clarabel's own
//! equilibration is off for these SDPs, as it would rescale `R` and `S` again); the controller
//! is then computed at `gamma_opt (1 + suboptimality)` maximising the margin `t` in
//! `[[Y, I], [I, X]] >= t I` under `X, Y <= kappa I`, which keeps `I - X Y` well conditioned.
//! Every controller is certified on the original plant.

//!
//! Polytopes (Apkarian, Gahinet & Becker, "Self-scheduled H-infinity control of linear
//! parameter-varying systems: a design example", Automatica 31, 1995) and parameter grids
//! with a rate bound (Wu, Yang, Packard & Becker 1996) go through `pdl`: the projected LMIs
//! for `X(l), Y` (a constant `X` for a polytope), then at each vertex or grid point the full
//! LMI with `X, Y` fixed for that point's controller variables, recovered with one `M` for
//! all points. With `B2, C2, D12, D21` and `D22 = 0` common to the vertices the polytope's
//! two vertex controllers, in those common state coordinates, interpolate with the plant's
//! polytopic coordinates ([`crate::lpv`]). The full LMI with every variable free
//! (`controller`) stays the LTI route, where it reaches the Riccati optimum within 1e-4 on
//! p1; on the rig's 20-state polytope it returned an unstable vertex controller.

mod condition;
mod controller;
mod gamma;
mod lemma;
mod pdl;
mod settings;

pub(crate) use condition::{condition, uncondition, Conditioned};

use crate::certificate::{certify, Certificate};
use crate::error::{Result, SynthesisError};
use crate::options::{HinfOptions, HinfSynthesis, Method};
use crate::plant::GeneralizedPlant;
use crate::sdp::Backend;
use lti::StateSpace;

/// The LTI controller (one vertex; in the original coordinates, before certification) and
/// the gammas: `(controllers, gamma_opt, gamma_lower, design gamma)`.
fn vertex_controllers(vertices: &[GeneralizedPlant], opts: &HinfOptions) -> Result<(Vec<StateSpace>, f64, f64, f64)> {
    let mut c = condition(vertices)?;
    let (p, d, balanced) = gamma::optimal_gamma(&c.blocks)?;
    c.blocks = balanced;
    let (gamma_opt, gamma_lower) = (p, d.min(p));
    let design = opts.target_gamma.unwrap_or(p * (1.0 + opts.suboptimality.max(1e-6)));
    let infeasible = SynthesisError::InfeasibleGamma {
        requested: design,
        lower: gamma_lower,
        upper: gamma_opt,
    };
    if design < gamma_lower {
        return Err(infeasible);
    }
    let ks = controller::controller_at(&c.blocks, design)?.ok_or(infeasible)?;
    let ks = ks.iter().map(|k| uncondition(&c, k)).collect::<Result<Vec<_>>>()?;
    Ok((ks, gamma_opt, gamma_lower, design))
}

/// What [`rate_bounded_controllers`] returns.
pub(crate) struct RateBounded {
    /// The controllers at the grid points (original coordinates, one state basis).
    pub controllers: Vec<StateSpace>,
    /// Optimal gamma of the parameter-dependent LMIs.
    pub gamma_opt: f64,
    /// Optimal gamma of the polytopic LMIs (one constant `X, Y`) on the same plant.
    pub gamma_polytopic: f64,
    /// Lower end of the polytopic optimum's bracket (its dual objective).
    pub polytopic_lower: f64,
    /// The design gamma.
    pub gamma: f64,
    /// Largest eigenvalue of the rate-bounded bounded real lemma at the returned point,
    /// scaled to a unit diagonal by congruence (negative when it holds).
    pub lemma: f64,
}

/// Rate-bounded parameter-dependent Lyapunov synthesis ([`pdl`]) on the segment between two
/// vertices at grid coordinates `coords` (in `[0, 1]`, increasing, 0 and 1 included), for
/// `|dl/dt| <= rate` (1/s); `rate: None` is the polytopic design (constant `X`, any rate;
/// `coords` then `[0, 1]`, the vertex controllers interpolate).
pub(crate) fn rate_bounded_controllers(
    vertices: &[GeneralizedPlant; 2],
    coords: &[f64],
    rate: Option<f64>,
    opts: &HinfOptions,
) -> Result<RateBounded> {
    let mut c = condition(vertices)?;
    // The polytopic optimum, and its coordinates (R and S balanced) for the grid LMIs.
    let best = gamma::optimal_gamma_round(&c.blocks)?;
    let (gamma_polytopic, polytopic_lower) = (best.primal, best.dual.min(best.primal));
    c.blocks = best.blocks;
    let ends = c
        .blocks
        .iter()
        .map(|b| GeneralizedPlant::from_blocks(b.clone(), lti::TimeDomain::Continuous))
        .collect::<Result<Vec<_>>>()?;
    let mut grid = coords
        .iter()
        .map(|&l| Ok(crate::lpv::interpolate_plant(&ends[0], &ends[1], l)?.blocks()))
        .collect::<Result<Vec<_>>>()?;
    // Time is scaled by omega0 in the conditioned coordinates: dl/dt' = (dl/dt) / omega0.
    let rho = rate.map(|r| r / c.omega0);
    let (gamma_opt, minimal) = match rho {
        // A constant X: the polytopic problem just solved.
        None => (gamma_polytopic, pdl::Lyapunov::constant(best.s, best.r)),
        Some(_) => {
            let what = "H-infinity LMI (parameter-dependent, projected), minimal gamma";
            let infeasible = || SynthesisError::Solver {
                what: what.into(),
                status: "infeasible".into(),
            };
            let gp = pdl::GridProblem {
                grid: &grid,
                coords,
                rho,
            };
            // The structured method first, clarabel when it fails: on the rig's analytic
            // model with its electronics (36 states, 6 points) clarabel's solves take minutes
            // each, the structured method's 11 s (reduced accuracy; 2,665 variables), on the
            // FE model's (40 states) 13 s (a stall accepted as a candidate, `pdl::solved`).
            let (backend, (mut g, mut minimal)) = match pdl::projected(&gp, None, Backend::Structured) {
                Ok(Some(v)) => (Backend::Structured, v),
                _ => (
                    Backend::Clarabel,
                    pdl::projected(&gp, None, Backend::Clarabel)?.ok_or_else(infeasible)?,
                ),
            };
            // The polytopic optimum's coordinates are not this one's (X(l) spans decades
            // more): one contragredient balancing of Y and X at mid-range, kept when it does
            // not make gamma worse; a failed balanced solve keeps the first coordinates.
            // Measured on the rig's analytic model (nominal weights), clarabel: without it
            // gamma_opt 0.8016 (above the polytopic 0.7891) and no strict point at a fixed
            // gamma; with it 0.7849. Not after the structured method: there it moved gamma_opt
            // by 5e-6 relative (bare model, 3 s) and with the electronics stopped "numerical"
            // (29 s).
            let balancing = match backend {
                Backend::Clarabel => gamma::contragredient(&minimal.y, &minimal.x_at(0.5))?,
                Backend::Structured => None,
            };
            if let Some(t) = balancing {
                let balanced = grid
                    .iter()
                    .map(|b| gamma::transform_blocks(b, &t))
                    .collect::<Result<Vec<_>>>()?;
                let bp = pdl::GridProblem {
                    grid: &balanced,
                    coords,
                    rho,
                };
                if let Ok(Some((gb, l))) = pdl::projected(&bp, None, backend) {
                    if gb <= g * (1.0 + 1e-6) {
                        (g, minimal, grid) = (gb, l, balanced);
                    }
                }
            }
            (g, minimal)
        }
    };
    let problem = pdl::GridProblem {
        grid: &grid,
        coords,
        rho,
    };
    let sub = opts.suboptimality.max(1e-6);
    let targets: Vec<f64> = match opts.target_gamma {
        Some(g) => vec![g],
        None => [1.0, 2.0, 4.0].iter().map(|k| gamma_opt * (1.0 + k * sub)).collect(),
    };
    let (design, ks, lemma) = fixed_gamma_design(&problem, &minimal, &targets)?;
    let controllers = ks.iter().map(|k| uncondition(&c, k)).collect::<Result<Vec<_>>>()?;
    Ok(RateBounded {
        controllers,
        gamma_opt,
        gamma_polytopic,
        polytopic_lower,
        gamma: design,
        lemma,
    })
}

/// The fixed-gamma design: at each of `targets` (ascending), with each solver and each cap of
/// [`settings::CAPS`] (the polytope) or [`settings::RATE_CAPS`] (rate-bounded), the
/// fixed-gamma projected program, its grid controllers and the rate-bounded lemma at the
/// returned point; the first whose lemma holds, else of those whose controllers were
/// recovered the one with the smallest lemma residual (reported). A target above the optimum
/// is needed when no strictly feasible point is found close to it (clarabel stops
/// "numerical" near the optimum on the rig's models). Returns `(gamma, controllers in
/// conditioned coordinates, lemma)`.
fn fixed_gamma_design(
    problem: &pdl::GridProblem,
    minimal: &pdl::Lyapunov,
    targets: &[f64],
) -> Result<(f64, Vec<StateSpace>, f64)> {
    // The structured method first, clarabel after it. The polytope's program (constant X):
    // on the rig's analytic model with its electronics (36 states) clarabel takes 60 s per
    // solve and finds no strict point, the structured method one in 6 s. The rate-bounded
    // programs: the same model's take minutes per clarabel solve, 10 s by the structured
    // method (2026-12-25, 2 cores). On S&P Ex. 2.11's constant segment the lemma sits at rounding level with either
    // solver (measured +8.4e-11 at best from the structured minimal-gamma point; -1.9e-11
    // when everything went to clarabel), so its sign there is rounding's; a lemma that does
    // not hold moves on to the next attempt, and the smallest is kept.
    let backends = [Backend::Structured, Backend::Clarabel];
    let caps: &[f64] = match problem.rho {
        None => &settings::CAPS,
        Some(_) => &settings::RATE_CAPS,
    };
    let mut recovered: Option<(f64, Vec<StateSpace>, f64)> = None;
    let mut last = String::from("no strictly feasible point");
    let attempts = targets.iter().flat_map(|&g| {
        backends
            .iter()
            .flat_map(move |&backend| caps.iter().map(move |&cap| (g, cap, backend)))
    });
    for (g, cap, backend) in attempts {
        let fixed = pdl::FixedGamma {
            gamma: g,
            reference: minimal,
            cap,
        };
        let lyap = match pdl::projected(problem, Some(&fixed), backend) {
            Ok(Some((_, l))) => l,
            Ok(None) => continue,
            Err(e) => {
                last = e.to_string();
                continue;
            }
        };
        let attempt = pdl::coordinates(&lyap).and_then(|mit| {
            let ks = pdl::grid_controllers(problem, &lyap, &mit, g)?;
            let lemma = lemma::check_lemma(problem, &lyap, &mit, &ks, g)?;
            Ok((ks, lemma))
        });
        match attempt {
            Ok((ks, lemma)) if lemma < 0.0 => return Ok((g, ks, lemma)),
            Ok((ks, lemma)) => {
                if recovered.as_ref().is_none_or(|r| lemma < r.2) {
                    recovered = Some((g, ks, lemma));
                }
            }
            Err(e) => last = e.to_string(),
        }
    }
    recovered.ok_or_else(|| SynthesisError::Solver {
        what: "H-infinity LMI (parameter-dependent, projected) at a fixed gamma".into(),
        status: format!(
            "{last} at gamma {}",
            targets
                .iter()
                .map(|g| format!("{g:.6e}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    })
}

pub(crate) fn lmi_synthesis(plant: &GeneralizedPlant, opts: &HinfOptions) -> Result<HinfSynthesis> {
    let (ks, gamma_opt, gamma_lower, design) = vertex_controllers(std::slice::from_ref(plant), opts)?;
    let k = ks.into_iter().next().expect("one vertex, one controller");
    let certificate: Certificate = certify(plant, &k, design, opts.certificate_tol)?;
    Ok(HinfSynthesis {
        controller: k,
        gamma_opt,
        gamma_lower,
        gamma: design,
        certificate,
        iterations: 2,
        method: Method::Lmi,
    })
}
