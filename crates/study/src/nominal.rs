//! The seed's nominal H-infinity controllers (Sec. 3.2): one per design model at the design
//! speed with the same weights (`synthesis::mixsyn`), realised for the rig and checked on its
//! sampled linearisation at the design speed and over the speed range.

use crate::context::Study;
use crate::design::DesignModel;
use crate::error::{Result, StudyError};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::Path;
use synthesis::mixsyn::NominalWeights;
use synthesis::realize::{check_loop, realize, LoopCheck, Realized};
use synthesis::{hinfsyn, HinfOptions, HinfSynthesis};

/// One design and its checks.
#[derive(Debug, Clone)]
pub struct Design {
    /// Synthesis result (continuous controller, gammas, certificate).
    pub hinf: HinfSynthesis,
    /// The rig-ready discrete controller.
    pub realized: Realized,
    /// The sampled loop on the rig's linearisation at the design speed (with its delay).
    pub design_loop: LoopCheck,
}

/// Reads a weights TOML file (`wp`, `win`, `wdelta` as `{num, den}` and `form`), or the
/// defaults of `synthesis::mixsyn` for `None`; checked.
pub fn load_weights(path: Option<&Path>) -> Result<NominalWeights> {
    let w = match path {
        None => NominalWeights::default(),
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| StudyError::file("weights", p, e))?;
            toml::from_str(&text).map_err(|e| StudyError::file("weights", p, one_line(&e.to_string())))?
        }
    };
    w.validate().map_err(|e| match path {
        Some(p) => StudyError::file("weights", p, e),
        None => e.into(),
    })?;
    Ok(w)
}

/// A multi-line message (toml's carets) as one line.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The rig's sampled linearisation at `rpm` with its computation delay.
pub fn rig_loop_plant(study: &Study, rpm: f64) -> Result<lti::StateSpace> {
    let cfg = study.config();
    Ok(study.plant()?.sampled_linearisation(
        rotor::rpm_to_rad_s(rpm),
        cfg.rig.sample_time_s,
        cfg.virtual_rig.delay_samples,
    )?)
}

/// Designs, realises and checks one nominal controller on `model`'s design plant.
pub fn nominal_design(
    study: &Study,
    model: DesignModel,
    weights: &NominalWeights,
    order: Option<usize>,
) -> Result<Design> {
    let g0 = model.design_plant(study)?;
    design_on(study, &g0, weights, order, &format!("the {} model", model.label()))
}

/// Designs on the continuous design plant `g0` (electronics included), realises the
/// controller at the rig's rate and checks it on the rig's sampled linearisation at the
/// design speed.
pub fn design_on(
    study: &Study,
    g0: &lti::StateSpace,
    weights: &NominalWeights,
    order: Option<usize>,
    what: &str,
) -> Result<Design> {
    let gp = weights
        .generalized_plant(g0)
        .map_err(|e| context(e, &format!("generalized plant around {what}")))?;
    design_for(study, &gp, order, what)
}

/// Synthesises on the generalized plant `gp` (built around `what`), realises the controller
/// at the rig's rate and checks it on the rig's sampled linearisation at the design speed.
pub fn design_for(study: &Study, gp: &synthesis::GeneralizedPlant, order: Option<usize>, what: &str) -> Result<Design> {
    let cfg = study.config();
    let hinf =
        hinfsyn(gp, &HinfOptions::default()).map_err(|e| context(e, &format!("H-infinity synthesis on {what}")))?;
    let realized = realize(
        &hinf.controller,
        cfg.rig.sample_time_s,
        order,
        hinf.certificate.peak_rad_s,
    )?;
    let design_loop = check_loop(&rig_loop_plant(study, cfg.rig.design_speed_rpm)?, &realized.discrete)?;
    Ok(Design {
        hinf,
        realized,
        design_loop,
    })
}

/// A synthesis error with what was being done.
pub(crate) fn context(e: synthesis::SynthesisError, what: &str) -> StudyError {
    StudyError::Experiment {
        what: what.to_string(),
        reason: e.to_string(),
    }
}

