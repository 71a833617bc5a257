//! `amb rig run` and `amb rig sweep`: closed-loop experiments on the virtual rig, with CSV
//! logs, JSON summaries and orbit plots.

use crate::output::{print_json, say, write_file, Bar, ConfigOpt, JsonOpt};
use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use report::tables::{sweep_table, SWEEP_HEADER};
use std::path::{Path, PathBuf};
use study::experiments::{run_sweep, sweep_rows};
use study::ControllerSpec;

mod run;
use run::run;

/// `amb rig ...`.
#[derive(Subcommand)]
pub enum RigCommand {
    /// One closed-loop run (constant speed or a ramp): SSE per cycle, peak displacement and
    /// ISO 14839-2 zone, RMS current, touchdowns; optional CSV log and orbit plot. With
    /// --excitation-a this is the seed's identification experiment (Sec. 2.3).
    Run(RunArgs),
    /// Speed sweep (seed Sec. 3.3): SSE per cycle per bearing at each speed (Table 3.1),
    /// peak displacement, ISO zone, RMS current, touchdowns; speeds run in parallel and the
    /// result does not depend on the thread count.
    Sweep(SweepArgs),
    /// Fit the rig's levitated dynamics to the seed's measurements (Eq. 2.22, Table 2.2)
    /// keeping the impact test (Table 2.1) and the mass: air gap, bearing and disk positions,
    /// journal and disk diameters, coupling stiffness (Nelder-Mead on the rig's exact
    /// linearisation). Prints each parameter beside its drawing value and every target; writes
    /// the calibrated rig (--out) only when every target is met.
    Calibrate(CalibrateArgs),
}

/// `amb rig calibrate`.
#[derive(Args)]
pub struct CalibrateArgs {
    /// Largest number of cost evaluations (about 60 ms each).
    #[arg(long, default_value_t = 3000)]
    evaluations: usize,
    /// Write the calibrated rig config (TOML) here.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigOpt,
    #[command(flatten)]
    json: JsonOpt,
}

/// `amb rig run`.
#[derive(Args)]
pub struct RunArgs {
    /// `pid` (the seed's decentralised PID) or a discrete state-space controller JSON file.
    #[arg(long, default_value = "pid")]
    controller: String,
    /// Rotor speed (rpm); the start speed of a ramp.
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present_any = ["speed_table", "speed_rad_s"],
        conflicts_with = "speed_rad_s"
    )]
    speed_rpm: Option<f64>,
    /// Rotor speed (rad/s), instead of --speed-rpm.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "speed_table")]
    speed_rad_s: Option<f64>,
    /// Ramp linearly from the start speed to this speed over the run (rpm).
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["speed_table", "ramp_to_rad_s"])]
    ramp_to_rpm: Option<f64>,
    /// Ramp end speed (rad/s), instead of --ramp-to-rpm.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "speed_table")]
    ramp_to_rad_s: Option<f64>,
    /// Speed profile as CSV lines `t_s,rpm` (piecewise linear; `#` comments and a header
    /// line allowed); replaces --speed-rpm.
    #[arg(long)]
    speed_table: Option<PathBuf>,
    /// Simulated time (s).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    duration: f64,
    /// Test mass (g) on the balancing disk at its radius (`[virtual_rig]`; the seed's
    /// robustness test uses 1 g).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    imbalance_g: f64,
    /// Amplitude (A) of uniform random noise added to every control current (identification
    /// excitation).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    excitation_a: f64,
    /// Noise stream: runs with different streams draw independent sensor noise and
    /// excitation from the rig's seed (repeated identification experiments), the same stream
    /// the same record.
    #[arg(long, default_value_t = 0)]
    stream: u64,
    /// Write the log as CSV (t, u1..u4, y1..y4 [, r1..r4]; header with units and config hash).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the orbit of the last cycles as SVG.
    #[arg(long)]
    plot: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigOpt,
    #[command(flatten)]
    json: JsonOpt,
}

