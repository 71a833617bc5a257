//! `amb synth hinf`, `amb synth nominal` and `amb certify`: H-infinity synthesis on a
//! generalized-plant file or on a design model of the rig, and the independent check of a
//! controller file.

use crate::commands::ModelArg;
use crate::output::{print_json, read_json, say, short, write_json, Bar, ConfigOpt, JsonOpt};
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use serde::Serialize;
use std::path::{Path, PathBuf};
use study::nominal::{ensure_stable_on_rig, load_weights, nominal_design, DesignSummary};
use study::DesignModel;
use synthesis::{certify, hinfsyn, ControllerFile, GeneralizedPlant, HinfOptions, Method, PlantFile};

/// `--method`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum MethodArg {
    /// Glover-Doyle Riccati formulas, gamma bisection (fast; needs the rank assumptions).
    Riccati,
    /// LMIs solved by clarabel (slower; no rank assumptions on D12, D21).
    Lmi,
}

/// `amb synth ...`.
#[derive(Subcommand)]
pub enum SynthCommand {
    /// H-infinity output-feedback synthesis on a generalized plant JSON
    /// {"A","B1","B2","C1","C2","D11","D12","D21","D22","nmeas","ncon"} (inputs [w; u],
    /// outputs [z; y], u = K y). The controller is always certified before it is written.
    Hinf(HinfArgs),
    /// The seed's nominal H-infinity controller (Sec. 3.2, Fig. 3.3) on one design model at
    /// the design speed: synthesis, Tustin discretisation at the rig's sample time, and the
    /// check of the sampled loop on the rig's linearisation (with its computation delay) at
    /// the design speed and at 0, 1000, ..., 10000 rpm (spectral radius, ISO 14839-3 zone).
    /// A controller that destabilises the rig at the design speed is not written.
    Nominal(NominalArgs),
    /// The seed's intelligent H-infinity controller (Ch. 5, Fig. 5.1) on one design model:
    /// the uncertainty identification on the rig (40 runs, seed Ch. 4), the additive W_delta
    /// fitted to its bound (CIN, or --estimator location-scale) in place of the nominal one
    /// (same Wp, Win), the small-gain check of
    /// robust stability on the design model, the rig's exact model error against W_delta,
    /// and the sampled rig loop at 0, 1000, ..., 10000 rpm.
    Intelligent(crate::commands::intelligent::IntelligentArgs),
    /// The weighted generalized plant of a design model at a speed, written as a plant file
    /// (for `amb synth hinf|sf --plant`).
    Plant(crate::commands::lpv::PlantArgs),
    /// State-feedback H-infinity by LMI on a plant file (full state measured); several
    /// --plant files are the vertices of a polytope: one gain, one Lyapunov matrix for all.
    /// The conditioning (scalings, time scale, balancing) is done by amb. Every vertex loop
    /// is certified.
    Sf(crate::commands::lpv::SfArgs),
    /// Polytopic self-scheduled LPV H-infinity controller over the rig's speed range (seed
    /// Ch. 6; Apkarian, Gahinet & Becker 1995): vertex controllers at 0 rpm and the maximum
    /// speed, certified at the vertices and at frozen speeds, checked on the rig's sampled
    /// loop at 0, 1000, ..., 10000 rpm.
    Lpv(crate::commands::lpv::LpvArgs),
}

/// `amb synth hinf`.
#[derive(Args)]
pub struct HinfArgs {
    /// The generalized plant file (e.g. ../shared/problems/p1-amb-mixsyn.json).
    #[arg(long)]
    plant: PathBuf,
    /// Method.
    #[arg(long, value_enum, default_value = "riccati")]
    method: MethodArg,
    /// Relative width of the final gamma bracket.
    #[arg(long, default_value_t = 1e-4)]
    gamma_tol: f64,
    /// Design the controller at gamma_opt (1 + this) (well-conditioned; 0 = at the optimum).
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    suboptimality: f64,
    /// Design at this gamma instead (error with the optimum's bracket if not achievable).
    #[arg(long, allow_negative_numbers = true)]
    gamma: Option<f64>,
    /// Write the controller (JSON with its certificate).
    #[arg(long)]
    out: Option<PathBuf>,
    /// JSON output (gamma, gamma_opt, certified_norm, elapsed_s, controller_order, ...).
    #[command(flatten)]
    json: JsonOpt,
}

/// `amb synth nominal`.
#[derive(Args)]
pub struct NominalArgs {
    /// Design model.
    #[arg(long, value_enum, default_value = "analytic")]
    model: ModelArg,
    /// Weights TOML: wp, win, wdelta as {num = [...], den = [...]} and form =
    /// "additive" | "multiplicative" (default: the documented nominal weights).
    #[arg(long)]
    weights: Option<PathBuf>,
    /// Reduce the controller to this order by balanced truncation (unstable part kept).
    #[arg(long)]
    order: Option<usize>,
    /// Write the rig-ready discrete controller (state-space JSON, u = K y) for
    /// `amb rig run --controller` / `amb rig sweep --controller`.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigOpt,
    #[command(flatten)]
    json: JsonOpt,
}

