//! Stage 5: intelligent uncertainty identification (seed Ch. 4, Figs. 4.3-4.5, 5.1, Table
//! 4.1), and the CIN's claims on synthetic data.

use crate::error::Result;
use crate::figures::uncertainty_plots;
use crate::plot::{line_panels_svg, Panel, Series};
use crate::stage::{Stage, StageContext};
use study::experiments::{ID_DURATION_S, ID_EXCITATION_A};
use study::uncertainty::time_domain::{run_time_domain, TimeDomainOptions};
use study::uncertainty::{
    all_models_and_location_scale, report_options, ErrorBound, FormSummary, StudySummary, REPORT_RUNS,
};
use study::DesignModel;

/// The stage.
pub struct Uncertainty;

const TABLE_4_1_HEADER: [&str; 10] = [
    "error",
    "training samples",
    "calibration samples / bands",
    "conformal correction",
    "held-out coverage, raw 0.95 network",
    "held-out coverage, calibrated",
    "bound over largest held-out run, median / max (dB)",
    "covers the exact error (fraction of grid)",
    "W_delta order",
    "W_delta excess mean / max (dB)",
];

fn row(name: &str, training: usize, b: &ErrorBound) -> Vec<String> {
    let f = FormSummary::from(b);
    let c = f.calibration.as_ref();
    vec![
        name.to_string(),
        training.to_string(),
        c.map_or("-".into(), |c| format!("{} / {}", c.samples, c.bands.len().max(1))),
        c.map_or("-".into(), |c| {
            if c.bands.is_empty() {
                format!("{:.3}", c.correction)
            } else {
                let lo = c.bands.iter().map(|b| b.correction).fold(f64::INFINITY, f64::min);
                let hi = c.bands.iter().map(|b| b.correction).fold(f64::NEG_INFINITY, f64::max);
                format!("{lo:.3} - {hi:.3}")
            }
        }),
        format!("{:.4}", f.raw_coverage_held_out),
        format!("{:.4}", f.coverage_held_out),
        format!("{:.2} / {:.2}", f.bound_over_runs_db.median, f.bound_over_runs_db.max),
        f.truth_coverage.map_or("-".into(), |c| format!("{c:.3}")),
        format!("{}", f.order),
        format!(
            "{:.2} / {:.2}{}",
            f.mean_excess_db,
            f.max_excess_db,
            if f.meets_excess_target { "" } else { " (misses 2 / 6)" }
        ),
    ]
}

