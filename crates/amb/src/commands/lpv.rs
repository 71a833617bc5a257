//! `amb synth plant`, `amb synth sf` and `amb synth lpv`: the weighted design plant at a
//! speed as a file, state-feedback H-infinity on one plant or a polytope of plants, and the
//! polytopic self-scheduled or the gain-scheduled (interpolated) controller over the rig's
//! speed range (seed Ch. 6).

use crate::commands::ModelArg;
use crate::output::{print_json, say, write_json, Bar, ConfigOpt, JsonOpt};
use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::path::{Path, PathBuf};
use study::lpv::LpvPlant;
use study::lpv_design::{LpvDesign, ScheduleDesign};
use study::nominal::load_weights;
use study::DesignModel;
use synthesis::state_feedback::state_feedback;
use synthesis::{HinfOptions, Method};

/// `amb synth plant`.
#[derive(Args)]
pub struct PlantArgs {
    /// Design model (analytic or fe: the identified model exists at one speed only).
    #[arg(long, value_enum, default_value = "analytic")]
    model: ModelArg,
    /// Rotor speed (rpm, 0 to the rig's maximum; default: the design speed).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "speed_rad_s")]
    speed_rpm: Option<f64>,
    /// Rotor speed in rad/s instead.
    #[arg(long, allow_negative_numbers = true)]
    speed_rad_s: Option<f64>,
    /// The model alone, without the loop's electronics (amplifier, anti-alias filter,
    /// sampling lag): the plant of the p1 problem with `--weights reference/p1-weights.toml`.
    #[arg(long)]
    bare_model: bool,
    /// Weights TOML (default: the documented nominal weights).
    #[arg(long)]
    weights: Option<PathBuf>,
    /// The generalized plant file to write (the format `amb synth hinf|sf --plant` reads).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    config: ConfigOpt,
    #[command(flatten)]
    json: JsonOpt,
}

/// `amb synth sf`.
#[derive(Args)]
pub struct SfArgs {
    /// Generalized plant file; give it several times for the vertices of a polytope (one
    /// common gain and Lyapunov matrix for all).
    #[arg(long, required = true)]
    plant: Vec<PathBuf>,
    /// Compute the gain at gamma_opt (1 + this).
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    suboptimality: f64,
    /// Write the gain (state-space JSON, static, u = K x).
    #[arg(long)]
    out: Option<PathBuf>,
    /// JSON output (gamma, gamma_opt, certified_norms, vertices, gain_route, elapsed_s).
    #[command(flatten)]
    json: JsonOpt,
}

/// `--method` of `amb synth lpv`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum LpvMethod {
    /// Polytopic self-scheduled (Apkarian, Gahinet & Becker 1995): any rate of speed change.
    Polytopic,
    /// Rate-bounded (Wu, Yang, Packard & Becker 1996): a parameter-dependent Lyapunov
    /// function X(Omega) = X0 + l X1, Y constant, LMIs at `--points` equally spaced speeds
    /// for |dOmega/dt| <= `--rate`.
    Pdl,
    /// Conventional gain scheduling: Riccati H-infinity at `--points` equally spaced speeds,
    /// interpolated; no guarantee between the points or while the speed changes.
    Interpolated,
}

/// `amb synth lpv`.
#[derive(Args)]
pub struct LpvArgs {
    /// Design model (analytic or fe).
    #[arg(long, value_enum, default_value = "analytic")]
    model: ModelArg,
    /// Synthesis method.
    #[arg(long, value_enum, default_value = "polytopic")]
    method: LpvMethod,
    /// Weights TOML (default: the documented nominal weights, one set over the range).
    #[arg(long)]
    weights: Option<PathBuf>,
    /// Design on the model alone, without the loop's electronics (20 instead of 36 states
    /// for the analytic model with the nominal weights: the polytopic LMIs take about 1.5 s
    /// instead of 11 s, the rate-bounded ones about 3 s instead of about 30 s); the rig
    /// check still runs on the rig with its electronics.
    #[arg(long)]
    bare_model: bool,
    /// Design with this W_delta (SISO state-space JSON, the additive weight `amb uncertainty
    /// identify --form additive --out` writes) in place of the nominal one: the Ch. 5
    /// (intelligent) interconnection at every speed, one W_delta for all (with electronics).
    #[arg(long, conflicts_with = "bare_model")]
    wdelta: Option<PathBuf>,
    /// Design with this W_delta affine in the speed (the file `amb uncertainty identify
    /// --speeds 0:MAX:STEP --form additive --affine-out` writes) in place of the nominal one:
    /// the Ch. 5 interconnection with each speed's own W_delta, the plant still affine in the
    /// speed (with electronics).
    #[arg(long, conflicts_with_all = ["bare_model", "wdelta"])]
    wdelta_affine: Option<PathBuf>,
    /// Grid points of `--method interpolated` or `pdl` (>= 2, equally spaced over 0 to the
    /// rig's maximum speed; default 11, every 1000 rpm, for interpolated and 6 for pdl).
    #[arg(long)]
    points: Option<usize>,
    /// Rate bound of `--method pdl` (rad/s^2; default: the rig drive's fastest run-up, 0 to
    /// the maximum speed in 2 s, 524 rad/s^2 for 10 krpm).
    #[arg(long, allow_negative_numbers = true)]
    rate: Option<f64>,
    /// Design the vertex controllers at gamma_opt (1 + this).
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    suboptimality: f64,
    /// Frozen speeds at which the scheduled loop is certified (>= 2).
    #[arg(long, default_value_t = study::lpv_design::FROZEN_POINTS)]
    frozen: usize,
    /// Write the LPV controller file (scheduling variable, range, vertex controllers, gamma).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigOpt,
    #[command(flatten)]
    json: JsonOpt,
}

