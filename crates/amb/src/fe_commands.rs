//! `amb model fe` and `amb campbell`: the FE rotor of the rig config.

use crate::config::RigConfig;
use crate::output::{print_json, say};
use crate::plot::{line_panels_svg, Panel, Series};
use anyhow::{bail, Result};
use lti::StateSpace;
use rotor::fe::FeRotor;
use rotor::modal::{campbell as campbell_diagram, free_free_hz, supported_modes, Campbell, CampbellOptions, Mode};
use rotor::reduction::ReducedPlant;
use rotor::rpm_to_rad_s;
use serde::Serialize;
use std::path::Path;

/// Reduced-basis size used for Campbell diagrams: several times the modes reported (the
/// tests measure the error this costs against the full model).
pub const CAMPBELL_BASIS_MODES: usize = 40;

#[derive(Serialize)]
struct FeOutput {
    elements: usize,
    nodes: usize,
    speed_rpm: f64,
    rigid_body: RigidBodyOut,
    free_free_hz: Vec<f64>,
    modes: Vec<Mode>,
    reduced_modes: usize,
    #[serde(flatten)]
    reduced: StateSpace,
    reduced_eigenvalues: Vec<[f64; 2]>,
}

#[derive(Serialize)]
struct RigidBodyOut {
    mass_kg: f64,
    z_cm_m: f64,
    transverse_inertia_kg_m2: f64,
    polar_inertia_kg_m2: f64,
}

/// Runs `amb model fe`.
pub fn model_fe(
    config: Option<&Path>,
    elements: Option<usize>,
    speed_rpm: Option<f64>,
    modes: usize,
    json: bool,
) -> Result<()> {
    let cfg = RigConfig::load(config)?;
    let rpm = speed_rpm.unwrap_or(cfg.rig.design_speed_rpm);
    cfg.check_speed(rpm)?;
    let rotor = FeRotor::with_elements(&cfg.fe, elements.unwrap_or(cfg.fe.elements))?;
    let rb = rotor.rigid_body();
    let ff: Vec<f64> = free_free_hz(&rotor)?.into_iter().take(12).collect();
    let sm: Vec<Mode> = supported_modes(&rotor, rpm_to_rad_s(rpm))?
        .into_iter()
        .take(12)
        .collect();
    let red = ReducedPlant::new(&rotor, modes)?;
    let ss = red.state_space(rpm_to_rad_s(rpm))?;
    let mut ev = lti::analysis::poles(&ss)?;
    ev.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    let out = FeOutput {
        elements: rotor.nodes.len() - 1,
        nodes: rotor.nodes.len(),
        speed_rpm: rpm,
        rigid_body: RigidBodyOut {
            mass_kg: rb.mass,
            z_cm_m: rb.z_cm,
            transverse_inertia_kg_m2: rb.transverse_inertia,
            polar_inertia_kg_m2: rb.polar_inertia,
        },
        free_free_hz: ff,
        modes: sm,
        reduced_modes: modes,
        reduced: ss,
        reduced_eigenvalues: ev.iter().map(|z| [z.re, z.im]).collect(),
    };
    if json {
        return print_json(&out);
    }
    let mut t = format!(
        "FE rotor: {} elements, {} DOF; mass {:.4} kg, CoM at {:.4} m, Id {:.4e} kg m^2, Ip {:.4e} kg m^2\nfree-free (Hz):",
        out.elements,
        rotor.ndof(),
        rb.mass,
        rb.z_cm,
        rb.transverse_inertia,
        rb.polar_inertia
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
    t += &format!("\nreduced plant ({modes} modes, {} states) eigenvalues:", 2 * modes);
    for [re, im] in &out.reduced_eigenvalues {
        t += &format!("\n  {re:>12.4} {im:>+12.4}i");
    }
    say(&t)
}

/// Computes a Campbell diagram of the config's FE rotor.
pub fn campbell_of(cfg: &RigConfig, from: f64, to: f64, steps: usize, modes: usize) -> Result<Campbell> {
    if !(from.is_finite() && to.is_finite() && from >= 0.0 && to > from) {
        bail!("invalid speed range --from-rpm {from} --to-rpm {to}: need 0 <= from < to");
    }
    if steps < 2 || steps > 100_000 {
        bail!("invalid --steps {steps}: allowed 2..=100000");
    }
    if modes == 0 || modes > 200 {
        bail!("invalid --modes {modes}: allowed 1..=200");
    }
    let rotor = FeRotor::new(&cfg.fe)?;
    let speeds: Vec<f64> = (0..steps)
        .map(|k| from + (to - from) * k as f64 / (steps - 1) as f64)
        .collect();
    Ok(campbell_diagram(
        &rotor,
        &speeds,
        CampbellOptions {
            modes,
            basis_modes: Some(CAMPBELL_BASIS_MODES.max(4 * modes)),
        },
    )?)
}

/// Plots a Campbell diagram (damped frequencies and the 1x line) as SVG.
pub fn campbell_svg(c: &Campbell, path: &Path) -> Result<()> {
    let nm = c.modes.first().map_or(0, |m| m.len());
    let mut series: Vec<Series> = (0..nm)
        .map(|k| Series {
            label: format!(
                "mode {} ({:?})",
                k + 1,
                c.modes
                    .last()
                    .and_then(|m| m.get(k))
                    .map(|m| m.whirl)
                    .unwrap_or(rotor::modal::Whirl::Mixed)
            ),
            points: c
                .speeds_rpm
                .iter()
                .zip(&c.modes)
                .filter_map(|(&s, m)| m.get(k).map(|m| (s, m.frequency_hz)))
                .collect(),
        })
        .collect();
    series.push(Series {
        label: "1x".into(),
        points: c.speeds_rpm.iter().map(|&s| (s, s / 60.0)).collect(),
    });
    let panel = Panel {
        title: "Campbell diagram".into(),
        x_label: "rotor speed (rpm)".into(),
        y_label: "damped natural frequency (Hz)".into(),
        series,
    };
    line_panels_svg(path, &[panel], 900, 600)
}

/// Runs `amb campbell`.
pub fn campbell(
    config: Option<&Path>,
    from: f64,
    to: f64,
    steps: usize,
    modes: usize,
    plot: Option<&Path>,
    json: bool,
) -> Result<()> {
    let cfg = RigConfig::load(config)?;
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message("Campbell diagram");
    let c = campbell_of(&cfg, from, to, steps, modes)?;
    bar.finish_and_clear();
    if let Some(p) = plot {
        campbell_svg(&c, p)?;
    }
    if json {
        return print_json(&c);
    }
    let mut t = String::from("speed_rpm");
    for k in 0..modes {
        t += &format!("  mode{:<2}_hz", k + 1);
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