/// `amb rig sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// `pid` or a discrete state-space controller JSON file.
    #[arg(long, default_value = "pid")]
    controller: String,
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
    /// Speed step (rpm).
    #[arg(
        long,
        default_value_t = 500.0,
        allow_negative_numbers = true,
        conflicts_with = "step_rad_s"
    )]
    step_rpm: f64,
    /// First speed (rad/s), instead of --from-rpm.
    #[arg(long, allow_negative_numbers = true)]
    from_rad_s: Option<f64>,
    /// Last speed (rad/s), instead of --to-rpm.
    #[arg(long, allow_negative_numbers = true)]
    to_rad_s: Option<f64>,
    /// Speed step (rad/s), instead of --step-rpm.
    #[arg(long, allow_negative_numbers = true)]
    step_rad_s: Option<f64>,
    /// Test mass (g) on the balancing disk.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    imbalance_g: f64,
    /// Settling time at each speed before recording (s).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    settle_s: f64,
    /// Rotor cycles recorded per speed.
    #[arg(long, default_value_t = 20)]
    cycles: usize,
    /// Folder for plots (SSE vs speed, orbits, 3-D orbit vs speed).
    #[arg(long)]
    plot: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigOpt,
    #[command(flatten)]
    json: JsonOpt,
}

/// `--controller pid|FILE` (a discrete state-space file or an LPV controller file,
/// discretised at the rig's sample time), checked against the rig.
pub fn controller_spec(arg: &str, cfg: &study::RigConfig) -> Result<ControllerSpec> {
    let spec = if arg == "pid" {
        ControllerSpec::SeedPid
    } else {
        ControllerSpec::from_file(Path::new(arg), cfg.rig.sample_time_s)?
    };
    // Checked against the rig (channels, sample time) before any simulation starts.
    let _ = spec.factory(cfg)?;
    Ok(spec)
}

/// Runs `amb rig ...`.
pub fn rig(cmd: &RigCommand) -> Result<()> {
    match cmd {
        RigCommand::Run(a) => run(a),
        RigCommand::Sweep(a) => sweep(a),
        RigCommand::Calibrate(a) => calibrate(a),
    }
}

fn sweep(a: &SweepArgs) -> Result<()> {
    let study = a.config.study()?;
    let cfg = study.config();
    let from_rpm = super::rpm_of(Some(a.from_rpm), a.from_rad_s).unwrap_or(a.from_rpm);
    let to_rpm = super::rpm_of(Some(a.to_rpm), a.to_rad_s).unwrap_or(a.to_rpm);
    let step_rpm = super::rpm_of(Some(a.step_rpm), a.step_rad_s).unwrap_or(a.step_rpm);
    cfg.check_speed(
        if a.from_rad_s.is_some() {
            "from_rad_s (in rpm)"
        } else {
            "from_rpm"
        },
        from_rpm,
    )?;
    cfg.check_speed(
        if a.to_rad_s.is_some() {
            "to_rad_s (in rpm)"
        } else {
            "to_rpm"
        },
        to_rpm,
    )?;
    let plant = study.plant()?;
    let controller = controller_spec(&a.controller, cfg).with_context(|| format!("--controller {}", a.controller))?;
    let spec = rig::sweep::SweepSpec {
        speeds_rpm: rig::sweep::SweepSpec::speeds(from_rpm, to_rpm, step_rpm)?,
        settle_s: a.settle_s,
        cycles: a.cycles,
        unbalance: rig::profile::rig_unbalance(&cfg.fe, &cfg.virtual_rig, plant.mass_kg, a.imbalance_g)?,
    };
    let bar = Bar::new();
    report::Progress::begin(&bar, &format!("sweep, {}", a.controller), spec.speeds_rpm.len());
    let points = run_sweep(cfg, plant, &controller, &spec, &|| report::Progress::tick(&bar));
    bar.done();
    let points = points?;
    if let Some(dir) = &a.plot {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let sensors: Vec<String> = cfg.fe.sensors.iter().map(|s| s.name.clone()).collect();
        report::figures::sweep_plots(dir, &sensors, &[(a.controller.as_str(), &points)])?;
    }
    if a.json.json {
        return print_json(&sweep_rows(&points));
    }
    let mut t = SWEEP_HEADER.join(" | ");
    for r in sweep_table(&points) {
        t += &format!("\n{}", r.join(" | "));
    }
    say(&t)
}

