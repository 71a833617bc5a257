//! Polytopic LPV H-infinity synthesis over one scheduling parameter (seed Ch. 6; Apkarian,
//! Gahinet & Becker, "Self-scheduled H-infinity control of linear parameter-varying
//! systems: a design example", Automatica 31(9), 1995, Sec. 3-4).
//!
//! The plant is affine in the parameter `p in [p_min, p_max]` (for the rotor, the speed
//! enters only through the gyroscopic term), so it is the convex combination of its two end
//! points, `P(p) = (1 - l) P_0 + l P_1`, `l = (p - p_min) / (p_max - p_min)`. One pair of
//! Lyapunov variables `X, Y` for both vertices and a controller per vertex
//! ([`crate::lmi`]); the scheduled controller is `K(p) = (1 - l) K_0 + l K_1` (its four
//! matrices interpolated in common state coordinates). With `B2, C2, D12, D21` independent of
//! `p` and `D22 = 0` this keeps `||z|| < gamma ||w||` for every frozen `p` and for `p(t)`
//! varying arbitrarily fast inside the range (the common quadratic Lyapunov function), which
//! [`certify_frozen`] checks independently at frozen speeds.

use crate::certificate::{certify, Certificate, CERTIFICATE_TOL};
use crate::error::{Result, SynthesisError};
use crate::options::HinfOptions;
use crate::plant::{Blocks, GeneralizedPlant};
use faer::Scale;
use lti::{Mat, StateSpace, TimeDomain};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The convex combination `(1 - l) a + l b` of two plants with the same dimensions.
pub fn interpolate_plant(a: &GeneralizedPlant, b: &GeneralizedPlant, l: f64) -> Result<GeneralizedPlant> {
    check_coordinate(l)?;
    same_dims(&[a.clone(), b.clone()])?;
    let (x, y) = (a.blocks(), b.blocks());
    let mix = |p: &Mat<f64>, q: &Mat<f64>| p * Scale(1.0 - l) + q * Scale(l);
    GeneralizedPlant::from_blocks(
        Blocks {
            a: mix(&x.a, &y.a),
            b1: mix(&x.b1, &y.b1),
            b2: mix(&x.b2, &y.b2),
            c1: mix(&x.c1, &y.c1),
            c2: mix(&x.c2, &y.c2),
            d11: mix(&x.d11, &y.d11),
            d12: mix(&x.d12, &y.d12),
            d21: mix(&x.d21, &y.d21),
            d22: mix(&x.d22, &y.d22),
        },
        TimeDomain::Continuous,
    )
}

fn check_coordinate(l: f64) -> Result<()> {
    if !(0.0..=1.0).contains(&l) {
        return Err(SynthesisError::invalid("polytopic coordinate", l, "[0, 1]"));
    }
    Ok(())
}

fn same_dims(vertices: &[GeneralizedPlant]) -> Result<()> {
    let d0 = vertices[0].dims();
    for (i, v) in vertices.iter().enumerate().skip(1) {
        if v.dims() != d0 {
            return Err(SynthesisError::DimensionMismatch {
                what: format!("vertex {} (states, w, u, z, y)", i + 1),
                expected: format!("{d0:?} as vertex 1"),
                found: format!("{:?}", v.dims()),
            });
        }
    }
    Ok(())
}

/// Checks what the polytopic synthesis assumes of its vertices: continuous time, equal
/// dimensions, the same `B2, C2, D12, D21`, and `D22 = 0`.
pub fn check_polytope(vertices: &[GeneralizedPlant]) -> Result<()> {
    if vertices.is_empty() {
        return Err(SynthesisError::invalid("vertices", 0, "at least one plant"));
    }
    same_dims(vertices)?;
    let b0 = vertices[0].blocks();
    let differs = |p: &Mat<f64>, q: &Mat<f64>| {
        let scale = p.norm_max().max(q.norm_max()).max(f64::MIN_POSITIVE);
        (p - q).norm_max() > 1e-12 * scale
    };
    for (i, v) in vertices.iter().enumerate() {
        let b = v.blocks();
        for (name, p, q) in [
            ("B2", &b.b2, &b0.b2),
            ("C2", &b.c2, &b0.c2),
            ("D12", &b.d12, &b0.d12),
            ("D21", &b.d21, &b0.d21),
        ] {
            if differs(p, q) {
                return Err(SynthesisError::invalid(
                    format!("vertex {} {name}", i + 1),
                    "differs from vertex 1",
                    "the same at every vertex (only A, B1, C1, D11 may depend on the parameter)",
                ));
            }
        }
        if b.d22.norm_max() != 0.0 {
            return Err(SynthesisError::invalid(
                format!("vertex {} D22", i + 1),
                format!("max |D22| = {:.3e}", b.d22.norm_max()),
                "zero (a loop shift would make the scheduled controller non-affine)",
            ));
        }
    }
    Ok(())
}

