//! The study's figures: Campbell diagrams, sweep plots (seed Fig. 3.5, Figs. 3.6-3.11),
//! prediction orbits (Figs. 3.1-3.2) and uncertainty bounds (Figs. 4.3, 4.5, 5.1), written
//! as SVG into a folder. Shared by `amb reproduce` and the commands that take `--plot`.

use crate::error::Result;
use crate::plot::{line_panels_svg, orbit_3d_svg, Panel, Series, SpeedOrbit};
use ident::data::IoData;
use ident::validate::Prediction;
use rig::sweep::SpeedPoint;
use rotor::modal::Campbell;
use std::path::Path;
use study::uncertainty::StudyResult;

/// `name` with every character that is not ASCII alphanumeric replaced by `_`.
pub fn slug(name: &str) -> String {
    name.replace(|c: char| !c.is_ascii_alphanumeric(), "_")
}

/// Plots a Campbell diagram (damped frequencies and the 1x line).
pub fn campbell_svg(c: &Campbell, path: &Path) -> Result<()> {
    let nm = c.modes.first().map_or(0, |m| m.len());
    let mut series: Vec<Series> = (0..nm)
        .map(|k| Series {
            label: format!(
                "mode {} ({:?})",
                k + 1,
                c.modes
                    .last()
                    .and_then(|m| m.get(k))
                    .map(|m| m.whirl)
                    .unwrap_or(rotor::modal::Whirl::Mixed)
            ),
            points: c
                .speeds_rpm
                .iter()
                .zip(&c.modes)
                .filter_map(|(&s, m)| m.get(k).map(|m| (s, m.frequency_hz)))
                .collect(),
        })
        .collect();
    series.push(Series {
        label: "1x".into(),
        points: c.speeds_rpm.iter().map(|&s| (s, s / 60.0)).collect(),
    });
    let panel = Panel {
        title: "Campbell diagram".into(),
        x_label: "rotor speed (rpm)".into(),
        log_x: false,
        y_label: "damped natural frequency (Hz)".into(),
        series,
    };
    line_panels_svg(path, &[panel], 900, 600)
}

