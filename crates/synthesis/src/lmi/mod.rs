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
//! State feedback (one plant or a polytope) is in [`crate::state_feedback`].
//!
//! Conditioning ([`condition`]): controls, measurements, time and states scaled. The
//! optimal gamma is found
//! first by the projected LMIs (minimise gamma), re-solved in coordinates that balance the
//! previous round's `R` and `S` against each other (`optimal_gamma`; clarabel's own
//! equilibration is off for these SDPs, as it would rescale `R` and `S` again); the controller
//! is then computed at `gamma_opt (1 + suboptimality)` maximising the margin `t` in
//! `[[Y, I], [I, X]] >= t I` under `X, Y <= kappa I`, which keeps `I - X Y` well conditioned.
//! Every controller is certified on the original plant.

//!
//! Polytopes (Apkarian, Gahinet & Becker, "Self-scheduled H-infinity control of linear
//! parameter-varying systems: a design example", Automatica 31, 1995): the same LMIs at
//! every vertex with one `X, Y` and the controller variables of each vertex; with `B2, C2,
//! D12, D21` and `D22 = 0` common to the vertices the vertex controllers, in common state
//! coordinates, interpolate with the plant's polytopic coordinates ([`crate::lpv`]).

mod condition;
mod controller;
mod gamma;

pub(crate) use condition::{condition, uncondition, Conditioned};

use crate::certificate::{certify, Certificate};
use crate::error::{Result, SynthesisError};
use crate::options::{HinfOptions, HinfSynthesis, Method};
use crate::plant::GeneralizedPlant;
use lti::StateSpace;

/// Controllers at the vertices (in the original coordinates, before certification) and the
/// gammas: `(controllers, gamma_opt, gamma_lower, design gamma)`.
pub(crate) fn vertex_controllers(
    vertices: &[GeneralizedPlant],
    opts: &HinfOptions,
) -> Result<(Vec<StateSpace>, f64, f64, f64)> {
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