/// `amb certify`.
#[derive(Args)]
pub struct CertifyArgs {
    /// Controller file from `amb synth hinf --out`, or a state-space JSON (then --gamma).
    #[arg(long)]
    controller: PathBuf,
    /// Generalized plant JSON {"A","B1","B2","C1","C2","D11","D12","D21","D22","nmeas","ncon"}.
    #[arg(long)]
    plant: PathBuf,
    /// The bound to check (default: the controller file's design gamma).
    #[arg(long, allow_negative_numbers = true)]
    gamma: Option<f64>,
    /// JSON output (gamma, norm, peak_rad_s, spectral_abscissa, order).
    #[command(flatten)]
    json: JsonOpt,
}

#[derive(Serialize)]
struct SynthOutput<'a> {
    method: Method,
    gamma: f64,
    gamma_opt: f64,
    gamma_lower: f64,
    certified_norm: f64,
    closed_loop_spectral_abscissa: f64,
    controller_order: usize,
    iterations: usize,
    elapsed_s: f64,
    out: Option<&'a Path>,
}

/// Reads a generalized plant file, naming it in errors.
pub fn load_plant(path: &Path) -> Result<GeneralizedPlant> {
    let f: PlantFile = read_json(
        path,
        "generalized plant {A, B1, B2, C1, C2, D11, D12, D21, D22, nmeas, ncon}",
    )?;
    f.to_plant()
        .with_context(|| format!("generalized plant {}", path.display()))
}

/// Runs `amb synth ...`.
pub fn synth(cmd: &SynthCommand) -> Result<()> {
    match cmd {
        SynthCommand::Hinf(a) => hinf(a),
        SynthCommand::Nominal(a) => nominal(a),
        SynthCommand::Intelligent(a) => crate::commands::intelligent::intelligent(a),
        SynthCommand::Plant(a) => crate::commands::lpv::plant(a),
        SynthCommand::Sf(a) => crate::commands::lpv::sf(a),
        SynthCommand::Lpv(a) => crate::commands::lpv::lpv(a),
    }
}

fn hinf(a: &HinfArgs) -> Result<()> {
    let plant = load_plant(&a.plant)?;
    let method = match a.method {
        MethodArg::Riccati => Method::Riccati,
        MethodArg::Lmi => Method::Lmi,
    };
    let opts = HinfOptions {
        method,
        gamma_tol: a.gamma_tol,
        suboptimality: a.suboptimality,
        target_gamma: a.gamma,
        ..Default::default()
    };
    // Options are the user's flags: name them so (the library names its fields).
    if let Err(synthesis::SynthesisError::InvalidArgument { what, value, allowed }) = opts.validate() {
        let flag = if what == "target_gamma" {
            "gamma".into()
        } else {
            what.replace('_', "-")
        };
        bail!("invalid --{flag} {value}: allowed {allowed}");
    }
    let t0 = std::time::Instant::now();
    // The LMI method takes seconds (interior-point SDPs): show that it works.
    let bar = matches!(a.method, MethodArg::Lmi).then(|| Bar::spinner("solving the H-infinity LMIs"));
    let r = hinfsyn(&plant, &opts).with_context(|| format!("H-infinity synthesis on {}", a.plant.display()));
    if let Some(b) = bar {
        b.done();
    }
    let r = r?;
    let elapsed_s = t0.elapsed().as_secs_f64();
    if let Some(out) = &a.out {
        write_json(out, &ControllerFile::from(&r))?;
    }
    let o = SynthOutput {
        method: r.method,
        gamma: r.gamma,
        gamma_opt: r.gamma_opt,
        gamma_lower: r.gamma_lower,
        certified_norm: r.certificate.norm,
        closed_loop_spectral_abscissa: r.certificate.spectral_abscissa,
        controller_order: r.controller.order(),
        iterations: r.iterations,
        elapsed_s,
        out: a.out.as_deref(),
    };
    if a.json.json {
        return print_json(&o);
    }
    say(&format!(
        "H-infinity ({:?}): optimal gamma in [{:.6}, {:.6}]; controller of order {} designed at gamma = {:.6}\n\
         certificate: ||F_l(P, K)||_inf = {:.6} <= gamma, closed-loop spectral abscissa {:.4e}\n{} existence tests, \
         {:.3} s{}",
        r.method,
        r.gamma_lower,
        r.gamma_opt,
        r.controller.order(),
        r.gamma,
        r.certificate.norm,
        r.certificate.spectral_abscissa,
        r.iterations,
        elapsed_s,
        a.out
            .as_ref()
            .map(|p| format!("\ncontroller written to {}", p.display()))
            .unwrap_or_default()
    ))
}

#[derive(Serialize)]
struct NominalOutput<'a> {
    #[serde(flatten)]
    summary: DesignSummary,
    out: Option<&'a Path>,
}

