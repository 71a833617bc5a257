//! The virtual-rig stage of `amb reproduce` (seed Sec. 2.3 and 3.3): what the rig is made of
//! and how it deviates from the design, the seed's PID swept 0-10 krpm without and with the
//! 1 g test mass (Table 3.1 layout, Fig. 3.5, Figs. 3.6-3.11 style orbits), the linear
//! stability of the sampled PID loop over speed, and the identification data set (seed's
//! PID plus uniform noise on the control currents at 6 krpm, logged at 10 kHz).

use crate::config::RigConfig;
use crate::output::ReportDir;
use crate::report::Report;
use crate::reproduce::StageSummary;
use crate::rig_commands::{controller_factory, plant, rows, run_sweep, sweep_plots, sweep_table};
use anyhow::Result;
use rig::controller::{DecentralizedPid, PidGains};
use rig::profile::rig_unbalance;
use rig::sim::{RunSpec, Simulator};

use rig::sweep::SweepSpec;

/// Identification experiment: excitation amplitude (A) and length (s). 0.05 A of uniform
/// noise moves the rotor by a few um at 6 krpm, well inside the 250 um clearance, while
/// dominating the sensor noise (0.1 um) across the band the eighth-order model covers.
pub const ID_EXCITATION_A: f64 = 0.05;
/// Length of the identification record (s).
pub const ID_DURATION_S: f64 = 3.0;

/// The identification experiment on the rig (the same run, bit for bit, every time).
pub fn identification_run(cfg: &RigConfig, plant: &rig::plant::RigPlant) -> Result<rig::sim::RunResult> {
    let vr = &cfg.virtual_rig;
    let sim = Simulator::new(plant, vr, cfg.rig.sample_time_s, cfg.rig.max_speed_rpm)?;
    let spec = RunSpec {
        profile: rig::profile::SpeedProfile::Constant(cfg.rig.design_speed_rpm),
        duration_s: ID_DURATION_S,
        unbalance: rig_unbalance(&cfg.fe, vr, plant.mass_kg, 0.0)?,
        excitation_a: ID_EXCITATION_A,
        stream: 1000,
    };
    let mut k = controller_factory("pid", cfg)?()?;
    let run = sim.run(k.as_mut(), &spec)?;
    if !run.levitated() {
        anyhow::bail!(
            "the identification experiment touched down or stopped: {:?} {:?}",
            run.touchdowns.first(),
            run.stop
        );
    }
    Ok(run)
}

