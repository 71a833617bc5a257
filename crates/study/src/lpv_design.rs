//! Scheduled designs over the rotor speed on an [`LpvPlant`] (seed Ch. 6) and their checks:
//! the polytopic self-scheduled controller (`synthesis::lpv`) and conventional gain
//! scheduling, LTI controllers at a speed grid interpolated (`synthesis::schedule`). Both
//! are checked the same way: the continuous loop at frozen speeds on the design plant, and
//! what runs on the rig (the vertices discretised by Tustin at the rig's rate and
//! interpolated, as `runtime::lpv` steps them) on the rig's sampled linearisation at every
//! [`rig_speeds`] speed, half-way between grid points included.

use crate::context::Study;
use crate::design::DesignModel;
use crate::error::Result;
use crate::lpv::LpvPlant;
use crate::nominal::{context, rig_loop_plant, SpeedCheck};
use rayon::prelude::*;
use serde::Serialize;
use synthesis::lpv::{certify_frozen, interpolate, FrozenCheck, LpvController};
use synthesis::Certificate;

/// The fastest run-up of the rig's drive (s): 0 to the maximum speed in 2 s (issue 17), so
/// `|dOmega/dt| <= max speed / 2 s` (524 rad/s^2 for 10 krpm), the default rate bound of a
/// rate-bounded design. The 0.5 s ramp of the ramp tests is four times faster: beyond the
/// bound on purpose.
pub const DRIVE_RUN_UP_S: f64 = 2.0;

/// The default rate bound (rad/s^2): the maximum speed over [`DRIVE_RUN_UP_S`].
pub fn drive_rate_rad_s2(study: &Study) -> f64 {
    rotor::rpm_to_rad_s(study.config().rig.max_speed_rpm) / DRIVE_RUN_UP_S
}

/// What a rate-bounded design adds to its checks.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct RateBoundedFacts {
    /// Optimal gamma of the polytopic LMIs on the same plant (constant Lyapunov pair, any
    /// rate): what the rate bound buys.
    pub gamma_polytopic: f64,
    /// Largest eigenvalue of the rate-bounded bounded real lemma at the returned point,
    /// scaled to a unit diagonal by congruence (negative: it holds at every grid point for both signs of the
    /// rate).
    pub lemma_residual: f64,
}

/// Frozen speeds at which a scheduled loop is certified by default (issue 17: at least 50).
pub const FROZEN_POINTS: usize = 50;

/// Grid points of conventional gain scheduling by default: 0, 1, ..., 10 krpm (issue 17).
pub const GRID_POINTS: usize = 11;

/// How the scheduled controller is designed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "lowercase", tag = "method")]
pub enum ScheduleDesign {
    /// Polytopic self-scheduled H-infinity on the two end points (LMIs).
    Polytopic,
    /// Rate-bounded parameter-dependent Lyapunov LMIs at `points` equally spaced speeds
    /// (`synthesis::pdl`), for `|dOmega/dt| <= rate_rad_s2`.
    Pdl {
        /// Grid points (>= 2).
        points: usize,
        /// The rate bound (rad/s^2).
        rate_rad_s2: f64,
    },
    /// Riccati H-infinity at `points` equally spaced speeds, interpolated.
    Interpolated {
        /// Grid points (>= 2).
        points: usize,
    },
}

/// A scheduled design on a design model and its checks.
#[derive(Debug, Clone)]
pub struct LpvDesign {
    /// The plant it was designed on.
    pub plant: LpvPlant,
    /// How.
    pub design: ScheduleDesign,
    /// The scheduled controller.
    pub controller: LpvController,
    /// Lower end of the polytopic optimum's bracket (`None` for a grid).
    pub gamma_lower: Option<f64>,
    /// For a rate-bounded design, its comparison and lemma check.
    pub rate_bounded: Option<RateBoundedFacts>,
    /// Each vertex controller's certificate on its own plant.
    pub certificates: Vec<Certificate>,
    /// The scheduled loop at frozen speeds on the design plant.
    pub frozen: Vec<FrozenCheck>,
    /// What runs on the rig at each [`rig_speeds`] speed, on the rig's sampled
    /// linearisation.
    pub rig: Vec<SpeedCheck>,
    /// Largest relative difference, over the [`rig_speeds`] speeds between grid speeds (at a
    /// grid speed the two are the same controller), between the interpolated
    /// discrete vertices (what runs) and the Tustin discretisation of the interpolated
    /// continuous controller: `||K_run - K_tustin||_inf / ||K_tustin||_inf`.
    pub discretisation_error: f64,
    /// Wall time of the synthesis (s).
    pub synthesis_s: f64,
}

