//! `amb synth hinf` and `amb certify`: H-infinity synthesis on a generalized-plant JSON file
//! and the independent check of a controller file.

use crate::output::{print_json, read_json, say, write_atomic};
use anyhow::{bail, Context, Result};
use lti::StateSpace;
use serde::{Deserialize, Serialize};
use std::path::Path;
use synthesis::{certify, hinfsyn, Certificate, GeneralizedPlant, HinfOptions, Method, PlantFile};

/// `--method` of `amb synth hinf`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum MethodArg {
    /// Glover-Doyle Riccati formulas, gamma bisection (fast; needs the rank assumptions).
    Riccati,
    /// LMIs solved by clarabel (slower; no rank assumptions on D12, D21).
    Lmi,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Riccati => Method::Riccati,
            MethodArg::Lmi => Method::Lmi,
        }
    }
}

/// The controller file written by `amb synth hinf --out` (and read by `amb certify`).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    /// What produced it.
    pub kind: String,
    /// The controller `u = K y` (continuous time).
    pub controller: StateSpace,
    /// Design gamma (the certificate's bound).
    pub gamma: f64,
    /// Smallest gamma proven achievable by the synthesis.
    pub gamma_opt: f64,
    /// The method.
    pub method: Method,
    /// The certificate computed when the file was written.
    pub certificate: Certificate,
}

/// JSON output of `amb synth hinf`.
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

/// Arguments of `amb synth hinf`.
pub struct HinfArgs<'a> {
    /// Generalized plant JSON.
    pub plant: &'a Path,
    /// Method.
    pub method: MethodArg,
    /// Relative bracket width.
    pub gamma_tol: f64,
    /// Design above the optimum by this factor.
    pub suboptimality: f64,
    /// Fixed design gamma.
    pub gamma: Option<f64>,
    /// Controller output file.
    pub out: Option<&'a Path>,
    /// JSON output.
    pub json: bool,
}

fn load_plant(path: &Path) -> Result<GeneralizedPlant> {
    let f: PlantFile = read_json(
        path,
        "generalized plant {A, B1, B2, C1, C2, D11, D12, D21, D22, nmeas, ncon}",
    )?;
    f.to_plant()
        .with_context(|| format!("generalized plant {}", path.display()))
}

/// Runs `amb synth hinf`.
pub fn hinf(a: &HinfArgs) -> Result<()> {
    let plant = load_plant(a.plant)?;
    let opts = HinfOptions {
        method: a.method.into(),
        gamma_tol: a.gamma_tol,
        suboptimality: a.suboptimality,
        target_gamma: a.gamma,
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    // The LMI method takes seconds to minutes (interior-point SDPs): show that it works.
    let spinner = matches!(a.method, MethodArg::Lmi).then(|| {
        let pb = indicatif::ProgressBar::new_spinner();
        pb.set_message("solving the H-infinity SDPs (clarabel)");
        pb.enable_steady_tick(std::time::Duration::from_millis(200));
        pb
    });
    let r = hinfsyn(&plant, &opts).with_context(|| format!("H-infinity synthesis on {}", a.plant.display()));
    if let Some(pb) = spinner {
        pb.finish_and_clear();
    }
    let r = r?;
    let elapsed_s = t0.elapsed().as_secs_f64();
    if let Some(out) = a.out {
        let file = ControllerFile {
            kind: "amb H-infinity controller".into(),
            controller: r.controller.clone(),
            gamma: r.gamma,
            gamma_opt: r.gamma_opt,
            method: r.method,
            certificate: r.certificate,
        };
        write_atomic(out, serde_json::to_string_pretty(&file)?.as_bytes())?;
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
        out: a.out,
    };
    if a.json {
        return print_json(&o);
    }
    say(&format!(
        "H-infinity ({:?}): optimal gamma in [{:.6}, {:.6}]; controller of order {} designed at gamma = {:.6}\ncertificate: ||F_l(P, K)||_inf = {:.6} <= gamma, closed-loop spectral abscissa {:.4e}\n{} existence tests, {:.3} s{}",
        r.method,
        r.gamma_lower,
        r.gamma_opt,
        r.controller.order(),
        r.gamma,
        r.certificate.norm,
        r.certificate.spectral_abscissa,
        r.iterations,
        elapsed_s,
        a.out.map(|p| format!("\ncontroller written to {}", p.display())).unwrap_or_default()
    ))
}

/// Runs `amb certify`: the controller file (from `amb synth hinf`, or a bare state-space
/// JSON with `--gamma`) closed around the plant; exits with an error when the certificate
/// fails.
pub fn certify_cmd(controller: &Path, plant: &Path, gamma: Option<f64>, json: bool) -> Result<()> {
    let p = load_plant(plant)?;
    let text = std::fs::read_to_string(controller).with_context(|| format!("cannot read {}", controller.display()))?;
    let (k, g) = match serde_json::from_str::<ControllerFile>(&text) {
        Ok(f) => (f.controller, gamma.unwrap_or(f.gamma)),
        Err(_) => {
            let k: StateSpace = serde_json::from_str(&text).with_context(|| {
                format!(
                    "{}: neither an amb controller file nor a state-space JSON",
                    controller.display()
                )
            })?;
            match gamma {
                Some(g) => (k, g),
                None => bail!("{}: a bare state-space controller needs --gamma", controller.display()),
            }
        }
    };
    let c = certify(&p, &k, g, synthesis::certificate::CERTIFICATE_TOL)
        .with_context(|| format!("certificate of {} on {}", controller.display(), plant.display()))?;
    if json {
        return print_json(&c);
    }
    say(&format!(
        "certified: closed loop stable (spectral abscissa {:.4e}), ||F_l(P, K)||_inf = {:.6} <= gamma = {:.6}",
        c.spectral_abscissa, c.norm, c.gamma
    ))
}
