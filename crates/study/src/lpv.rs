//! The LPV design plant over rotor speed (seed Ch. 6): the weighted generalized plant of
//! the Ch. 3 / Ch. 5 interconnection with the design model at speed `p = Omega`,
//! `P(p) = P0 + p P1`. Only the rotor's `A` depends on the speed (the gyroscopic term
//! `Omega G`, seed Eq. (2.1); the FE reduction keeps a speed-independent modal basis,
//! `rotor::reduction`), and the weights and electronics are LTI, so the plant is exactly
//! affine in `p` and the polytope of its two end points contains the plant at every speed
//! in between: `P(p) = (1 - l) P(p_min) + l P(p_max)`, `l = (p - p_min) / (p_max - p_min)`.
//!
//! The weights are one set for the whole range (the nominal weights, or a `--weights` file).
//! The uncertainty identification over speed (`crate::uncertainty::speeds`, `amb uncertainty
//! identify --speeds`) gives a W_delta per speed, each fitted on its own (own poles, own
//! order), so their realisations are not affine in the speed and would break the exact
//! two-vertex polytope. What the plant takes instead is one W_delta covering every speed, or
//! one affine in the speed, fitted to every speed's bound on common poles
//! ([`LpvPlant::intelligent_affine_over_rig_range`]).

use crate::context::Study;
use crate::design::DesignModel;
use crate::error::{Result, StudyError};
use crate::uncertainty::speeds::AffineWeightFile;
use synthesis::mixsyn::NominalWeights;
use synthesis::GeneralizedPlant;

/// The generalized plant over a speed range, as its two vertices.
#[derive(Debug, Clone)]
pub struct LpvPlant {
    /// Which design model.
    pub model: DesignModel,
    /// Scheduling range `[p_min, p_max]` (rad/s).
    pub range_rad_s: (f64, f64),
    /// `P(p_min)` and `P(p_max)`.
    pub vertices: [GeneralizedPlant; 2],
}

/// Relative size of the affinity residual that [`LpvPlant::new`] accepts (rounding of the
/// weight interconnection; a plant that is not affine in the speed misses it by orders).
const AFFINE_TOL: f64 = 1e-9;

impl LpvPlant {
    /// The LPV plant of `model` over `[lo, hi]` rad/s with `weights`, with the loop's
    /// electronics (`electronics`, the design plant of [`crate::design`]) or the bare model;
    /// checks that the plant at the middle speed is the mean of the vertices (the affinity
    /// the polytope relies on).
    pub fn new(
        study: &Study,
        model: DesignModel,
        weights: &NominalWeights,
        range: (f64, f64),
        electronics: bool,
    ) -> Result<Self> {
        Self::build(model, range, &|w| {
            let g = if electronics {
                model.design_plant_at(study, w)?
            } else {
                model.model_at(study, w)?
            };
            Ok(weights.generalized_plant(&g)?)
        })
    }

    /// The LPV plant of the Ch. 5 (intelligent) interconnection over the rig's speed range:
    /// the design plant with its electronics at each speed, `weights`' `Wp` and `Win`, and
    /// `wdelta` in place of the nominal W_delta, in the intelligent designs' form
    /// ([`crate::intelligent::INTELLIGENT_FORM`], additive). One W_delta for every speed
    /// (the per-speed fits have their own orders, so the plant would not be affine in the
    /// speed with them).
    pub fn intelligent_over_rig_range(
        study: &Study,
        model: DesignModel,
        weights: &NominalWeights,
        wdelta: &lti::StateSpace,
    ) -> Result<Self> {
        let hi = rotor::rpm_to_rad_s(study.config().rig.max_speed_rpm);
        Self::build(model, (0.0, hi), &|w| {
            let g = model.design_plant_at(study, w)?;
            Ok(weights.generalized_plant_with(&g, wdelta, crate::intelligent::INTELLIGENT_FORM)?)
        })
    }

