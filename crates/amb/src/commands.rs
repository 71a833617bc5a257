//! The `model` and `lti` subcommands.

use crate::cli::{LtiCommand, ModelCommand};
use crate::config::RigConfig;
use crate::output::{print_json, read_json, say};
use anyhow::{Context, Result};
use lti::matrix::{from_rows, to_rows};
use lti::StateSpace;
use rotor::{rpm_to_rad_s, AnalyticModel};
use serde::{Deserialize, Serialize};

/// JSON output of `amb model analytic`.
#[derive(Serialize)]
pub struct AnalyticOutput {
    /// Rotor speed (rpm).
    pub speed_rpm: f64,
    /// Rotor speed (rad/s).
    pub speed_rad_s: f64,
    /// The model (`a`, `b`, `c`, `d`, `dt`).
    #[serde(flatten)]
    pub model: StateSpace,
    /// Eigenvalues as `[re, im]`.
    pub eigenvalues: Vec<[f64; 2]>,
}

/// Builds the analytic model output at a speed.
pub fn analytic_output(cfg: &RigConfig, speed_rpm: f64) -> Result<AnalyticOutput> {
    cfg.check_speed(speed_rpm)?;
    let model = AnalyticModel::new(&cfg.analytic)?;
    let w = rpm_to_rad_s(speed_rpm);
    let ss = model.state_space(w)?;
    let mut ev = lti::analysis::poles(&ss)?;
    ev.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Ok(AnalyticOutput {
        speed_rpm,
        speed_rad_s: w,
        model: ss,
        eigenvalues: ev.iter().map(|z| [z.re, z.im]).collect(),
    })
}

/// Runs `amb model ...`.
pub fn model(cmd: &ModelCommand) -> Result<()> {
    match cmd {
        ModelCommand::Analytic {
            speed_rpm,
            config,
            json,
        } => {
            let cfg = RigConfig::load(config.as_deref())?;
            let rpm = speed_rpm.unwrap_or(cfg.rig.design_speed_rpm);
            let out = analytic_output(&cfg, rpm)?;
            if *json {
                return print_json(&out);
            }
            let mut text = format!(
                "Analytic rigid-rotor model (seed Eq. 2.1-2.2) at {rpm} rpm = {:.3} rad/s\n",
                out.speed_rad_s
            );
            for (name, m) in [
                ("A", out.model.a()),
                ("B", out.model.b()),
                ("C", out.model.c()),
                ("D", out.model.d()),
            ] {
                text += &format!("{name} =\n{}", crate::report::matrix_text(m));
            }
            text += "eigenvalues:";
            for [re, im] in &out.eigenvalues {
                text += &format!("\n  {re:>12.4} {im:>+12.4}i");
            }
            say(&text)
        }
        ModelCommand::Fe {
            rotor,
            elements,
            speed_rpm,
            modes,
            json,
        } => crate::fe_commands::model_fe(rotor.as_deref(), *elements, *speed_rpm, *modes, *json),
    }
}

/// Input of `amb lti care`: `{"a", "b", "q", "r"}` as row-major nested lists.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CareProblem {
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    q: Vec<Vec<f64>>,
    r: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct CareOutput {
    x: Vec<Vec<f64>>,
    residual: f64,
    closed_loop_eigenvalues: Vec<[f64; 2]>,
}

#[derive(Serialize)]
struct NormOutput {
    norm: f64,
    peak_rad_s: Option<f64>,
}

/// Runs `amb lti ...`.
pub fn lti_cmd(cmd: &LtiCommand) -> Result<()> {
    match cmd {
        LtiCommand::Hinfnorm { system, json } => {
            let sys: StateSpace = read_json(system, "state-space system")?;
            let pk = lti::norms::hinf_norm(&sys).with_context(|| format!("H-infinity norm of {}", system.display()))?;
            // JSON has no infinity: a peak at infinite frequency is reported as null.
            let out = NormOutput {
                norm: pk.norm,
                peak_rad_s: pk.peak_rad_s.is_finite().then_some(pk.peak_rad_s),
            };
            if *json {
                return print_json(&out);
            }
            match out.peak_rad_s {
                Some(w) => say(&format!("H-infinity norm {:.10e} at {w:.6e} rad/s", pk.norm)),
                None => say(&format!("H-infinity norm {:.10e} at infinite frequency", pk.norm)),
            }
        }
        LtiCommand::Care { problem, json } => {
            let p: CareProblem = read_json(problem, "CARE problem")?;
            let m = |name: &str, rows: &[Vec<f64>]| {
                from_rows(name, rows).with_context(|| format!("CARE problem {}", problem.display()))
            };
            let (a, b, q, r) = (m("a", &p.a)?, m("b", &p.b)?, m("q", &p.q)?, m("r", &p.r)?);
            let s = lti::riccati::care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
                .with_context(|| format!("CARE of {}", problem.display()))?;
            let out = CareOutput {
                x: to_rows(s.x.as_ref()),
                residual: s.residual,
                closed_loop_eigenvalues: s.closed_loop_eigenvalues.iter().map(|z| [z.re, z.im]).collect(),
            };
            if *json {
                return print_json(&out);
            }
            say(&format!(
                "X =\n{}relative residual {:.3e}",
                crate::report::matrix_text(&s.x),
                s.residual
            ))
        }
    }
}
