//! The seed's nominal H-infinity controllers (Sec. 3.2): one per design model at the design
//! speed with the same weights, realised for the rig and checked on its sampled
//! linearisation; `amb synth nominal`.

use crate::config::RigConfig;
use crate::output::{print_json, say, write_atomic};
use crate::uncertainty_study::{design_model, DesignModel};
use anyhow::{bail, Context, Result};
use rig::plant::RigPlant;
use serde::Serialize;
use std::path::Path;
use synthesis::mixsyn::NominalWeights;
use synthesis::realize::{check_loop, realize, LoopCheck, Realized};
use synthesis::{hinfsyn, HinfOptions, HinfSynthesis};

/// One nominal design and its checks.
pub struct NominalDesign {
    /// Synthesis result (continuous controller, gammas, certificate).
    pub hinf: HinfSynthesis,
    /// The rig-ready discrete controller.
    pub realized: Realized,
    /// The sampled loop on the rig's linearisation at the design speed (with its delay).
    pub design_loop: LoopCheck,
}

/// Loads `--weights FILE` (TOML with `wp`, `win`, `wdelta` as `{num, den}` and `form`) or the
/// defaults of `synthesis::mixsyn`.
pub fn load_weights(path: Option<&Path>) -> Result<NominalWeights> {
    let w = match path {
        None => NominalWeights::default(),
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
            toml::from_str(&text).with_context(|| format!("weights file {}", p.display()))?
        }
    };
    w.validate().context("weights")?;
    Ok(w)
}

/// The design plant: the chosen model (FE: the seed's eighth-order reduction, Eq. 2.16, four
/// modes: the rigid-body modes on the bearings) with the loop's known electronics at their
/// nominal (data-sheet) values: on each control input a first-order Pade approximation of the
/// digital lag, `(1 - s tau / 2) / (1 + s tau / 2)` with `tau = (delay + 1/2) T` (computation
/// delay plus the half sample of the zero-order hold; Franklin, Powell & Workman, Sec. 4.3.2),
/// and the first-order current amplifier; on each measurement the second-order Butterworth
/// anti-alias filter (standard practice for a sampled AMB loop).
/// The identified model already contains amplifier and filter (it maps commanded currents
/// to sensor readings); only the lag is added to it.
///
/// Why the FE model enters with four modes, not the six of `rotor::reduction::DEFAULT_MODES`:
/// measured on the rig's sampled linearisation at 0, 1, ..., 10 krpm with the nominal weights,
/// the six-mode model's lightly damped 93/101 Hz bending pair (1 % design damping) makes the
/// H-infinity controller place zeros on it (the pole-zero cancellation of mixed-sensitivity
/// designs); the rig's pair is at 92/100 Hz at 6 krpm and moves with speed (gyroscopics), and
/// the loop goes unstable away from the design speed (max |z| 1.0036; 1.0035 with eight
/// modes; 1.0008 and 1.0020 even at 10 % design damping). With the seed's eighth-order model
/// the controller has no notch there and is stable at every test speed: max |z| 0.9994.
pub fn design_plant(cfg: &RigConfig, model: DesignModel) -> Result<lti::StateSpace> {
    let mut g0 = match model {
        DesignModel::Fe => {
            let w = rotor::rpm_to_rad_s(cfg.rig.design_speed_rpm);
            rotor::reduction::ReducedPlant::new(
                &rotor::fe::FeRotor::new(&cfg.fe)?,
                rotor::reduction::SEED_EIGHTH_ORDER_MODES,
            )?
            .state_space(w)?
        }
        _ => design_model(cfg, model)?,
    };
    let mut input = sampling_lag(cfg, g0.inputs())?;
    let vr = &cfg.virtual_rig;
    if model != DesignModel::Sysid {
        let wa = 2.0 * std::f64::consts::PI * vr.amplifier_bandwidth_hz;
        let amp = lti::weights::tf(&[1.0], &[1.0 / wa, 1.0], lti::TimeDomain::Continuous)?;
        input = lti::connect::series(&input, &lti::weights::diagonal_weight(&amp, g0.inputs())?)?;
        let wf = 2.0 * std::f64::consts::PI * vr.anti_alias_hz;
        let aa = lti::weights::second_order_lowpass(1.0, wf, std::f64::consts::FRAC_1_SQRT_2)?;
        let out = lti::weights::diagonal_weight(&aa, g0.outputs())?;
        g0 = lti::connect::series(&g0, &out)?;
    }
    Ok(lti::connect::series(&input, &g0)?)
}