impl Stage for Uncertainty {
    fn name(&self) -> &'static str {
        "uncertainty"
    }

    fn title(&self) -> &'static str {
        "uncertainty identification"
    }

    fn run(&self, cx: &mut StageContext<'_>) -> Result<serde_json::Value> {
        synthetic(cx)?;
        let study = cx.study;
        let cfg = study.config();
        cx.progress.begin("uncertainty identification runs", REPORT_RUNS);
        let progress = cx.progress;
        let (results, quality, location_scale) = all_models_and_location_scale(study, true, &|| progress.tick())?;
        let (_, r) = &results[0];
        let folder = cx.dir.folder("uncertainty")?;
        for f in uncertainty_plots(&folder, r)? {
            cx.dir.record(&format!("uncertainty/{f}"));
        }
        cx.dir.write(
            "uncertainty/wdelta_additive.json",
            serde_json::to_string_pretty(&r.additive.fit.weight)?.as_bytes(),
        )?;
        cx.dir.write(
            "uncertainty/wdelta_multiplicative.json",
            serde_json::to_string_pretty(&r.multiplicative.fit.weight)?.as_bytes(),
        )?;
        // The report's 40 runs always allow whole-run calibration (the point-split CIN is the
        // fallback for fewer runs, which the report never uses).
        let fit_runs = r.additive.model.whole_run_split().map_or(r.train_runs, |(fit, _)| fit);
        let page = &mut *cx.page;
        page.heading("5. Intelligent uncertainty identification (seed Ch. 4, Figs. 4.3-4.5, 5.1, Table 4.1)");
        page.para(&format!(
            "The identification experiment (seed PID at {} rpm, +-{ID_EXCITATION_A} A uniform excitation, \
             {ID_DURATION_S} s) was repeated {REPORT_RUNS} times with independent noise. From each run the plant's \
             frequency response was estimated at {} frequencies (5 Hz - 1 kHz, without the bins within {} Hz of the \
             first three rotor harmonics) by the closed-loop cross-spectral ratio G = S_yr S_ur^-1, which the \
             feedback does not bias, after removing the synchronous response (least-squares sinusoids at the three \
             harmonics over the whole record) and each Welch segment's linear trend (the bias currents and static \
             offsets would otherwise leak into the lowest bins through the window's side lobes), and compared with \
             the analytic design model with its nominal electronics (amplifier, anti-alias filter: the plant the \
             controllers are designed on) sampled at the rig's rate with its computation delay: additive error \
             sigma_max(G - G0) and multiplicative sigma_max((G - G0) G0^-1). Of {} training runs, the first {} give the error's location \
             (the mean of log10 e per grid frequency, which carries the narrow bending-mode peaks) and train a CIN \
             on the residual about it (one Gaussian RBF neuron per three grid frequencies on log10 f, the 0.95 \
             quantile and the median with the bilinear cost, LP); the other {} calibrate it, whole runs, by \
             normalised split-conformal prediction to 0.999, with Mondrian bands over frequency when the \
             calibration samples allow more than one (each band needs 999); the remaining {} runs check the coverage. In simulation the exact model error is known (the rig's sampled linearisation against the same \
             sampled model): the bound is checked against it at every grid frequency. W_delta is fitted at the \
             lowest order (up to 16 additive, 24 multiplicative) whose excess over the bound is at most 2 dB mean and 6 dB max on a grid ten \
             times finer than the fit grid (the bound interpolated linearly in dB over log f between measured \
             frequencies); where no order meets that, the tightest fit found is kept and the table says so.",
            cfg.rig.design_speed_rpm,
            r.freqs.len(),
            study::uncertainty::HARMONIC_GUARD_HZ,
            r.train_runs,
            fit_runs,
            r.train_runs - fit_runs,
            REPORT_RUNS - r.train_runs
        ));
        let training = r.train_runs * r.freqs.len();
        page.table(
            "Table 4.1 on the rig: intelligent uncertainty identification against the analytic model (bound 99.9%)",
            &TABLE_4_1_HEADER,
            &[
                row("analytic, additive", training, &r.additive),
                row("analytic, multiplicative", training, &r.multiplicative),
            ],
        );
        let rows: Vec<Vec<String>> = results[1..]
            .iter()
            .flat_map(|(m, o)| {
                [
                    row(&format!("{}, additive", m.label()), training, &o.additive),
                    row(&format!("{}, multiplicative", m.label()), training, &o.multiplicative),
                ]
            })
            .collect();
        page.table(
            "The same data against the FE and the identified design models",
            &TABLE_4_1_HEADER,
            &rows,
        );
        if let Some(ls) = &location_scale {
            page.table(
                "The same data, analytic model, with the location-scale bound (amb uncertainty identify --estimator \
                 location-scale: mean and scale per grid frequency, the scale the largest deviation of the frequency \
                 and its neighbours, calibrated on whole runs, raw bound m + 1.645 s: the CIN's location with a \
                 per-frequency scale in place of the network's spread)",
                &TABLE_4_1_HEADER,
                &[
                    row("analytic, additive, location-scale", training, &ls.additive),
                    row("analytic, multiplicative, location-scale", training, &ls.multiplicative),
                ],
            );
        }
        let pick = |f: fn(&study::uncertainty::FrfQuality) -> f64| {
            study::uncertainty::median_max(&quality.iter().map(f).collect::<Vec<_>>())
        };
        let (bias, spread) = (pick(|q| q.bias), pick(|q| q.spread));
        let worst = quality.iter().max_by(|a, b| a.bias.total_cmp(&b.bias));
        page.table(
            "The closed-loop FRF estimate the bound is trained on, against the rig's exact response (relative to \
             sigma_max of the exact G; bias of the mean over runs, RMS spread of one run)",
            &["quantity", "median over the grid", "largest", "at (Hz)"],
            &[
                vec![
                    "bias sigma_max(mean G_r - G) / sigma_max(G)".into(),
                    format!("{:.4}", bias.0),
                    format!("{:.4}", bias.1),
                    worst.map_or("-".into(), |q| format!("{:.1}", q.hz)),
                ],
                vec![
                    "spread RMS ||G_r - mean G_r||_F / sigma_max(G)".into(),
                    format!("{:.4}", spread.0),
                    format!("{:.4}", spread.1),
                    "-".into(),
                ],
            ],
        );
        page.figure(
            "uncertainty/additive_samples.svg",
            "Additive model error of the analytic model, one curve per run, the empirical 95% quantile over runs and \
             the calibrated 99.9% CIN bound, and the exact model error the simulation knows (seed Fig. 4.3).",
        );
        page.figure(
            "uncertainty/additive_wdelta.svg",
            "The 99.9% CIN bound of the additive error (seed Fig. 4.5) and the fitted W_delta.",
        );
        page.figure(
            "uncertainty/multiplicative_wdelta.svg",
            "Multiplicative error: CIN bound, fitted W_delta and the nominal W_delta of the mixed-sensitivity design \
             (reference/p1-amb-mixsyn.json, W3) (seed Fig. 5.1).",
        );
        page.para(
            "Reading: the analytic rigid-rotor model misses the levitated rotor's first bending pair (95.8 and \
             108 Hz at 6 krpm, either side of the 100 Hz rotor harmonic) entirely, so the error peaks there by some 40 dB above its floor; the nominal \
             W_delta (5% at low frequency, crossing 1 near 300 Hz) is far below the measured multiplicative error \
             at that mode, which is the seed's motivation for learning W_delta from data. The held-out coverage \
             column is the check of \
             the calibration: the 0.999 target against the raw 0.95 network's coverage. The bound-over-runs column \
             is the tightness: how far the bound sits above the largest of the held-out runs at each frequency \
             (its median meets the 2 dB aim; its maximum, at the few frequencies where the estimate is heavy-tailed \
             or the networks misfit the second bending peak, does not meet 4 dB).",
        );
        let mut summary = serde_json::to_value(StudySummary::new(r, &report_options(DesignModel::Analytic)))?;
        if let Some(ls) = &location_scale {
            let opt = study::uncertainty::StudyOptions {
                estimator: study::uncertainty::BoundEstimator::LocationScale,
                ..report_options(DesignModel::Analytic)
            };
            summary["location_scale"] = serde_json::to_value(StudySummary::new(ls, &opt))?;
        }
        summary["time_domain"] = time_domain(cx)?;
        cx.shared.uncertainty = Some(results);
        cx.shared.location_scale = location_scale
            .into_iter()
            .map(|ls| (DesignModel::Analytic, ls))
            .collect();
        Ok(summary)
    }
}

