//! `amb lti hinfnorm` and `amb lti care`: linear-systems tools on JSON files.

use crate::output::{print_json, read_json, say, JsonOpt};
use anyhow::{Context, Result};
use clap::Subcommand;
use lti::matrix::{from_rows, to_rows};
use lti::StateSpace;
use report::tables::matrix_text;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// `amb lti ...`.
#[derive(Subcommand)]
pub enum LtiCommand {
    /// H-infinity norm of a stable system given as JSON {"a","b","c","d","dt"}.
    Hinfnorm {
        /// The system file.
        #[arg(long)]
        system: PathBuf,
        /// JSON output {"norm", "peak_rad_s"}.
        #[command(flatten)]
        json: JsonOpt,
    },
    /// Continuous algebraic Riccati equation from JSON {"a","b","q","r"}.
    Care {
        /// The problem file.
        #[arg(long)]
        problem: PathBuf,
        /// JSON output {"x", "residual", "closed_loop_eigenvalues"}.
        #[command(flatten)]
        json: JsonOpt,
    },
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
            if json.json {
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
                let m = from_rows(name, rows)?;
                lti::range::check_entries(name, m.as_ref())?;
                Ok::<_, lti::LtiError>(m)
            };
            let m = |name: &str, rows: &[Vec<f64>]| {
                m(name, rows).with_context(|| format!("CARE problem {}", problem.display()))
            };
            let (a, b, q, r) = (m("a", &p.a)?, m("b", &p.b)?, m("q", &p.q)?, m("r", &p.r)?);
            let s = lti::riccati::care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
                .with_context(|| format!("CARE of {}", problem.display()))?;
            let out = CareOutput {
                x: to_rows(s.x.as_ref()),
                residual: s.residual,
                closed_loop_eigenvalues: s.closed_loop_eigenvalues.iter().map(|z| [z.re, z.im]).collect(),
            };
            if json.json {
                return print_json(&out);
            }
            say(&format!(
                "X =\n{}relative residual {:.3e}",
                matrix_text(&s.x),
                s.residual
            ))
        }
    }
}
