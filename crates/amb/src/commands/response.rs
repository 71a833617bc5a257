//! `amb unbalance` and `amb freq-response`: steady-state forced responses of any FE rotor
//! (the rig's, a rotor-only file or a ROSS rotor).

use crate::commands::fe::RotorOpt;
use crate::output::{print_json, say, write_file, JsonOpt};
use anyhow::{bail, Context, Result};
use clap::Args;
use rotor::response::{frequency_response, unbalance_response, Direction, Unbalance, UnbalanceResponse};
use serde::Serialize;
use std::fmt::Write;
use std::path::PathBuf;

/// `amb unbalance`.
#[derive(Args)]
pub struct UnbalanceArgs {
    #[command(flatten)]
    rotor: RotorOpt,
    /// An unbalance as `NODE:KG_M[:PHASE_DEG]` (e.g. 3:0.001:0), repeated for several.
    #[arg(long, required = true, value_name = "NODE:KG_M[:DEG]")]
    unbalance: Vec<String>,
    /// Nodes whose response is reported, comma-separated.
    #[arg(long, value_delimiter = ',', required = true)]
    at: Vec<usize>,
    /// First speed (rad/s).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    from_rad_s: f64,
    /// Last speed (rad/s).
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
    to_rad_s: f64,
    /// Number of speeds (evenly spaced).
    #[arg(long, default_value_t = 201)]
    steps: usize,
    /// Write amplitude and phase per node and direction as CSV.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Folder for the Bode and polar plots.
    #[arg(long)]
    plot: Option<PathBuf>,
    #[command(flatten)]
    json: JsonOpt,
}

/// `amb freq-response`.
#[derive(Args)]
pub struct FreqResponseArgs {
    #[command(flatten)]
    rotor: RotorOpt,
    /// Excitation as NODE:x or NODE:y.
    #[arg(long)]
    input: String,
    /// Response as NODE:x or NODE:y.
    #[arg(long)]
    output: String,
    /// Rotor speed (rad/s).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    speed_rad_s: f64,
    /// Lowest frequency (Hz).
    #[arg(long, default_value_t = 1.0)]
    from_hz: f64,
    /// Highest frequency (Hz).
    #[arg(long, default_value_t = 1000.0)]
    to_hz: f64,
    /// Frequencies (log-spaced).
    #[arg(long, default_value_t = 400)]
    points: usize,
    /// Write frequency, amplitude and phase as CSV.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the Bode plot as SVG.
    #[arg(long)]
    plot: Option<PathBuf>,
    #[command(flatten)]
    json: JsonOpt,
}

fn parse_unbalance(s: &str) -> Result<Unbalance> {
    let parts: Vec<&str> = s.split(':').collect();
    let num = |i: usize, what: &str| -> Result<f64> {
        parts[i]
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .with_context(|| format!("--unbalance {s}: {what} is not a finite number"))
    };
    if !(2..=3).contains(&parts.len()) {
        bail!("--unbalance {s}: expected NODE:KG_M[:PHASE_DEG]");
    }
    let node = parts[0]
        .trim()
        .parse::<usize>()
        .with_context(|| format!("--unbalance {s}: the node is not an index"))?;
    Ok(Unbalance {
        node,
        magnitude_kg_m: num(1, "the magnitude")?,
        phase_rad: if parts.len() == 3 {
            num(2, "the phase")?.to_radians()
        } else {
            0.0
        },
    })
}

fn parse_dof(flag: &str, s: &str) -> Result<(usize, Direction)> {
    let (n, d) = s
        .split_once(':')
        .with_context(|| format!("--{flag} {s}: expected NODE:x or NODE:y"))?;
    let node = n
        .trim()
        .parse::<usize>()
        .with_context(|| format!("--{flag} {s}: the node is not an index"))?;
    let dir = match d.trim() {
        "x" => Direction::X,
        "y" => Direction::Y,
        other => bail!("--{flag} {s}: direction {other:?}, expected x or y"),
    };
    Ok((node, dir))
}

fn grid(from: f64, to: f64, steps: usize, flag: &str) -> Result<Vec<f64>> {
    if !(from.is_finite() && to.is_finite() && to > from && (2..=rotor::response::MAX_POINTS).contains(&steps)) {
        bail!(
            "--{flag}: need a finite range with from < to and 2..={} points (got {from} to {to}, {steps})",
            rotor::response::MAX_POINTS
        );
    }
    Ok((0..steps)
        .map(|k| from + (to - from) * k as f64 / (steps - 1) as f64)
        .collect())
}

fn amp_phase(v: [f64; 2]) -> (f64, f64) {
    (v[0].hypot(v[1]), v[1].atan2(v[0]).to_degrees())
}

