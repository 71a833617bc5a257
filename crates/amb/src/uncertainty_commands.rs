//! `amb uncertainty identify`: the intelligent uncertainty identification study on the rig
//! ([`crate::uncertainty_study`]) with its plots (seed Figs. 4.3, 4.5, 5.1) and W_delta file.

use crate::config::RigConfig;
use crate::output::{print_json, say, write_atomic};
use crate::plot::{line_panels_svg, Panel, Series};
use crate::uncertainty_study::{run_study, DesignModel, ErrorBound, StudyOptions, StudyResult};
use anyhow::Result;
use serde::Serialize;
use std::path::Path;

/// Error form written to `--out`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Form {
    /// `|G - G0|` (the seed's W_delta).
    Additive,
    /// `|(G - G0) G0^-1|`.
    Multiplicative,
}

/// The nominal multiplicative W_delta of the mixed-sensitivity design
/// (reference/p1-amb-mixsyn.json, W3): `(tau s + 0.05) / ((tau / 2) s + 1)`,
/// `tau = 1 / (2 pi 300)`: 5% at low frequency, crossing 1 near 300 Hz, 2 at high frequency.
pub fn nominal_wdelta() -> Result<lti::StateSpace> {
    let tau = 1.0 / (2.0 * std::f64::consts::PI * 300.0);
    Ok(lti::weights::tf(
        &[tau, 0.05],
        &[tau / 2.0, 1.0],
        lti::TimeDomain::Continuous,
    )?)
}

fn mag(sys: &lti::StateSpace, freqs: &[f64]) -> Result<Vec<f64>> {
    Ok(lti::freq::freqresp(
        sys,
        &freqs.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect::<Vec<_>>(),
    )?
    .iter()
    .map(|h| h.get(0, 0).norm())
    .collect())
}

/// Writes the study's figures into `dir` (names relative to it) and returns them.
pub fn study_plots(dir: &Path, prefix: &str, r: &StudyResult) -> Result<Vec<String>> {
    let lf: Vec<f64> = r.freqs.iter().map(|f| f.log10()).collect();
    let mut files = Vec::new();
    for (name, b) in [("additive", &r.additive), ("multiplicative", &r.multiplicative)] {
        let db = |v: f64| 20.0 * v.log10();
        let mut series: Vec<Series> = b
            .samples
            .iter()
            .take(r.train_runs)
            .enumerate()
            .map(|(k, s)| Series {
                label: if k == 0 { "runs".into() } else { String::new() },
                points: lf.iter().zip(s).map(|(x, e)| (*x, db(*e))).collect(),
            })
            .collect();
        series.truncate(12); // a dozen runs shown; all are used
        let empirical: Vec<(f64, f64)> = (0..r.freqs.len())
            .map(|i| {
                let mut v: Vec<f64> = b.samples.iter().take(r.train_runs).map(|s| s[i]).collect();
                v.sort_by(f64::total_cmp);
                (
                    lf[i],
                    db(v[((v.len() as f64) * 0.95).floor().min(v.len() as f64 - 1.0) as usize]),
                )
            })
            .collect();
        series.push(Series {
            label: "empirical 95% over runs".into(),
            points: empirical,
        });
        series.push(Series {
            label: "CIN bound".into(),
            points: lf.iter().zip(&b.bound).map(|(x, v)| (*x, db(*v))).collect(),
        });
        let f = format!("{prefix}{name}_samples.svg");
        line_panels_svg(
            &dir.join(&f),
            &[Panel {
                title: format!("{name} model error, multiple-time sampled data (seed Fig. 4.3)"),
                x_label: "log10 frequency (Hz)".into(),
                y_label: "dB".into(),
                series,
            }],
            900,
            500,
        )?;
        files.push(f);
        let mut s2 = vec![
            Series {
                label: "CIN bound".into(),
                points: lf.iter().zip(&b.bound).map(|(x, v)| (*x, db(*v))).collect(),
            },
            Series {
                label: format!("fitted W_delta, order {}", b.fit.weight.order()),
                points: lf
                    .iter()
                    .zip(mag(&b.fit.weight, &r.freqs)?)
                    .map(|(x, v)| (*x, db(v)))
                    .collect(),
            },
        ];
        if name == "multiplicative" {
            s2.push(Series {
                label: "nominal W_delta".into(),
                points: lf
                    .iter()
                    .zip(mag(&nominal_wdelta()?, &r.freqs)?)
                    .map(|(x, v)| (*x, db(v)))
                    .collect(),
            });
        }
        let f = format!("{prefix}{name}_wdelta.svg");
        line_panels_svg(
            &dir.join(&f),
            &[Panel {
                title: format!("{name}: CIN bound (seed Fig. 4.5) and W_delta (Fig. 5.1)"),
                x_label: "log10 frequency (Hz)".into(),
                y_label: "dB".into(),
                series: s2,
            }],
            900,
            500,
        )?;
        files.push(f);
    }
    Ok(files)
}

