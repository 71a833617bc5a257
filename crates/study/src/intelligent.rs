//! The seed's intelligent robust controllers (Ch. 5, Fig. 5.1): the nominal H-infinity
//! problem of Sec. 3.2 (same `Wp` and `Win`) with the CIN-derived W_delta of Ch. 4 in place
//! of the hand-set one, per design model at the design speed.
//!
//! Uncertainty form: **additive** (`G = G0 + W_delta Delta`, seed Eq. 3.1), for three
//! measured reasons: the seed's Fig. 5.1 W_delta is the additive one; the additive CIN bound
//! is the tighter (Table 4.1: W_delta excess over its bound about half the multiplicative
//! one's); and the multiplicative error exceeds 1 (100 %) around the rig's bending modes
//! (95.8 / 108 Hz at 6 krpm, 280-310 Hz), where `||W_delta T|| < 1` would ask for a loop
//! bandwidth below the rigid-body modes of an open-loop unstable rotor.
//!
//! Each design is
//! - certified on its design plant (the whole mixed-sensitivity gamma, `synthesis::certificate`);
//! - checked for **robust stability** on the design model: the small-gain condition for
//!   additive uncertainty, `||W_delta K S||_inf < 1` with `S = (I + G0 K)^-1` (Zhou, Doyle &
//!   Glover 1996, Thm. 9.5), evaluated on the closed loop of the continuous controller;
//! - checked against the rig's **exact model error** (known in simulation) on a dense grid to
//!   Nyquist: is it inside `|W_delta|` at every frequency, and by how much where it is not;
//! - closed around the rig's sampled linearisation with its computation delay at 0, 1, ...,
//!   10 krpm (`crate::nominal::loop_over_speed`).
//!
//! The nominal `Wp` and `Win` are kept (issue 16: change them only with numbers that show
//! why). Measured on the FE and SysId designs with the W_delta over speed
//! (`crate::scheduling_intelligent::OverSpeedDesign`, 2026-12-24; worst rig sensitivity peak
//! over 0-10 krpm, mean SSE at 0 g, sweep speeds levitated with the 1 g mass), nominal
//! weights first: FE 12.55 dB, 20,956 um^2, 18 of 21; SysId 13.97 dB, 28,762 um^2, 19 of 21
//! (on 2026-12-25, after the W_delta fit's later passes gave the FE over-speed W_delta order
//! 16: FE 12.00 dB, 19,442 um^2, 17 of 21).
//! `Wp`'s corner 2, 4 and 8 times higher (6, 12, 24 Hz): FE 12.00 / 12.49 / 14.84 dB,
//! 20,813 / 21,366 / 23,544 um^2, 18 of 21 each; SysId 14.91 / 16.50 / 18.65 dB, 29,559 /
//! 31,519 / 35,928 um^2, 17 of 21 each. Its high-frequency gain doubled: FE 12.01 dB,
//! 18,129 um^2, 19 of 21. An input-disturbance channel (`Wp S G0 Wd`, `Wd` 10 to 1000):
//! within 0.4 dB and 6 % of the nominal. None meets the targets (12 dB, no touchdown, SSE
//! below the seed PID's 8,367 um^2): the SSE is set by the bending critical speed (FE 133,333
//! and SysId 307,160 um^2 at 6.5 krpm against the PID's 11,146), where W_delta keeps
//! `|K S|` small at the bending pair, so no weight on `S` alone can add damping there.

use crate::context::Study;
use crate::design::{sampled_model, DesignModel};
use crate::error::{Result, StudyError};
use crate::nominal::{context, design_for, load_weights, loop_over_speed, worst_peak, Design, SpeedCheck};
use crate::uncertainty::{exact_error, BoundEstimator, BoundModel, ErrorBound, FormSummary};
use lti::StateSpace;
use serde::Serialize;
use std::f64::consts::PI;
use synthesis::mixsyn::NominalWeights;
use synthesis::mixsyn::UncertaintyForm;
use synthesis::realize::SensitivityZone;
use synthesis::GeneralizedPlant;

