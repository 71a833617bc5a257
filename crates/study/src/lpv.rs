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
//! identify --speeds`) now gives a W_delta per speed, but each is fitted on its own (own poles,
//! own order), so their realisations are not affine in the speed and would break the exact
//! two-vertex polytope; the LPV plant does not take them yet.

use crate::context::Study;
use crate::design::DesignModel;
use crate::error::{Result, StudyError};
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
        (lo, hi): (f64, f64),
        electronics: bool,
    ) -> Result<Self> {
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
            return Err(StudyError::invalid(
                "speed range",
                format!("[{lo}, {hi}] rad/s"),
                "0 <= p_min < p_max, finite",
            ));
        }
        let at = |w: f64| -> Result<GeneralizedPlant> {
            let g = if electronics {
                model.design_plant_at(study, w)?
            } else {
                model.model_at(study, w)?
            };
            Ok(weights.generalized_plant(&g)?)
        };
        let plant = LpvPlant {
            model,
            range_rad_s: (lo, hi),
            vertices: [at(lo)?, at(hi)?],
        };
        let mid = at(0.5 * (lo + hi))?.system().a().clone();
        let interp = plant.at(0.5 * (lo + hi))?.system().a().clone();
        let scale = mid.norm_max().max(f64::MIN_POSITIVE);
        let residual = (&mid - &interp).norm_max() / scale;
        if !(residual <= AFFINE_TOL) {
            return Err(StudyError::Experiment {
                what: format!("LPV plant of the {} model", model.label()),
                reason: format!("not affine in the speed: midpoint residual {residual:.2e} of max |A|"),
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

/// Frozen speeds at which a scheduled loop is certified by default (issue 17: at least 50).
pub const FROZEN_POINTS: usize = 50;

/// A polytopic LPV design on a design model and its checks.
#[derive(Debug, Clone)]
pub struct LpvDesign {
    /// The plant it was designed on.
    pub plant: LpvPlant,
    /// The synthesis (scheduled controller, vertex certificates).
    pub synthesis: synthesis::lpv::PolytopicSynthesis,
    /// The scheduled loop at frozen speeds on the design plant.
    pub frozen: Vec<synthesis::lpv::FrozenCheck>,
    /// The frozen controller `K(Omega)`, discretised by Tustin at the rig's rate, on the
    /// rig's sampled linearisation at each [`crate::nominal::check_speeds`] speed.
    pub rig: Vec<crate::nominal::SpeedCheck>,
    /// Wall time of the synthesis (s).
    pub synthesis_s: f64,
}

impl LpvDesign {
    /// Designs the polytopic self-scheduled controller on `plant` and checks it at `frozen`
    /// frozen speeds and on the rig.
    pub fn new(study: &Study, plant: LpvPlant, opts: &synthesis::HinfOptions, frozen: usize) -> Result<Self> {
        let (lo, hi) = plant.range_rad_s;
        let t0 = std::time::Instant::now();
        let synthesis = synthesis::lpv::polytopic_hinf(&plant.vertices, "rotor speed (rad/s)", [lo, hi], opts)
            .map_err(|e| {
                crate::nominal::context(e, &format!("polytopic H-infinity on the {} model", plant.model.label()))
            })?;
        let synthesis_s = t0.elapsed().as_secs_f64();
        let frozen = synthesis::lpv::certify_frozen(&plant.vertices, &synthesis.controller, frozen)?;
        let dt = study.config().rig.sample_time_s;
        let rig = crate::nominal::check_speeds(study)
            .into_iter()
            .map(|rpm| {
                let w = rotor::rpm_to_rad_s(rpm).min(hi);
                let k = synthesis::realize::realize(&synthesis.controller.at(w)?, dt, None, None)?;
                Ok(crate::nominal::SpeedCheck {
                    rpm,
                    check: synthesis::realize::check_loop(&crate::nominal::rig_loop_plant(study, rpm)?, &k.discrete)?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(LpvDesign {
            plant,
            synthesis,
            frozen,
            rig,
            synthesis_s,
        })
    }

    /// The summary for `--json` and the text line.
    pub fn summary(&self, out: Option<&std::path::Path>) -> LpvSummary {
        let k = &self.synthesis.controller;
        let worst = self.frozen.iter().map(|f| f.certificate.norm).fold(0.0, f64::max);
        let (radius, stable) = crate::nominal::worst_radius(&self.rig);
        LpvSummary {
            model: self.plant.model,
            range_rad_s: k.range,
            gamma: k.gamma,
            gamma_opt: k.gamma_opt,
            gamma_lower: self.synthesis.gamma_lower,
            controller_order: k.vertices[0].order(),
            certified_norms: self.synthesis.certificates.iter().map(|c| c.norm).collect(),
            frozen_points: self.frozen.len(),
            frozen_worst_norm: worst,
            frozen_all_hold: self.frozen.iter().all(|f| f.holds),
            rig_worst_radius: radius,
            rig_stable_everywhere: stable,
            rig: self.rig.clone(),
            elapsed_s: self.synthesis_s,
            out: out.map(|p| p.display().to_string()),
        }
    }
}

/// The summary of an LPV design (`amb synth lpv --json`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct LpvSummary {
    /// Design model.
    pub model: DesignModel,
    /// Scheduling range (rad/s).
    pub range_rad_s: [f64; 2],
    /// Design gamma.
    pub gamma: f64,
    /// Optimal gamma of the polytopic LMIs.
    pub gamma_opt: f64,
    /// Lower end of the optimum's bracket.
    pub gamma_lower: f64,
    /// Order of the scheduled controller.
    pub controller_order: usize,
    /// Closed-loop norms at the two vertices.
    pub certified_norms: Vec<f64>,
    /// Frozen speeds checked.
    pub frozen_points: usize,
    /// Largest closed-loop norm over them.
    pub frozen_worst_norm: f64,
    /// Whether all are stable within gamma.
    pub frozen_all_hold: bool,
    /// Largest closed-loop spectral radius on the rig over the test speeds.
    pub rig_worst_radius: f64,
    /// Whether the rig loop is stable at every test speed.
    pub rig_stable_everywhere: bool,
    /// The rig loop per test speed.
    pub rig: Vec<crate::nominal::SpeedCheck>,
    /// Synthesis wall time (s).
    pub elapsed_s: f64,
    /// Where the controller was written.
    pub out: Option<String>,
}

impl LpvSummary {
    /// The text report of `amb synth lpv`.
    pub fn text(&self) -> String {
        let rig: Vec<String> = self
            .rig
            .iter()
            .map(|c| {
                if c.check.spectral_radius < 1.0 {
                    format!("{:.0}: {:.1} dB ({})", c.rpm, c.check.sensitivity_peak_db, c.check.zone)
                } else {
                    format!("{:.0}: UNSTABLE (|z| {:.5})", c.rpm, c.check.spectral_radius)
                }
            })
            .collect();
        format!(
            "polytopic LPV H-infinity on the {} model over {:.0}-{:.0} rad/s: gamma_opt {:.4}, designed at {:.4}; \
             order {}; vertex norms {}; {} frozen speeds: worst norm {:.4} ({}); {:.1} s\nrig's sampled loop with \
             K(Omega) frozen (Tustin): {}{}",
            self.model.label(),
            self.range_rad_s[0],
            self.range_rad_s[1],
            self.gamma_opt,
            self.gamma,
            self.controller_order,
            self.certified_norms
                .iter()
                .map(|n| format!("{n:.4}"))
                .collect::<Vec<_>>()
                .join(", "),
            self.frozen_points,
            self.frozen_worst_norm,
            if self.frozen_all_hold {
                "all within gamma"
            } else {
                "NOT all within gamma"
            },
            self.elapsed_s,
            rig.join(", "),
            self.out
                .as_ref()
                .map(|p| format!("\nLPV controller written to {p}"))
                .unwrap_or_default()
        )
    }
}
