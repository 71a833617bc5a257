//! Conventional gain scheduling (seed Ch. 1 and Ch. 6's point of comparison): an LTI
//! H-infinity controller designed at each point of a parameter grid, the controllers
//! interpolated between neighbouring grid points.
//!
//! Interpolating controller matrices is only meaningful in common state coordinates. The
//! Riccati central controller is observer based (Zhou, Doyle & Glover 1996, Thm 17.1 / Sec.
//! 17.2): its state estimates the state of the plant it was designed on, which
//! [`crate::hinfsyn`] first scales, `x = diag(d) z` (`lti::StateSpace::balance_states`, as
//! SLICOT `TB01ID`; `crate::normalize`). The rotor's plant at every speed is in the same
//! coordinates `x` (only the gyroscopic part of `A` changes), but `d` depends on `A`, so each
//! grid controller is moved to the scaling `d_ref` of the middle grid plant:
//! `r = diag(d / d_ref) z` (powers of two, so exact), `A <- S A S^-1, B <- S B, C <- C S^-1`.
//! Not to the unscaled `x`: its entries span too many decades for the discretisation. Each grid
//! controller is certified on its own plant; in between, and while the parameter moves,
//! nothing is guaranteed ([`crate::lpv::ScheduleMethod::Interpolated`]): that is what the
//! polytopic design adds, and what `crate::lpv::certify_frozen` and the rig's ramps measure.

use crate::certificate::Certificate;
use crate::error::{Result, SynthesisError};
use crate::lpv::{LpvController, ScheduleMethod};
use crate::options::{HinfOptions, Method};
use crate::plant::GeneralizedPlant;
use lti::{Mat, StateSpace};
use rayon::prelude::*;

/// The result of [`interpolated_hinf`].
#[derive(Debug, Clone)]
pub struct InterpolatedSynthesis {
    /// The scheduled controller (one vertex per grid point).
    pub controller: LpvController,
    /// Optimal gamma at each grid point.
    pub gamma_opt: Vec<f64>,
    /// Each grid controller's certificate on its own plant.
    pub certificates: Vec<Certificate>,
}

/// Riccati H-infinity at each of `plants` (at equally spaced points of `range`, at least 2,
/// the same dimensions), scheduled by interpolation. `opts.method` must be Riccati (the LMI
/// controller's coordinates are arbitrary, so its grid controllers could not be mixed).
pub fn interpolated_hinf(
    plants: &[GeneralizedPlant],
    scheduling: &str,
    range: [f64; 2],
    opts: &HinfOptions,
) -> Result<InterpolatedSynthesis> {
    opts.validate()?;
    if plants.len() < 2 {
        return Err(SynthesisError::invalid("grid plants", plants.len(), "at least two"));
    }
    if opts.method != Method::Riccati {
        return Err(SynthesisError::invalid(
            "method",
            format!("{:?}", opts.method),
            "Riccati (observer-based controllers in the plant's coordinates)",
        ));
    }
    let d0 = plants[0].dims();
    for (i, p) in plants.iter().enumerate() {
        if p.dims() != d0 {
            return Err(SynthesisError::DimensionMismatch {
                what: format!("grid plant {} (states, w, u, z, y)", i + 1),
                expected: format!("{d0:?} as grid plant 1"),
                found: format!("{:?}", p.dims()),
            });
        }
    }
    // The grid designs are independent.
    let designs = plants
        .par_iter()
        .map(|p| crate::hinfsyn(p, opts))
        .collect::<Result<Vec<_>>>()?;
    // The scaling hinfsyn applied to each plant (the same deterministic function on the same
    // plant), and the reference.
    let scales = plants
        .iter()
        .map(|p| Ok(p.system().balance_states()?.1))
        .collect::<Result<Vec<_>>>()?;
    let reference = &scales[plants.len() / 2];
    let vertices = designs
        .iter()
        .zip(&scales)
        .map(|(d, sc)| to_reference(&d.controller, sc, reference))
        .collect::<Result<Vec<_>>>()?;
    let gamma = designs.iter().map(|d| d.gamma).fold(0.0, f64::max);
    let gamma_opt_max = designs.iter().map(|d| d.gamma_opt).fold(0.0, f64::max);
    let controller = LpvController {
        scheduling: scheduling.to_string(),
        range,
        vertices,
        method: ScheduleMethod::Interpolated,
        gamma,
        gamma_opt: gamma_opt_max,
        rate_bound: None,
    };
    controller.validate()?;
    Ok(InterpolatedSynthesis {
        controller,
        gamma_opt: designs.iter().map(|d| d.gamma_opt).collect(),
        certificates: designs.into_iter().map(|d| d.certificate).collect(),
    })
}

/// The controller whose state is `z` (`x = diag(scale) z`) in the coordinates `r` of
/// `x = diag(reference) r`: `r = S z`, `S = diag(scale / reference)`.
fn to_reference(k: &StateSpace, scale: &[f64], reference: &[f64]) -> Result<StateSpace> {
    let n = k.order();
    if scale.len() != n || reference.len() != n {
        return Err(SynthesisError::DimensionMismatch {
            what: "grid controller order".into(),
            expected: format!("{} (the plant's)", scale.len()),
            found: n.to_string(),
        });
    }
    let s: Vec<f64> = scale.iter().zip(reference).map(|(a, b)| a / b).collect();
    let (a, b, c) = (k.a(), k.b(), k.c());
    // Rounding residue below the range amb reads (lti::range) is written as zero, so the
    // controller file reads back.
    let flush = lti::range::flush_below_range;
    Ok(StateSpace::continuous(
        flush(&Mat::from_fn(n, n, |i, j| s[i] * a[(i, j)] / s[j])),
        flush(&Mat::from_fn(n, b.ncols(), |i, j| s[i] * b[(i, j)])),
        flush(&Mat::from_fn(c.nrows(), n, |i, j| c[(i, j)] / s[j])),
        flush(&k.d().to_owned()),
    )?)
}
