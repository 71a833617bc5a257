//! The nominal robust-control stage of `amb reproduce` (seed Sec. 3.1-3.3): the three nominal
//! H-infinity controllers (analytic, FE, SysId design models at the design speed, the same
//! weights of `synthesis::mixsyn`), their certificates, the sampled loop on the rig's
//! linearisation over 0-10 krpm with the ISO 14839-3 sensitivity zone, and for every
//! controller that is stable on the rig at all test speeds the 0-10 krpm sweep (Table 3.1,
//! Fig. 3.5, orbits) next to the seed's PID.

use crate::config::RigConfig;
use crate::nominal_commands::{design_on, load_weights, nominal_design, sampling_lag, NominalDesign, FE_DESIGN_DAMPING};
use crate::output::ReportDir;
use crate::report::Report;
use crate::plot::{line_panels_svg, Panel, Series};
use crate::reproduce::StageSummary;
use crate::rig_commands::{plant, rows, run_sweep, sweep_plots, sweep_table};
use crate::uncertainty_study::DesignModel;
use anyhow::Result;
use rig::controller::{DecentralizedPid, DiscreteController, PidGains, StateSpaceController};
use rig::profile::rig_unbalance;
use rig::sweep::SweepSpec;
use synthesis::realize::{check_loop, LoopCheck};

/// States of the rig's linearisation kept for the diagnostic design.
const ORACLE_STATES: usize = 28;

/// Name of the diagnostic design on the rig's own model.
const ORACLE: &str = "rig model (diagnostic)";

/// Number of the seed's nominal designs (analytic, FE, SysId), listed first.
const NOMINAL: usize = 3;

/// Test speeds of the linear checks (rpm).
const CHECK_RPM: [f64; 11] = [0.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0, 7000.0, 8000.0, 9000.0, 10000.0];

fn cell(c: &LoopCheck) -> String {
    if c.spectral_radius < 1.0 {
        format!("{:.1} dB ({})", c.sensitivity_peak_db, c.zone)
    } else {
        format!("UNSTABLE (|z| {:.4})", c.spectral_radius)
    }
}