/// Speeds of the rig checks of a scheduled controller: 0 to the rig's maximum in 500 rpm
/// steps (every grid point of the default 11-point grid and half-way between them).
pub fn rig_speeds(study: &Study) -> Vec<f64> {
    let max = study.config().rig.max_speed_rpm;
    let mut v: Vec<f64> = (0..).map(|k| 500.0 * k as f64).take_while(|r| *r < max).collect();
    v.push(max);
    v
}

impl LpvDesign {
    /// Designs the scheduled controller on `plant` as `design` says and checks it at
    /// `frozen` frozen speeds and on the rig.
    pub fn new(
        study: &Study,
        plant: LpvPlant,
        design: ScheduleDesign,
        opts: &synthesis::HinfOptions,
        frozen: usize,
    ) -> Result<Self> {
        let (lo, hi) = plant.range_rad_s;
        let label = plant.model.label();
        let t0 = std::time::Instant::now();
        let scheduling = "rotor speed (rad/s)";
        let mut rate_bounded = None;
        let (controller, gamma_lower, certificates) = match design {
            ScheduleDesign::Polytopic => {
                let s = synthesis::lpv::polytopic_hinf(&plant.vertices, scheduling, [lo, hi], opts)
                    .map_err(|e| context(e, &format!("polytopic H-infinity on the {label} model")))?;
                (s.controller, Some(s.gamma_lower), s.certificates.to_vec())
            }
            ScheduleDesign::Pdl { points, rate_rad_s2 } => {
                let s = synthesis::pdl::pdl_hinf(&plant.vertices, scheduling, [lo, hi], rate_rad_s2, points, opts)
                    .map_err(|e| context(e, &format!("rate-bounded LPV H-infinity on the {label} model")))?;
                rate_bounded = Some(RateBoundedFacts {
                    gamma_polytopic: s.gamma_polytopic,
                    lemma_residual: s.lemma_residual,
                });
                (s.controller, None, s.certificates)
            }
            ScheduleDesign::Interpolated { points } => {
                if points < 2 {
                    return Err(crate::error::StudyError::invalid("grid points", points, ">= 2"));
                }
                let grid = (0..points)
                    .map(|i| plant.at(lo + (hi - lo) * i as f64 / (points - 1) as f64))
                    .collect::<Result<Vec<_>>>()?;
                let s = synthesis::schedule::interpolated_hinf(&grid, scheduling, [lo, hi], opts)
                    .map_err(|e| context(e, &format!("gain-scheduled H-infinity on the {label} model")))?;
                (s.controller, None, s.certificates)
            }
        };
        let synthesis_s = t0.elapsed().as_secs_f64();
        let frozen = certify_frozen(&plant.vertices, &controller, frozen)?;
        let dt = study.config().rig.sample_time_s;
        let discrete = controller
            .vertices
            .iter()
            .map(|k| Ok(synthesis::realize::realize(k, dt, None, None)?.discrete))
            .collect::<Result<Vec<_>>>()?;
        // Independent checks per speed: in parallel.
        let checked = rig_speeds(study)
            .into_par_iter()
            .map(|rpm| {
                let w = rotor::rpm_to_rad_s(rpm).min(hi);
                let l = controller.coordinate(w)?;
                let running = interpolate(&discrete, l)?;
                // At a grid speed (the other vertex's weight below 1e-9) what runs is that
                // vertex's Tustin discretisation, so is the Tustin discretisation of the
                // frozen controller: nothing to compare, and the L-infinity norm of an
                // order-2n difference that cancels to rounding is the costliest check here
                // (0.4-1.2 s on the intelligent FE schedule).
                let (_, t) = synthesis::lpv::segment(l, discrete.len())?;
                let rel = if t.min(1.0 - t) < 1e-9 {
                    None
                } else {
                    let tustin = synthesis::realize::realize(&controller.at(w)?, dt, None, None)?.discrete;
                    let diff = lti::connect::parallel(&running, &tustin.negated())?;
                    Some(
                        lti::norms::linf_norm(&diff)?.norm
                            / lti::norms::linf_norm(&tustin)?.norm.max(f64::MIN_POSITIVE),
                    )
                };
                Ok((
                    rel,
                    SpeedCheck {
                        rpm,
                        check: synthesis::realize::check_loop(&rig_loop_plant(study, rpm)?, &running)?,
                    },
                ))
            })
            .collect::<Result<Vec<_>>>()?;
        let discretisation_error = checked.iter().filter_map(|c| c.0).fold(0.0, f64::max);
        let rig = checked.into_iter().map(|c| c.1).collect();
        Ok(LpvDesign {
            plant,
            design,
            controller,
            gamma_lower,
            rate_bounded,
            certificates,
            frozen,
            rig,
            discretisation_error,
            synthesis_s,
        })
    }

