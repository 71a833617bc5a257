//! The uncertainty stage of `amb reproduce` (seed Ch. 4, Figs. 4.3, 4.5, 5.1, Table 4.1):
//! intelligent uncertainty identification on the rig against the analytic design model, 40
//! runs of the identification experiment, CIN bounds at 99.9% (conformally calibrated), and
//! the fitted W_delta against the nominal one.

use crate::config::RigConfig;
use crate::output::ReportDir;
use crate::plot::{line_panels_svg, Panel, Series};
use crate::report::Report;
use crate::reproduce::StageSummary;
use crate::uncertainty_commands::{study_json, study_plots};
use crate::uncertainty_study::{analyse, measure, DesignModel, StudyOptions, StudyResult};
use anyhow::Result;
use uncertainty::cin::{Cin, CinSpec, Training};
use uncertainty::rbf::{Placement, RbfNetwork};
use uncertainty::train::{train_batch, train_online, Cost, Online};

/// Runs of the identification experiment (30 train the CIN, 10 check its coverage).
pub const RUNS: usize = 40;

/// Runs the stage.
pub fn uncertainty_stage(cfg: &RigConfig, dir: &ReportDir, report: &mut Report) -> Result<StageSummary> {
    let mut files = synthetic(dir, report)?;
    let opt = StudyOptions {
        model: DesignModel::Analytic,
        runs: RUNS,
        quantile: 0.999,
        order: 3,
        neurons: 12,
    };
    let measured = measure(cfg, RUNS, &|| {})?;
    let r = analyse(cfg, &measured, &opt)?;
    let others: Vec<(&str, StudyResult)> = [("FE", DesignModel::Fe), ("SysId", DesignModel::Sysid)]
        .into_iter()
        .map(|(name, model)| Ok((name, analyse(cfg, &measured, &StudyOptions { model, ..opt })?)))
        .collect::<Result<_>>()?;
    let folder = dir
        .file("uncertainty/.keep")?
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_default();
    files.extend(
        study_plots(&folder, "", &r)?
            .into_iter()
            .map(|f| format!("uncertainty/{f}")),
    );
    dir.write(
        "uncertainty/wdelta_additive.json",
        serde_json::to_string_pretty(&r.additive.fit.weight)?.as_bytes(),
    )?;
    dir.write(
        "uncertainty/wdelta_multiplicative.json",
        serde_json::to_string_pretty(&r.multiplicative.fit.weight)?.as_bytes(),
    )?;
    report.heading("5. Intelligent uncertainty identification (seed Ch. 4, Figs. 4.3-4.5, 5.1, Table 4.1)");
    report.para(&format!(
        "The identification experiment (seed PID at {} rpm, +-{} A uniform excitation, {} s) was repeated {RUNS} times with independent noise. From each run the plant's frequency response was estimated at {} frequencies (5 Hz - 1 kHz, without the bins near the first three rotor harmonics) by the closed-loop cross-spectral ratio G = S_yr S_ur^-1, which the feedback does not bias, and compared with the analytic design model sampled at the rig's rate with its computation delay: additive error sigma_max(G - G0) and multiplicative sigma_max((G - G0) G0^-1). A CIN (12 Gaussian RBF neurons on log10 f, target log10 e) was trained on {} runs at the 0.95 quantile with the bilinear cost (LP) and calibrated by normalised split-conformal prediction to 0.999; the other {} runs check the coverage.",
        cfg.rig.design_speed_rpm, crate::reproduce_rig::ID_EXCITATION_A, crate::reproduce_rig::ID_DURATION_S, r.freqs.len(), r.train_runs, RUNS - r.train_runs
    ));
    let row = |name: &str, b: &crate::uncertainty_study::ErrorBound| -> Vec<String> {
        let c = b.cin.calibration;
        vec![
            name.to_string(),
            format!("{}", r.train_runs * r.freqs.len()),
            c.map_or("-".into(), |c| c.samples.to_string()),
            c.map_or("-".into(), |c| format!("{:.3}", c.correction)),
            format!("{:.4}", b.raw_coverage),
            format!("{:.4}", b.coverage),
            format!("{}", b.fit.weight.order()),
            format!("{:.1} / {:.1}", b.fit.mean_excess_db, b.fit.max_excess_db),
        ]
    };
    report.table(
        "Table 4.1 on the rig: intelligent uncertainty identification against the analytic model (bound 99.9%)",
        &[
            "error",
            "training samples",
            "calibration samples",
            "conformal correction",
            "held-out coverage, raw 0.95 network",
            "held-out coverage, calibrated",
            "W_delta order",
            "W_delta excess mean / max (dB)",
        ],
        &[
            row("analytic, additive", &r.additive),
            row("analytic, multiplicative", &r.multiplicative),
        ],
    );
    let mut rows = Vec::new();
    for (name, o) in &others {
        rows.push(row(&format!("{name}, additive"), &o.additive));
        rows.push(row(&format!("{name}, multiplicative"), &o.multiplicative));
    }
    report.table(
        "The same data against the FE and the identified design models",
        &[
            "error",
            "training samples",
            "calibration samples",
            "conformal correction",
            "held-out coverage, raw 0.95 network",
            "held-out coverage, calibrated",
            "W_delta order",
            "W_delta excess mean / max (dB)",
        ],
        &rows,
    );
    report.figure("uncertainty/additive_samples.svg", "Additive model error of the analytic model, one curve per run, the empirical 95% quantile over runs and the calibrated 99.9% CIN bound (seed Fig. 4.3).");
    report.figure(
        "uncertainty/additive_wdelta.svg",
        "The 99.9% CIN bound of the additive error (seed Fig. 4.5) and the fitted W_delta.",
    );
    report.figure("uncertainty/multiplicative_wdelta.svg", "Multiplicative error: CIN bound, fitted W_delta and the nominal W_delta of the mixed-sensitivity design (reference/p1-amb-mixsyn.json, W3) (seed Fig. 5.1).");
    report.para("Reading: the analytic rigid-rotor model misses the levitated rotor's first bending pair (92-100 Hz) entirely, so the error peaks there by some 40 dB above its floor; the nominal W_delta (5% at low frequency, crossing 1 near 300 Hz) is far below the measured multiplicative error at that mode, which is the seed's motivation for learning W_delta from data. The held-out coverage column is the check of the calibration: the 0.999 target against the raw 0.95 network's coverage.");
    files.extend([
        "uncertainty/wdelta_additive.json".to_string(),
        "uncertainty/wdelta_multiplicative.json".to_string(),
    ]);
    Ok(StageSummary {
        name: "uncertainty".into(),
        files,
        figures: study_json(&r, &opt),
    })
}

