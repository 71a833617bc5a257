//! `amb model analytic` (the seed's rigid-rotor model) and the `amb model` group; `amb model fe`
//! and `amb campbell` are in [`crate::commands::fe`].

use crate::output::{print_json, say, ConfigOpt, JsonOpt};
use anyhow::Result;
use clap::{Args, Subcommand};
use report::tables::matrix_text;
use serde::Serialize;

/// `amb model ...`.
#[derive(Subcommand)]
pub enum ModelCommand {
    /// The seed's analytic rigid-rotor model (Eq. 2.1-2.2): A, B, C, D and eigenvalues.
    Analytic(AnalyticArgs),
    /// The finite-element rotor: free-free modes, supported modes at speed, reduced plant.
    Fe(crate::commands::fe::FeArgs),
    /// Convert a rotor saved by ROSS (Rotor.save) into amb's rotor-only `[fe]` TOML.
    Convert(crate::commands::fe::ConvertArgs),
}

/// `amb model analytic`.
#[derive(Args)]
pub struct AnalyticArgs {
    /// Rotor speed in rpm (default: the rig's design speed).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "speed_rad_s")]
    speed_rpm: Option<f64>,
    /// Rotor speed in rad/s (instead of --speed-rpm).
    #[arg(long, allow_negative_numbers = true)]
    speed_rad_s: Option<f64>,
    #[command(flatten)]
    config: ConfigOpt,
    /// JSON output (keys a, b, c, d, dt, eigenvalues as [re, im]).
    #[command(flatten)]
    json: JsonOpt,
}

/// JSON output of `amb model analytic`.
#[derive(Serialize)]
struct AnalyticOutput {
    speed_rpm: f64,
    speed_rad_s: f64,
    #[serde(flatten)]
    model: lti::StateSpace,
    eigenvalues: Vec<[f64; 2]>,
}

/// Runs `amb model ...`.
pub fn model(cmd: &ModelCommand) -> Result<()> {
    match cmd {
        ModelCommand::Analytic(a) => analytic(a),
        ModelCommand::Fe(a) => crate::commands::fe::fe(a),
        ModelCommand::Convert(a) => crate::commands::fe::convert(a),
    }
}

fn analytic(a: &AnalyticArgs) -> Result<()> {
    let study = a.config.study()?;
    let rpm = super::rpm_of(a.speed_rpm, a.speed_rad_s).unwrap_or(study.config().rig.design_speed_rpm);
    let (model, ev) = study::analytic::model_at(&study, rpm)?;
    let out = AnalyticOutput {
        speed_rpm: rpm,
        speed_rad_s: rotor::rpm_to_rad_s(rpm),
        model,
        eigenvalues: ev.iter().map(|z| [z.re, z.im]).collect(),
    };
    if a.json.json {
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
        text += &format!("{name} =\n{}", matrix_text(m));
    }
    text += "eigenvalues:";
    for [re, im] in &out.eigenvalues {
        text += &format!("\n  {re:>12.4} {im:>+12.4}i");
    }
    say(&text)
}