    /// The summary for `--json` and the text line.
    pub fn summary(&self, out: Option<&std::path::Path>) -> LpvSummary {
        let k = &self.controller;
        let worst = self.frozen.iter().map(|f| f.certificate.norm).fold(0.0, f64::max);
        let (radius, stable) = crate::nominal::worst_radius(&self.rig);
        LpvSummary {
            model: self.plant.model,
            range_rad_s: k.range,
            gamma: k.gamma,
            gamma_opt: k.gamma_opt,
            design: self.design,
            grid_rad_s: k.grid(),
            gamma_lower: self.gamma_lower,
            rate_bounded: self.rate_bounded,
            controller_order: k.vertices[0].order(),
            certified_norms: self.certificates.iter().map(|c| c.norm).collect(),
            frozen_points: self.frozen.len(),
            frozen_worst_norm: worst,
            frozen_all_hold: self.frozen.iter().all(|f| f.holds),
            rig_worst_radius: radius,
            rig_stable_everywhere: stable,
            rig: self.rig.clone(),
            discretisation_error: self.discretisation_error,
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
    /// How it was designed.
    #[serde(flatten)]
    pub design: ScheduleDesign,
    /// Speeds of the vertex controllers (rad/s).
    pub grid_rad_s: Vec<f64>,
    /// Optimal gamma of the polytopic LMIs (a grid: the largest grid optimum).
    pub gamma_opt: f64,
    /// Lower end of the polytopic optimum's bracket (a grid: none).
    pub gamma_lower: Option<f64>,
    /// A rate-bounded design's polytopic comparison and lemma check.
    pub rate_bounded: Option<RateBoundedFacts>,
    /// Order of the scheduled controller.
    pub controller_order: usize,
    /// Each vertex controller's closed-loop norm on its own plant.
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
    /// The rig loop per [`rig_speeds`] speed.
    pub rig: Vec<SpeedCheck>,
    /// Interpolated discrete vertices against the discretised interpolation (relative
    /// L-infinity distance, worst over the rig speeds).
    pub discretisation_error: f64,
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
        let what = match self.design {
            ScheduleDesign::Polytopic => "polytopic LPV H-infinity".to_string(),
            ScheduleDesign::Pdl { points, rate_rad_s2 } => format!(
                "rate-bounded LPV H-infinity (parameter-dependent Lyapunov function, {points} grid speeds, \
                 |dOmega/dt| <= {rate_rad_s2:.0} rad/s^2{})",
                self.rate_bounded
                    .map(|r| format!(
                        "; polytopic optimum {:.4}; rate-bounded lemma at the returned point {:.1e} ({})",
                        r.gamma_polytopic,
                        r.lemma_residual,
                        if r.lemma_residual < 0.0 {
                            "holds"
                        } else {
                            "does NOT hold"
                        }
                    ))
                    .unwrap_or_default()
            ),
            ScheduleDesign::Interpolated { points } => {
                format!("gain scheduling ({points} LTI H-infinity designs, interpolated)")
            }
        };
        format!(
            "{what} on the {} model over {:.0}-{:.0} rad/s: gamma_opt {:.4}, designed at {:.4}; \
             order {}; vertex norms {}; {} frozen speeds: worst norm {:.4} ({}); {:.1} s\nrig's sampled loop with \
             K(Omega) frozen (vertices by Tustin, interpolated; {:.1e} from the discretised interpolation): {}{}",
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
            self.discretisation_error,
            rig.join(", "),
            self.out
                .as_ref()
                .map(|p| format!("\nLPV controller written to {p}"))
                .unwrap_or_default()
        )
    }
}
