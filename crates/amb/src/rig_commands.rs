//! `amb rig run` and `amb rig sweep`: closed-loop experiments on the virtual rig
//! (crates/rig), with CSV logs, JSON summaries and orbit plots.

use crate::config::RigConfig;
use crate::output::{print_json, read_json, say, write_atomic};
use crate::plot::{line_panels_svg, orbit_3d_svg, Panel, Series, SpeedOrbit};
use anyhow::{bail, Context, Result};
use rig::controller::{DecentralizedPid, DiscreteController, PidGains, StateSpaceController};
use rig::metrics::{peak_radius, rms_current, sse_per_cycle, IsoZone};
use rig::plant::RigPlant;
use rig::profile::{rig_unbalance, SpeedProfile};
use rig::sim::{RunSpec, Simulator};
use rig::sweep::{sweep, SpeedPoint, SweepSpec};
use serde::Serialize;
use std::path::Path;

/// Builds fresh controllers for the rig: the seed's PID or a discrete state space from JSON.
pub type ControllerFactory = Box<dyn Fn() -> rig::sim::ControllerResult + Sync>;

/// `pid` or a controller file, checked against the rig's channels.
pub fn controller_factory(spec: &str, cfg: &RigConfig) -> Result<ControllerFactory> {
    let dt = cfg.rig.sample_time_s;
    let (ns, na) = (2 * cfg.fe.sensors.len(), 2 * cfg.fe.actuators.len());
    if spec == "pid" {
        if ns != na {
            bail!("the decentralised PID needs as many sensor as actuator channels ({ns} vs {na})");
        }
        DecentralizedPid::new(PidGains::seed(), ns, dt)?;
        return Ok(Box::new(move || {
            Ok(Box::new(DecentralizedPid::new(PidGains::seed(), ns, dt)?) as Box<dyn DiscreteController>)
        }));
    }
    let sys: lti::StateSpace = read_json(Path::new(spec), "controller")?;
    let c = StateSpaceController::new(&sys, dt).with_context(|| format!("controller {spec}"))?;
    c.check_dims(ns, na).with_context(|| format!("controller {spec}"))?;
    Ok(Box::new(move || {
        Ok(Box::new(StateSpaceController::new(&sys, dt)?) as Box<dyn DiscreteController>)
    }))
}

/// The rig as built from a config.
pub fn plant(cfg: &RigConfig) -> Result<RigPlant> {
    Ok(RigPlant::new(&cfg.fe, &cfg.virtual_rig, &cfg.as_built)?)
}

#[derive(Serialize)]
struct TouchdownOut {
    t_s: f64,
    actuator: usize,
    peak_radius_m: f64,
}

#[derive(Serialize)]
struct RunSummary {
    from_rpm: f64,
    to_rpm: f64,
    duration_s: f64,
    samples: usize,
    touchdowns: Vec<TouchdownOut>,
    contact_samples: usize,
    stopped: Option<String>,
    sse_per_cycle_m2: Option<Vec<f64>>,
    sse_per_cycle_sum_m2: Option<f64>,
    peak_radius_m: f64,
    iso_14839_2_zone: IsoZone,
    rms_current_a: f64,
    config_hash: String,
}

/// Options of `amb rig run`.
pub struct RunArgs<'a> {
    /// `pid` or a controller file.
    pub controller: &'a str,
    /// Speed (rpm), or the ramp's start (None with a speed table).
    pub speed_rpm: Option<f64>,
    /// Ramp end (rpm), if a ramp.
    pub ramp_to_rpm: Option<f64>,
    /// Speed table file, if any.
    pub speed_table: Option<&'a Path>,
    /// Simulated time (s).
    pub duration: f64,
    /// Test mass (g).
    pub imbalance_g: f64,
    /// Excitation amplitude (A).
    pub excitation_a: f64,
    /// CSV log path.
    pub out: Option<&'a Path>,
    /// Orbit plot path.
    pub plot: Option<&'a Path>,
    /// Rig config.
    pub config: Option<&'a Path>,
    /// JSON output.
    pub json: bool,
}