/// Runs of the time-domain comparison: 18 train the FRF route's bound (enough points to
/// calibrate it to 0.999), 6 are held out.
const TIME_DOMAIN_RUNS: usize = 24;

/// The seed's time-domain route (Sec. 4.4, Fig. 4.4) beside the FRF route on the same runs.
fn time_domain(cx: &mut StageContext<'_>) -> Result<serde_json::Value> {
    cx.progress.begin("time-domain route runs", TIME_DOMAIN_RUNS);
    let progress = cx.progress;
    let opt = TimeDomainOptions::new(DesignModel::Analytic, TIME_DOMAIN_RUNS);
    let r = run_time_domain(cx.study, &opt, &|| progress.tick())?;
    let folder = cx.dir.folder("uncertainty")?;
    let f = crate::figures::time_domain_plot(&folder, &r)?;
    cx.dir.record(&format!("uncertainty/{f}"));
    let (train, cal, held) = r.runs;
    let page = &mut *cx.page;
    page.para(&format!(
        "The seed's time-domain route (Sec. 4.4, Fig. 4.4) on {TIME_DOMAIN_RUNS} fresh identification runs: the \
         model-error signal e = y_rig - y_model, y_model the analytic design model (sampled, with its delay) in \
         closed loop with the seed PID on the run's excitation, rotor harmonics removed; per sensor channel a \
         non-recurrent Gaussian RBF network ({} neurons) from the measured e(t-1) and u(t-1) of every channel \
         ({} inputs) to e(t), at the 0.05 and 0.95 quantiles, calibrated by split conformal prediction on {cal} runs \
         that did not train it ({train} did) to a {} interval, and checked on {held} held-out runs. The FRF route \
         (the CIN above) is run on the same runs for comparison.",
        opt.neurons, r.inputs, opt.coverage
    ));
    let mut rows: Vec<Vec<String>> = r
        .channels
        .iter()
        .map(|c| {
            vec![
                format!("time domain, channel {}", c.channel),
                format!("{:.4} / {:.4}", c.raw_coverage, c.coverage),
                format!("{:.3} / {:.3}", c.mean_width_um, c.constant_band_um),
                format!("{:.3}", c.explained_variance),
                format!("{:.3}", c.error_rms_um),
                "-".into(),
            ]
        })
        .collect();
    rows.push(vec![
        "FRF route (additive, all channels)".into(),
        format!(
            "- / {:.4}{}",
            r.frf.coverage,
            if r.frf.calibrated { "" } else { " (uncalibrated)" }
        ),
        "-".into(),
        "-".into(),
        "-".into(),
        format!("{:.2} (time domain {:.2})", r.frf.seconds, r.seconds),
    ]);
    page.table(
        "The two routes on the same runs: held-out coverage, interval width against the best constant band that knows \
         the held-out data, the error variance the network predicts, and cost",
        &[
            "route",
            "held-out coverage raw / calibrated",
            "mean width / constant band (um)",
            "explained variance",
            "error RMS (um)",
            "time (s)",
        ],
        &rows,
    );
    page.figure(
        &format!("uncertainty/{f}"),
        "A held-out window of the model-error signal (channel 0) with the calibrated time-domain CIN bounds (seed \
         Fig. 4.4 analogue).",
    );
    page.para(&format!(
        "Which route feeds W_delta: {}. The time-domain bound is the tighter description of this experiment's \
         error (it predicts most of it from one step of history), but it is a one-step-ahead bound of a signal, not \
         a bound of the operator that robust stability needs.",
        r.feeds_wdelta
    ));
    Ok(serde_json::to_value(&r)?)
}