/// The CIN's convergence claims on synthetic data with a known conditional distribution
/// (`y = sin x + (0.1 + 0.1 x) eps`): quantile recovery raw and calibrated, and the
/// stationary distribution of online training at two learning rates (Appendix E.2).
fn synthetic(dir: &ReportDir, report: &mut Report) -> Result<Vec<String>> {
    let data = |n: usize, seed: u64| {
        let mut r = lti::rng::Xorshift64::new(seed);
        let x: Vec<Vec<f64>> = (0..n).map(|_| vec![10.0 * r.uniform()]).collect();
        let y: Vec<f64> = x.iter().map(|v| v[0].sin() + (0.1 + 0.1 * v[0]) * r.normal()).collect();
        (x, y)
    };
    let (x, y) = data(5000, 1);
    let (xf, yf) = data(20_000, 2);
    report.subheading("CINs on synthetic data with known quantiles (y = sin x + (0.1 + 0.1 x) eps, 5000 training points, 2e4 fresh points)");
    let mut rows = Vec::new();
    for (q, z, train_q) in [
        (0.5, 0.0, 0.5),
        (0.95, 1.644_853_626_951_472_2, 0.95),
        (0.999, 3.090_232_306_167_813, 0.999),
        (0.999, 3.090_232_306_167_813, 0.95),
    ] {
        let calibrated = train_q != q;
        let spec = CinSpec {
            lower_q: None,
            upper_q: Some(train_q),
            placement: Placement {
                neurons: if calibrated { 12 } else { 20 },
                overlap: 1.0,
                seed: 1,
            },
            training: Training::Batch,
            calibrate: if calibrated { 0.3 } else { 0.0 },
            normalised: calibrated,
            target: Some(q),
            seed: 3,
        };
        let t0 = std::time::Instant::now();
        let cin = Cin::train(&x, &y, &spec)?;
        let secs = t0.elapsed().as_secs_f64();
        let mae = xf
            .iter()
            .map(|v| (cin.bounds(v).1 - (v[0].sin() + (0.1 + 0.1 * v[0]) * z)).abs())
            .sum::<f64>()
            / xf.len() as f64;
        let raw = xf.iter().zip(&yf).filter(|(v, t)| **t <= cin.raw_bounds(v).1).count() as f64 / xf.len() as f64;
        rows.push(vec![
            format!("{q}"),
            if calibrated {
                format!("0.95 network + normalised conformal to {q}")
            } else {
                "direct (LP)".into()
            },
            format!("{raw:.4}"),
            format!("{:.4}", cin.coverage(&xf, &yf)),
            format!("{mae:.4}"),
            format!("{secs:.3}"),
        ]);
    }
    report.table("Quantile recovery (coverage on fresh data, raw network and final bound; MAE against the true quantile; training time in this run). Reference: scikit-learn's gradient-boosting quantile regressor at 0.999 reaches coverage 0.997, MAE 0.34 in about 0.3 s on this machine (benches/peers.py).", &["q", "method", "raw coverage", "coverage", "MAE", "train (s)"], &rows);
    // Stationary distribution of online training with a fixed learning rate.
    let (xs, ys) = data(4000, 3);
    let cost = Cost::quantile(0.9)?;
    let mut lp = RbfNetwork::place(
        &xs,
        &ys,
        &Placement {
            neurons: 10,
            overlap: 1.0,
            seed: 1,
        },
    )?;
    train_batch(&mut lp, &xs, &ys, cost, 0.0)?;
    let mut series = Vec::new();
    let mut spreads = Vec::new();
    for eta in [0.02, 0.005] {
        let mut net = lp.clone();
        let mut w = Vec::new();
        train_online(
            &mut net,
            &xs,
            &ys,
            cost,
            &Online {
                eta0: eta,
                tau: f64::INFINITY,
                epochs: 40,
                seed: 2,
            },
            |k, wt| {
                if k > 40_000 && k % 50 == 0 {
                    w.push(wt[1]);
                }
            },
        )?;
        let mean = w.iter().sum::<f64>() / w.len() as f64;
        spreads.push((w.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / w.len() as f64).sqrt());
        let (lo, hi) = (lp.weights[1] - 0.2, lp.weights[1] + 0.2);
        let bins = 40;
        let mut counts = vec![0usize; bins];
        for v in &w {
            let b = (((v - lo) / (hi - lo)) * bins as f64).floor();
            if b >= 0.0 && (b as usize) < bins {
                counts[b as usize] += 1;
            }
        }
        let pts = counts
            .iter()
            .enumerate()
            .map(|(b, c)| {
                (
                    lo + (b as f64 + 0.5) * (hi - lo) / bins as f64,
                    *c as f64 / w.len() as f64,
                )
            })
            .collect();
        series.push(Series {
            label: format!("eta = {eta}"),
            points: pts,
        });
    }
    series.push(Series {
        label: "LP optimum".into(),
        points: vec![(lp.weights[1], 0.0), (lp.weights[1], 0.3)],
    });
    let f = "uncertainty/online_stationary_histogram.svg";
    line_panels_svg(
        &dir.file(f)?,
        &[Panel {
            title: "Online training, fixed rate: weight w_1 after burn-in (seed App. E.2)".into(),
            x_label: "w_1".into(),
            y_label: "fraction of samples".into(),
            series,
        }],
        900,
        480,
    )?;
    report.figure(f, &format!("Stationary distribution of an output weight under online training with the bilinear cost (q = 0.9) at two fixed learning rates, around the LP optimum: the spread is {:.4} at eta = 0.02 and {:.4} at eta = 0.005 (ratio {:.2}; SGD theory: sqrt(4) = 2).", spreads[0], spreads[1], spreads[0] / spreads[1]));
    Ok(vec![f.to_string()])
}