/// Runs `amb rig run`.
pub fn run(a: &RunArgs<'_>) -> Result<()> {
    let cfg = RigConfig::load(a.config)?;
    let profile = match (a.speed_table, a.speed_rpm, a.ramp_to_rpm) {
        (Some(path), _, _) => read_speed_table(path)?,
        (None, Some(rpm), None) => SpeedProfile::Constant(rpm),
        (None, Some(rpm), Some(to)) => {
            cfg.check_speed(to).context("--ramp-to-rpm")?;
            SpeedProfile::ramp(rpm, to, a.duration)?
        }
        (None, None, _) => bail!("give --speed-rpm or --speed-table"),
    };
    let (lo, hi) = profile.range();
    cfg.check_speed(lo)?;
    cfg.check_speed(hi)?;
    if !(a.duration > 0.0 && a.duration <= 600.0) {
        bail!("invalid --duration {}: allowed 0 < duration <= 600 s", a.duration);
    }
    let hash = rig::log::config_hash(&cfg.source_text);
    let plant = plant(&cfg)?;
    let make = controller_factory(a.controller, &cfg)?;
    let sim = Simulator::new(&plant, &cfg.virtual_rig, cfg.rig.sample_time_s, cfg.rig.max_speed_rpm)?;
    let start_rpm = profile.rpm(0.0);
    let end_rpm = profile.rpm(a.duration);
    let spec = RunSpec {
        profile,
        duration_s: a.duration,
        unbalance: rig_unbalance(&cfg.fe, &cfg.virtual_rig, plant.mass_kg, a.imbalance_g)?,
        excitation_a: a.excitation_a,
        stream: 0,
    };
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message(format!("simulating {} s on the virtual rig", a.duration));
    let mut k = make()?;
    let run = sim.run(k.as_mut(), &spec)?;
    bar.finish_and_clear();
    let samples = run.samples();
    let dt = run.dt;
    // Metrics over the second half of the run (after the start transient).
    let from = samples / 2;
    let cycles = ((samples - from) as f64 * dt * end_rpm / 60.0).floor() as usize;
    let sse = if spec.profile.is_constant() && cycles > 0 {
        sse_per_cycle(&run, end_rpm, cycles)
    } else {
        None
    };
    let peak = peak_radius(&run, from);
    if let Some(path) = a.out {
        let comment = vec![format!(
            "speed {start_rpm} rpm at t = 0, {end_rpm} rpm at the end; duration {} s; test mass {} g; excitation {} A",
            a.duration, a.imbalance_g, a.excitation_a
        )];
        write_atomic(path, rig::log::to_csv(&run, &hash, &comment).as_bytes())?;
    }
    if let Some(path) = a.plot {
        let n = rig::metrics::samples_per_cycle(end_rpm, dt).unwrap_or(600).min(samples) * 3;
        let orbits = rig::metrics::orbit(&run, n);
        let names: Vec<String> = cfg.fe.sensors.iter().map(|s| s.name.clone()).collect();
        let panels: Vec<Panel> = orbits
            .iter()
            .zip(&names)
            .map(|(o, name)| Panel {
                title: format!("orbit at sensor {name}"),
                x_label: "x (um)".into(),
                y_label: "y (um)".into(),
                series: vec![Series {
                    label: format!("{end_rpm} rpm"),
                    points: o.iter().map(|&(x, y)| (x * 1e6, y * 1e6)).collect(),
                }],
            })
            .collect();
        line_panels_svg(path, &panels, 500 * panels.len() as u32, 480)?;
    }
    let summary = RunSummary {
        from_rpm: start_rpm,
        to_rpm: end_rpm,
        duration_s: a.duration,
        samples,
        touchdowns: run
            .touchdowns
            .iter()
            .map(|t| TouchdownOut {
                t_s: t.t_s,
                actuator: t.actuator,
                peak_radius_m: t.peak_radius_m,
            })
            .collect(),
        contact_samples: run.contact_samples,
        stopped: run.stop.map(|s| s.to_string()),
        sse_per_cycle_m2: sse.as_ref().map(|s| s.0.clone()),
        sse_per_cycle_sum_m2: sse.as_ref().map(|s| s.1),
        peak_radius_m: peak,
        iso_14839_2_zone: if run.stop.is_some() {
            IsoZone::D
        } else {
            IsoZone::of(peak, cfg.virtual_rig.touchdown_clearance_m)
        },
        rms_current_a: rms_current(&run, from),
        config_hash: hash,
    };
    if a.json {
        return print_json(&summary);
    }
    let mut t = format!(
        "{samples} samples ({:.3} s); second half: peak radial displacement {peak:.3e} m (ISO 14839-2 zone {:?}), RMS control current {:.3e} A",
        samples as f64 * dt,
        summary.iso_14839_2_zone,
        summary.rms_current_a
    );
    if let Some((per, sum)) = &sse {
        let per: Vec<String> = per.iter().map(|v| format!("{v:.3e}")).collect();
        t += &format!(
            "\nSSE per cycle (seed Eq. 3.3): [{}] m^2 per bearing, {sum:.3e} m^2 total",
            per.join(", ")
        );
    }
    if let Some(td) = run.touchdowns.first() {
        t += &format!("\nTOUCHDOWN: {} contact events, first at t = {:.4} s at bearing {} (radius {:.3e} m); in contact during {} samples", run.touchdowns.len(), td.t_s, td.actuator, td.peak_radius_m, run.contact_samples);
    }
    if let Some(s) = &run.stop {
        t += &format!("\nSTOPPED: {s}; the data up to then are kept");
    }
    say(&t)
}

