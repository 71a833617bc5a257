//! The uncertainty stage of `amb reproduce` (seed Ch. 4, Figs. 4.3, 4.5, 5.1, Table 4.1):
//! intelligent uncertainty identification on the rig against the analytic design model, 40
//! runs of the identification experiment, CIN bounds at 99.9% (conformally calibrated), and
//! the fitted W_delta against the nominal one.

use crate::config::RigConfig;
use crate::output::ReportDir;
use crate::report::Report;
use crate::reproduce::StageSummary;
use crate::uncertainty_commands::{study_json, study_plots};
use crate::uncertainty_study::{run_study, DesignModel, StudyOptions};
use anyhow::Result;

/// Runs of the identification experiment (30 train the CIN, 10 check its coverage).
pub const RUNS: usize = 40;

/// Runs the stage.
pub fn uncertainty_stage(cfg: &RigConfig, dir: &ReportDir, report: &mut Report) -> Result<StageSummary> {
    let opt = StudyOptions { model: DesignModel::Analytic, runs: RUNS, quantile: 0.999, order: 3, neurons: 12 };
    let r = run_study(cfg, &opt, &|| {})?;
    let folder = dir.file("uncertainty/.keep")?.parent().map(|p| p.to_path_buf()).unwrap_or_default();
    let files: Vec<String> = study_plots(&folder, "", &r)?.into_iter().map(|f| format!("uncertainty/{f}")).collect();
    dir.write("uncertainty/wdelta_additive.json", serde_json::to_string_pretty(&r.additive.fit.weight)?.as_bytes())?;
    dir.write("uncertainty/wdelta_multiplicative.json", serde_json::to_string_pretty(&r.multiplicative.fit.weight)?.as_bytes())?;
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
        &["error", "training samples", "calibration samples", "conformal correction", "held-out coverage, raw 0.95 network", "held-out coverage, calibrated", "W_delta order", "W_delta excess mean / max (dB)"],
        &[row("additive", &r.additive), row("multiplicative", &r.multiplicative)],
    );
    report.figure("uncertainty/additive_samples.svg", "Additive model error of the analytic model, one curve per run, the empirical 95% quantile over runs and the calibrated 99.9% CIN bound (seed Fig. 4.3).");
    report.figure("uncertainty/additive_wdelta.svg", "The 99.9% CIN bound of the additive error (seed Fig. 4.5) and the fitted W_delta.");
    report.figure("uncertainty/multiplicative_wdelta.svg", "Multiplicative error: CIN bound, fitted W_delta and the nominal W_delta of the mixed-sensitivity design (reference/p1-amb-mixsyn.json, W3) (seed Fig. 5.1).");
    report.para("Reading: the analytic rigid-rotor model misses the levitated rotor's first bending pair (92-100 Hz) entirely, so the error peaks there by some 40 dB above its floor; the nominal W_delta (5% at low frequency, crossing 1 near 300 Hz) is far below the measured multiplicative error at that mode, which is the seed's motivation for learning W_delta from data. The held-out coverage column is the check of the calibration: the 0.999 target against the raw 0.95 network's coverage.");
    let mut files = files;
    files.extend(["uncertainty/wdelta_additive.json".to_string(), "uncertainty/wdelta_multiplicative.json".to_string()]);
    Ok(StageSummary { name: "uncertainty".into(), files, figures: study_json(&r, &opt) })
}