    /// [`Self::intelligent_over_rig_range`] with a W_delta affine in the speed (`wdelta`,
    /// [`crate::uncertainty::speeds::SpeedAffineWeight`]) in place of one for every speed:
    /// the plant stays affine in the speed (the weight's `A`, `B` and `D` are the same at
    /// every speed, its `C` affine), and `D12` constant. The weight's range must be the
    /// rig's, 0 to `rig.max_speed_rpm`.
    pub fn intelligent_affine_over_rig_range(
        study: &Study,
        model: DesignModel,
        weights: &NominalWeights,
        wdelta: &AffineWeightFile,
    ) -> Result<Self> {
        let max_rpm = study.config().rig.max_speed_rpm;
        let (lo, hi) = wdelta.range_rpm;
        let refuse = |reason: String| StudyError::Experiment {
            what: "W_delta affine in the speed".into(),
            reason,
        };
        if !(lo == 0.0 && (hi - max_rpm).abs() <= 1e-9 * max_rpm) {
            return Err(refuse(format!(
                "range_rpm [{lo}, {hi}]: must be [0, {max_rpm}] rpm (the rig's speed range, the LPV plant's)"
            )));
        }
        if wdelta.form != crate::intelligent::INTELLIGENT_FORM {
            return Err(refuse(format!(
                "form {:?}: must be additive (the Ch. 5 designs' form)",
                wdelta.form
            )));
        }
        let top = rotor::rpm_to_rad_s(max_rpm);
        Self::build(model, (0.0, top), &|w| {
            let g = model.design_plant_at(study, w)?;
            let wd = wdelta.weight.at((w / top).clamp(0.0, 1.0))?;
            Ok(weights.generalized_plant_with(&g, &wd, crate::intelligent::INTELLIGENT_FORM)?)
        })
    }

    /// The vertices from `at` (the generalized plant at a speed), checked for affinity.
    fn build(model: DesignModel, (lo, hi): (f64, f64), at: &dyn Fn(f64) -> Result<GeneralizedPlant>) -> Result<Self> {
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
            return Err(StudyError::invalid(
                "speed range",
                format!("[{lo}, {hi}] rad/s"),
                "0 <= p_min < p_max, finite",
            ));
        }
        let plant = LpvPlant {
            model,
            range_rad_s: (lo, hi),
            vertices: [at(lo)?, at(hi)?],
        };
        let (mid, interp) = (at(0.5 * (lo + hi))?, plant.at(0.5 * (lo + hi))?);
        let (m, i) = (mid.system(), interp.system());
        let residual = [(m.a(), i.a()), (m.b(), i.b()), (m.c(), i.c()), (m.d(), i.d())]
            .iter()
            .map(|(x, y)| (*x - *y).norm_max() / x.norm_max().max(f64::MIN_POSITIVE))
            .fold(0.0, f64::max);
        if !(residual <= AFFINE_TOL) {
            return Err(StudyError::Experiment {
                what: format!("LPV plant of the {} model", model.label()),
                reason: format!(
                    "not affine in the speed: midpoint residual {residual:.2e} of the largest entry of A, B, C or D"
                ),
            });
        }
        Ok(plant)
    }

    /// The LPV plant over the rig's speed range, 0 to `rig.max_speed_rpm`.
    pub fn over_rig_range(
        study: &Study,
        model: DesignModel,
        weights: &NominalWeights,
        electronics: bool,
    ) -> Result<Self> {
        let hi = rotor::rpm_to_rad_s(study.config().rig.max_speed_rpm);
        Self::new(study, model, weights, (0.0, hi), electronics)
    }

    /// The plant at speed `p` (rad/s), interpolated between the vertices; a speed outside the
    /// range is an error, never an extrapolation.
    pub fn at(&self, p: f64) -> Result<GeneralizedPlant> {
        let l = self.coordinate(p)?;
        Ok(synthesis::lpv::interpolate_plant(
            &self.vertices[0],
            &self.vertices[1],
            l,
        )?)
    }

    /// The polytopic coordinate `l` of speed `p` in `[0, 1]`.
    pub fn coordinate(&self, p: f64) -> Result<f64> {
        let (lo, hi) = self.range_rad_s;
        if !(p >= lo && p <= hi) {
            return Err(StudyError::invalid(
                "speed",
                format!("{p} rad/s"),
                format!("[{lo}, {hi:.1}] rad/s (the LPV plant's range)"),
            ));
        }
        Ok((p - lo) / (hi - lo))
    }
}