/// The uncertainty form of the intelligent designs (module documentation).
pub const INTELLIGENT_FORM: UncertaintyForm = UncertaintyForm::Additive;
/// Points of the dense log grid the exact error is checked on (1 Hz to just below Nyquist).
pub const TRUTH_POINTS: usize = 600;
/// Lowest frequency of the truth check (Hz).
pub const TRUTH_LOW_HZ: f64 = 1.0;

/// The small-gain condition on the design model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RobustStability {
    /// `||W_delta K S||_inf` on the design plant.
    pub norm: f64,
    /// Its peak frequency (Hz), when finite.
    pub peak_hz: Option<f64>,
    /// `1 / norm`: how much larger the uncertainty could be (a factor) before the condition fails.
    pub margin: f64,
    /// `norm < 1`: stable for every additive perturbation inside W_delta.
    pub holds: bool,
    /// The smallest `||[W_delta K S; Win K S]||_inf` any controller achieves on the design
    /// plant (the same problem with `Wp` scaled by [`FLOOR_WP_SCALE`]): above 1, no
    /// controller meets the small-gain condition with this W_delta and the seed's `Win`,
    /// whatever the performance weight.
    pub floor: f64,
}

/// Scale of `Wp` in the [`RobustStability::floor`] problem (performance asked for at a
/// millionth of the nominal; zero would leave the plant without a `Wp` state to stabilise).
pub const FLOOR_WP_SCALE: f64 = 1e-6;

/// The rig's exact additive model error against `|W_delta|` on a dense grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TruthCheck {
    /// Grid points (1 Hz to just below Nyquist, log spaced).
    pub points: usize,
    /// Fraction of the points of the measured band (5 Hz - 1 kHz) where the exact error is
    /// inside `|W_delta|`.
    pub covered_in_band: f64,
    /// The same over the whole grid.
    pub covered: f64,
    /// Smallest `20 log10(|W_delta| / error)` in the measured band (dB; negative: outside).
    pub worst_margin_in_band_db: f64,
    /// Where (Hz).
    pub worst_in_band_hz: f64,
    /// Smallest margin over the whole grid (dB) and where (Hz).
    pub worst_margin_db: f64,
    /// Where (Hz).
    pub worst_hz: f64,
}

/// One intelligent design and its checks.
#[derive(Debug, Clone)]
pub struct IntelligentDesign {
    /// Design model.
    pub model: DesignModel,
    /// Scale of the performance weight `Wp` against the nominal (1: the seed's weights).
    pub wp_scale: f64,
    /// The fit of W_delta to the bound of the uncertainty study (`None`: W_delta was given).
    pub uncertainty: Option<FormSummary>,
    /// What that bound was computed from (`None`: W_delta was given).
    pub estimator: Option<BoundEstimator>,
    /// The W_delta itself.
    pub wdelta: StateSpace,
    /// Synthesis, realisation and the rig loop at the design speed.
    pub design: Design,
    /// The small-gain condition on the design model.
    pub robust_stability: RobustStability,
    /// The exact model error against W_delta.
    pub truth: TruthCheck,
    /// The rig loop at every test speed.
    pub checks: Vec<SpeedCheck>,
}

impl IntelligentDesign {
    /// Stable on the rig's sampled linearisation at every test speed.
    pub fn stable_everywhere(&self) -> bool {
        self.checks.iter().all(|c| c.check.spectral_radius < 1.0)
    }
}

/// The additive W_delta a design uses: fitted to a bound of the uncertainty study, or given
/// (a file of the user's).
#[derive(Debug, Clone)]
pub struct DesignWeight {
    /// W_delta (SISO, continuous, stable).
    pub wdelta: StateSpace,
    /// Its fit to the bound, when it was fitted to one.
    pub fit: Option<FormSummary>,
    /// What that bound was computed from, when it was fitted to one.
    pub estimator: Option<BoundEstimator>,
}

