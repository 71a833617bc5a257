//! Stage 6: the nominal H-infinity controllers (seed Sec. 3.1-3.3, Fig. 3.3, Table 3.1).

use crate::error::Result;
use crate::plot::{line_panels_svg, Panel, Series};
use crate::stage::{Stage, StageContext};
use crate::tables::tf_text;
use std::collections::BTreeMap;
use study::design::lag_s;
use study::findings::Controller;
use study::nominal::worst_peak;
use study::nominal_study::{run, Checked, NominalStudy};
use synthesis::realize::{LoopCheck, SensitivityZone};

/// The stage.
pub struct Nominal;

fn cell(c: &LoopCheck) -> String {
    if c.spectral_radius < 1.0 {
        format!("{:.1} dB ({})", c.sensitivity_peak_db, c.zone)
    } else {
        format!("UNSTABLE (|z| {:.4})", c.spectral_radius)
    }
}

pub(super) fn um2(v: Option<f64>) -> String {
    v.map_or("n/a".into(), |v| format!("{:.4}", v * 1e12))
}

impl Stage for Nominal {
    fn name(&self) -> &'static str {
        "nominal"
    }

    fn title(&self) -> &'static str {
        "nominal H-infinity control"
    }

    fn run(&self, cx: &mut StageContext<'_>) -> Result<serde_json::Value> {
        let study = cx.study;
        let cfg = study.config();
        let speeds = (cfg.rig.max_speed_rpm / study::experiments::SWEEP_STEP_RPM) as usize + 1;
        let progress = cx.progress;
        let s = run(study, &|what| progress.begin(what, speeds), &|| progress.tick())?;
        designs_section(cx, &s)?;
        speed_section(cx, &s)?;
        super::nominal_sweep::sweep_section(cx, &s)?;
        Ok(figures(&s))
    }
}

fn designs_section(cx: &mut StageContext<'_>, s: &NominalStudy) -> Result<()> {
    let cfg = cx.study.config();
    let w = &s.weights;
    let page = &mut *cx.page;
    page.heading("6. Nominal H-infinity controllers (seed Sec. 3.1-3.3, Fig. 3.3, Table 3.1)");
    page.para(&format!(
        "Interconnection of Fig. 3.3 (e = r - y, Wp on e, Win on u, W_delta multiplicative on G0 u) with the nominal \
         weights of synthesis::mixsyn: Wp = {}, Win = {}, W_delta = {} (why these numbers: the module \
         documentation; p1-amb-mixsyn.json's Win = 1e-4 forces gamma above 2 on this bearing). One controller per \
         design model at {} rpm by the Riccati method (designed 1 % above the optimal gamma, certified on the design \
         plant). The design plant adds the known electronics at nominal values to the rotor model: a first-order \
         Pade lag of (delay + 1/2) T = {:.0} us, the {} Hz current amplifier and the {} Hz anti-alias filter (the \
         SysId model contains amplifier and filter already and gets the lag only); the FE model is the \
         reduction to the rigid-body modes and the first bending mode (Eq. 2.16, 12 states, 2 % assumed damping on \
         the bending pair). Controllers are discretised by Tustin (prewarped at the \
         closed-loop peak) at {} s and closed around the rig's sampled linearisation with {} sample(s) of delay.",
        tf_text(&w.wp),
        tf_text(&w.win),
        tf_text(&w.wdelta),
        cfg.rig.design_speed_rpm,
        lag_s(cx.study) * 1e6,
        cfg.virtual_rig.amplifier_bandwidth_hz,
        cfg.virtual_rig.anti_alias_hz,
        cfg.rig.sample_time_s,
        cfg.virtual_rig.delay_samples
    ));
    let designed: Vec<&Checked> = s.controllers.iter().filter(|c| c.design.is_some()).collect();
    let rows: Vec<Vec<String>> = designed
        .iter()
        .filter_map(|c| c.design.as_ref().map(|d| (c, d)))
        .map(|(c, d)| {
            vec![
                c.label.clone(),
                d.realized.orders.1.to_string(),
                format!("{:.4}", d.hinf.gamma_opt),
                format!("{:.4}", d.hinf.gamma),
                format!("{:.4}", d.hinf.certificate.norm),
                format!("{:.5}", d.design_loop.spectral_radius),
                if d.design_loop.spectral_radius < 1.0 {
                    "stable"
                } else {
                    "UNSTABLE"
                }
                .to_string(),
            ]
        })
        .collect();
    page.table(
        "Nominal designs: gammas, certificate, and the sampled rig loop at the design speed",
        &[
            "design",
            "controller order",
            "gamma_opt",
            "design gamma",
            "certified ||F_l(P,K)||",
            "rig loop max |z| at design speed",
            "verdict",
        ],
        &rows,
    );
    if let Some(d) = s.controller(Controller::Diagnostic).and_then(|c| c.design.as_ref()) {
        let stable = d.design_loop.spectral_radius < 1.0;
        page.para(&format!(
            "Diagnostic (last row, not one of the seed's designs): the same weights and pipeline on the rig's own \
             linearisation at the design speed (its {} lowest-frequency states: rigid body, bending modes to 900 Hz, \
             amplifiers; plus the sampling lag): gamma_opt {:.4}, controller order {}, rig loop max |z| {:.5} at the \
             design speed ({}). {}",
            s.diagnostic_states,
            d.hinf.gamma_opt,
            d.realized.orders.1,
            d.design_loop.spectral_radius,
            if stable { "stable" } else { "UNSTABLE" },
            if stable {
                "Synthesis, discretisation and the loop check agree with the rig at the design speed."
            } else {
                "Even a design on the rig's own model is unstable on the sampled rig: the weights ask for more than \
                 sampling at this rate allows."
            }
        ));
    }
    let rows: Vec<Vec<String>> = s
        .reduction
        .iter()
        .map(|r| {
            let (loss, radius) = match &r.outcome {
                Ok((loss, radius)) => (format!("{loss:.2e}"), format!("{radius:.5}")),
                Err(e) => (format!("not reducible: {e}"), "-".into()),
            };
            vec![
                r.label.clone(),
                format!("{} -> {}", r.orders.0, r.orders.1),
                loss,
                radius,
            ]
        })
        .collect();
    page.table(
        "Controller order reduction by balanced truncation (unstable part kept): relative L-infinity loss ||K - Kr|| \
         / ||K|| and the rig loop at the design speed",
        &["design", "order", "relative loss", "rig loop max |z|"],
        &rows,
    );
    Ok(())
}

