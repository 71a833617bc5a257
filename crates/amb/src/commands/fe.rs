//! `amb model fe` and `amb campbell`: any FE rotor (the rig's, a rotor-only `[fe]` file, or
//! a rotor saved by ROSS) at a speed and over a speed range.

use crate::output::{print_json, say, JsonOpt};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use rotor::modal::Whirl;
use std::path::PathBuf;
use study::rotor_models::{LoadedRotor, RotorSource, SpeedArg};

/// `--table-range`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableRangeArg {
    /// The coefficient at the nearest end of the table.
    Clamp,
    /// The end pieces continued, as ROSS does.
    Extrapolate,
    /// An error naming the bearing.
    Refuse,
}

impl From<TableRangeArg> for rotor::fe::TableRange {
    fn from(a: TableRangeArg) -> Self {
        match a {
            TableRangeArg::Clamp => Self::Clamp,
            TableRangeArg::Extrapolate => Self::Extrapolate,
            TableRangeArg::Refuse => Self::Refuse,
        }
    }
}

/// Where the rotor comes from.
#[derive(Args)]
pub struct RotorOpt {
    /// Rig config or rotor-only TOML (an `[fe]` table alone; default: the embedded
    /// rigs/mbrotor.toml).
    #[arg(long, alias = "rotor", conflicts_with = "ross")]
    config: Option<PathBuf>,
    /// A rotor saved by ROSS (`Rotor.save`, TOML) instead.
    #[arg(long, value_name = "FILE")]
    ross: Option<PathBuf>,
    /// A speed outside a bearing's coefficient table (ROSS tables over frequency): clamp to
    /// the table, extrapolate it (ROSS's behaviour) or refuse.
    #[arg(long, value_enum, default_value = "clamp")]
    table_range: TableRangeArg,
}

impl RotorOpt {
    /// The rotor, read and assembled.
    pub fn load(&self) -> Result<LoadedRotor> {
        let source = match &self.ross {
            Some(path) => RotorSource::Ross {
                path: path.clone(),
                range: self.table_range.into(),
            },
            None => RotorSource::Config(self.config.clone()),
        };
        Ok(LoadedRotor::load(&source)?)
    }
}

/// `amb model fe`.
#[derive(Args)]
pub struct FeArgs {
    #[command(flatten)]
    rotor: RotorOpt,
    /// Target number of shaft elements (default: the description's; not for ROSS rotors).
    #[arg(long)]
    elements: Option<usize>,
    /// Rotor speed (rpm) for the supported modes and the reduced model (default: the rig's
    /// design speed, 0 without a rig).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "speed_rad_s")]
    speed_rpm: Option<f64>,
    /// Rotor speed (rad/s), instead of --speed-rpm.
    #[arg(long, allow_negative_numbers = true)]
    speed_rad_s: Option<f64>,
    /// Modes kept in the reduced model (4 = the seed's eighth-order model).
    #[arg(long, default_value_t = 6)]
    modes: usize,
    /// JSON output (free_free_hz, modes with frequency_hz, natural_frequency_hz,
    /// damping_ratio, whirl; a, b, c, d of the reduced plant when there is one).
    #[command(flatten)]
    json: JsonOpt,
}

/// `amb campbell`.
#[derive(Args)]
pub struct CampbellArgs {
    #[command(flatten)]
    rotor: RotorOpt,
    /// First speed (rpm).
    #[arg(
        long,
        default_value_t = 0.0,
        allow_negative_numbers = true,
        conflicts_with = "from_rad_s"
    )]
    from_rpm: f64,
    /// Last speed (rpm).
    #[arg(
        long,
        default_value_t = 10000.0,
        allow_negative_numbers = true,
        conflicts_with = "to_rad_s"
    )]
    to_rpm: f64,
    /// First speed (rad/s), instead of --from-rpm.
    #[arg(long, allow_negative_numbers = true)]
    from_rad_s: Option<f64>,
    /// Last speed (rad/s), instead of --to-rpm.
    #[arg(long, allow_negative_numbers = true)]
    to_rad_s: Option<f64>,
    /// Number of speeds.
    #[arg(long, default_value_t = 21)]
    steps: usize,
    /// Number of modes to track.
    #[arg(long, default_value_t = 8)]
    modes: usize,
    /// Write the diagram as SVG.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Write the diagram as CSV (per speed: each mode's damped and natural frequency,
    /// damping ratio and whirl).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    json: JsonOpt,
}

fn whirl_letter(w: Whirl) -> char {
    match w {
        Whirl::Forward => 'F',
        Whirl::Backward => 'B',
        Whirl::Mixed => 'M',
    }
}