/// The computation delay plus the ZOH's half sample as a first-order Pade lag per input:
/// `(1 - s tau / 2) / (1 + s tau / 2)`, `tau = (delay + 1/2) T`.
pub fn sampling_lag(cfg: &RigConfig, inputs: usize) -> Result<lti::StateSpace> {
    let tau = (cfg.virtual_rig.delay_samples as f64 + 0.5) * cfg.rig.sample_time_s;
    let pade = lti::weights::tf(&[-tau / 2.0, 1.0], &[tau / 2.0, 1.0], lti::TimeDomain::Continuous)?;
    Ok(lti::weights::diagonal_weight(&pade, inputs)?)
}

/// Designs, realises and checks one nominal controller.
pub fn nominal_design(
    cfg: &RigConfig,
    plant: &RigPlant,
    model: DesignModel,
    weights: &NominalWeights,
    order: Option<usize>,
) -> Result<NominalDesign> {
    let g0 = design_plant(cfg, model)?;
    design_on(cfg, plant, &g0, weights, order, &format!("the {model:?} model"))
}

/// Designs on the continuous design plant `g0` (electronics included), realises the
/// controller at the rig's rate and checks it on the rig's sampled linearisation.
pub fn design_on(
    cfg: &RigConfig,
    plant: &RigPlant,
    g0: &lti::StateSpace,
    weights: &NominalWeights,
    order: Option<usize>,
    what: &str,
) -> Result<NominalDesign> {
    let gp = weights
        .generalized_plant(g0)
        .with_context(|| format!("generalized plant around {what}"))?;
    let hinf = hinfsyn(&gp, &HinfOptions::default()).with_context(|| format!("H-infinity synthesis on {what}"))?;
    let dt = cfg.rig.sample_time_s;
    let realized = realize(&hinf.controller, dt, order, hinf.certificate.peak_rad_s)?;
    let g = plant.sampled_linearisation(
        rotor::rpm_to_rad_s(cfg.rig.design_speed_rpm),
        dt,
        cfg.virtual_rig.delay_samples,
    )?;
    let design_loop = check_loop(&g, &realized.discrete)?;
    Ok(NominalDesign {
        hinf,
        realized,
        design_loop,
    })
}

/// The rig loop at one test speed.
#[derive(Serialize)]
pub struct SpeedCheck {
    /// Rotor speed (rpm).
    pub rpm: f64,
    /// The sampled loop there.
    #[serde(flatten)]
    pub check: LoopCheck,
}

/// Test speeds of the linear checks: 0 to the rig's maximum speed in 1000 rpm steps (and the
/// maximum itself).
pub fn check_speeds(cfg: &RigConfig) -> Vec<f64> {
    let mut v: Vec<f64> = (0..)
        .map(|k| 1000.0 * k as f64)
        .take_while(|r| *r < cfg.rig.max_speed_rpm)
        .collect();
    v.push(cfg.rig.max_speed_rpm);
    v
}

/// The rig-convention controller `k` closed around the rig's sampled linearisation (with its
/// computation delay) at every [`check_speeds`] speed.
pub fn loop_over_speed(cfg: &RigConfig, plant: &RigPlant, k: &lti::StateSpace) -> Result<Vec<SpeedCheck>> {
    check_speeds(cfg)
        .into_iter()
        .map(|rpm| {
            let g = plant.sampled_linearisation(
                rotor::rpm_to_rad_s(rpm),
                cfg.rig.sample_time_s,
                cfg.virtual_rig.delay_samples,
            )?;
            Ok(SpeedCheck {
                rpm,
                check: check_loop(&g, k)?,
            })
        })
        .collect()
}

#[derive(Serialize)]
struct NominalOutput<'a> {
    model: DesignModel,
    gamma_opt: f64,
    gamma: f64,
    certified_norm: f64,
    controller_order: usize,
    reduction_loss: f64,
    prewarp_rad_s: Option<f64>,
    rig_loop_at_design_speed: &'a LoopCheck,
    rig_loop_over_speed: &'a [SpeedCheck],
    out: Option<&'a Path>,
}