#[derive(Serialize)]
struct PlantOutput<'a> {
    model: DesignModel,
    speed_rad_s: f64,
    electronics: bool,
    states: usize,
    out: &'a Path,
}

/// Runs `amb synth plant`.
pub fn plant(a: &PlantArgs) -> Result<()> {
    let study = a.config.study()?;
    let cfg = study.config();
    let max = rotor::rpm_to_rad_s(cfg.rig.max_speed_rpm);
    let (w, flag) = match (a.speed_rpm, a.speed_rad_s) {
        (_, Some(w)) => (w, format!("--speed-rad-s {w}")),
        (rpm, None) => {
            let rpm = rpm.unwrap_or(cfg.rig.design_speed_rpm);
            (rotor::rpm_to_rad_s(rpm), format!("--speed-rpm {rpm}"))
        }
    };
    // 1e-9 relative: 10000 rpm given as 1047.1975511965977 rad/s is the maximum itself.
    if !(w.is_finite() && w >= 0.0 && w <= max * (1.0 + 1e-9)) {
        bail!(
            "invalid {flag}: allowed 0 to {} rpm ({max:.4} rad/s, rig.max_speed_rpm)",
            cfg.rig.max_speed_rpm
        );
    }
    let weights = load_weights(a.weights.as_deref())?;
    let model: DesignModel = a.model.into();
    let g = if a.bare_model {
        model.model_at(&study, w)?
    } else {
        model.design_plant_at(&study, w)?
    };
    let gp = weights.generalized_plant(&g)?;
    write_json(&a.out, &gp.to_file())?;
    let o = PlantOutput {
        model,
        speed_rad_s: w,
        electronics: !a.bare_model,
        states: gp.dims().0,
        out: &a.out,
    };
    if a.json.json {
        return print_json(&o);
    }
    say(&format!(
        "generalized plant of the {} model{} at {w:.4} rad/s ({} states) written to {}",
        model.label(),
        if a.bare_model { " (without electronics)" } else { "" },
        o.states,
        a.out.display()
    ))
}

#[derive(Serialize)]
struct SfOutput<'a> {
    gamma: f64,
    gamma_opt: f64,
    certified_norms: Vec<f64>,
    vertices: usize,
    /// `minimiser` (the gamma-minimising solve's own gain certified) or `gain_solve`.
    gain_route: &'static str,
    elapsed_s: f64,
    out: Option<&'a Path>,
}

/// Runs `amb synth sf`.
pub fn sf(a: &SfArgs) -> Result<()> {
    let plants = a
        .plant
        .iter()
        .map(|p| crate::commands::synth::load_plant(p))
        .collect::<Result<Vec<_>>>()?;
    let t0 = std::time::Instant::now();
    let r = state_feedback(&plants, a.suboptimality, synthesis::certificate::CERTIFICATE_TOL)
        .context("state-feedback H-infinity")?;
    let elapsed_s = t0.elapsed().as_secs_f64();
    if let Some(out) = &a.out {
        write_json(out, &lti::StateSpace::gain(r.k.clone(), lti::TimeDomain::Continuous)?)?;
    }
    let o = SfOutput {
        gamma: r.gamma,
        gamma_opt: r.gamma_opt,
        certified_norms: r.certificates.iter().map(|c| c.norm).collect(),
        vertices: plants.len(),
        gain_route: match r.route {
            synthesis::state_feedback::GainRoute::MinimiserFirst => "minimiser",
            synthesis::state_feedback::GainRoute::GainSolve => "gain_solve",
        },
        elapsed_s,
        out: a.out.as_deref(),
    };
    if a.json.json {
        return print_json(&o);
    }
    say(&format!(
        "state-feedback H-infinity on {} plant{}: optimal gamma {:.6}, gain at gamma {:.6}; certified norms {}; \
         {elapsed_s:.3} s{}",
        plants.len(),
        if plants.len() > 1 { "s (one common gain)" } else { "" },
        r.gamma_opt,
        r.gamma,
        o.certified_norms
            .iter()
            .map(|n| format!("{n:.6}"))
            .collect::<Vec<_>>()
            .join(", "),
        a.out
            .as_ref()
            .map(|p| format!("\ngain written to {}", p.display()))
            .unwrap_or_default()
    ))
}