/// Runs `amb model fe`.
pub fn fe(a: &FeArgs) -> Result<()> {
    let loaded = a.rotor.load()?;
    let speed = match (a.speed_rpm, a.speed_rad_s) {
        (_, Some(w)) => SpeedArg::rad_s(w),
        (Some(r), None) => SpeedArg::rpm(r),
        (None, None) => SpeedArg::rpm(loaded.rig.as_ref().map_or(0.0, |c| c.rig.design_speed_rpm)),
    };
    let out = study::fe::model_summary(&loaded, a.elements, speed, a.modes)?;
    if a.json.json {
        return print_json(&out);
    }
    let rb = &out.rigid_body;
    let mut t = format!(
        "FE rotor{}: {} elements, {} nodes, {} DOF; mass {:.4} kg, CoM at {:.4} m, Id {:.4e} kg m^2, Ip {:.4e} \
         kg m^2\nfree-free (Hz; the first {} are rigid-body modes):",
        out.ross.as_ref().map_or(String::new(), |r| format!(
            " (ROSS {}: {} shaft elements, {} disks, {} bearings of which {} seals; lateral DOFs only)",
            r.ross_version.as_deref().unwrap_or("?"),
            r.shaft_elements,
            r.disks,
            r.bearings,
            r.seals
        )),
        out.elements,
        out.nodes,
        out.dofs,
        rb.mass_kg,
        rb.z_cm_m,
        rb.transverse_inertia_kg_m2,
        rb.polar_inertia_kg_m2,
        out.rigid_body_modes,
    );
    for f in &out.free_free_hz {
        t += &format!(" {f:.2}");
    }
    if out.modes.is_empty() {
        t += "\nno bearings or coupling: no supported modes";
    } else {
        t += &format!(
            "\nsupported modes at {:.1} rpm ({:.2} rad/s): damped Hz, natural Hz, damping ratio, whirl",
            out.speed_rpm, out.speed_rad_s
        );
    }
    for m in &out.modes {
        t += &format!(
            "\n  {:>10.4} Hz  {:>10.4} Hz  zeta {:>7.4}  {:?}",
            m.frequency_hz, m.natural_frequency_hz, m.damping_ratio, m.whirl
        );
    }
    if let Some(r) = out.ross.as_ref().filter(|r| !r.ambs.is_empty()) {
        t += "\nmagnetic bearings (ROSS parameters): node, ks N/m, ki N/A, PID kp, ki 1/s, kd s, filter rad/s";
        for a in &r.ambs {
            t += &format!(
                "\n  {} node {}: ks {:.4e}, ki {:.4}, kp {:.4e}, ki {:.4e}, kd {:.4e}, n_f {:.1}",
                a.name,
                a.node,
                a.ks(),
                a.ki(),
                a.kp,
                a.ki_pid,
                a.kd,
                a.n_f
            );
        }
        t += "\nclosed loop with the PIDs (the modes above use ROSS's coefficients at the spin speed): damped Hz, natural Hz, damping ratio, whirl";
        for m in &out.closed_loop_modes {
            t += &format!(
                "\n  {:>10.4} Hz  {:>10.4} Hz  zeta {:>7.4}  {:?}",
                m.frequency_hz, m.natural_frequency_hz, m.damping_ratio, m.whirl
            );
        }
    }
    if let Some(ss) = &out.reduced {
        t += &format!(
            "\nreduced plant ({} modes, {} states) eigenvalues:",
            out.reduced_modes,
            ss.order()
        );
        for [re, im] in &out.reduced_eigenvalues {
            t += &format!("\n  {re:>12.4} {im:>+12.4}i");
        }
    } else {
        t += "\nno AMB actuators and sensors: no reduced plant";
    }
    say(&t)
}

/// Runs `amb campbell`.
pub fn campbell(a: &CampbellArgs) -> Result<()> {
    let loaded = a.rotor.load()?;
    let to_rpm = |w: f64| w * 30.0 / std::f64::consts::PI;
    let from = a.from_rad_s.map_or(a.from_rpm, to_rpm);
    let to = a.to_rad_s.map_or(a.to_rpm, to_rpm);
    let arg = |rad_s: Option<f64>, rpm: f64, flags: [&'static str; 2]| match rad_s {
        Some(w) => SpeedArg {
            flag: flags[1],
            given: w,
            rad_s: w,
        },
        None => SpeedArg {
            flag: flags[0],
            ..SpeedArg::rpm(rpm)
        },
    };
    loaded.check_speed(&arg(a.from_rad_s, a.from_rpm, ["from_rpm", "from_rad_s"]))?;
    loaded.check_speed(&arg(a.to_rad_s, a.to_rpm, ["to_rpm", "to_rad_s"]))?;
    let bar = crate::output::Bar::spinner("Campbell diagram");
    let c = study::fe::campbell_of(&loaded.rotor, from, to, a.steps, a.modes);
    bar.done();
    let c = c?;
    if let Some(p) = &a.plot {
        report::figures::campbell_svg(&c, p)?;
    }
    if let Some(p) = &a.out {
        crate::output::write_file(p, &campbell_csv(&c, a.modes)?)?;
    }
    if a.json.json {
        return print_json(&c);
    }
    let mut t = format!("{:>9}  {:>9}", "speed_rpm", "rad_s");
    for k in 0..a.modes {
        t += &format!("  {:>12}", format!("mode{}_hz", k + 1));
    }
    for (s, ms) in c.speeds_rpm.iter().zip(&c.modes) {
        t += &format!("\n{s:>9.1}  {:>9.2}", s * std::f64::consts::PI / 30.0);
        for m in ms {
            t += &format!("  {:>10.3} {}", m.frequency_hz, whirl_letter(m.whirl));
        }
    }
    t += "\n(F forward, B backward, M mixed whirl)\ncritical speeds (1x crossings):";
    for cs in &c.critical_speeds {
        t += &format!("\n  {:.1} rpm, mode {} ({:?})", cs.speed_rpm, cs.mode + 1, cs.whirl);
    }
    say(&t)
}