fn speed_section(cx: &mut StageContext<'_>, s: &NominalStudy) -> Result<()> {
    let radius: Vec<Series> = s
        .controllers
        .iter()
        .map(|c| Series {
            label: c.label.clone(),
            points: c.checks.iter().map(|k| (k.rpm, k.check.spectral_radius)).collect(),
        })
        .collect();
    let peak: Vec<Series> = s
        .controllers
        .iter()
        .map(|c| Series {
            label: c.label.clone(),
            points: c
                .checks
                .iter()
                .filter(|k| k.check.spectral_radius < 1.0)
                .map(|k| (k.rpm, k.check.sensitivity_peak_db))
                .collect(),
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    let f = "nominal/loop_vs_speed.svg";
    let panels = [
        Panel {
            title: "Sampled rig loop: largest closed-loop |z| (stable below 1)".into(),
            x_label: "speed (rpm)".into(),
            log_x: false,
            y_label: "max |z|".into(),
            series: radius,
        },
        Panel {
            title: "Output-sensitivity peak where stable (zones: 9.5 / 12 / 14 dB)".into(),
            x_label: "speed (rpm)".into(),
            log_x: false,
            y_label: "dB".into(),
            series: peak,
        },
    ];
    line_panels_svg(&cx.dir.file(f)?, &panels, 1100, 480)?;
    let speeds: Vec<f64> = s.controllers[0].checks.iter().map(|c| c.rpm).collect();
    let rows: Vec<Vec<String>> = speeds
        .iter()
        .enumerate()
        .map(|(j, rpm)| {
            std::iter::once(format!("{rpm}"))
                .chain(s.controllers.iter().map(|c| cell(&c.checks[j].check)))
                .collect()
        })
        .collect();
    let header: Vec<&str> = std::iter::once("speed (rpm)")
        .chain(s.controllers.iter().map(|c| c.label.as_str()))
        .collect();
    let page = &mut *cx.page;
    page.table(
        "Output-sensitivity peak on the rig's sampled linearisation (ISO 14839-3 zone: A < 9.5 dB < B < 12 dB < C < \
         14 dB < D)",
        &header,
        &rows,
    );
    page.figure(
        f,
        "Closed-loop spectral radius and output-sensitivity peak versus speed on the rig's sampled linearisation, the \
         seed PID, the three nominal H-infinity controllers and the diagnostic design on the rig's model.",
    );
    if let Some(diag) = s.controller(Controller::Diagnostic) {
        let stable: Vec<String> = diag
            .checks
            .iter()
            .filter(|c| c.check.spectral_radius < 1.0)
            .map(|c| format!("{:.0}", c.rpm))
            .collect();
        let nominal_all_stable = s
            .controllers
            .iter()
            .filter(|c| matches!(c.controller, Controller::Nominal(_)))
            .all(Checked::stable_everywhere);
        page.para(&format!(
            "The diagnostic design on the rig's own model is stable on the rig's linearisation at {} of the {} test \
             speeds ({} rpm; largest |z| {:.5}).{}",
            stable.len(),
            speeds.len(),
            if stable.is_empty() {
                "none".to_string()
            } else {
                stable.join(", ")
            },
            diag.worst_radius(),
            if stable.len() < speeds.len() && nominal_all_stable {
                " A controller designed on the exact 28-state model at the design speed relies on where the bending \
                 modes are at that speed and loses them when gyroscopics move them; the nominal models' controllers \
                 are stable at every test speed."
            } else {
                ""
            }
        ));
    }
    let unstable: Vec<String> = s
        .controllers
        .iter()
        .filter(|c| matches!(c.controller, Controller::Nominal(_)) && !c.stable_everywhere())
        .map(|c| format!("{} (max |z| {:.5})", c.label, c.worst_radius()))
        .collect();
    let worst: Vec<String> = s
        .controllers
        .iter()
        .filter_map(|c| worst_peak(&c.checks).map(|(rpm, db)| (c, rpm, db)))
        .map(|(c, rpm, db)| {
            format!(
                "{} {db:.1} dB at {rpm:.0} rpm (zone {})",
                c.label,
                SensitivityZone::of(10f64.powf(db / 20.0))
            )
        })
        .collect();
    let pid_stable = s
        .controller(Controller::SeedPid)
        .is_some_and(Checked::stable_everywhere);
    page.para(&format!(
        "Linear check over speed: the seed's PID is {} at every test speed; of the three nominal H-infinity \
         controllers {}. Worst output-sensitivity peak over the stable test speeds (ISO 14839-3: a new machine should \
         be in zone A or B): {}.",
        if pid_stable { "stable" } else { "NOT stable" },
        if unstable.is_empty() {
            "none is unstable at any test speed".to_string()
        } else {
            format!(
                "{} {} unstable at some test speed and not swept",
                unstable.join(", "),
                if unstable.len() == 1 { "is" } else { "are" }
            )
        },
        worst.join("; "),
    ));
    Ok(())
}

fn figures(s: &NominalStudy) -> serde_json::Value {
    let by_label = |f: &dyn Fn(&Checked) -> Option<serde_json::Value>| -> BTreeMap<String, serde_json::Value> {
        s.controllers
            .iter()
            .filter(|c| c.design.is_some())
            .filter_map(|c| f(c).map(|v| (name(c), v)))
            .collect()
    };
    let mean_sse: BTreeMap<String, Option<f64>> = s
        .findings
        .controllers
        .iter()
        .map(|c| (c.label.clone(), c.mean_sse_m2.map(|v| v * 1e12)))
        .collect();
    let diag = s
        .controller(Controller::Diagnostic)
        .and_then(|c| c.design.as_ref().map(|d| (c, d)));
    serde_json::json!({
        "gamma_opt": by_label(&|c| c.design.as_ref().map(|d| d.hinf.gamma_opt.into())),
        "rig_spectral_radius_at_design_speed":
            by_label(&|c| c.design.as_ref().map(|d| d.design_loop.spectral_radius.into())),
        "stable_at_all_test_speeds": by_label(&|c| Some(c.stable_everywhere().into())),
        "mean_sse_um2": mean_sse,
        "pid_stable_at_all_test_speeds": s.controller(Controller::SeedPid).is_some_and(Checked::stable_everywhere),
        "diagnostic_design_on_rig_model": {
            "states": s.diagnostic_states,
            "gamma_opt": diag.map(|(_, d)| d.hinf.gamma_opt),
            "rig_spectral_radius_at_design_speed": diag.map(|(_, d)| d.design_loop.spectral_radius),
            "stable_at_all_test_speeds": diag.is_some_and(|(c, _)| c.stable_everywhere()),
        },
    })
}

/// The manifest's key of a designed controller ("analytic", "FE", "SysId", the diagnostic's label).
fn name(c: &Checked) -> String {
    match c.controller {
        Controller::Nominal(m) => m.label().to_string(),
        _ => "rig model (diagnostic)".to_string(),
    }
}