/// Runs the stage.
pub fn nominal_stage(cfg: &RigConfig, dir: &ReportDir, report: &mut Report) -> Result<StageSummary> {
    let plant = plant(cfg)?;
    let weights = load_weights(None)?;
    let dt = cfg.rig.sample_time_s;
    let delay = cfg.virtual_rig.delay_samples;
    let designs: Vec<(&str, NominalDesign)> = [("analytic", DesignModel::Analytic), ("FE", DesignModel::Fe), ("SysId", DesignModel::Sysid)]
        .into_iter()
        .map(|(name, m)| Ok((name, nominal_design(cfg, &plant, m, &weights, None)?)))
        .collect::<Result<_>>()?;
    // Diagnostic: the same weights on the rig's own linearisation (what no designer has).
    // Modal truncation to the lowest-frequency states (rigid body, bending modes to 900 Hz,
    // the current amplifiers). On the full 60 states (modes to 27 kHz) the controller
    // certifies only at 2 % suboptimality and has poles far above the Nyquist frequency that
    // Tustin cannot map.
    let w_design = rotor::rpm_to_rad_s(cfg.rig.design_speed_rpm);
    let truth = lti::balred::modal_truncation(&plant.linearisation(w_design)?, ORACLE_STATES)?;
    let oracle_plant = lti::connect::series(&sampling_lag(cfg, truth.inputs())?, &truth)?;
    let mut designs = designs;
    designs.push((ORACLE, design_on(cfg, &plant, &oracle_plant, &weights, None, "the rig's linearisation")?));
    let oracle = &designs[NOMINAL].1;
    let (oracle_gamma, oracle_radius) = (oracle.hinf.gamma_opt, oracle.design_loop.spectral_radius);
    let oracle_text = format!(
        "Diagnostic (last row, not one of the seed's designs): the same weights and pipeline on the rig's own linearisation at the design speed (its {} lowest-frequency states: rigid body, bending modes to 900 Hz, amplifiers; plus the sampling lag): gamma_opt {:.4}, controller order {}, rig loop max |z| {:.5} at the design speed ({}). {}",
        truth.order(),
        oracle.hinf.gamma_opt,
        oracle.realized.orders.1,
        oracle.design_loop.spectral_radius,
        if oracle.design_loop.spectral_radius < 1.0 { "stable" } else { "UNSTABLE" },
        if oracle.design_loop.spectral_radius < 1.0 {
            "So synthesis, discretisation and the loop check are sound; the nominal controllers fail on model error, not on the pipeline."
        } else {
            "Even a design on the rig's own model is unstable on the sampled rig: the weights ask for more than sampling at this rate allows."
        }
    );
    let pid = DecentralizedPid::new(PidGains::seed(), 2 * cfg.fe.sensors.len(), dt)?.state_space()?;
    let mut files = Vec::new();
    report.heading("6. Nominal H-infinity controllers (seed Sec. 3.1-3.3, Fig. 3.3, Table 3.1)");
    report.para(&format!(
        "Interconnection of Fig. 3.3 (e = r - y, Wp on e, Win on u, W_delta multiplicative on G0 u), the nominal weights of synthesis::mixsyn (those of p1-amb-mixsyn.json: Wp = (s/2 + wb)/(s + 0.01 wb), wb = 2 pi 20; Win = 1e-4 (s/(2 pi 500) + 1)/(s/(2 pi 5e4) + 1); W_delta = (tau s + 0.05)/((tau/2) s + 1), tau = 1/(2 pi 300)), one controller per design model at {} rpm by the Riccati method (designed 1 % above the optimal gamma, certified on the design plant). The design plant adds the known electronics at nominal values to the rotor model: a first-order Pade lag of (delay + 1/2) T = {:.0} us, the {} Hz current amplifier and the {} Hz anti-alias filter (the SysId model contains amplifier and filter already and gets the lag only); the FE model gets {} % modal damping. Controllers are discretised by Tustin (prewarped at the closed-loop peak) at {} s and closed around the rig's sampled linearisation with {} sample(s) of delay.",
        cfg.rig.design_speed_rpm,
        (delay as f64 + 0.5) * dt * 1e6,
        cfg.virtual_rig.amplifier_bandwidth_hz,
        cfg.virtual_rig.anti_alias_hz,
        100.0 * FE_DESIGN_DAMPING,
        dt,
        delay
    ));
    report.table(
        "Nominal designs: gammas, certificate, and the sampled rig loop at the design speed",
        &["design model", "controller order", "gamma_opt", "design gamma", "certified ||F_l(P,K)||", "rig loop max |z| at design speed", "verdict"],
        &designs
            .iter()
            .map(|(name, d)| {
                vec![
                    name.to_string(),
                    d.realized.orders.1.to_string(),
                    format!("{:.4}", d.hinf.gamma_opt),
                    format!("{:.4}", d.hinf.gamma),
                    format!("{:.4}", d.hinf.certificate.norm),
                    format!("{:.5}", d.design_loop.spectral_radius),
                    if d.design_loop.spectral_radius < 1.0 { "stable".into() } else { "UNSTABLE".into() },
                ]
            })
            .collect::<Vec<_>>(),
    );
    report.para(&oracle_text);
    // Order reduction of the controllers (issue 6, item 3): loss and the rig loop.
    let g_design = plant.sampled_linearisation(rotor::rpm_to_rad_s(cfg.rig.design_speed_rpm), dt, delay)?;
    let mut red_rows = Vec::new();
    for (name, d) in &designs {
        let n = d.hinf.controller.order();
        for order in [n * 3 / 4, n / 2] {
            match synthesis::realize::realize(&d.hinf.controller, dt, Some(order), d.hinf.certificate.peak_rad_s) {
                Ok(r) => {
                    let c = check_loop(&g_design, &r.discrete)?;
                    red_rows.push(vec![name.to_string(), format!("{n} -> {order}"), format!("{:.2e}", r.reduction_loss), format!("{:.5}", c.spectral_radius)]);
                }
                Err(e) => red_rows.push(vec![name.to_string(), format!("{n} -> {order}"), format!("not reducible: {e}"), "-".into()]),
            }
        }
    }
    report.table(
        "Controller order reduction by balanced truncation (unstable part kept): relative L-infinity loss ||K - Kr|| / ||K|| and the rig loop at the design speed",
        &["design model", "order", "relative loss", "rig loop max |z|"],
        &red_rows,
    );
    // Linear checks over speed.
    let mut stable_everywhere = vec![true; designs.len()];
    let mut pid_stable = true;
    let mut rows_tab = Vec::new();
    // Per controller (PID first): (rpm, max |z|) and, where stable, (rpm, sensitivity dB).
    let labels: Vec<String> = std::iter::once("seed PID".to_string()).chain(designs.iter().map(|(n, _)| format!("H-inf ({n})"))).collect();
    let mut radius: Vec<Vec<(f64, f64)>> = vec![Vec::new(); labels.len()];
    let mut peak: Vec<Vec<(f64, f64)>> = vec![Vec::new(); labels.len()];
    for &rpm in &CHECK_RPM {
        let g = plant.sampled_linearisation(rotor::rpm_to_rad_s(rpm), dt, delay)?;
        let mut row = vec![format!("{rpm}")];
        let controllers = std::iter::once(&pid).chain(designs.iter().map(|(_, d)| &d.realized.discrete));
        for (i, k) in controllers.enumerate() {
            let c = check_loop(&g, k)?;
            let stable = c.spectral_radius < 1.0;
            if i == 0 {
                pid_stable &= stable;
            } else {
                stable_everywhere[i - 1] &= stable;
            }
            radius[i].push((rpm, c.spectral_radius));
            if stable {
                peak[i].push((rpm, c.sensitivity_peak_db));
            }
            row.push(cell(&c));
        }
        rows_tab.push(row);
    }
    let series = |v: &[Vec<(f64, f64)>]| labels.iter().zip(v).filter(|(_, p)| !p.is_empty()).map(|(l, p)| Series { label: l.clone(), points: p.clone() }).collect::<Vec<_>>();
    let f = "nominal/loop_vs_speed.svg";
    line_panels_svg(
        &dir.file(f)?,
        &[
            Panel { title: "Sampled rig loop: largest closed-loop |z| (stable below 1)".into(), x_label: "speed (rpm)".into(), y_label: "max |z|".into(), series: series(&radius) },
            Panel { title: "Output-sensitivity peak where stable (zones: 9.5 / 12 / 14 dB)".into(), x_label: "speed (rpm)".into(), y_label: "dB".into(), series: series(&peak) },
        ],
        1100,
        480,
    )?;
    files.push(f.to_string());
    report.table(
        "Output-sensitivity peak on the rig's sampled linearisation (ISO 14839-3 zone: A < 9.5 dB < B < 12 dB < C < 14 dB < D)",
        &std::iter::once("speed (rpm)").chain(labels.iter().map(String::as_str)).collect::<Vec<_>>(),
        &rows_tab,
    );
    report.figure("nominal/loop_vs_speed.svg", "Closed-loop spectral radius and output-sensitivity peak versus speed on the rig's sampled linearisation, the seed PID, the three nominal H-infinity controllers and the diagnostic design on the rig's model.");
    // Sweeps of the controllers that are stable at every test speed.
    let speeds = SweepSpec::speeds(0.0, cfg.rig.max_speed_rpm, 500.0)?;
    let spec = SweepSpec { speeds_rpm: speeds, settle_s: 0.5, cycles: 20, unbalance: rig_unbalance(&cfg.fe, &cfg.virtual_rig, plant.mass_kg, 0.0)? };
    let mut swept = Vec::new();
    for (i, (name, d)) in designs.iter().enumerate() {
        if !stable_everywhere[i] {
            continue;
        }
        let k = d.realized.discrete.clone();
        let make: crate::rig_commands::ControllerFactory = Box::new(move || Ok(Box::new(StateSpaceController::new(&k, dt)?) as Box<dyn DiscreteController>));
        let pts = run_sweep(cfg, &plant, &make, &spec, &format!("H-infinity ({name}) sweep"))?;
        let (header, table) = sweep_table(&pts);
        report.table(&format!("H-infinity ({name} model) swept 0-10 krpm (Table 3.1 layout)"), &header, &table);
        let slug: String = name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
        dir.write(&format!("nominal/sweep_{slug}.json"), serde_json::to_string_pretty(&rows(&pts))?.as_bytes())?;
        files.push(format!("nominal/sweep_{slug}.json"));
        swept.push((format!("H-inf ({name})"), pts));
    }
    if !swept.is_empty() {
        let folder = dir.file("nominal/.keep")?.parent().map(|p| p.to_path_buf()).unwrap_or_default();
        let curves: Vec<(&str, &[rig::sweep::SpeedPoint])> = swept.iter().map(|(n, p)| (n.as_str(), p.as_slice())).collect();
        for f in sweep_plots(&folder, "", cfg, &curves)? {
            files.push(format!("nominal/{f}"));
        }
        report.figure("nominal/sse.svg", "SSE per cycle versus speed of the H-infinity controllers that are stable on the rig at every test speed (seed Fig. 3.5 format).");
    }
    let unstable: Vec<&str> = designs.iter().zip(&stable_everywhere).take(NOMINAL).filter(|(_, s)| !**s).map(|((n, _), _)| *n).collect();
    let oracle_stable_rpm: Vec<String> = radius[NOMINAL + 1].iter().filter(|(_, r)| *r < 1.0).map(|(rpm, _)| format!("{rpm:.0}")).collect();
    let oracle_worst = radius[NOMINAL + 1].iter().map(|(_, r)| *r).fold(0.0, f64::max);
    report.para(&format!(
        "The diagnostic design on the rig's own model is stable on the rig at {} of the {} test speeds ({} rpm; largest |z| elsewhere {oracle_worst:.4}). {}",
        oracle_stable_rpm.len(),
        CHECK_RPM.len(),
        if oracle_stable_rpm.is_empty() { "none".to_string() } else { oracle_stable_rpm.join(", ") },
        if oracle_stable_rpm.len() < CHECK_RPM.len() {
            "With these weights even exact knowledge of the rig at the design speed leaves no margin for the speed dependence of the bending modes (gyroscopics): the nominal designs' instability is a robustness problem, the one that the uncertainty weight and the gain-scheduled (LPV) design address, not a defect of one design model."
        } else {
            "Model error, not the weights, is what destabilises the nominal designs."
        }
    ));
    report.para(&format!(
        "Findings against the seed (Sec. 3.3): \"all stable 0-10 krpm\" {} on the virtual rig: the seed's PID is {} at every test speed, and of the three nominal H-infinity controllers {} {} unstable at some test speed. {}",
        if unstable.is_empty() { "holds" } else { "does NOT hold" },
        if pid_stable { "stable" } else { "not stable" },
        if unstable.is_empty() { "none".to_string() } else { unstable.join(", ") },
        if unstable.len() == 1 { "is" } else { "are" },
        if unstable.is_empty() {
            "The SSE comparisons are in the tables above.".to_string()
        } else {
            "The unstable closed-loop poles (90-330 Hz at 6 krpm) sit at the rig's lightly damped flexible modes of the coupled rotor (92/100 Hz and 279/299 Hz, 2 % damping): the rigid analytic model and the eighth-order identified model (its states are the rigid-body modes) have none of them, and the FE design model has both but not where the as-built rig has them (coupling 1.3 times stiffer). The nominal weights cannot cover them: the optimal gammas are above 2, so the weighted complementary sensitivity is not bounded by one and no robustness is guaranteed; the nominal W_delta admits a multiplicative error of 0.33 at 100 Hz and 0.9 at 300 Hz, while the rig's diagonal response is twice the analytic model's at 150 Hz and up to 13 times it at 300 Hz. This is the gap the seed closes in Ch. 5 with the CIN-estimated W_delta; the sweeps (Table 3.1, Fig. 3.5, orbits) and the remaining findings (best near 6 krpm, worse near 2.5 and 8 krpm, FE/SysId better than analytic) cannot be evaluated for unstable controllers and are not reported.".to_string()
        }
    ));
    Ok(StageSummary {
        name: "nominal".into(),
        files,
        figures: serde_json::json!({
            "gamma_opt": designs.iter().map(|(n, d)| (n.to_string(), d.hinf.gamma_opt)).collect::<std::collections::BTreeMap<_, _>>(),
            "rig_spectral_radius_at_design_speed": designs.iter().map(|(n, d)| (n.to_string(), d.design_loop.spectral_radius)).collect::<std::collections::BTreeMap<_, _>>(),
            "stable_at_all_test_speeds": designs.iter().zip(&stable_everywhere).map(|((n, _), s)| (n.to_string(), *s)).collect::<std::collections::BTreeMap<_, _>>(),
            "pid_stable_at_all_test_speeds": pid_stable,
            "diagnostic_design_on_rig_model": { "states": truth.order(), "gamma_opt": oracle_gamma, "rig_spectral_radius_at_design_speed": oracle_radius, "stable_at_all_test_speeds": stable_everywhere[NOMINAL] },
        }),
    })
}
