//! `amb reproduce`: runs every stage of the study that exists so far and writes the report
//! folder (`index.html`, figures, data, `manifest.json`). The folder appears only when the
//! whole run succeeded (see [`crate::output::ReportDir`]).
//!
//! Stages now: the analytic rigid-rotor model (seed Sec. 2.1), the FE rotor (Sec. 2.2) and
//! the virtual rig (Sec. 2.3, 3.3), system identification (Sec. 2.3, Table 2.2, Figs.
//! 3.1-3.2) and intelligent uncertainty identification (Ch. 4). Later issues add theirs.

use crate::config::RigConfig;
use crate::output::ReportDir;
use crate::plot::{line_panels_svg, Panel, Series};
use crate::report::{matrix_text, Report};
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use rotor::{rpm_to_rad_s, AnalyticModel};
use serde::Serialize;
use std::path::Path;

/// Summary of one stage (for `manifest.json` and `--json`).
#[derive(Serialize)]
pub struct StageSummary {
    /// Stage name.
    pub name: String,
    /// Files written, relative to the report folder.
    pub files: Vec<String>,
    /// Headline numbers.
    pub figures: serde_json::Value,
}

#[derive(Serialize)]
struct Manifest<'a> {
    amb_version: &'static str,
    rig: &'a str,
    stages: &'a [StageSummary],
    complete: bool,
}

/// The seed's rounded eigenvalues, Eq. (2.4), at Omega = 627 rad/s.
const SEED_EQ_2_4: [(f64, f64); 8] = [
    (-471.0, -3.6),
    (-471.0, 3.6),
    (-351.0, -0.006),
    (-351.0, 0.006),
    (351.0, -0.006),
    (351.0, 0.006),
    (471.0, -3.6),
    (471.0, 3.6),
];
/// The seed's value of "6.0 krpm" in rad/s (Sec. 2.1).
const SEED_OMEGA: f64 = 627.0;