impl DesignWeight {
    /// The W_delta fitted to `bound` (the additive bound of the uncertainty study against the
    /// design model).
    pub fn from_bound(bound: &ErrorBound) -> Self {
        DesignWeight {
            wdelta: bound.fit.weight.clone(),
            fit: Some(FormSummary::from(bound)),
            estimator: Some(match bound.model {
                BoundModel::Cin(_) | BoundModel::ResidualCin(_) => BoundEstimator::Cin,
                BoundModel::LocationScale(_) => BoundEstimator::LocationScale,
            }),
        }
    }

    /// A given W_delta, checked: SISO, continuous and stable (the weights of an H-infinity
    /// design must be); errors name `wdelta`.
    pub fn given(wdelta: StateSpace) -> Result<Self> {
        let (p, m) = (wdelta.outputs(), wdelta.inputs());
        if (p, m) != (1, 1) {
            return Err(StudyError::invalid(
                "wdelta",
                format!("{p}x{m} system"),
                "a SISO (1x1) W_delta",
            ));
        }
        if !wdelta.domain().is_continuous() {
            return Err(StudyError::invalid(
                "wdelta",
                "a discrete system",
                "a continuous W_delta",
            ));
        }
        let poles = lti::analysis::poles(&wdelta)?;
        if let Some(p) = poles.iter().find(|p| p.re >= 0.0) {
            return Err(StudyError::invalid(
                "wdelta",
                format!("a pole at {:.3e}{:+.3e}j", p.re, p.im),
                "a stable W_delta (every pole in the open left half-plane)",
            ));
        }
        Ok(DesignWeight {
            wdelta,
            fit: None,
            estimator: None,
        })
    }
}

/// Designs the intelligent controller on `model` with the additive W_delta `w` and checks it.
pub fn design(study: &Study, model: DesignModel, w: &DesignWeight) -> Result<IntelligentDesign> {
    design_scaled(study, model, w, 1.0)
}

/// The nominal weights with `Wp` scaled by `scale`.
fn scaled_weights(scale: f64) -> Result<NominalWeights> {
    let mut w = load_weights(None)?;
    w.wp.num.iter_mut().for_each(|v| *v *= scale);
    Ok(w)
}

/// The generalized plant around `g0` with `Wp` scaled by `wp_scale` and `wdelta`.
fn plant_at(g0: &StateSpace, wdelta: &StateSpace, wp_scale: f64, what: &str) -> Result<GeneralizedPlant> {
    scaled_weights(wp_scale)?
        .generalized_plant_with(g0, wdelta, INTELLIGENT_FORM)
        .map_err(|e| context(e, &format!("generalized plant around {what} (Wp x {wp_scale:.3e})")))
}

/// The smallest gamma on the plant with `Wp` scaled by `wp_scale`.
fn gamma_opt_at(g0: &StateSpace, wdelta: &StateSpace, wp_scale: f64, what: &str) -> Result<f64> {
    let gp = plant_at(g0, wdelta, wp_scale, what)?;
    Ok(synthesis::hinfsyn(&gp, &synthesis::HinfOptions::default())
        .map_err(|e| context(e, &format!("H-infinity synthesis on {what} (Wp x {wp_scale:.3e})")))?
        .gamma_opt)
}

/// As [`design`] with the performance weight `Wp` scaled by `wp_scale`.
pub fn design_scaled(study: &Study, model: DesignModel, w: &DesignWeight, wp_scale: f64) -> Result<IntelligentDesign> {
    let wdelta = w.wdelta.clone();
    let g0 = model.design_plant(study)?;
    let what = format!("the {} model with its W_delta", model.label());
    let gp = plant_at(&g0, &wdelta, wp_scale, &what)?;
    let design = design_for(study, &gp, None, &what)?;
    let floor = gamma_opt_at(&g0, &wdelta, FLOOR_WP_SCALE, &what)?;
    let robust_stability = small_gain(&gp, &design.hinf.controller, floor)?;
    let truth = truth_check(study, model, &wdelta)?;
    let checks = loop_over_speed(study, &design.realized.discrete)?;
    Ok(IntelligentDesign {
        model,
        wp_scale,
        uncertainty: w.fit.clone(),
        estimator: w.estimator,
        wdelta,
        design,
        robust_stability,
        truth,
        checks,
    })
}