#[derive(Serialize)]
struct FormSummary {
    raw_coverage_held_out: f64,
    coverage_held_out: f64,
    mean_excess_db: f64,
    max_excess_db: f64,
    calibration: Option<uncertainty::cin::Calibration>,
}

fn summary(b: &ErrorBound) -> FormSummary {
    FormSummary {
        raw_coverage_held_out: b.raw_coverage,
        coverage_held_out: b.coverage,
        mean_excess_db: b.fit.mean_excess_db,
        max_excess_db: b.fit.max_excess_db,
        calibration: b.cin.calibration,
    }
}

/// JSON summary of a study.
pub fn study_json(r: &StudyResult, opt: &StudyOptions) -> serde_json::Value {
    serde_json::json!({
        "model": opt.model,
        "runs": opt.runs,
        "train_runs": r.train_runs,
        "frequencies": r.freqs.len(),
        "quantile": opt.quantile,
        "calibrated": r.calibrated,
        "additive": summary(&r.additive),
        "multiplicative": summary(&r.multiplicative),
    })
}

/// Runs `amb uncertainty identify`.
#[allow(clippy::too_many_arguments)]
pub fn identify(
    model: DesignModel,
    runs: usize,
    quantile: f64,
    order: usize,
    form: Form,
    out: Option<&Path>,
    plot: Option<&Path>,
    config: Option<&Path>,
    json: bool,
) -> Result<()> {
    let cfg = RigConfig::load(config)?;
    let opt = StudyOptions {
        model,
        runs,
        quantile,
        order,
        neurons: 12,
    };
    let bar = indicatif::ProgressBar::new(runs as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} runs")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let r = run_study(&cfg, &opt, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let chosen = match form {
        Form::Additive => &r.additive,
        Form::Multiplicative => &r.multiplicative,
    };
    if let Some(p) = out {
        write_atomic(p, serde_json::to_string_pretty(&chosen.fit.weight)?.as_bytes())?;
    }
    if let Some(d) = plot {
        std::fs::create_dir_all(d)?;
        study_plots(d, "", &r)?;
    }
    let j = study_json(&r, &opt);
    if json {
        return print_json(&j);
    }
    say(&format!(
        "{} runs ({} for training) against the {:?} model, {} frequencies; {} bound {}: held-out coverage raw {:.4} / bound {:.4}; W_delta order {} overbounds it with mean excess {:.2} dB (max {:.2} dB){}",
        runs,
        r.train_runs,
        model,
        r.freqs.len(),
        quantile,
        if r.calibrated { "(conformally calibrated)" } else { "(uncalibrated: too few samples to calibrate this quantile)" },
        chosen.raw_coverage,
        chosen.coverage,
        chosen.fit.weight.order(),
        chosen.fit.mean_excess_db,
        chosen.fit.max_excess_db,
        out.map_or(String::new(), |p| format!("; written to {}", p.display()))
    ))
}