/// Writes the sweep plots into `dir` and returns the file names (relative to it):
/// `sse.svg` (SSE per cycle vs speed, seed Fig. 3.5), `orbits_<label>.svg` (orbits at a few
/// speeds per sensor) and `orbit3d_<label>_<sensor>.svg` (seed Figs. 3.6-3.11).
pub fn sweep_plots(dir: &Path, sensors: &[String], curves: &[(&str, &[SpeedPoint])]) -> Result<Vec<String>> {
    let mut files = Vec::new();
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
    let f = "sse.svg".to_string();
    let panel = Panel {
        title: "SSE per rotor cycle, both bearings (seed Eq. 3.3)".into(),
        x_label: "rotor speed (rpm)".into(),
        log_x: false,
        y_label: "SSE (um^2)".into(),
        series: sse_series,
    };
    line_panels_svg(&dir.join(&f), &[panel], 800, 480)?;
    files.push(f);
    for (label, pts) in curves {
        let tag = slug(label);
        let pick: Vec<&SpeedPoint> = pts
            .iter()
            .filter(|p| p.rpm > 0.0)
            .step_by((pts.len() / 4).max(1))
            .collect();
        let panels: Vec<Panel> = sensors
            .iter()
            .enumerate()
            .map(|(s, name)| Panel {
                title: format!("{label}: orbit at sensor {name}"),
                x_label: "x (um)".into(),
                log_x: false,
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
        let f = format!("orbits_{tag}.svg");
        line_panels_svg(&dir.join(&f), &panels, 520 * panels.len() as u32, 500)?;
        files.push(f);
        for (s, name) in sensors.iter().enumerate() {
            let orbits: Vec<SpeedOrbit> = pts
                .iter()
                .map(|p| SpeedOrbit {
                    rpm: p.rpm,
                    points: p.orbit[s].iter().map(|&(x, y)| (x * 1e6, y * 1e6)).collect(),
                })
                .collect();
            let f = format!("orbit3d_{tag}_{}.svg", slug(name));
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

/// Orbit panel of measured vs predicted outputs (channels `x`, `y`) over the last samples.
pub fn orbit_panel(title: &str, data: &IoData, preds: &[&Prediction], x: usize, y: usize, samples: usize) -> Panel {
    let ny = data.ny;
    let n = data.len();
    let from = n.saturating_sub(samples);
    let mut series = vec![Series {
        label: "measured".into(),
        points: (from..n)
            .map(|t| (data.y[t * ny + x] * 1e6, data.y[t * ny + y] * 1e6))
            .collect(),
    }];
    for p in preds {
        let pts = (from.max(p.from)..n)
            .map(|t| (p.y[(t - p.from) * ny + x] * 1e6, p.y[(t - p.from) * ny + y] * 1e6))
            .collect();
        series.push(Series {
            label: format!("{}-step prediction", p.k),
            points: pts,
        });
    }
    Panel {
        title: title.into(),
        x_label: "x (um)".into(),
        log_x: false,
        y_label: "y (um)".into(),
        series,
    }
}

/// `|W(jw)|` of a SISO weight at `freqs` (Hz).
pub fn magnitude(sys: &lti::StateSpace, freqs: &[f64]) -> Result<Vec<f64>> {
    let w: Vec<f64> = freqs.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    Ok(lti::freq::freqresp(sys, &w)?.iter().map(|h| h[(0, 0)].norm()).collect())
}

/// Writes the uncertainty study's figures into `dir` and returns their names: per error form
/// the samples with the empirical quantile and the bound (seed Fig. 4.3) and the bound with
/// W_delta (Figs. 4.5, 5.1; the nominal W_delta with the multiplicative form).
pub fn uncertainty_plots(dir: &Path, r: &StudyResult) -> Result<Vec<String>> {
    // Frequencies in Hz on a logarithmic axis.
    let lf: Vec<f64> = r.freqs.clone();
    let db = |v: f64| 20.0 * v.log10();
    let mut files = Vec::new();
    for (name, b) in [("additive", &r.additive), ("multiplicative", &r.multiplicative)] {
        let mut series: Vec<Series> = b
            .samples
            .iter()
            .take(r.train_runs.min(12)) // a dozen runs shown; all are used
            .enumerate()
            .map(|(k, s)| Series {
                label: if k == 0 { "runs".into() } else { String::new() },
                points: lf.iter().zip(s).map(|(x, e)| (*x, db(*e))).collect(),
            })
            .collect();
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
        let bound: Vec<(f64, f64)> = lf.iter().zip(&b.bound).map(|(x, v)| (*x, db(*v))).collect();
        series.push(Series {
            label: "CIN bound".into(),
            points: bound.clone(),
        });
        if let Some(truth) = &b.truth {
            series.push(Series {
                label: "exact error (rig linearisation)".into(),
                points: lf.iter().zip(truth).map(|(x, v)| (*x, db(*v))).collect(),
            });
        }
        let f = format!("{name}_samples.svg");
        let panel = Panel {
            title: format!("{name} model error, multiple-time sampled data (seed Fig. 4.3)"),
            x_label: "frequency (Hz)".into(),
            log_x: true,
            y_label: "dB".into(),
            series,
        };
        line_panels_svg(&dir.join(&f), &[panel], 900, 500)?;
        files.push(f);
        let mut s2 = vec![
            Series {
                label: "CIN bound".into(),
                points: bound,
            },
            Series {
                label: format!("fitted W_delta, order {}", b.fit.weight.order()),
                points: lf
                    .iter()
                    .zip(magnitude(&b.fit.weight, &r.freqs)?)
                    .map(|(x, v)| (*x, db(v)))
                    .collect(),
            },
        ];
        if name == "multiplicative" {
            let nominal = study::uncertainty::nominal_wdelta()?;
            s2.push(Series {
                label: "nominal W_delta".into(),
                points: lf
                    .iter()
                    .zip(magnitude(&nominal, &r.freqs)?)
                    .map(|(x, v)| (*x, db(v)))
                    .collect(),
            });
        }
        let f = format!("{name}_wdelta.svg");
        let panel = Panel {
            title: format!("{name}: CIN bound (seed Fig. 4.5) and W_delta (Fig. 5.1)"),
            x_label: "frequency (Hz)".into(),
            log_x: true,
            y_label: "dB".into(),
            series: s2,
        };
        line_panels_svg(&dir.join(&f), &[panel], 900, 500)?;
        files.push(f);
    }
    Ok(files)
}

/// The orbit of the last samples of a run at each sensor (`amb rig run --plot`).
pub fn run_orbit_svg(path: &Path, sensors: &[String], orbits: &[Vec<(f64, f64)>], label: &str) -> Result<()> {
    let panels: Vec<Panel> = orbits
        .iter()
        .zip(sensors)
        .map(|(o, name)| Panel {
            title: format!("orbit at sensor {name}"),
            x_label: "x (um)".into(),
            log_x: false,
            y_label: "y (um)".into(),
            series: vec![Series {
                label: label.to_string(),
                points: o.iter().map(|&(x, y)| (x * 1e6, y * 1e6)).collect(),
            }],
        })
        .collect();
    line_panels_svg(path, &panels, 500 * panels.len().max(1) as u32, 480)
}

/// Writes `time_domain_error.svg` (seed Fig. 4.4 analogue): a window of the first held-out
/// run's model-error signal on sensor channel 0 with the calibrated CIN bounds from the
/// non-recurrent network; returns the file name.
pub fn time_domain_plot(dir: &Path, r: &study::uncertainty::time_domain::TimeDomainResult) -> Result<String> {
    let t = &r.trace;
    let ms = |v: &[f64]| -> Vec<(f64, f64)> { t.t_s.iter().zip(v).map(|(a, b)| (1e3 * a, *b)).collect() };
    let panel = Panel {
        title: format!(
            "model-error signal and its {} CIN bounds (held-out run, channel 0)",
            r.options.coverage
        ),
        x_label: "time (ms)".into(),
        log_x: false,
        y_label: "um".into(),
        series: vec![
            Series {
                label: "y_rig - y_model".into(),
                points: ms(&t.error_um),
            },
            Series {
                label: "lower bound".into(),
                points: ms(&t.lower_um),
            },
            Series {
                label: "upper bound".into(),
                points: ms(&t.upper_um),
            },
        ],
    };
    let f = "time_domain_error.svg".to_string();
    line_panels_svg(&dir.join(&f), &[panel], 900, 420)?;
    Ok(f)
}