/// The CIN's convergence claims on synthetic data (study::cin_synthetic).
fn synthetic(cx: &mut StageContext<'_>) -> Result<()> {
    let s = study::cin_synthetic::run()?;
    let page = &mut *cx.page;
    page.subheading(
        "CINs on synthetic data with known quantiles (y = sin x + (0.1 + 0.1 x) eps, 5000 training points, 2e4 \
         fresh points)",
    );
    let rows: Vec<Vec<String>> = s
        .recovery
        .iter()
        .map(|r| {
            vec![
                format!("{}", r.quantile),
                if r.calibrated {
                    format!("0.95 network + normalised conformal to {}", r.quantile)
                } else {
                    "direct (LP)".into()
                },
                format!("{:.4}", r.raw_coverage),
                format!("{:.4}", r.coverage),
                format!("{:.4}", r.mae),
                format!("{:.3}", r.train_s),
            ]
        })
        .collect();
    page.table(
        "Quantile recovery (coverage on fresh data, raw network and final bound; MAE against the true quantile; \
         training time in this run). Reference: scikit-learn's gradient-boosting quantile regressor at 0.999 reaches \
         coverage 0.997, MAE 0.34 in about 0.3 s on this machine (benches/peers.py).",
        &["q", "method", "raw coverage", "coverage", "MAE", "train (s)"],
        &rows,
    );
    let mut series: Vec<Series> = s
        .histograms
        .iter()
        .map(|h| Series {
            label: format!("eta = {}", h.eta),
            points: h.bins.clone(),
        })
        .collect();
    series.push(Series {
        label: "LP optimum".into(),
        points: vec![(s.lp_weight, 0.0), (s.lp_weight, 0.3)],
    });
    let f = "uncertainty/online_stationary_histogram.svg";
    let panel = Panel {
        title: "Online training, fixed rate: weight w_1 after burn-in (seed App. E.2)".into(),
        x_label: "w_1".into(),
        log_x: false,
        y_label: "fraction of samples".into(),
        series,
    };
    line_panels_svg(&cx.dir.file(f)?, &[panel], 900, 480)?;
    let (a, b) = (s.histograms[0].spread, s.histograms[1].spread);
    cx.page.figure(
        f,
        &format!(
            "Stationary distribution of an output weight under online training with the bilinear cost (q = 0.9) at \
             two fixed learning rates, around the LP optimum: the spread is {a:.4} at eta = 0.02 and {b:.4} at eta = \
             0.005 (ratio {:.2}; SGD theory: sqrt(4) = 2).",
            a / b
        ),
    );
    Ok(())
}
