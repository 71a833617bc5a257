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

/// A controller scheduled on one parameter: `K(p) = (1 - l) K_0 + l K_1` between the end
/// points of `range` (the JSON file of `amb synth lpv`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LpvController {
    /// What the parameter is (e.g. "rotor speed (rad/s)").
    pub scheduling: String,
    /// `[p_min, p_max]`.
    pub range: [f64; 2],
    /// The controllers at `p_min` and `p_max` (continuous, `u = K y`), in common state
    /// coordinates.
    pub vertices: [StateSpace; 2],
    /// The bound the controller is designed for.
    pub gamma: f64,
    /// Optimal gamma of the polytopic LMIs.
    pub gamma_opt: f64,
    /// Largest rate of the parameter the guarantee holds for (`None`: any rate, a common
    /// quadratic Lyapunov function).
    pub rate_bound: Option<f64>,
}

impl LpvController {
    /// Checks the file's contents: a finite, increasing range, continuous vertex controllers
    /// of equal dimensions, a finite positive gamma.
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
        let [k0, k1] = &self.vertices;
        if (k0.order(), k0.inputs(), k0.outputs()) != (k1.order(), k1.inputs(), k1.outputs()) {
            return Err(SynthesisError::DimensionMismatch {
                what: "vertices[1] (order, inputs, outputs)".into(),
                expected: format!("{:?}", (k0.order(), k0.inputs(), k0.outputs())),
                found: format!("{:?}", (k1.order(), k1.inputs(), k1.outputs())),
            });
        }
        if !k0.domain().is_continuous() || !k1.domain().is_continuous() {
            return Err(SynthesisError::invalid(
                "vertices",
                "discrete",
                "continuous-time controllers",
            ));
        }
        Ok(())
    }

    /// The polytopic coordinate of `p`; outside the range an error, never an extrapolation.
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

    /// The frozen controller at `p`.
    pub fn at(&self, p: f64) -> Result<StateSpace> {
        let l = self.coordinate(p)?;
        let [k0, k1] = &self.vertices;
        let mix = |x: &Mat<f64>, y: &Mat<f64>| x * Scale(1.0 - l) + y * Scale(l);
        Ok(StateSpace::continuous(
            mix(k0.a(), k1.a()),
            mix(k0.b(), k1.b()),
            mix(k0.c(), k1.c()),
            mix(k0.d(), k1.d()),
        )?)
    }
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
    let (ks, gamma_opt, gamma_lower, gamma) = crate::lmi::vertex_controllers(vertices, opts)?;
    let [k0, k1]: [StateSpace; 2] = ks
        .try_into()
        .map_err(|_| SynthesisError::invalid("vertex controllers", "not two", "two"))?;
    let certificates = [
        certify(&vertices[0], &k0, gamma, opts.certificate_tol)?,
        certify(&vertices[1], &k1, gamma, opts.certificate_tol)?,
    ];
    let controller = LpvController {
        scheduling: scheduling.to_string(),
        range,
        vertices: [k0, k1],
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
    (0..points)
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
