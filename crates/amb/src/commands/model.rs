//! `amb model analytic`, `amb model fe` and `amb campbell`: the rotor models.

use crate::output::{print_json, say, ConfigOpt, JsonOpt};
use anyhow::Result;
use clap::{Args, Subcommand};
use report::tables::matrix_text;
use serde::Serialize;
use std::path::PathBuf;

/// `amb model ...`.
#[derive(Subcommand)]
pub enum ModelCommand {
    /// The seed's analytic rigid-rotor model (Eq. 2.1-2.2): A, B, C, D and eigenvalues.
    Analytic(AnalyticArgs),
    /// The finite-element rotor: free-free modes, supported modes at speed, reduced plant.
    Fe(FeArgs),
}

/// `amb model analytic`.
#[derive(Args)]
pub struct AnalyticArgs {
    /// Rotor speed in rpm (default: the rig's design speed).
    #[arg(long, allow_negative_numbers = true)]
    speed_rpm: Option<f64>,
    #[command(flatten)]
    config: ConfigOpt,
    /// JSON output (keys a, b, c, d, dt, eigenvalues as [re, im]).
    #[command(flatten)]
    json: JsonOpt,
}

/// `amb model fe`.
#[derive(Args)]
pub struct FeArgs {
    #[command(flatten)]
    config: ConfigOpt,
    /// Target number of shaft elements (default: the config's).
    #[arg(long)]
    elements: Option<usize>,
    /// Rotor speed in rpm for the supported modes and the reduced model (default: design speed).
    #[arg(long, allow_negative_numbers = true)]
    speed_rpm: Option<f64>,
    /// Modes kept in the reduced model (4 = the seed's eighth-order model).
    #[arg(long, default_value_t = 6)]
    modes: usize,
    /// JSON output (free_free_hz, modes, a, b, c, d).
    #[command(flatten)]
    json: JsonOpt,
}

/// `amb campbell`.
#[derive(Args)]
pub struct CampbellArgs {
    #[command(flatten)]
    config: ConfigOpt,
    /// First speed (rpm).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    from_rpm: f64,
    /// Last speed (rpm).
    #[arg(long, default_value_t = 10000.0, allow_negative_numbers = true)]
    to_rpm: f64,
    /// Number of speeds.
    #[arg(long, default_value_t = 21)]
    steps: usize,
    /// Number of modes to track.
    #[arg(long, default_value_t = 8)]
    modes: usize,
    /// Write the diagram as SVG.
    #[arg(long)]
    plot: Option<PathBuf>,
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
        ModelCommand::Fe(a) => fe(a),
    }
}

fn analytic(a: &AnalyticArgs) -> Result<()> {
    let study = a.config.study()?;
    let rpm = a.speed_rpm.unwrap_or(study.config().rig.design_speed_rpm);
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

fn fe(a: &FeArgs) -> Result<()> {
    let study = a.config.study()?;
    let rpm = a.speed_rpm.unwrap_or(study.config().rig.design_speed_rpm);
    let out = study::fe::model_summary(&study, a.elements, rpm, a.modes)?;
    if a.json.json {
        return print_json(&out);
    }
    let rb = &out.rigid_body;
    let mut t = format!(
        "FE rotor: {} elements, {} DOF; mass {:.4} kg, CoM at {:.4} m, Id {:.4e} kg m^2, Ip {:.4e} kg \
            m^2\nfree-free (Hz):",
        out.elements, out.dofs, rb.mass_kg, rb.z_cm_m, rb.transverse_inertia_kg_m2, rb.polar_inertia_kg_m2
    );
    for f in &out.free_free_hz {
        t += &format!(" {f:.2}");
    }
    t += &format!("\nsupported modes at {rpm} rpm (Hz, damping, whirl):");
    for m in &out.modes {
        t += &format!(
            "\n  {:>9.3} Hz  zeta {:>7.4}  {:?}",
            m.frequency_hz, m.damping_ratio, m.whirl
        );
    }
    t += &format!(
        "\nreduced plant ({} modes, {} states) eigenvalues:",
        out.reduced_modes,
        out.reduced.order()
    );
    for [re, im] in &out.reduced_eigenvalues {
        t += &format!("\n  {re:>12.4} {im:>+12.4}i");
    }
    say(&t)
}

/// Runs `amb campbell`.
pub fn campbell(a: &CampbellArgs) -> Result<()> {
    let study = a.config.study()?;
    let bar = crate::output::Bar::spinner("Campbell diagram");
    let c = study::fe::campbell_of(&study, a.from_rpm, a.to_rpm, a.steps, a.modes);
    bar.done();
    let c = c?;
    if let Some(p) = &a.plot {
        report::figures::campbell_svg(&c, p)?;
    }
    if a.json.json {
        return print_json(&c);
    }
    let mut t = String::from("speed_rpm");
    for k in 0..a.modes {
        t += &format!("  {:>10}", format!("mode{}_hz", k + 1));
    }
    for (s, ms) in c.speeds_rpm.iter().zip(&c.modes) {
        t += &format!("\n{s:>9.1}");
        for m in ms {
            t += &format!("  {:>10.3}", m.frequency_hz);
        }
    }
    t += "\ncritical speeds (1x crossings):";
    for cs in &c.critical_speeds {
        t += &format!("\n  {:.1} rpm, mode {} ({:?})", cs.speed_rpm, cs.mode + 1, cs.whirl);
    }
    say(&t)
}