#[derive(serde::Serialize)]
struct CalibrateOut<'a> {
    drawing: study::calibration::Parameters,
    calibrated: study::calibration::Parameters,
    targets: Vec<(&'a str, f64, (f64, f64), bool)>,
    evaluations: usize,
    written: Option<String>,
}

fn calibrate(a: &CalibrateArgs) -> Result<()> {
    let cfg = a.config.load()?;
    let bar = Bar::spinner("calibrating the rig (Nelder-Mead)");
    let fit = study::calibration::fit::fit(&cfg, a.evaluations, &|n, c| {
        report::Progress::begin(&bar, &format!("calibrating the rig: {n} evaluations, cost {c:.3e}"), 0)
    });
    bar.done();
    let fit = fit?;
    let missed: Vec<String> = fit
        .checks
        .iter()
        .filter(|c| !c.pass())
        .map(|c| {
            format!(
                "{}: {:.4} outside {:.4}..{:.4} ({:.1} % off)",
                c.target,
                c.measured,
                c.allowed.0,
                c.allowed.1,
                100.0 * c.miss()
            )
        })
        .collect();
    let written = match (&a.out, missed.is_empty()) {
        (Some(p), true) => {
            write_file(p, toml::to_string(&fit.config)?.as_bytes())?;
            Some(p.display().to_string())
        }
        _ => None,
    };
    if a.json.json {
        print_json(&CalibrateOut {
            drawing: study::calibration::DRAWING,
            calibrated: fit.parameters,
            targets: fit
                .checks
                .iter()
                .map(|c| (c.target.as_str(), c.measured, c.allowed, c.pass()))
                .collect(),
            evaluations: fit.evaluations,
            written,
        })?;
    } else {
        let d = study::calibration::DRAWING;
        let p = fit.parameters;
        let mut t = format!(
            "calibration after {} evaluations (parameter: drawing -> calibrated)",
            fit.evaluations
        );
        for (name, x, y) in [
            ("air gap factor", d.air_gap_factor, p.air_gap_factor),
            ("actuator A (m)", d.actuator_a_m, p.actuator_a_m),
            ("actuator B (m)", d.actuator_b_m, p.actuator_b_m),
            ("journal OD (m)", d.journal_od_m, p.journal_od_m),
            ("disk 1 position (m)", d.disk1.0, p.disk1.0),
            ("disk 1 OD (m)", d.disk1.1, p.disk1.1),
            ("disk 2 position (m)", d.disk2.0, p.disk2.0),
            ("disk 2 OD (m)", d.disk2.1, p.disk2.1),
            ("coupling (N/m)", d.coupling_n_per_m, p.coupling_n_per_m),
        ] {
            t += &format!("\n  {name:<22} {x:>12.5} -> {y:>12.5}");
        }
        for c in &fit.checks {
            t += &format!(
                "\n  [{}] {}: {:.4} (allowed {:.4}..{:.4})",
                if c.pass() { "ok" } else { "MISS" },
                c.target,
                c.measured,
                c.allowed.0,
                c.allowed.1
            );
        }
        say(&t)?;
    }
    if !missed.is_empty() {
        anyhow::bail!(
            "calibration missed {} target(s), nothing written: {}",
            missed.len(),
            missed.join("; ")
        );
    }
    if a.out.is_none() && !a.json.json {
        say("every target met; pass --out FILE to write the calibrated rig")?;
    }
    Ok(())
}