/// How a scheduled controller was designed (what its guarantee is).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ScheduleMethod {
    /// Polytopic self-scheduled synthesis ([`polytopic_hinf`]): one Lyapunov pair for the
    /// whole range, the bound holds for any rate of change of the parameter.
    #[default]
    Polytopic,
    /// Rate-bounded synthesis with a parameter-dependent Lyapunov function on a grid
    /// ([`crate::pdl::pdl_hinf`]): the bound holds at the grid points for
    /// `|dp/dt| <= rate_bound`; frozen speeds in between are checked, not proven.
    Pdl,
    /// Conventional gain scheduling ([`crate::schedule::interpolated_hinf`]): LTI
    /// controllers designed at grid points, interpolated; each holds at its own grid point
    /// only, nothing is guaranteed in between or while the parameter moves.
    Interpolated,
}

/// A controller scheduled on one parameter (the JSON file of `amb synth lpv`): `N >= 2`
/// vertex controllers at equally spaced points `p_i = p_min + i (p_max - p_min) / (N - 1)`
/// of `range`, and in between the two neighbours interpolated,
/// `K(p) = (1 - t) K_i + t K_(i+1)`. Two vertices are the polytopic controller.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LpvController {
    /// What the parameter is (e.g. "rotor speed (rad/s)").
    pub scheduling: String,
    /// `[p_min, p_max]`.
    pub range: [f64; 2],
    /// The controllers at the grid points (continuous, `u = K y`), in common state
    /// coordinates.
    pub vertices: Vec<StateSpace>,
    /// How it was designed (files without the field: polytopic).
    #[serde(default)]
    pub method: ScheduleMethod,
    /// The bound the controller is designed for (interpolated: the largest over the grid).
    pub gamma: f64,
    /// Optimal gamma of the polytopic LMIs (interpolated: the largest grid optimum).
    pub gamma_opt: f64,
    /// Largest rate of the parameter the guarantee holds for (`None`: any rate for a
    /// polytopic controller, a common quadratic Lyapunov function; none at all for an
    /// interpolated one).
    pub rate_bound: Option<f64>,
}

impl LpvController {
    /// Checks the file's contents: a finite, increasing range, at least two continuous vertex
    /// controllers of equal dimensions, a finite positive gamma.
    pub fn validate(&self) -> Result<()> {
        let [lo, hi] = self.range;
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(SynthesisError::invalid(
                "range",
                format!("[{lo}, {hi}]"),
                "finite, p_min < p_max",
            ));
        }
        if !(self.gamma.is_finite() && self.gamma > 0.0) {
            return Err(SynthesisError::invalid("gamma", self.gamma, "finite, > 0"));
        }
        let Some(k0) = self.vertices.first().filter(|_| self.vertices.len() >= 2) else {
            return Err(SynthesisError::invalid(
                "vertices",
                self.vertices.len(),
                "at least two controllers",
            ));
        };
        let dims = (k0.order(), k0.inputs(), k0.outputs());
        for (i, k) in self.vertices.iter().enumerate() {
            if (k.order(), k.inputs(), k.outputs()) != dims {
                return Err(SynthesisError::DimensionMismatch {
                    what: format!("vertices[{i}] (order, inputs, outputs)"),
                    expected: format!("{dims:?}"),
                    found: format!("{:?}", (k.order(), k.inputs(), k.outputs())),
                });
            }
            if !k.domain().is_continuous() {
                return Err(SynthesisError::invalid(
                    format!("vertices[{i}]"),
                    "discrete",
                    "continuous-time controllers",
                ));
            }
        }
        Ok(())
    }

    /// The grid points of the vertices.
    pub fn grid(&self) -> Vec<f64> {
        let [lo, hi] = self.range;
        let last = (self.vertices.len().max(2) - 1) as f64;
        (0..self.vertices.len())
            .map(|i| lo + (hi - lo) * i as f64 / last)
            .collect()
    }

    /// The coordinate of `p` in `[0, 1]` over the range; outside the range an error, never
    /// an extrapolation.
    pub fn coordinate(&self, p: f64) -> Result<f64> {
        let [lo, hi] = self.range;
        if !(p >= lo && p <= hi) {
            return Err(SynthesisError::invalid(
                format!("scheduling parameter ({})", self.scheduling),
                p,
                format!("[{lo}, {hi}] (the controller's range)"),
            ));
        }
        Ok((p - lo) / (hi - lo))
    }

    /// The frozen controller at `p`: the neighbouring vertices interpolated.
    pub fn at(&self, p: f64) -> Result<StateSpace> {
        interpolate(&self.vertices, self.coordinate(p)?)
    }
}