/// The robust-first design's bound on gamma_opt: the controller is designed 1 % above it
/// (`synthesis::HinfOptions`), so every channel, the small-gain one included, stays below 1.
pub const ROBUST_FIRST_GAMMA: f64 = 0.985;
/// Bisection steps on `log10` of the `Wp` scale between [`FLOOR_WP_SCALE`] and 1 (six
/// decades in 2^-10 steps: the scale found is within a factor 1.014 of the largest).
pub const ROBUST_FIRST_STEPS: usize = 10;

/// The robust-first design on `model`: the largest performance weight (`Wp` scaled by
/// `s` in `[FLOOR_WP_SCALE, 1]`, bisection on `log10 s`) whose optimal gamma is at most
/// [`ROBUST_FIRST_GAMMA`], so that the small-gain condition holds; `None` when even the floor
/// is above it (no controller is robustly stable against this W_delta with the seed's Win).
pub fn robust_first(study: &Study, model: DesignModel, w: &DesignWeight) -> Result<Option<IntelligentDesign>> {
    let wdelta = &w.wdelta;
    let g0 = model.design_plant(study)?;
    let what = format!("the {} model with its W_delta", model.label());
    if gamma_opt_at(&g0, wdelta, FLOOR_WP_SCALE, &what)? > ROBUST_FIRST_GAMMA {
        return Ok(None);
    }
    let scale = if gamma_opt_at(&g0, wdelta, 1.0, &what)? <= ROBUST_FIRST_GAMMA {
        1.0
    } else {
        let (mut lo, mut hi) = (FLOOR_WP_SCALE.log10(), 0.0);
        for _ in 0..ROBUST_FIRST_STEPS {
            let mid = 0.5 * (lo + hi);
            if gamma_opt_at(&g0, wdelta, 10f64.powf(mid), &what)? <= ROBUST_FIRST_GAMMA {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        10f64.powf(lo)
    };
    Ok(Some(design_scaled(study, model, w, scale)?))
}

/// `||W_delta K S||_inf`: the `r -> z3` block of the closed loop of Fig. 3.3 (inputs `[r; u]`,
/// outputs `[z1; z2; z3; e]`, `crate::nominal` wiring).
fn small_gain(gp: &GeneralizedPlant, k: &StateSpace, floor: f64) -> Result<RobustStability> {
    let cl = gp.closed_loop(k)?;
    let ny = gp.nmeas();
    let nu = gp.ncon();
    let z3: Vec<usize> = (ny + nu..cl.outputs()).collect();
    let r: Vec<usize> = (0..ny).collect();
    let wks = lti::connect::select(&cl, &r, &z3)?;
    let peak = lti::norms::hinf_norm(&wks)?;
    Ok(RobustStability {
        norm: peak.norm,
        peak_hz: peak.peak_rad_s.is_finite().then(|| peak.peak_rad_s / (2.0 * PI)),
        margin: 1.0 / peak.norm,
        holds: peak.norm < 1.0,
        floor,
    })
}

/// The exact additive error of `model` (with its electronics, sampled with the rig's delay)
/// against `|W_delta|` on [`TRUTH_POINTS`] log points from [`TRUTH_LOW_HZ`] to just below
/// Nyquist.
pub fn truth_check(study: &Study, model: DesignModel, wdelta: &StateSpace) -> Result<TruthCheck> {
    let nyquist = 0.5 / study.config().rig.sample_time_s;
    let freqs = lti::freq::logspace(TRUTH_LOW_HZ.log10(), (0.999 * nyquist).log10(), TRUTH_POINTS);
    let g0d = sampled_model(study, &model.electronics_model(study)?)?;
    let exact = exact_error(study, &freqs, &g0d)?;
    let omegas: Vec<f64> = freqs.iter().map(|f| 2.0 * PI * f).collect();
    let w = lti::freq::freqresp(wdelta, &omegas)?;
    let margins: Vec<f64> = w
        .iter()
        .zip(&exact.additive[0])
        .map(|(h, e)| 20.0 * (h[(0, 0)].norm() / e.max(f64::MIN_POSITIVE)).log10())
        .collect();
    let in_band = |f: f64| (crate::uncertainty::GRID_LOW_HZ..=crate::uncertainty::GRID_HIGH_HZ).contains(&f);
    let worst = |pick: &dyn Fn(f64) -> bool| {
        freqs
            .iter()
            .zip(&margins)
            .filter(|(f, _)| pick(**f))
            .fold(
                (f64::NAN, f64::INFINITY),
                |a, (f, m)| if *m < a.1 { (*f, *m) } else { a },
            )
    };
    let fraction = |pick: &dyn Fn(f64) -> bool| {
        let (n, k) = freqs
            .iter()
            .zip(&margins)
            .filter(|(f, _)| pick(**f))
            .fold((0usize, 0usize), |(n, k), (_, m)| (n + 1, k + usize::from(*m >= 0.0)));
        k as f64 / n.max(1) as f64
    };
    let (band_hz, band_db) = worst(&in_band);
    let (all_hz, all_db) = worst(&|_| true);
    Ok(TruthCheck {
        points: freqs.len(),
        covered_in_band: fraction(&in_band),
        covered: fraction(&|_| true),
        worst_margin_in_band_db: band_db,
        worst_in_band_hz: band_hz,
        worst_margin_db: all_db,
        worst_hz: all_hz,
    })
}

/// The summary of an intelligent design (`amb synth intelligent --json`).
#[derive(Debug, Clone, Serialize)]
pub struct IntelligentSummary {
    /// Design model.
    pub model: DesignModel,
    /// Uncertainty form.
    pub form: UncertaintyForm,
    /// Scale of `Wp` against the nominal weights.
    pub wp_scale: f64,
    /// W_delta's fit to the bound of the uncertainty study (`None`: W_delta was given).
    pub uncertainty: Option<FormSummary>,
    /// What that bound was computed from (`None`: W_delta was given).
    pub estimator: Option<BoundEstimator>,
    /// Smallest gamma proven achievable.
    pub gamma_opt: f64,
    /// Design gamma.
    pub gamma: f64,
    /// Certified closed-loop norm on the design plant.
    pub certified_norm: f64,
    /// Order of the discrete controller.
    pub controller_order: usize,
    /// The small-gain condition on the design model.
    pub robust_stability: RobustStability,
    /// The exact model error against W_delta.
    pub truth: TruthCheck,
    /// Stable on the rig at every test speed.
    pub stable_on_rig: bool,
    /// Worst output-sensitivity peak over the stable test speeds (dB) and its speed (rpm).
    pub worst_sensitivity_db: Option<f64>,
    /// Its speed (rpm).
    pub worst_sensitivity_rpm: Option<f64>,
    /// Its ISO 14839-3 zone.
    pub worst_zone: Option<SensitivityZone>,
    /// The rig loop at every test speed.
    pub rig_loop_over_speed: Vec<SpeedCheck>,
}

impl From<&IntelligentDesign> for IntelligentSummary {
    fn from(d: &IntelligentDesign) -> Self {
        let worst = worst_peak(&d.checks);
        IntelligentSummary {
            model: d.model,
            form: INTELLIGENT_FORM,
            wp_scale: d.wp_scale,
            uncertainty: d.uncertainty.clone(),
            estimator: d.estimator,
            gamma_opt: d.design.hinf.gamma_opt,
            gamma: d.design.hinf.gamma,
            certified_norm: d.design.hinf.certificate.norm,
            controller_order: d.design.realized.orders.1,
            robust_stability: d.robust_stability,
            truth: d.truth,
            stable_on_rig: d.stable_everywhere(),
            worst_sensitivity_db: worst.map(|w| w.1),
            worst_sensitivity_rpm: worst.map(|w| w.0),
            worst_zone: worst.map(|w| SensitivityZone::of(10f64.powf(w.1 / 20.0))),
            rig_loop_over_speed: d.checks.clone(),
        }
    }
}