/// Refuses a design that destabilises the rig's sampled loop at the design speed, naming the
/// unstable closed-loop poles.
pub fn ensure_stable_on_rig(study: &Study, d: &Design, model: DesignModel) -> Result<()> {
    if d.design_loop.spectral_radius < 1.0 {
        return Ok(());
    }
    let cfg = study.config();
    let g = rig_loop_plant(study, cfg.rig.design_speed_rpm)?;
    let cl = lti::connect::feedback(&g, &d.realized.discrete, lti::connect::FeedbackSign::Positive)?;
    let bad: Vec<String> = lti::analysis::poles(&cl)?
        .iter()
        .filter(|z| z.norm() >= 1.0 && z.im >= 0.0)
        .map(|z| {
            format!(
                "|z| {:.5} at {:.1} Hz",
                z.norm(),
                z.arg() / (2.0 * PI * cfg.rig.sample_time_s)
            )
        })
        .collect();
    Err(StudyError::DestabilisesRig(format!(
        "unstable closed-loop poles: {}; the {}-model controller is certified on its design plant (norm {:.4} <= \
         gamma {:.4}) but destabilises the rig's sampled linearisation at {} rpm (spectral radius {:.6})",
        bad.join(", "),
        model.label(),
        d.hinf.certificate.norm,
        d.hinf.gamma,
        cfg.rig.design_speed_rpm,
        d.design_loop.spectral_radius
    )))
}

/// The rig loop at one test speed.
#[derive(Debug, Clone, Serialize)]
pub struct SpeedCheck {
    /// Rotor speed (rpm).
    pub rpm: f64,
    /// The sampled loop there.
    #[serde(flatten)]
    pub check: LoopCheck,
}

/// Test speeds of the linear checks: 0 to the rig's maximum speed in 1000 rpm steps (and the
/// maximum itself).
pub fn check_speeds(study: &Study) -> Vec<f64> {
    let max = study.config().rig.max_speed_rpm;
    let mut v: Vec<f64> = (0..).map(|k| 1000.0 * k as f64).take_while(|r| *r < max).collect();
    v.push(max);
    v
}

/// The rig-convention controller `k` closed around the rig's sampled linearisation (with its
/// computation delay) at every [`check_speeds`] speed.
pub fn loop_over_speed(study: &Study, k: &lti::StateSpace) -> Result<Vec<SpeedCheck>> {
    loop_at_speeds(study, k, &check_speeds(study))
}

/// The sampled rig loop with `k` (discrete, at the rig's rate) checked at the given speeds
/// (rpm).
pub fn loop_at_speeds(study: &Study, k: &lti::StateSpace, speeds_rpm: &[f64]) -> Result<Vec<SpeedCheck>> {
    speeds_rpm
        .iter()
        .map(|&rpm| {
            Ok(SpeedCheck {
                rpm,
                check: check_loop(&rig_loop_plant(study, rpm)?, k)?,
            })
        })
        .collect()
}

/// Largest closed-loop spectral radius over the checks, and whether every check is stable.
pub fn worst_radius(checks: &[SpeedCheck]) -> (f64, bool) {
    let worst = checks.iter().map(|c| c.check.spectral_radius).fold(0.0, f64::max);
    (worst, checks.iter().all(|c| c.check.spectral_radius < 1.0))
}

/// The worst output-sensitivity peak (dB) over the stable test speeds and its speed.
pub fn worst_peak(checks: &[SpeedCheck]) -> Option<(f64, f64)> {
    checks
        .iter()
        .filter(|c| c.check.spectral_radius < 1.0)
        .map(|c| (c.rpm, c.check.sensitivity_peak_db))
        .fold(None, |a: Option<(f64, f64)>, b| match a {
            Some(x) if x.1 >= b.1 => Some(x),
            _ => Some(b),
        })
}

/// The summary of a nominal design (`amb synth nominal --json`).
#[derive(Debug, Clone, Serialize)]
pub struct DesignSummary {
    /// Design model.
    pub model: DesignModel,
    /// Smallest gamma proven achievable.
    pub gamma_opt: f64,
    /// Design gamma.
    pub gamma: f64,
    /// Certified closed-loop norm on the design plant.
    pub certified_norm: f64,
    /// Order of the discrete controller.
    pub controller_order: usize,
    /// Relative loss of the order reduction (0 without).
    pub reduction_loss: f64,
    /// Tustin prewarping frequency (rad/s).
    pub prewarp_rad_s: Option<f64>,
    /// The rig loop at the design speed.
    pub rig_loop_at_design_speed: LoopCheck,
    /// The rig loop at every test speed.
    pub rig_loop_over_speed: Vec<SpeedCheck>,
}

impl DesignSummary {
    /// The summary of `d` on `model`, with the loop over speed.
    pub fn new(study: &Study, model: DesignModel, d: &Design) -> Result<Self> {
        Ok(DesignSummary {
            model,
            gamma_opt: d.hinf.gamma_opt,
            gamma: d.hinf.gamma,
            certified_norm: d.hinf.certificate.norm,
            controller_order: d.realized.orders.1,
            reduction_loss: d.realized.reduction_loss,
            prewarp_rad_s: d.realized.prewarp_rad_s,
            rig_loop_at_design_speed: d.design_loop,
            rig_loop_over_speed: loop_over_speed(study, &d.realized.discrete)?,
        })
    }
}