/// The Campbell diagram as CSV: one row per speed, four columns per mode (empty where a
/// speed has fewer modes).
fn campbell_csv(c: &rotor::modal::Campbell, modes: usize) -> Result<Vec<u8>> {
    let mut header = vec!["speed_rpm".to_string(), "speed_rad_s".to_string()];
    for k in 1..=modes {
        header.extend([
            format!("mode{k}_hz"),
            format!("mode{k}_natural_hz"),
            format!("mode{k}_damping_ratio"),
            format!("mode{k}_whirl"),
        ]);
    }
    let mut t = report::csv_table::CsvTable::new("Campbell diagram", header);
    for (rpm, ms) in c.speeds_rpm.iter().zip(&c.modes) {
        let mut row = vec![rpm.to_string(), (rpm * std::f64::consts::PI / 30.0).to_string()];
        for k in 0..modes {
            match ms.get(k) {
                Some(m) => row.extend([
                    m.frequency_hz.to_string(),
                    m.natural_frequency_hz.to_string(),
                    format!("{:e}", m.damping_ratio),
                    format!("{:?}", m.whirl),
                ]),
                None => row.extend(std::iter::repeat_n(String::new(), 4)),
            }
        }
        t.row(row);
    }
    Ok(t.to_bytes()?)
}

/// `amb model convert`.
#[derive(Args)]
pub struct ConvertArgs {
    /// The ROSS rotor file (`Rotor.save`, TOML).
    #[arg(long, value_name = "FILE")]
    ross: PathBuf,
    /// Where to write amb's rotor-only `[fe]` TOML (an existing file is replaced only if
    /// amb wrote it).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    json: JsonOpt,
}

/// First line of a converted rotor file (marks files amb may replace).
const CONVERTED_MARKER: &str = "# amb rotor description converted from a ROSS file";

/// Runs `amb model convert`.
pub fn convert(a: &ConvertArgs) -> Result<()> {
    let text = std::fs::read_to_string(&a.ross).with_context(|| format!("--ross {}", a.ross.display()))?;
    let (fe, notes) =
        rotor::fe::ross_convert::to_fe_config(&text).with_context(|| format!("--ross {}", a.ross.display()))?;
    if let Ok(old) = std::fs::read_to_string(&a.out) {
        if !old.starts_with(CONVERTED_MARKER) {
            anyhow::bail!(
                "--out {}: the file exists and was not written by amb model convert; not replaced",
                a.out.display()
            );
        }
    } else if a.out.exists() {
        anyhow::bail!(
            "--out {}: exists and is not a readable text file; not replaced",
            a.out.display()
        );
    }
    #[derive(serde::Serialize)]
    struct File<'a> {
        fe: &'a rotor::fe::FeRotorConfig,
    }
    let mut out = format!("{CONVERTED_MARKER} ({}) by amb model convert\n", a.ross.display());
    for n in &notes {
        out += &format!("# {n}\n");
    }
    out += &toml::to_string(&File { fe: &fe })?;
    crate::output::write_file(&a.out, out.as_bytes())?;
    if a.json.json {
        return print_json(&serde_json::json!({
            "out": a.out,
            "nodes": fe.nodes_m.as_ref().map_or(0, Vec::len),
            "sections": fe.shaft.len(),
            "disks": fe.disks.len(),
            "bearings": fe.bearings.len(),
            "added_masses": fe.added_masses.len(),
            "notes": notes,
        }));
    }
    say(&format!(
        "{} converted to amb's [fe] ({} sections, {} disks, {} bearings, {} sleeves as elements of their own): {}",
        a.ross.display(),
        fe.shaft.len(),
        fe.disks.len(),
        fe.bearings.len(),
        fe.added_masses.len(),
        a.out.display()
    ))
}