/// Runs `amb unbalance`.
pub fn unbalance(a: &UnbalanceArgs) -> Result<()> {
    let loaded = a.rotor.load()?;
    let unbalances = a
        .unbalance
        .iter()
        .map(|s| parse_unbalance(s))
        .collect::<Result<Vec<_>>>()?;
    let speeds = grid(a.from_rad_s, a.to_rad_s, a.steps, "from-rad-s / --to-rad-s / --steps")?;
    let r = unbalance_response(&loaded.rotor, &unbalances, &speeds, &a.at)?;
    if let Some(p) = &a.out {
        write_file(p, &csv(&r)?)?;
    }
    if let Some(d) = &a.plot {
        std::fs::create_dir_all(d).with_context(|| format!("--plot {}", d.display()))?;
        report::response_figures::unbalance_svgs(d, &r)?;
    }
    if a.json.json {
        return print_json(&r);
    }
    let list: Vec<String> = unbalances
        .iter()
        .map(|u| {
            format!(
                "{} kg m at node {} ({:.1} deg)",
                u.magnitude_kg_m,
                u.node,
                u.phase_rad.to_degrees()
            )
        })
        .collect();
    let mut t = format!(
        "unbalance response at {} speeds ({} to {} rad/s) to {}; peak amplitudes:",
        speeds.len(),
        speeds[0],
        speeds[speeds.len() - 1],
        list.join(", ")
    );
    for (k, n) in r.nodes.iter().enumerate() {
        for (d, z) in [("x", &r.x[k]), ("y", &r.y[k])] {
            let (i, peak) = z
                .iter()
                .map(|v| amp_phase(*v).0)
                .enumerate()
                .fold((0, 0.0), |b, (i, v)| if v > b.1 { (i, v) } else { b });
            let _ = write!(t, "\n  node {n} {d}: {:.4e} m at {:.2} rad/s", peak, speeds[i]);
        }
    }
    say(&t)
}

/// The unbalance response as CSV: amplitude (m) and phase (deg) of x and y per node.
fn csv(r: &UnbalanceResponse) -> Result<Vec<u8>> {
    let mut header = vec!["speed_rad_s".to_string(), "speed_rpm".to_string()];
    for n in &r.nodes {
        for d in ["x", "y"] {
            header.extend([format!("node{n}_{d}_amplitude_m"), format!("node{n}_{d}_phase_deg")]);
        }
    }
    let mut t = report::csv_table::CsvTable::new("unbalance response", header);
    for (i, w) in r.speeds_rad_s.iter().enumerate() {
        let mut row = vec![w.to_string(), (w * 30.0 / std::f64::consts::PI).to_string()];
        for k in 0..r.nodes.len() {
            for z in [r.x[k][i], r.y[k][i]] {
                let (a, p) = amp_phase(z);
                row.extend([format!("{a:e}"), p.to_string()]);
            }
        }
        t.row(row);
    }
    Ok(t.to_bytes()?)
}

#[derive(Serialize)]
struct FreqResponseOutput {
    input: (usize, Direction),
    output: (usize, Direction),
    speed_rad_s: f64,
    frequencies_hz: Vec<f64>,
    /// `[re, im]` per frequency (m/N).
    response: Vec<[f64; 2]>,
}

/// Runs `amb freq-response`.
pub fn freq_response(a: &FreqResponseArgs) -> Result<()> {
    let loaded = a.rotor.load()?;
    let input = parse_dof("input", &a.input)?;
    let output = parse_dof("output", &a.output)?;
    if !(a.from_hz > 0.0) {
        bail!("--from-hz {}: must be > 0 (log-spaced grid)", a.from_hz);
    }
    let logs = grid(
        a.from_hz.log10(),
        a.to_hz.log10(),
        a.points,
        "from-hz / --to-hz / --points",
    )?;
    let hz: Vec<f64> = logs.iter().map(|l| 10f64.powf(*l)).collect();
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let h = frequency_response(&loaded.rotor, a.speed_rad_s, input, output, &w)?;
    if let Some(p) = &a.out {
        let mut t = report::csv_table::CsvTable::new(
            "frequency response",
            ["frequency_hz", "amplitude_m_per_n", "phase_deg"]
                .map(String::from)
                .to_vec(),
        );
        for (f, v) in hz.iter().zip(&h) {
            let (amp, ph) = amp_phase(*v);
            t.row(vec![f.to_string(), format!("{amp:e}"), ph.to_string()]);
        }
        write_file(p, &t.to_bytes()?)?;
    }
    if let Some(p) = &a.plot {
        let label = format!("{}:{:?} -> {}:{:?}", input.0, input.1, output.0, output.1);
        report::response_figures::frequency_response_svg(p, &hz, &h, &label)?;
    }
    let out = FreqResponseOutput {
        input,
        output,
        speed_rad_s: a.speed_rad_s,
        frequencies_hz: hz,
        response: h,
    };
    if a.json.json {
        return print_json(&out);
    }
    let (i, peak) = out
        .response
        .iter()
        .map(|v| amp_phase(*v).0)
        .enumerate()
        .fold((0, 0.0), |b, (i, v)| if v > b.1 { (i, v) } else { b });
    say(&format!(
        "frequency response {}:{:?} -> {}:{:?} at {} rad/s over {:.3}-{:.1} Hz: peak {:.4e} m/N at {:.3} Hz",
        input.0,
        input.1,
        output.0,
        output.1,
        a.speed_rad_s,
        out.frequencies_hz[0],
        out.frequencies_hz[out.frequencies_hz.len() - 1],
        peak,
        out.frequencies_hz[i]
    ))
}
