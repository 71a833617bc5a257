//! The nominal robust-control stage of `amb reproduce` (seed Sec. 3.1-3.3): the three nominal
//! H-infinity controllers (analytic, FE, SysId design models at the design speed, the same
//! weights of `synthesis::mixsyn`), their certificates, the sampled loop on the rig's
//! linearisation over 0-10 krpm with the ISO 14839-3 sensitivity zone, and for every
//! controller that is stable on the rig at all test speeds the 0-10 krpm sweep (Table 3.1,
//! Fig. 3.5, orbits) next to the seed's PID.

use crate::config::RigConfig;
use crate::nominal_commands::{
    check_speeds, design_on, load_weights, loop_over_speed, nominal_design, sampling_lag, NominalDesign, SpeedCheck,
};
use crate::nominal_findings::{findings, mean_sse, Swept, FINDINGS_HEADER};
use crate::output::ReportDir;
use crate::plot::{line_panels_svg, Panel, Series};
use crate::report::Report;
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

/// `(n1 s + n0) / (d1 s + d0)` with four significant digits.
fn tf_text(w: &synthesis::mixsyn::Weight) -> String {
    let poly = |c: &[f64]| {
        let n = c.len();
        c.iter()
            .enumerate()
            .map(|(i, v)| match n - 1 - i {
                0 => format!("{v:.4e}"),
                1 => format!("{v:.4e} s"),
                p => format!("{v:.4e} s^{p}"),
            })
            .collect::<Vec<_>>()
            .join(" + ")
    };
    format!("({}) / ({})", poly(&w.num), poly(&w.den))
}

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
    let designs: Vec<(&str, NominalDesign)> = [
        ("analytic", DesignModel::Analytic),
        ("FE", DesignModel::Fe),
        ("SysId", DesignModel::Sysid),
    ]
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
    designs.push((
        ORACLE,
        design_on(cfg, &plant, &oracle_plant, &weights, None, "the rig's linearisation")?,
    ));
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
            "Synthesis, discretisation and the loop check agree with the rig at the design speed."
        } else {
            "Even a design on the rig's own model is unstable on the sampled rig: the weights ask for more than sampling at this rate allows."
        }
    );
    let pid = DecentralizedPid::new(PidGains::seed(), 2 * cfg.fe.sensors.len(), dt)?.state_space()?;
    let mut files = Vec::new();
    report.heading("6. Nominal H-infinity controllers (seed Sec. 3.1-3.3, Fig. 3.3, Table 3.1)");
    report.para(&format!(
        "Interconnection of Fig. 3.3 (e = r - y, Wp on e, Win on u, W_delta multiplicative on G0 u) with the nominal weights of synthesis::mixsyn: Wp = {}, Win = {}, W_delta = {} (why these numbers: the module documentation; p1-amb-mixsyn.json's Win = 1e-4 forces gamma above 2 on this bearing). One controller per design model at {} rpm by the Riccati method (designed 1 % above the optimal gamma, certified on the design plant). The design plant adds the known electronics at nominal values to the rotor model: a first-order Pade lag of (delay + 1/2) T = {:.0} us, the {} Hz current amplifier and the {} Hz anti-alias filter (the SysId model contains amplifier and filter already and gets the lag only); the FE model is the seed's eighth-order reduction (Eq. 2.16, rigid-body modes). Controllers are discretised by Tustin (prewarped at the closed-loop peak) at {} s and closed around the rig's sampled linearisation with {} sample(s) of delay.",
        tf_text(&weights.wp),
        tf_text(&weights.win),
        tf_text(&weights.wdelta),
        cfg.rig.design_speed_rpm,
        (delay as f64 + 0.5) * dt * 1e6,
        cfg.virtual_rig.amplifier_bandwidth_hz,
        cfg.virtual_rig.anti_alias_hz,
        dt,
        delay
    ));
    report.table(
        "Nominal designs: gammas, certificate, and the sampled rig loop at the design speed",
        &[
            "design model",
            "controller order",
            "gamma_opt",
            "design gamma",
            "certified ||F_l(P,K)||",
            "rig loop max |z| at design speed",
            "verdict",
        ],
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
                    if d.design_loop.spectral_radius < 1.0 {
                        "stable".into()
                    } else {
                        "UNSTABLE".into()
                    },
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
                    red_rows.push(vec![
                        name.to_string(),
                        format!("{n} -> {order}"),
                        format!("{:.2e}", r.reduction_loss),
                        format!("{:.5}", c.spectral_radius),
                    ]);
                }
                Err(e) => red_rows.push(vec![
                    name.to_string(),
                    format!("{n} -> {order}"),
                    format!("not reducible: {e}"),
                    "-".into(),
                ]),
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
    let labels: Vec<String> = std::iter::once("seed PID".to_string())
        .chain(designs.iter().map(|(n, _)| format!("H-inf ({n})")))
        .collect();
    let mut radius: Vec<Vec<(f64, f64)>> = vec![Vec::new(); labels.len()];
    let mut peak: Vec<Vec<(f64, f64)>> = vec![Vec::new(); labels.len()];
    let controllers: Vec<&lti::StateSpace> = std::iter::once(&pid)
        .chain(designs.iter().map(|(_, d)| &d.realized.discrete))
        .collect();
    let checks: Vec<Vec<SpeedCheck>> = controllers
        .iter()
        .map(|k| loop_over_speed(cfg, &plant, k))
        .collect::<Result<_>>()?;
    let test_speeds = check_speeds(cfg);
    for (j, rpm) in test_speeds.iter().enumerate() {
        let mut row = vec![format!("{rpm}")];
        for (i, per_speed) in checks.iter().enumerate() {
            let c = &per_speed[j].check;
            let stable = c.spectral_radius < 1.0;
            if i == 0 {
                pid_stable &= stable;
            } else {
                stable_everywhere[i - 1] &= stable;
            }
            radius[i].push((*rpm, c.spectral_radius));
            if stable {
                peak[i].push((*rpm, c.sensitivity_peak_db));
            }
            row.push(cell(c));
        }
        rows_tab.push(row);
    }
    let series = |v: &[Vec<(f64, f64)>]| {
        labels
            .iter()
            .zip(v)
            .filter(|(_, p)| !p.is_empty())
            .map(|(l, p)| Series {
                label: l.clone(),
                points: p.clone(),
            })
            .collect::<Vec<_>>()
    };
    let f = "nominal/loop_vs_speed.svg";
    line_panels_svg(
        &dir.file(f)?,
        &[
            Panel {
                title: "Sampled rig loop: largest closed-loop |z| (stable below 1)".into(),
                x_label: "speed (rpm)".into(),
                y_label: "max |z|".into(),
                series: series(&radius),
            },
            Panel {
                title: "Output-sensitivity peak where stable (zones: 9.5 / 12 / 14 dB)".into(),
                x_label: "speed (rpm)".into(),
                y_label: "dB".into(),
                series: series(&peak),
            },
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
    // Sweeps (seed Table 3.1, Fig. 3.5, orbits): the seed PID and every controller that is
    // stable on the rig's linearisation at every test speed.
    let speeds = SweepSpec::speeds(0.0, cfg.rig.max_speed_rpm, 500.0)?;
    let spec = SweepSpec {
        speeds_rpm: speeds,
        settle_s: 0.5,
        cycles: 20,
        unbalance: rig_unbalance(&cfg.fe, &cfg.virtual_rig, plant.mass_kg, 0.0)?,
    };
    let pid_make = crate::rig_commands::controller_factory("pid", cfg)?;
    let mut swept = vec![Swept {
        label: "seed PID".into(),
        points: run_sweep(cfg, &plant, &pid_make, &spec, "PID sweep")?,
    }];
    let mut nominal_index = [None; NOMINAL];
    for (i, (name, d)) in designs.iter().enumerate() {
        if !stable_everywhere[i] {
            continue;
        }
        let k = d.realized.discrete.clone();
        let make: crate::rig_commands::ControllerFactory =
            Box::new(move || Ok(Box::new(StateSpaceController::new(&k, dt)?) as Box<dyn DiscreteController>));
        let pts = run_sweep(cfg, &plant, &make, &spec, &format!("H-infinity ({name}) sweep"))?;
        let (header, table) = sweep_table(&pts);
        report.table(
            &format!("H-infinity ({name} model) swept 0-10 krpm (Table 3.1 layout)"),
            &header,
            &table,
        );
        let slug: String = name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '_'
                }
            })
            .collect();
        dir.write(
            &format!("nominal/sweep_{slug}.json"),
            serde_json::to_string_pretty(&rows(&pts))?.as_bytes(),
        )?;
        files.push(format!("nominal/sweep_{slug}.json"));
        if i < NOMINAL {
            nominal_index[i] = Some(swept.len());
        }
        swept.push(Swept {
            label: format!("H-inf ({name})"),
            points: pts,
        });
    }
    // Table 3.1 proper: SSE sum per speed, one column per controller.
    let header: Vec<&str> = std::iter::once("speed (rpm)")
        .chain(swept.iter().map(|s| s.label.as_str()))
        .collect();
    let table: Vec<Vec<String>> = spec
        .speeds_rpm
        .iter()
        .enumerate()
        .map(|(j, rpm)| {
            std::iter::once(format!("{rpm}"))
                .chain(swept.iter().map(|s| {
                    s.points
                        .get(j)
                        .and_then(|p| p.sse_sum)
                        .map_or("n/a".into(), |v| format!("{:.4}", v * 1e12))
                }))
                .collect()
        })
        .collect();
    report.table("Table 3.1: SSE per rotor cycle, both bearings (um^2, seed Eq. 3.3), per speed and controller, on the virtual rig", &header, &table);
    let folder = dir
        .file("nominal/.keep")?
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_default();
    let curves: Vec<(&str, &[rig::sweep::SpeedPoint])> =
        swept.iter().map(|s| (s.label.as_str(), s.points.as_slice())).collect();
    let plots = sweep_plots(&folder, "", cfg, &curves)?;
    report.figure("nominal/sse.svg", "Seed Fig. 3.5: SSE per cycle versus speed, the seed PID and the H-infinity controllers that are stable on the rig at every test speed.");
    for f in plots.iter().filter(|f| f.starts_with("orbits_")) {
        report.figure(&format!("nominal/{f}"), "Orbits at the two sensors at four speeds (seed Figs. 3.6-3.11); the controller is named in the panel titles.");
    }
    files.extend(plots.into_iter().map(|f| format!("nominal/{f}")));
    let unstable: Vec<String> = designs
        .iter()
        .zip(&stable_everywhere)
        .zip(&radius[1..])
        .take(NOMINAL)
        .filter(|((_, s), _)| !**s)
        .map(|(((n, _), _), r)| format!("{n} (max |z| {:.5})", r.iter().map(|(_, v)| *v).fold(0.0, f64::max)))
        .collect();
    let oracle_stable_rpm: Vec<String> = radius[NOMINAL + 1]
        .iter()
        .filter(|(_, r)| *r < 1.0)
        .map(|(rpm, _)| format!("{rpm:.0}"))
        .collect();
    let oracle_worst = radius[NOMINAL + 1].iter().map(|(_, r)| *r).fold(0.0, f64::max);
    report.para(&format!(
        "The diagnostic design on the rig's own model is stable on the rig's linearisation at {} of the {} test speeds ({} rpm; largest |z| {oracle_worst:.5}).{}",
        oracle_stable_rpm.len(),
        test_speeds.len(),
        if oracle_stable_rpm.is_empty() { "none".to_string() } else { oracle_stable_rpm.join(", ") },
        if oracle_stable_rpm.len() < test_speeds.len() && unstable.is_empty() {
            " A controller designed on the exact 28-state model at the design speed relies on where the bending modes are at that speed and loses them when gyroscopics move them; the eighth-order nominal models have no bending modes to rely on, and their controllers are stable at every test speed."
        } else {
            ""
        }
    ));
    // Worst output-sensitivity peak over the test speeds, per controller (stable speeds only).
    let worst_peaks: Vec<String> = labels
        .iter()
        .zip(&peak)
        .filter(|(_, p)| !p.is_empty())
        .map(|(l, p)| {
            let (rpm, db) = p
                .iter()
                .copied()
                .fold((0.0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
            format!(
                "{l} {db:.1} dB at {rpm:.0} rpm (zone {})",
                synthesis::realize::SensitivityZone::of(10f64.powf(db / 20.0))
            )
        })
        .collect();
    report.para(&format!(
        "Linear check over speed: the seed's PID is {} at every test speed; of the three nominal H-infinity controllers {}. Worst output-sensitivity peak over the stable test speeds (ISO 14839-3: a new machine should be in zone A or B): {}.",
        if pid_stable { "stable" } else { "NOT stable" },
        if unstable.is_empty() {
            "none is unstable at any test speed".to_string()
        } else {
            format!("{} {} unstable at some test speed and not swept", unstable.join(", "), if unstable.len() == 1 { "is" } else { "are" })
        },
        worst_peaks.join("; "),
    ));
    let (finding_rows, finding_text) = findings(&swept, nominal_index, cfg.rig.design_speed_rpm, dt);
    report.table(
        "The seed's findings (Sec. 3.3) evaluated on the sweeps; SSE/N is the mean square radius per sample",
        &FINDINGS_HEADER,
        &finding_rows,
    );
    report.para(&format!("Findings against the seed: {finding_text}"));
    Ok(StageSummary {
        name: "nominal".into(),
        files,
        figures: serde_json::json!({
            "gamma_opt": designs.iter().map(|(n, d)| (n.to_string(), d.hinf.gamma_opt)).collect::<std::collections::BTreeMap<_, _>>(),
            "rig_spectral_radius_at_design_speed": designs.iter().map(|(n, d)| (n.to_string(), d.design_loop.spectral_radius)).collect::<std::collections::BTreeMap<_, _>>(),
            "stable_at_all_test_speeds": designs.iter().zip(&stable_everywhere).map(|((n, _), s)| (n.to_string(), *s)).collect::<std::collections::BTreeMap<_, _>>(),
            "mean_sse_um2": swept.iter().map(|s| (s.label.clone(), mean_sse(s).map(|v| v * 1e12))).collect::<std::collections::BTreeMap<_, _>>(),
            "pid_stable_at_all_test_speeds": pid_stable,
            "diagnostic_design_on_rig_model": { "states": truth.order(), "gamma_opt": oracle_gamma, "rig_spectral_radius_at_design_speed": oracle_radius, "stable_at_all_test_speeds": stable_everywhere[NOMINAL] },
        }),
    })
}