/// The frozen controller at range coordinate `l in [0, 1]` of `vertices` (equally spaced,
/// the same dimensions and time domain): the neighbouring vertices' matrices interpolated,
/// as the runtime steps them (for discretised vertices, exactly what runs on the rig).
pub fn interpolate(vertices: &[StateSpace], l: f64) -> Result<StateSpace> {
    let (i, t) = segment(l, vertices.len())?;
    let (k0, k1) = (&vertices[i], &vertices[i + 1]);
    if k0.domain() != k1.domain() {
        return Err(SynthesisError::invalid(
            format!("vertex {} time domain", i + 2),
            format!("{:?}", k1.domain()),
            format!("{:?} as vertex {}", k0.domain(), i + 1),
        ));
    }
    let mix = |x: &Mat<f64>, y: &Mat<f64>| -> Result<Mat<f64>> {
        if x.shape() != y.shape() {
            return Err(SynthesisError::DimensionMismatch {
                what: format!("vertex {} matrices", i + 2),
                expected: format!("{:?}", x.shape()),
                found: format!("{:?}", y.shape()),
            });
        }
        Ok(x * Scale(1.0 - t) + y * Scale(t))
    };
    Ok(StateSpace::new(
        mix(k0.a(), k1.a())?,
        mix(k0.b(), k1.b())?,
        mix(k0.c(), k1.c())?,
        mix(k0.d(), k1.d())?,
        k0.domain(),
    )?)
}

/// The segment `i` and local coordinate `t in [0, 1]` of range coordinate `l in [0, 1]` on
/// a grid of `count >= 2` equally spaced points (the runtime's rule: the last point belongs
/// to the last segment).
pub fn segment(l: f64, count: usize) -> Result<(usize, f64)> {
    check_coordinate(l)?;
    if count < 2 {
        return Err(SynthesisError::invalid("grid points", count, ">= 2"));
    }
    let s = l * (count - 1) as f64;
    let i = s.floor().clamp(0.0, (count - 2) as f64);
    Ok((i as usize, (s - i).clamp(0.0, 1.0)))
}

/// The result of [`polytopic_hinf`].
#[derive(Debug, Clone)]
pub struct PolytopicSynthesis {
    /// The scheduled controller.
    pub controller: LpvController,
    /// Lower end of the optimum's bracket (dual objective).
    pub gamma_lower: f64,
    /// Certificates of the vertex controllers on their vertex plants.
    pub certificates: [Certificate; 2],
}

/// Polytopic self-scheduled H-infinity output feedback on the two end points of `range`
/// (module documentation); both vertex loops are certified on the original plants.
pub fn polytopic_hinf(
    vertices: &[GeneralizedPlant; 2],
    scheduling: &str,
    range: [f64; 2],
    opts: &HinfOptions,
) -> Result<PolytopicSynthesis> {
    opts.validate()?;
    check_polytope(vertices)?;
    let r = crate::lmi::rate_bounded_controllers(vertices, &[0.0, 1.0], None, opts)?;
    let (gamma_opt, gamma_lower, gamma) = (r.gamma_opt, r.polytopic_lower, r.gamma);
    let [k0, k1]: [StateSpace; 2] = r
        .controllers
        .try_into()
        .map_err(|_| SynthesisError::invalid("vertex controllers", "not two", "two"))?;
    let certificates = [
        certify(&vertices[0], &k0, gamma, opts.certificate_tol)?,
        certify(&vertices[1], &k1, gamma, opts.certificate_tol)?,
    ];
    let controller = LpvController {
        scheduling: scheduling.to_string(),
        range,
        vertices: vec![k0, k1],
        method: ScheduleMethod::Polytopic,
        gamma,
        gamma_opt,
        rate_bound: None,
    };
    controller.validate()?;
    Ok(PolytopicSynthesis {
        controller,
        gamma_lower,
        certificates,
    })
}

/// One frozen-parameter check of a scheduled loop.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct FrozenCheck {
    /// The parameter value.
    pub p: f64,
    /// Closed-loop norm and poles of `F_l(P(p), K(p))`.
    pub certificate: Certificate,
    /// Whether the loop is stable with `norm <= gamma (1 + CERTIFICATE_TOL)`.
    pub holds: bool,
}

/// `F_l(P(p), K(p))` at `points` equally spaced frozen values over the controller's range
/// (at least 2), each checked independently ([`crate::certificate::evaluate`]).
pub fn certify_frozen(vertices: &[GeneralizedPlant; 2], k: &LpvController, points: usize) -> Result<Vec<FrozenCheck>> {
    if points < 2 {
        return Err(SynthesisError::invalid("frozen points", points, ">= 2"));
    }
    let [lo, hi] = k.range;
    // Independent checks (one closed-loop H-infinity norm each): in parallel.
    (0..points)
        .into_par_iter()
        .map(|i| {
            let l = i as f64 / (points - 1) as f64;
            let p = lo + l * (hi - lo);
            let plant = interpolate_plant(&vertices[0], &vertices[1], l)?;
            let certificate = crate::certificate::evaluate(&plant, &k.at(p)?, k.gamma)?;
            let holds = certificate.spectral_abscissa < 0.0 && certificate.norm <= k.gamma * (1.0 + CERTIFICATE_TOL);
            Ok(FrozenCheck { p, certificate, holds })
        })
        .collect()
}