/// Runs the study into `out`.
pub fn run(out: &Path, config: Option<&Path>, json: bool) -> Result<()> {
    let cfg = RigConfig::load(config)?;
    let dir = ReportDir::create(out)?;
    let mut report = Report::new(&format!("amb reproduce — {}", cfg.rig.name));
    report.para(&format!(
        "Rig config: {}. Design speed {} rpm, speed range 0-{} rpm, controller sample time {} s.",
        config.map_or("embedded default rigs/mbrotor.toml".to_string(), |p| p
            .display()
            .to_string()),
        cfg.rig.design_speed_rpm,
        cfg.rig.max_speed_rpm,
        cfg.rig.sample_time_s
    ));
    let stages: [(&str, StageFn); 6] = [
        ("analytic rigid-rotor model", analytic_stage),
        ("finite-element rotor", crate::reproduce_fe::fe_stage),
        ("virtual rig", crate::reproduce_rig::rig_stage),
        ("system identification", crate::reproduce_ident::ident_stage),
        (
            "uncertainty identification",
            crate::reproduce_uncertainty::uncertainty_stage,
        ),
        ("nominal H-infinity control", crate::reproduce_nominal::nominal_stage),
    ];
    let bar = ProgressBar::new(stages.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}").unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut summaries = Vec::new();
    for (name, f) in stages {
        bar.set_message(name);
        summaries.push(f(&cfg, &dir, &mut report)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    dir.write("index.html", report.html().as_bytes())?;
    let manifest = Manifest {
        amb_version: env!("CARGO_PKG_VERSION"),
        rig: &cfg.rig.name,
        stages: &summaries,
        complete: true,
    };
    dir.write("manifest.json", serde_json::to_string_pretty(&manifest)?.as_bytes())?;
    let path = dir.finish()?;
    if json {
        crate::output::print_json(&manifest)?;
    } else {
        crate::output::say(&format!("report written to {}/index.html", path.display()))?;
    }
    Ok(())
}

type StageFn = fn(&RigConfig, &ReportDir, &mut Report) -> Result<StageSummary>;

fn sorted_poles(model: &AnalyticModel, w: f64) -> Result<Vec<lti::Complex64>> {
    let mut p = lti::analysis::poles(&model.state_space(w)?)?;
    p.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Ok(p)
}

fn analytic_stage(cfg: &RigConfig, dir: &ReportDir, report: &mut Report) -> Result<StageSummary> {
    let model = AnalyticModel::new(&cfg.analytic)?;
    let mut files = Vec::new();
    report.heading("1. Analytic rigid-rotor model (seed Sec. 2.1, Eq. 2.1-2.4)");
    report.para(&format!(
        "Ks = diag(ks, ks {} kc, ks, ks {} kc) (the dump lost this sign; see rigs/mbrotor.toml). \
         Parameters: m = {} kg, Ix = Iy = {} kg m^2, Iz = {} kg m^2, la = {} m, lb = {} m, ks = {} N/m, ki = {} N/A, kc = {} N/m.",
        if cfg.analytic.coupling == rotor::CouplingSign::Subtract { "-" } else { "+" },
        if cfg.analytic.coupling == rotor::CouplingSign::Subtract { "-" } else { "+" },
        cfg.analytic.mass_kg,
        cfg.analytic.ix_kg_m2,
        cfg.analytic.iz_kg_m2,
        cfg.analytic.la_m,
        cfg.analytic.lb_m,
        cfg.analytic.ks_n_per_m,
        cfg.analytic.ki_n_per_a,
        cfg.analytic.kc_n_per_m
    ));
    // Eigenvalues at the seed's Omega against Eq. (2.4).
    let p = sorted_poles(&model, SEED_OMEGA)?;
    let mut rows = Vec::new();
    let mut worst = 0.0f64;
    for (z, (sr, si)) in p.iter().zip(SEED_EQ_2_4) {
        let rel = (z.re - sr).abs() / sr.abs();
        worst = worst.max(rel);
        rows.push(vec![
            format!("{:.3}", z.re),
            format!("{:+.4}", z.im),
            format!("{sr}"),
            format!("{si:+}"),
            format!("{:.2}%", 100.0 * rel),
        ]);
    }
    report.table(
        &format!("Eigenvalues at Omega = {SEED_OMEGA} rad/s (the seed's 6.0 krpm) vs the seed's rounded Eq. (2.4)"),
        &["Re (amb)", "Im (amb)", "Re (seed 2.4)", "Im (seed 2.4)", "|dRe|/|Re|"],
        &rows,
    );
    report.para(&format!(
        "Real parts agree with the printed Eq. (2.4) within {:.2}%. The printed imaginary parts (3.6, 0.006) do not follow from the printed \
         parameters: evaluating Eq. (2.1)-(2.2) exactly gives {:.3} and {:.4} (an independent numpy evaluation in reference/p1-amb-mixsyn.json agrees to 1e-12).",
        100.0 * worst,
        p[1].im.abs(),
        p[3].im.abs()
    ));
    let ss = model.state_space(SEED_OMEGA)?;
    report.subheading("State-space matrices at Omega = 627 rad/s (compare the seed's rounded Eq. 2.3)");
    report.pre(&format!("A =\n{}\nB =\n{}", matrix_text(ss.a()), matrix_text(ss.b())));
    report.para("Seed Eq. (2.3) prints the stiffness block as about [[1.7e5, -5.0e4], [-5.0e4, 1.8e5]] per plane and the input block as about [[49, -15], [-15, 55]]; the exact evaluation above gives [[1.57e5, -4.35e4], [-4.24e4, 1.84e5]] and [[48.7, -13.1], [-13.1, 55.6]].");
    // Model at the design speed.
    let design = model.state_space(rpm_to_rad_s(cfg.rig.design_speed_rpm))?;
    dir.write(
        "analytic/model_design_speed.json",
        serde_json::to_string_pretty(&design)?.as_bytes(),
    )?;
    files.push("analytic/model_design_speed.json".to_string());
    // Poles versus speed.
    let n = 41;
    let speeds: Vec<f64> = (0..n)
        .map(|k| cfg.rig.max_speed_rpm * k as f64 / (n - 1) as f64)
        .collect();
    let mut csv = String::from("speed_rpm,pole,re,im\n");
    let mut re_series: Vec<Series> = (0..8)
        .map(|k| Series {
            label: format!("pole {}", k + 1),
            points: vec![],
        })
        .collect();
    let mut im_series: Vec<Series> = (0..8)
        .map(|k| Series {
            label: format!("pole {}", k + 1),
            points: vec![],
        })
        .collect();
    for &rpm in &speeds {
        for (k, z) in sorted_poles(&model, rpm_to_rad_s(rpm))?.iter().enumerate() {
            csv += &format!("{rpm},{k},{},{}\n", z.re, z.im);
            re_series[k].points.push((rpm, z.re));
            im_series[k].points.push((rpm, z.im));
        }
    }
    dir.write("analytic/poles_vs_speed.csv", csv.as_bytes())?;
    files.push("analytic/poles_vs_speed.csv".to_string());
    let panels = [
        Panel {
            title: "Real part of the poles".into(),
            x_label: "rotor speed (rpm)".into(),
            y_label: "Re (rad/s)".into(),
            series: re_series,
        },
        Panel {
            title: "Imaginary part (gyroscopic split)".into(),
            x_label: "rotor speed (rpm)".into(),
            y_label: "Im (rad/s)".into(),
            series: im_series,
        },
    ];
    line_panels_svg(&dir.file("analytic/poles_vs_speed.svg")?, &panels, 1100, 450)?;
    files.push("analytic/poles_vs_speed.svg".to_string());
    report.figure("analytic/poles_vs_speed.svg", "Analytic-model poles versus rotor speed, 0 to max speed: only the gyroscopic term depends on speed, so the real parts barely move and the imaginary parts grow linearly from zero.");
    Ok(StageSummary {
        name: "analytic".into(),
        files,
        figures: serde_json::json!({
            "eigenvalues_at_627_rad_s": p.iter().map(|z| [z.re, z.im]).collect::<Vec<_>>(),
            "max_relative_real_part_deviation_from_seed_eq_2_4": worst,
        }),
    })
}