/// Reads a speed table: lines `t_s,rpm`, `#` comments, an optional header line.
fn read_speed_table(path: &Path) -> Result<SpeedProfile> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut pts = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        let parsed: Option<(f64, f64)> = match cells.as_slice() {
            [t, r] => t.parse().ok().zip(r.parse().ok()),
            _ => None,
        };
        match parsed {
            Some(p) => pts.push(p),
            None if pts.is_empty()
                && i == text
                    .lines()
                    .position(|l| !l.trim().is_empty() && !l.trim().starts_with('#'))
                    .unwrap_or(0) => {} // header
            None => bail!(
                "{} line {}: expected `t_s,rpm` (two numbers), found {l:?}",
                path.display(),
                i + 1
            ),
        }
    }
    let p = SpeedProfile::Table(pts);
    p.validate(f64::INFINITY)
        .with_context(|| format!("speed table {}", path.display()))?;
    Ok(p)
}

/// Options of `amb rig sweep`.
pub struct SweepArgs<'a> {
    /// `pid` or a controller file.
    pub controller: &'a str,
    /// First speed (rpm).
    pub from_rpm: f64,
    /// Last speed (rpm).
    pub to_rpm: f64,
    /// Speed step (rpm).
    pub step_rpm: f64,
    /// Test mass (g).
    pub imbalance_g: f64,
    /// Settling time per speed (s).
    pub settle_s: f64,
    /// Cycles recorded per speed.
    pub cycles: usize,
    /// Plot folder.
    pub plot: Option<&'a Path>,
    /// Rig config.
    pub config: Option<&'a Path>,
    /// JSON output.
    pub json: bool,
}

/// One speed of a sweep, as written to JSON.
#[derive(Serialize)]
pub struct SpeedRow {
    /// Speed (rpm).
    pub rpm: f64,
    /// SSE per cycle per bearing (m^2).
    pub sse_per_bearing_m2: Option<Vec<f64>>,
    /// Sum over bearings (m^2).
    pub sse_sum_m2: Option<f64>,
    /// Peak radial displacement (m).
    pub peak_radius_m: f64,
    /// ISO 14839-2 zone.
    pub iso_14839_2_zone: IsoZone,
    /// RMS control current (A).
    pub rms_current_a: f64,
    /// Touchdown events.
    pub touchdowns: usize,
    /// Why the run stopped early, if it did.
    pub stopped: Option<String>,
}

/// JSON rows of a sweep.
pub fn rows(points: &[SpeedPoint]) -> Vec<SpeedRow> {
    points
        .iter()
        .map(|p| SpeedRow {
            rpm: p.rpm,
            sse_per_bearing_m2: p.sse_per_bearing.clone(),
            sse_sum_m2: p.sse_sum,
            peak_radius_m: p.peak_radius_m,
            iso_14839_2_zone: p.zone,
            rms_current_a: p.rms_current_a,
            touchdowns: p.touchdowns,
            stopped: p.stop.map(|s| s.to_string()),
        })
        .collect()
}