/// Most grid points of `--method interpolated` (one Riccati design each).
const MAX_POINTS: usize = 101;

/// Runs `amb synth lpv`.
pub fn lpv(a: &LpvArgs) -> Result<()> {
    let study = a.config.study()?;
    let weights = load_weights(a.weights.as_deref())?;
    let model: DesignModel = a.model.into();
    let plant = match (&a.wdelta, &a.wdelta_affine) {
        (Some(p), _) => {
            let w = study::intelligent::DesignWeight::given(crate::output::read_json(p, "W_delta")?)
                .with_context(|| format!("--wdelta {}", p.display()))?;
            LpvPlant::intelligent_over_rig_range(&study, model, &weights, &w.wdelta)
                .with_context(|| format!("--wdelta {}", p.display()))?
        }
        (None, Some(p)) => {
            let file: study::uncertainty::speeds::AffineWeightFile = crate::output::read_json(p, "affine W_delta")?;
            let w = file
                .checked()
                .with_context(|| format!("--wdelta-affine {}", p.display()))?;
            LpvPlant::intelligent_affine_over_rig_range(&study, model, &weights, &w)
                .with_context(|| format!("--wdelta-affine {}", p.display()))?
        }
        (None, None) => LpvPlant::over_rig_range(&study, model, &weights, !a.bare_model)?,
    };
    if a.frozen < 2 {
        bail!("invalid --frozen {}: allowed >= 2", a.frozen);
    }
    if a.rate.is_some() && !matches!(a.method, LpvMethod::Pdl) {
        bail!("invalid --rate: only --method pdl has a rate bound");
    }
    if a.points.is_some() && matches!(a.method, LpvMethod::Polytopic) {
        bail!("invalid --points: --method polytopic designs at the two ends of the range");
    }
    let points = |default: usize| -> Result<usize> {
        let p = a.points.unwrap_or(default);
        if !(2..=MAX_POINTS).contains(&p) {
            bail!("invalid --points {p}: allowed 2 to {MAX_POINTS}");
        }
        Ok(p)
    };
    let (design, method, what) = match a.method {
        LpvMethod::Polytopic => (
            ScheduleDesign::Polytopic,
            Method::Lmi,
            "polytopic H-infinity LMIs (structured interior point, clarabel as fallback)".to_string(),
        ),
        LpvMethod::Pdl => {
            let points = points(synthesis::pdl::DEFAULT_POINTS)?;
            let rate = a.rate.unwrap_or_else(|| study::lpv_design::drive_rate_rad_s2(&study));
            if !(rate.is_finite() && rate >= 0.0) {
                bail!("invalid --rate {rate}: allowed finite, >= 0 (rad/s^2)");
            }
            (
                ScheduleDesign::Pdl {
                    points,
                    rate_rad_s2: rate,
                },
                Method::Lmi,
                format!("rate-bounded LPV LMIs at {points} speeds (structured interior point, clarabel as fallback)"),
            )
        }
        LpvMethod::Interpolated => {
            let points = points(study::lpv_design::GRID_POINTS)?;
            (
                ScheduleDesign::Interpolated { points },
                Method::Riccati,
                format!("Riccati H-infinity at {points} speeds"),
            )
        }
    };
    let opts = HinfOptions {
        method,
        suboptimality: a.suboptimality,
        ..Default::default()
    };
    opts.validate().context("--suboptimality")?;
    let bar = Bar::spinner(&format!("{what} on the {} model", model.label()));
    let d = LpvDesign::new(&study, plant, design, &opts, a.frozen);
    bar.done();
    let d = d?;
    if let Some(out) = &a.out {
        write_json(out, &d.controller)?;
    }
    let s = d.summary(a.out.as_deref());
    if a.json.json {
        return print_json(&s);
    }
    say(&s.text())
}
