//! `amb rig run`: one closed-loop run of the virtual rig (crates/rig).

use crate::config::{RigConfig, DEFAULT_RIG_TOML};
use crate::output::{print_json, read_json, say, write_atomic};
use anyhow::{bail, Context, Result};
use rig::controller::{DecentralizedPid, DiscreteController, PidGains, StateSpaceController};
use rig::plant::RigPlant;
use rig::sim::{run_constant_speed, sse_per_cycle, Unbalance};
use serde::Serialize;
use std::path::Path;

/// Radius of the test mass on the balancing disk (m).
const TEST_MASS_RADIUS_M: f64 = 0.02;
/// Index of the balancing disk ("disk 2" in rigs/mbrotor.toml).
const BALANCING_DISK: usize = 1;

#[derive(Serialize)]
struct TouchdownOut {
    t_s: f64,
    actuator: usize,
    radius_m: f64,
}

#[derive(Serialize)]
struct RunSummary {
    speed_rpm: f64,
    duration_s: f64,
    samples: usize,
    touchdown: Option<TouchdownOut>,
    sse_per_cycle_m2: Option<Vec<f64>>,
    sse_per_cycle_sum_m2: Option<f64>,
    peak_displacement_m: f64,
    rms_current_a: f64,
    config_hash: String,
}

/// FNV-1a 64-bit hash of the config text (identifies the rig a log came from).
fn config_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// Runs `amb rig run`.
pub fn run(controller: &str, rpm: f64, duration: f64, imbalance_g: f64, out: Option<&Path>, config: Option<&Path>, json: bool) -> Result<()> {
    let cfg = RigConfig::load(config)?;
    cfg.check_speed(rpm)?;
    if !(duration > 0.0 && duration <= 600.0) {
        bail!("invalid --duration {duration}: allowed 0 < duration <= 600 s");
    }
    if !(imbalance_g >= 0.0 && imbalance_g <= 1000.0) {
        bail!("invalid --imbalance-g {imbalance_g}: allowed 0 to 1000 g");
    }
    let text = match config {
        None => DEFAULT_RIG_TOML.to_string(),
        Some(p) => std::fs::read_to_string(p)?,
    };
    let dt = cfg.rig.sample_time_s;
    let plant = RigPlant::new(&cfg.fe, &cfg.virtual_rig)?;
    let (ns, na) = (2 * cfg.fe.sensors.len(), 2 * cfg.fe.actuators.len());
    let mut k: Box<dyn DiscreteController> = if controller == "pid" {
        if ns != na {
            bail!("the decentralised PID needs as many sensor as actuator channels ({ns} vs {na})");
        }
        Box::new(DecentralizedPid::new(PidGains::seed(), ns, dt)?)
    } else {
        let sys: lti::StateSpace = read_json(Path::new(controller), "controller")?;
        let c = StateSpaceController::new(&sys, dt).with_context(|| format!("controller {controller}"))?;
        c.check_dims(ns, na)?;
        Box::new(c)
    };
    let ub: Vec<Unbalance> = if imbalance_g > 0.0 {
        if cfg.fe.disks.len() <= BALANCING_DISK {
            bail!("--imbalance-g needs a second disk in [[fe.disks]] (the balancing disk)");
        }
        vec![Unbalance { disk: BALANCING_DISK, me_kg_m: imbalance_g * 1e-3 * TEST_MASS_RADIUS_M, phase_rad: 0.0 }]
    } else {
        vec![]
    };
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message(format!("simulating {duration} s at {rpm} rpm"));
    let run = run_constant_speed(&plant, &cfg.virtual_rig, k.as_mut(), rotor::rpm_to_rad_s(rpm), duration, dt, &ub)?;
    bar.finish_and_clear();
    let samples = run.y.len() / run.sensors.max(1);
    let cycles = ((samples as f64 * dt * rpm / 60.0) / 2.0).floor() as usize; // the second half
    let sse = if rpm > 0.0 && cycles > 0 { sse_per_cycle(&run, rpm, cycles) } else { None };
    let peak = run.y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rms = (run.u.iter().map(|v| v * v).sum::<f64>() / run.u.len().max(1) as f64).sqrt();
    let hash = config_hash(&text);
    if let Some(path) = out {
        let mut csv = format!("# amb rig run: t in s, u in A (control currents), y in m (sensors); rig config hash {hash}; speed {rpm} rpm\n");
        csv += "t";
        for i in 0..run.actuators {
            csv += &format!(",u{}", i + 1);
        }
        for i in 0..run.sensors {
            csv += &format!(",y{}", i + 1);
        }
        csv.push('\n');
        for s in 0..samples {
            csv += &format!("{:.6}", s as f64 * dt);
            for v in &run.u[s * run.actuators..(s + 1) * run.actuators] {
                csv += &format!(",{v:.9e}");
            }
            for v in &run.y[s * run.sensors..(s + 1) * run.sensors] {
                csv += &format!(",{v:.9e}");
            }
            csv.push('\n');
        }
        write_atomic(path, csv.as_bytes())?;
    }
    let summary = RunSummary {
        speed_rpm: rpm,
        duration_s: duration,
        samples,
        touchdown: run.touchdown.map(|t| TouchdownOut { t_s: t.t_s, actuator: t.actuator, radius_m: t.radius_m }),
        sse_per_cycle_m2: sse.as_ref().map(|s| s.0.clone()),
        sse_per_cycle_sum_m2: sse.as_ref().map(|s| s.1),
        peak_displacement_m: peak,
        rms_current_a: rms,
        config_hash: hash,
    };
    if json {
        return print_json(&summary);
    }
    let mut t = format!("{samples} samples at {rpm} rpm; peak sensor displacement {peak:.3e} m, RMS control current {rms:.3e} A");
    match &summary.touchdown {
        Some(td) => t += &format!("\nTOUCHDOWN at t = {:.4} s at actuator {} (radius {:.3e} m): the run stopped there", td.t_s, td.actuator, td.radius_m),
        None => {
            if let Some((per, sum)) = &sse {
                let per: Vec<String> = per.iter().map(|v| format!("{v:.3e}")).collect();
                t += &format!("\nSSE per cycle (seed Eq. 3.3): [{}] m^2 per bearing, {sum:.3e} m^2 total", per.join(", "));
            }
        }
    }
    say(&t)
}