/// Runs `amb synth nominal`.
pub fn nominal_cmd(
    model: DesignModel,
    weights: Option<&Path>,
    order: Option<usize>,
    out: Option<&Path>,
    config: Option<&Path>,
    json: bool,
) -> Result<()> {
    let cfg = RigConfig::load(config)?;
    let w = load_weights(weights)?;
    let plant = crate::rig_commands::plant(&cfg)?;
    let d = nominal_design(&cfg, &plant, model, &w, order)?;
    if d.design_loop.spectral_radius >= 1.0 {
        let g = plant.sampled_linearisation(
            rotor::rpm_to_rad_s(cfg.rig.design_speed_rpm),
            cfg.rig.sample_time_s,
            cfg.virtual_rig.delay_samples,
        )?;
        let cl = lti::connect::feedback(&g, &d.realized.discrete, lti::connect::FeedbackSign::Positive)?;
        let bad: Vec<String> = lti::analysis::poles(&cl)?
            .iter()
            .filter(|z| z.norm() >= 1.0 && z.im >= 0.0)
            .map(|z| {
                format!(
                    "|z| {:.5} at {:.1} Hz",
                    z.norm(),
                    z.arg() / (2.0 * std::f64::consts::PI * cfg.rig.sample_time_s)
                )
            })
            .collect();
        bail!(
            "unstable closed-loop poles: {}; the {model:?}-model controller is certified on its design plant (norm {:.4} <= gamma {:.4}) but destabilises the rig's sampled linearisation at {} rpm (spectral radius {:.6}); not written",
            bad.join(", "),
            d.hinf.certificate.norm,
            d.hinf.gamma,
            cfg.rig.design_speed_rpm,
            d.design_loop.spectral_radius
        );
    }
    if let Some(p) = out {
        write_atomic(p, serde_json::to_string_pretty(&d.realized.discrete)?.as_bytes())?;
    }
    let over_speed = loop_over_speed(&cfg, &plant, &d.realized.discrete)?;
    let o = NominalOutput {
        model,
        gamma_opt: d.hinf.gamma_opt,
        gamma: d.hinf.gamma,
        certified_norm: d.hinf.certificate.norm,
        controller_order: d.realized.orders.1,
        reduction_loss: d.realized.reduction_loss,
        prewarp_rad_s: d.realized.prewarp_rad_s,
        rig_loop_at_design_speed: &d.design_loop,
        rig_loop_over_speed: &over_speed,
        out,
    };
    if json {
        return print_json(&o);
    }
    let l = &d.design_loop;
    let worst = over_speed
        .iter()
        .max_by(|a, b| a.check.spectral_radius.total_cmp(&b.check.spectral_radius));
    let unstable: Vec<String> = over_speed
        .iter()
        .filter(|c| c.check.spectral_radius >= 1.0)
        .map(|c| format!("{:.0}", c.rpm))
        .collect();
    let speed_line = match worst {
        Some(w) if unstable.is_empty() => format!(
            "\nstable at all {} test speeds 0-{:.0} rpm (largest |z| {:.6} at {:.0} rpm); sensitivity peaks {}",
            over_speed.len(),
            cfg.rig.max_speed_rpm,
            w.check.spectral_radius,
            w.rpm,
            over_speed
                .iter()
                .map(|c| format!("{:.0}: {:.1} dB ({})", c.rpm, c.check.sensitivity_peak_db, c.check.zone))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Some(w) => format!(
            "\nUNSTABLE on the rig at {} rpm (largest |z| {:.6} at {:.0} rpm)",
            unstable.join(", "),
            w.check.spectral_radius,
            w.rpm
        ),
        None => String::new(),
    };
    say(&(format!(
        "nominal H-infinity controller on the {model:?} model at {} rpm: gamma_opt {:.4}, designed at {:.4}, certified norm {:.4}; order {} (reduction loss {:.2e}), Tustin at {} s{}\nrig's sampled loop at {} rpm: spectral radius {:.6}, output sensitivity peak {:.2} dB at {:.1} Hz (ISO 14839-3 zone {}), gain margin >= {:.1} dB, phase margin >= {:.1} deg{}",
        cfg.rig.design_speed_rpm,
        d.hinf.gamma_opt,
        d.hinf.gamma,
        d.hinf.certificate.norm,
        d.realized.orders.1,
        d.realized.reduction_loss,
        cfg.rig.sample_time_s,
        d.realized.prewarp_rad_s.map(|w| format!(" prewarped at {:.1} Hz", w / (2.0 * std::f64::consts::PI))).unwrap_or_default(),
        cfg.rig.design_speed_rpm,
        l.spectral_radius,
        l.sensitivity_peak_db,
        l.peak_hz.unwrap_or(f64::NAN),
        l.zone,
        l.gain_margin_db,
        l.phase_margin_deg,
        out.map(|p| format!("\nrig-ready discrete controller (u = K y) written to {}", p.display())).unwrap_or_default()
    ) + &speed_line))
}
