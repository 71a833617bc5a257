//! Rate-bounded LPV H-infinity synthesis with a parameter-dependent Lyapunov function on a
//! grid of the parameter (seed Ch. 6; Wu, Yang, Packard & Becker, "Induced L2-norm control
//! for LPV systems with bounded parameter variation rates", Int. J. Robust Nonlinear Control
//! 6, 1996).
//!
//! The plant is affine in `p in [p_min, p_max]` as for the polytopic design
//! ([`crate::lpv`]), `l = (p - p_min) / (p_max - p_min)`. Basis functions: `X(p) = X0 + l X1`
//! and `Y` constant, which keeps the controller free of `dp/dt`; the rate bound
//! `|dp/dt| <= nu` enters the `X` inequality (`crate::lmi::pdl`). At each of `points`
//! equally spaced grid speeds the controller is recovered in one state basis; between grid
//! points the rig interpolates the neighbours' matrices, as for every [`LpvController`].
//!
//! What is guaranteed: at every grid point the closed loop satisfies the rate-bounded bounded
//! real lemma with `||z|| < gamma ||w||` for parameter trajectories with `|dp/dt| <= nu`
//! (checked at the returned point, [`PdlSynthesis::lemma_residual`]), and each frozen grid
//! loop is certified on its plant. Between grid points nothing is proven:
//! [`crate::lpv::certify_frozen`] checks the interpolated controller at frozen speeds. With
//! `nu = 0` the rate term vanishes (frozen parameters, `X` affine in `l`); as `nu` grows,
//! `X1` costs more and the design tends to a constant `X`. The polytopic optimum
//! ([`PdlSynthesis::gamma_polytopic`], constant `X`, any rate) is a feasible point of these
//! LMIs (`X1 = Q = 0`), so it bounds this design's optimum from above.

use crate::certificate::{certify, Certificate};
use crate::error::{Result, SynthesisError};
use crate::lpv::{check_polytope, interpolate_plant, LpvController, ScheduleMethod};
use crate::options::HinfOptions;
use crate::plant::GeneralizedPlant;

/// Grid points of a rate-bounded design by default (issue 17: at least 6).
pub const DEFAULT_POINTS: usize = 6;

/// The result of [`pdl_hinf`].
#[derive(Debug, Clone)]
pub struct PdlSynthesis {
    /// The scheduled controller (`points` grid controllers, `method: pdl`, the rate bound).
    pub controller: LpvController,
    /// Optimal gamma of the polytopic LMIs (constant `X, Y`, any rate) on the same plant, in
    /// the same coordinates: the comparison the rate bound buys.
    pub gamma_polytopic: f64,
    /// Largest eigenvalue of the rate-bounded bounded real lemma over the grid points and
    /// both signs of the rate, at the returned Lyapunov function and controllers, after a
    /// diagonal congruence scaling to a unit diagonal (negative: the lemma holds).
    pub lemma_residual: f64,
    /// Each grid controller's certificate on its grid plant.
    pub certificates: Vec<Certificate>,
}

/// Rate-bounded LPV H-infinity synthesis on the segment between `vertices` (the plant at
/// the two ends of `range`) at `points >= 2` equally spaced grid points for
/// `|dp/dt| <= rate_bound` (parameter units per second; module documentation).
pub fn pdl_hinf(
    vertices: &[GeneralizedPlant; 2],
    scheduling: &str,
    range: [f64; 2],
    rate_bound: f64,
    points: usize,
    opts: &HinfOptions,
) -> Result<PdlSynthesis> {
    opts.validate()?;
    check_polytope(vertices)?;
    if points < 2 {
        return Err(SynthesisError::invalid("grid points", points, ">= 2"));
    }
    if !(rate_bound.is_finite() && rate_bound >= 0.0) {
        return Err(SynthesisError::invalid("rate bound", rate_bound, "finite, >= 0"));
    }
    let [lo, hi] = range;
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Err(SynthesisError::invalid(
            "range",
            format!("[{lo}, {hi}]"),
            "finite, p_min < p_max",
        ));
    }
    let coords: Vec<f64> = (0..points).map(|i| i as f64 / (points - 1) as f64).collect();
    let r = crate::lmi::rate_bounded_controllers(vertices, &coords, Some(rate_bound / (hi - lo)), opts)?;
    let certificates = r
        .controllers
        .iter()
        .zip(&coords)
        .map(|(k, &l)| {
            certify(
                &interpolate_plant(&vertices[0], &vertices[1], l)?,
                k,
                r.gamma,
                opts.certificate_tol,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    let controller = LpvController {
        scheduling: scheduling.to_string(),
        range,
        vertices: r.controllers,
        method: ScheduleMethod::Pdl,
        gamma: r.gamma,
        gamma_opt: r.gamma_opt,
        rate_bound: Some(rate_bound),
    };
    controller.validate()?;
    Ok(PdlSynthesis {
        controller,
        gamma_polytopic: r.gamma_polytopic,
        lemma_residual: r.lemma,
        certificates,
    })
}
