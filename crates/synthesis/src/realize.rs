//! Controllers for the rig: optional order reduction, discretisation at the rig's sample
//! time, and verification of the sampled loop.
//!
//! - Reduction: balanced truncation with the unstable part kept (`lti::balred`, Safonov,
//!   Chiang & Limebeer 1987 split + Moore 1981); the loss is reported as the computed
//!   `||K - K_r||_inf / ||K||_inf` over the stable parts' a-priori bound.
//! - Discretisation: Tustin (bilinear) with prewarping at the closed loop's peak frequency
//!   (capped at a third of Nyquist): the bilinear map keeps stability and H-infinity norms exactly and
//!   the prewarp makes the response exact where the design is tight (Franklin, Powell &
//!   Workman, *Digital Control of Dynamic Systems*, 3rd ed., Sec. 6.3). ZOH is the
//!   alternative (exact for piecewise-constant inputs, but adds half a sample of lag to the
//!   controller's own response).
//! - Verification on a sampled plant (the rig's linearisation with its computation delay):
//!   closed-loop spectral radius, and the peak of the output sensitivity
//!   `S = (I - G K_rig)^-1` with its ISO 14839-3 zone (A/B 3 = 9.5 dB, B/C 4 = 12 dB,
//!   C/D 5 = 14 dB) and the disk margins it implies: gain margin at least `Ms / (Ms - 1)`,
//!   phase margin at least `2 asin(1 / (2 Ms))` (Skogestad & Postlethwaite 2005, Eq. 2.43).

use crate::error::{Result, SynthesisError};
use lti::balred::balanced_truncation_unstable;
use lti::connect::{feedback, FeedbackSign};
use lti::discretize::{c2d, Discretization};
use lti::norms::linf_norm;
use lti::{Mat, StateSpace};
use serde::{Deserialize, Serialize};

/// ISO 14839-3 zone of an output-sensitivity peak.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum SensitivityZone {
    /// Peak below 3 (9.5 dB): newly commissioned machines.
    A,
    /// 3 to 4 (12 dB): unrestricted long-term operation.
    B,
    /// 4 to 5 (14 dB): restricted operation.
    C,
    /// Above 5 (or unstable): damage may occur.
    D,
}

impl SensitivityZone {
    /// The zone of a peak (absolute value, not dB).
    pub fn of(peak: f64) -> Self {
        if !(peak.is_finite()) {
            SensitivityZone::D
        } else if peak < 3.0 {
            SensitivityZone::A
        } else if peak < 4.0 {
            SensitivityZone::B
        } else if peak < 5.0 {
            SensitivityZone::C
        } else {
            SensitivityZone::D
        }
    }
}

impl std::fmt::Display for SensitivityZone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{self:?}")
    }
}

/// A controller ready for the rig.
#[derive(Debug, Clone)]
pub struct Realized {
    /// Discrete controller in the rig's convention `u = K_rig y` (`K_rig = -K` for a design
    /// with `u = K e`, `e = r - y`).
    pub discrete: StateSpace,
    /// Order before and after reduction.
    pub orders: (usize, usize),
    /// `||K - K_r||_inf / ||K||_inf` (0 without reduction).
    pub reduction_loss: f64,
    /// Prewarp frequency used (rad/s), if any.
    pub prewarp_rad_s: Option<f64>,
}

/// Reduces (optionally, to `order` states) and discretises a continuous controller designed
/// for `u = K e` with `e = r - y`, returning the rig-convention discrete controller.
pub fn realize(k: &StateSpace, dt: f64, order: Option<usize>, peak_rad_s: Option<f64>) -> Result<Realized> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(SynthesisError::invalid("sample time", dt, "a finite number > 0 s"));
    }
    let n = k.order();
    let (kr, loss) = match order {
        Some(r) if r < n => {
            let bt = balanced_truncation_unstable(k, r)?;
            let err = lti::connect::parallel(k, &bt.reduced.negated())?;
            let loss = linf_norm(&err)?.norm / linf_norm(k)?.norm.max(f64::MIN_POSITIVE);
            (bt.reduced, loss)
        }
        Some(r) if r > n => {
            return Err(SynthesisError::invalid(
                "controller order",
                r,
                format!("at most the full order {n}"),
            ))
        }
        _ => (k.clone(), 0.0),
    };
    let nyquist = std::f64::consts::PI / dt;
    let prewarp = peak_rad_s
        .filter(|w| w.is_finite() && *w > 0.0)
        .map(|w| w.min(nyquist / 3.0));
    let kd = c2d(&kr, dt, Discretization::Tustin { prewarp_rad_s: prewarp })?;
    Ok(Realized {
        orders: (n, kr.order()),
        discrete: kd.negated(),
        reduction_loss: loss,
        prewarp_rad_s: prewarp,
    })
}

/// The sampled loop of a discrete plant `g` (`y = g u`) and a rig-convention controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LoopCheck {
    /// Largest closed-loop pole magnitude (below one: stable).
    pub spectral_radius: f64,
    /// Peak of `sigma_max(S)`, `S = (I - G K_rig)^-1` (infinite when unstable).
    pub sensitivity_peak: f64,
    /// In dB.
    pub sensitivity_peak_db: f64,
    /// Frequency of the peak (Hz).
    pub peak_hz: Option<f64>,
    /// ISO 14839-3 zone.
    pub zone: SensitivityZone,
    /// Guaranteed gain margin `Ms / (Ms - 1)` (dB).
    pub gain_margin_db: f64,
    /// Guaranteed phase margin `2 asin(1 / (2 Ms))` (degrees).
    pub phase_margin_deg: f64,
}

/// Checks the sampled loop: closed-loop poles and the output sensitivity.
pub fn check_loop(g: &StateSpace, k_rig: &StateSpace) -> Result<LoopCheck> {
    let cl = feedback(g, k_rig, FeedbackSign::Positive)?;
    let rho = lti::analysis::poles(&cl)?.iter().map(|z| z.norm()).fold(0.0, f64::max);
    // S = (I - G K)^-1: feedback of the identity through the loop G K, positive sign.
    let gk = lti::connect::series(k_rig, g)?;
    let ny = g.outputs();
    let eye = StateSpace::gain(Mat::<f64>::identity(ny, ny), g.domain())?;
    let s = feedback(&eye, &gk, FeedbackSign::Positive)?;
    let (peak, peak_hz) = if rho < 1.0 {
        let pk = linf_norm(&s)?;
        (pk.norm, Some(pk.peak_rad_s / (2.0 * std::f64::consts::PI)))
    } else {
        (f64::INFINITY, None)
    };
    let gm = if peak > 1.0 && peak.is_finite() {
        20.0 * (peak / (peak - 1.0)).log10()
    } else if peak <= 1.0 {
        f64::INFINITY
    } else {
        0.0
    };
    let pm = if peak.is_finite() {
        2.0 * (1.0 / (2.0 * peak)).min(1.0).asin().to_degrees()
    } else {
        0.0
    };
    Ok(LoopCheck {
        spectral_radius: rho,
        sensitivity_peak: peak,
        sensitivity_peak_db: 20.0 * peak.log10(),
        peak_hz,
        zone: SensitivityZone::of(peak),
        gain_margin_db: gm,
        phase_margin_deg: pm,
    })
}