/// Runs the stage.
pub fn rig_stage(cfg: &RigConfig, dir: &ReportDir, report: &mut Report) -> Result<StageSummary> {
    let vr = &cfg.virtual_rig;
    let plant = plant(cfg)?;
    let mut files = Vec::new();
    report.heading("3. Virtual MBRotor rig (seed Sec. 2.3, 3.3)");
    report.para(&format!(
        "No hardware exists here, so a simulated rig plays the MBRotor: the FE rotor on a {}-element mesh as built, {} modes up to {} Hz with {}% modal damping, gyroscopics at the instantaneous speed, nonlinear differential bias-current AMBs (gap {} mm), {} Hz current amplifiers saturating at {} A, sensors {}-outboard with a {} Hz anti-alias filter, {} um runout, {} um noise and {} um ADC steps, touchdown bearings at {} um with contact stiffness {:.1e} N/m and friction {}, residual unbalance G{} and a computation delay of {} sample(s) at {} s.",
        vr.fe_elements, plant.modes(), vr.max_mode_hz, 100.0 * vr.modal_damping, vr.air_gap_m * 1e3, plant.amplifier_bandwidth_hz, vr.amplifier_limit_a, "20 mm", vr.anti_alias_hz, vr.runout_m * 1e6, vr.sensor_noise_m * 1e6, vr.adc_resolution_m * 1e6,
        vr.touchdown_clearance_m * 1e6, vr.contact_stiffness_n_per_m, vr.contact_friction, vr.unbalance_grade_mm_s, vr.delay_samples, cfg.rig.sample_time_s
    ));
    let ab = &cfg.as_built;
    report.table(
        "As built vs as designed ([as_built] in rigs/mbrotor.toml): the deviations every design model misses",
        &["quantity", "as built / nominal"],
        &[
            vec!["actuator ks factor (A, B)".into(), format!("{:?}", ab.ks_factor)],
            vec!["actuator ki factor (A, B)".into(), format!("{:?}", ab.ki_factor)],
            vec![
                "sensor gains (A x, B x, A y, B y)".into(),
                format!("{:?}", ab.sensor_gain),
            ],
            vec!["sensor axial offsets (m)".into(), format!("{:?}", ab.sensor_offset_m)],
            vec!["disk axial offsets (m)".into(), format!("{:?}", ab.disk_offset_m)],
            vec!["coupling stiffness factor".into(), format!("{}", ab.coupling_factor)],
            vec![
                "amplifier bandwidth factor".into(),
                format!("{}", ab.amplifier_bandwidth_factor),
            ],
        ],
    );
    // Linear stability of the sampled PID loop over speed.
    let pid =
        DecentralizedPid::new(PidGains::seed(), 2 * cfg.fe.sensors.len(), cfg.rig.sample_time_s)?.state_space()?;
    let mut stab_rows = Vec::new();
    let mut worst_rho = 0.0f64;
    for rpm in [0.0, 2500.0, 5000.0, 6000.0, 7500.0, 10000.0] {
        let g = plant.sampled_linearisation(rotor::rpm_to_rad_s(rpm), cfg.rig.sample_time_s, vr.delay_samples)?;
        let cl = lti::connect::feedback(&g, &pid, lti::connect::FeedbackSign::Positive)?;
        let rho = lti::analysis::spectral_abscissa(&cl)?.unwrap_or(0.0);
        worst_rho = worst_rho.max(rho);
        stab_rows.push(vec![
            format!("{rpm}"),
            format!("{rho:.6}"),
            if rho < 1.0 { "stable".into() } else { "UNSTABLE".into() },
        ]);
    }
    report.table(
        "Seed PID on the rig's sampled linearisation (ZOH, computation delay): spectral radius of the closed loop",
        &["speed (rpm)", "max |z|", "verdict"],
        &stab_rows,
    );
    // Sweeps without and with the test mass.
    let make = controller_factory("pid", cfg)?;
    let speeds = SweepSpec::speeds(0.0, cfg.rig.max_speed_rpm, 500.0)?;
    let mut spec = SweepSpec {
        speeds_rpm: speeds,
        settle_s: 0.5,
        cycles: 20,
        unbalance: rig_unbalance(&cfg.fe, vr, plant.mass_kg, 0.0)?,
    };
    let nominal = run_sweep(cfg, &plant, &make, &spec, "PID sweep")?;
    spec.unbalance = rig_unbalance(&cfg.fe, vr, plant.mass_kg, 1.0)?;
    let with_mass = run_sweep(cfg, &plant, &make, &spec, "PID sweep, 1 g test mass")?;
    let plots_dir = dir
        .file("rig/plots.keep")?
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_default();
    for f in sweep_plots(&plots_dir, "", cfg, &[("PID", &nominal), ("PID + 1 g", &with_mass)])? {
        files.push(format!("rig/{f}"));
    }
    let (header, table) = sweep_table(&nominal);
    report.table("Seed PID swept 0-10 krpm on the rig (Table 3.1 layout; SSE per rotor cycle, seed Eq. 3.3, 20 recorded cycles after 0.5 s settling, residual unbalance G2.5)", &header, &table);
    let (header, table) = sweep_table(&with_mass);
    report.table(
        &format!(
            "The same with the seed's 1 g test mass at {} mm on {}",
            vr.test_mass_radius_m * 1e3,
            vr.balancing_disk
        ),
        &header,
        &table,
    );
    report.figure("rig/sse.svg", "SSE per cycle versus speed, seed PID, without and with the 1 g test mass (seed Fig. 3.5 format). The SSE sums over the samples of one cycle, so a constant orbit gives an SSE falling as 1/speed.");
    report.figure(
        "rig/orbits_PID.svg",
        "Orbits at the two sensors at four speeds, seed PID.",
    );
    report.figure(
        "rig/orbit3d_PID___1_g_A.svg",
        "Orbit versus rotor speed at sensor A with the 1 g test mass (seed Figs. 3.6-3.11 format).",
    );
    dir.write(
        "rig/sweep_pid.json",
        serde_json::to_string_pretty(&rows(&nominal))?.as_bytes(),
    )?;
    dir.write(
        "rig/sweep_pid_1g.json",
        serde_json::to_string_pretty(&rows(&with_mass))?.as_bytes(),
    )?;
    files.extend(["rig/sweep_pid.json".to_string(), "rig/sweep_pid_1g.json".to_string()]);
    let all_levitated = nominal
        .iter()
        .chain(&with_mass)
        .all(|p| p.stop.is_none() && p.touchdowns == 0);
    // Identification data set and the rig's true linearisation at 6 krpm.
    let design = cfg.rig.design_speed_rpm;
    let run = identification_run(cfg, &plant)?;
    let hash = rig::log::config_hash(&cfg.source_text);
    let comment = vec![format!("identification experiment: seed PID at {design} rpm, uniform excitation +-{ID_EXCITATION_A} A on every control current, {ID_DURATION_S} s")];
    dir.write(
        "rig/identification_6krpm.csv",
        rig::log::to_csv(&run, &hash, &comment).as_bytes(),
    )?;
    let truth = plant.linearisation(rotor::rpm_to_rad_s(design))?;
    dir.write(
        "rig/true_linearisation_6krpm.json",
        serde_json::to_string(&truth)?.as_bytes(),
    )?;
    files.extend([
        "rig/identification_6krpm.csv".to_string(),
        "rig/true_linearisation_6krpm.json".to_string(),
    ]);
    let peak = rig::metrics::peak_radius(&run, 0);
    report.para(&format!(
        "Identification data set (rig/identification_6krpm.csv, {} samples at 10 kHz): the seed's PID at {design} rpm with uniform noise of +-{ID_EXCITATION_A} A added to every control current; columns t, u1..u4 (A), y1..y4 (m), r1..r4 (the excitation, A). Peak displacement {:.2} um. The rig's true small-signal model at {design} rpm (currents to sensor readings, {} states) is in rig/true_linearisation_6krpm.json for the identification stage to compare against.",
        run.samples(), peak * 1e6, truth.order()
    ));
    let sse6 = nominal.iter().find(|p| p.rpm == design).and_then(|p| p.sse_sum);
    Ok(StageSummary {
        name: "rig".into(),
        files,
        figures: serde_json::json!({
            "modes": plant.modes(),
            "pid_max_closed_loop_spectral_radius": worst_rho,
            "pid_all_speeds_levitated": all_levitated,
            "pid_sse_sum_at_design_speed_m2": sse6,
            "identification_samples": run.samples(),
        }),
    })
}