/// Runs a sweep with a progress bar.
pub fn run_sweep(
    cfg: &RigConfig,
    plant: &RigPlant,
    make: &ControllerFactory,
    spec: &SweepSpec,
    label: &str,
) -> Result<Vec<SpeedPoint>> {
    let sim = Simulator::new(plant, &cfg.virtual_rig, cfg.rig.sample_time_s, cfg.rig.max_speed_rpm)?;
    let bar = indicatif::ProgressBar::new(spec.speeds_rpm.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} speeds {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(label.to_string());
    let points = sweep(&sim, make.as_ref(), spec, &|| bar.inc(1))?;
    bar.finish_and_clear();
    Ok(points)
}

/// Writes the sweep's plots into `dir` (file names relative to it) and returns them:
/// `sse.svg` (SSE per cycle vs speed, seed Fig. 3.5), `orbits.svg` (orbits at a few speeds
/// per bearing) and `orbit3d_<sensor>.svg` (seed Figs. 3.6-3.11).
pub fn sweep_plots(dir: &Path, prefix: &str, cfg: &RigConfig, curves: &[(&str, &[SpeedPoint])]) -> Result<Vec<String>> {
    let mut files = Vec::new();
    let names: Vec<String> = cfg.fe.sensors.iter().map(|s| s.name.clone()).collect();
    let sse_series: Vec<Series> = curves
        .iter()
        .map(|(label, pts)| Series {
            label: label.to_string(),
            points: pts
                .iter()
                .filter_map(|p| p.sse_sum.map(|s| (p.rpm, s * 1e12)))
                .collect(),
        })
        .collect();
    let f = format!("{prefix}sse.svg");
    line_panels_svg(
        &dir.join(&f),
        &[Panel {
            title: "SSE per rotor cycle, both bearings (seed Eq. 3.3)".into(),
            x_label: "rotor speed (rpm)".into(),
            y_label: "SSE (um^2)".into(),
            series: sse_series,
        }],
        800,
        480,
    )?;
    files.push(f);
    for (label, pts) in curves {
        let tag = label.replace(|c: char| !c.is_ascii_alphanumeric(), "_");
        let pick: Vec<&SpeedPoint> = pts
            .iter()
            .filter(|p| p.rpm > 0.0)
            .step_by((pts.len() / 4).max(1))
            .collect();
        let panels: Vec<Panel> = (0..names.len())
            .map(|s| Panel {
                title: format!("{label}: orbit at sensor {}", names[s]),
                x_label: "x (um)".into(),
                y_label: "y (um)".into(),
                series: pick
                    .iter()
                    .map(|p| Series {
                        label: format!("{} rpm", p.rpm),
                        points: p.orbit[s].iter().map(|&(x, y)| (x * 1e6, y * 1e6)).collect(),
                    })
                    .collect(),
            })
            .collect();
        let f = format!("{prefix}orbits_{tag}.svg");
        line_panels_svg(&dir.join(&f), &panels, 520 * panels.len() as u32, 500)?;
        files.push(f);
        for (s, name) in names.iter().enumerate() {
            let orbits: Vec<SpeedOrbit> = pts
                .iter()
                .map(|p| SpeedOrbit {
                    rpm: p.rpm,
                    points: p.orbit[s].iter().map(|&(x, y)| (x * 1e6, y * 1e6)).collect(),
                })
                .collect();
            let f = format!(
                "{prefix}orbit3d_{tag}_{}.svg",
                name.replace(|c: char| !c.is_ascii_alphanumeric(), "_")
            );
            orbit_3d_svg(
                &dir.join(&f),
                &format!("{label}: orbit versus rotor speed, sensor {name}"),
                &orbits,
                800,
                600,
            )?;
            files.push(f);
        }
    }
    Ok(files)
}

/// Text table of a sweep (the seed's Table 3.1 layout, plus zone, current and touchdowns).
pub fn sweep_table(points: &[SpeedPoint]) -> (Vec<&'static str>, Vec<Vec<String>>) {
    let header = vec![
        "speed (rpm)",
        "SSE A (um^2)",
        "SSE B (um^2)",
        "SSE sum (um^2)",
        "peak (um)",
        "ISO zone",
        "RMS current (A)",
        "touchdowns",
    ];
    let fmt = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{:.4}", x * 1e12));
    let rows = points
        .iter()
        .map(|p| {
            let per = p.sse_per_bearing.clone().unwrap_or_default();
            vec![
                format!("{}", p.rpm),
                fmt(per.first().copied()),
                fmt(per.get(1).copied()),
                fmt(p.sse_sum),
                format!("{:.2}", p.peak_radius_m * 1e6),
                format!("{:?}", p.zone),
                format!("{:.4}", p.rms_current_a),
                match &p.stop {
                    Some(s) => format!("{} (stopped: {s})", p.touchdowns),
                    None => p.touchdowns.to_string(),
                },
            ]
        })
        .collect();
    (header, rows)
}

/// Runs `amb rig sweep`.
pub fn sweep_cmd(a: &SweepArgs<'_>) -> Result<()> {
    let cfg = RigConfig::load(a.config)?;
    cfg.check_speed(a.from_rpm).context("--from-rpm")?;
    cfg.check_speed(a.to_rpm).context("--to-rpm")?;
    let plant = plant(&cfg)?;
    let make = controller_factory(a.controller, &cfg)?;
    let spec = SweepSpec {
        speeds_rpm: SweepSpec::speeds(a.from_rpm, a.to_rpm, a.step_rpm)?,
        settle_s: a.settle_s,
        cycles: a.cycles,
        unbalance: rig_unbalance(&cfg.fe, &cfg.virtual_rig, plant.mass_kg, a.imbalance_g)?,
    };
    let points = run_sweep(&cfg, &plant, &make, &spec, a.controller)?;
    if let Some(dir) = a.plot {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        sweep_plots(dir, "", &cfg, &[(a.controller, &points)])?;
    }
    if a.json {
        return print_json(&rows(&points));
    }
    let (header, rows) = sweep_table(&points);
    let mut t = header.join(" | ");
    for r in rows {
        t += &format!("\n{}", r.join(" | "));
    }
    say(&t)
}