fn nominal(a: &NominalArgs) -> Result<()> {
    let study = a.config.study()?;
    let cfg = study.config();
    let weights = load_weights(a.weights.as_deref())?;
    let model: DesignModel = a.model.into();
    let bar = Bar::spinner(&format!("H-infinity design on the {} model", model.label()));
    let d = nominal_design(&study, model, &weights, a.order);
    bar.done();
    let d = d?;
    ensure_stable_on_rig(&study, &d, model).map_err(|e| anyhow::anyhow!("{e}; not written"))?;
    if let Some(p) = &a.out {
        write_json(p, &d.realized.discrete)?;
    }
    let summary = DesignSummary::new(&study, model, &d)?;
    if a.json.json {
        return print_json(&NominalOutput {
            summary,
            out: a.out.as_deref(),
        });
    }
    let l = &summary.rig_loop_at_design_speed;
    let over = &summary.rig_loop_over_speed;
    let (worst, all_stable) = study::nominal::worst_radius(over);
    let speed_line = if all_stable {
        format!(
            "\nstable at all {} test speeds 0-{:.0} rpm (largest |z| {worst:.6}); sensitivity peaks {}",
            over.len(),
            cfg.rig.max_speed_rpm,
            over.iter()
                .map(|c| format!("{:.0}: {:.1} dB ({})", c.rpm, c.check.sensitivity_peak_db, c.check.zone))
                .collect::<Vec<_>>()
                .join(", ")
        )
    } else {
        let unstable: Vec<String> = over
            .iter()
            .filter(|c| c.check.spectral_radius >= 1.0)
            .map(|c| format!("{:.0}", c.rpm))
            .collect();
        format!(
            "\nUNSTABLE on the rig at {} rpm (largest |z| {worst:.6})",
            unstable.join(", ")
        )
    };
    say(&format!(
        "nominal H-infinity controller on the {} model at {} rpm: gamma_opt {:.4}, designed at {:.4}, certified norm \
         {:.4}; order {} (reduction loss {:.2e}), Tustin at {} s{}\nrig's sampled loop at {} rpm: spectral radius \
         {:.6}, output sensitivity peak {:.2} dB{} (ISO 14839-3 zone {}), gain margin >= {:.1} dB, phase margin >= \
         {:.1} deg{}{speed_line}",
        model.label(),
        cfg.rig.design_speed_rpm,
        summary.gamma_opt,
        summary.gamma,
        summary.certified_norm,
        summary.controller_order,
        summary.reduction_loss,
        cfg.rig.sample_time_s,
        summary
            .prewarp_rad_s
            .map(|w| format!(" prewarped at {:.1} Hz", w / (2.0 * std::f64::consts::PI)))
            .unwrap_or_default(),
        cfg.rig.design_speed_rpm,
        l.spectral_radius,
        l.sensitivity_peak_db,
        l.peak_hz.map(|f| format!(" at {f:.1} Hz")).unwrap_or_default(),
        l.zone,
        l.gain_margin_db,
        l.phase_margin_deg,
        a.out
            .as_ref()
            .map(|p| format!("\nrig-ready discrete controller (u = K y) written to {}", p.display()))
            .unwrap_or_default()
    ))
}

/// Runs `amb certify`: the controller file (from `amb synth hinf`, or a bare state-space
/// JSON with `--gamma`) closed around the plant; exits with an error when it fails.
pub fn certify_cmd(a: &CertifyArgs) -> Result<()> {
    let p = load_plant(&a.plant)?;
    if let Some(g) = a.gamma {
        if !(g.is_finite() && g > 0.0) {
            bail!("invalid --gamma {g}: allowed a finite gamma > 0");
        }
    }
    let text =
        std::fs::read_to_string(&a.controller).with_context(|| format!("cannot read {}", a.controller.display()))?;
    let (k, g) = match serde_json::from_str::<ControllerFile>(&text) {
        Ok(f) => (f.controller, a.gamma.unwrap_or(f.gamma)),
        Err(_) => {
            let k: lti::StateSpace = serde_json::from_str(&text).with_context(|| {
                format!(
                    "{}: neither an amb controller file nor a state-space JSON",
                    a.controller.display()
                )
            })?;
            match a.gamma {
                Some(g) => (k, g),
                None => bail!(
                    "{}: a bare state-space controller needs --gamma",
                    a.controller.display()
                ),
            }
        }
    };
    let c = certify(&p, &k, g, synthesis::certificate::CERTIFICATE_TOL)
        .with_context(|| format!("certificate of {} on {}", a.controller.display(), a.plant.display()))?;
    if a.json.json {
        return print_json(&c);
    }
    say(&format!(
        "certified: closed loop stable (spectral abscissa {:.4e}), ||F_l(P, K)||_inf = {} <= gamma = {}",
        c.spectral_abscissa,
        short(c.norm),
        short(c.gamma)
    ))
}
