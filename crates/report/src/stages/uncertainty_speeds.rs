//! Stage 5b: the uncertainty identification over speed (the Ch. 6 analogue of the seed's
//! Fig. 6.2): the location-scale bound at 0, 1, ..., 10 krpm, each speed calibrated on its
//! own runs, the bound surface, a W_delta per speed for the LPV design, and the design
//! speed's slice against the single-speed study on the same runs.

use crate::error::Result;
use crate::speed_figures::speed_plots;
use crate::stage::{Stage, StageContext};
use study::uncertainty::speeds::{run_speed_study, SpeedWeights};
use study::uncertainty::{median_max, report_options, BoundEstimator, ErrorBound, SpeedStudySummary, StudyOptions};
use study::DesignModel;

/// The stage.
pub struct UncertaintySpeeds;

/// Runs per speed: 18 train (11 calibrate: 999 scores of one speed's grid; 7 fit), 6 are
/// held out: the fewest the location-scale bound at 0.999 accepts.
pub const SPEED_RUNS: usize = 24;
/// The speed grid (rpm): 0, 1000, ..., 10 000.
pub const SPEED_GRID: (f64, f64, f64) = (0.0, 10_000.0, 1000.0);

/// The options of the stage's study.
pub fn speed_options() -> StudyOptions {
    StudyOptions {
        runs: SPEED_RUNS,
        estimator: BoundEstimator::LocationScale,
        ..report_options(DesignModel::Analytic)
    }
}

/// One table cell per form: coverage, bound over runs, exact error, W_delta.
fn cells(b: &ErrorBound) -> [String; 4] {
    let (median, max) = median_max(&b.bound_over_runs_db());
    [
        format!("{:.4}", b.coverage),
        format!("{median:.2} / {max:.2}"),
        b.truth_coverage().map_or("-".into(), |c| format!("{:.1}%", 100.0 * c)),
        format!(
            "{}, {:.2} / {:.2}{}",
            b.fit.weight.order(),
            b.fit.mean_excess_db,
            b.fit.max_excess_db,
            if b.fit.meets_target { "" } else { " (misses)" }
        ),
    ]
}

impl Stage for UncertaintySpeeds {
    fn name(&self) -> &'static str {
        "uncertainty_speeds"
    }

    fn title(&self) -> &'static str {
        "uncertainty identification over speed"
    }

    fn run(&self, cx: &mut StageContext<'_>) -> Result<serde_json::Value> {
        let opt = speed_options();
        let (from, to, step) = SPEED_GRID;
        let speeds = study::uncertainty::speeds::speed_grid("speed grid", from, to, step)?;
        cx.progress
            .begin("identification runs over speed", SPEED_RUNS * speeds.len());
        let progress = cx.progress;
        let r = run_speed_study(cx.study, &opt, &speeds, &|| progress.tick())?;
        let folder = cx.dir.folder("uncertainty_speed")?;
        for f in speed_plots(&folder, &r)? {
            cx.dir.record(&format!("uncertainty_speed/{f}"));
        }
        for multiplicative in [false, true] {
            let file = SpeedWeights::new(&r, &opt, multiplicative);
            cx.dir.write(
                &format!("uncertainty_speed/wdelta_{}_speeds.json", file.form),
                serde_json::to_string_pretty(&file)?.as_bytes(),
            )?;
        }
        let page = &mut *cx.page;
        page.heading("5b. Uncertainty identification over speed (Ch. 6 analogue of seed Fig. 6.2)");
        page.para(&format!(
            "The identification experiment of Sec. 5 repeated at {} speeds ({from:.0} to {to:.0} rpm, {SPEED_RUNS} \
             runs each, the last quarter held out) against the analytic model at each speed (its gyroscopic term \
             at that speed). The bound is the location-scale estimator (per grid frequency the mean and spread of \
             log e over the fitting runs, normalised split-conformal calibration on whole runs), each speed \
             calibrated on its own calibration runs: run k has the same noise streams at every speed, so scores \
             pooled over speeds are not independent (one pooled calibration was measured to undercover, 0.991-0.997 \
             at every speed with 40 runs). The guarantee is per speed, per frequency band, under runs exchangeable \
             within the speed. A W_delta is fitted to each speed's slice for the LPV design \
             (uncertainty_speed/wdelta_*_speeds.json).",
            speeds.len()
        ));
        let rows: Vec<Vec<String>> = r
            .slices
            .iter()
            .map(|s| {
                let mut row = vec![format!("{:.0}", s.rpm)];
                row.extend(cells(&s.additive));
                row.extend(cells(&s.multiplicative));
                row
            })
            .collect();
        page.table(
            "Bounds over speed, additive then multiplicative: held-out coverage, bound over the largest held-out \
             run (median / max, dB), exact error covered (fraction of grid), W_delta order and excess over the \
             bound (mean / max, dB; target 2 / 6)",
            &[
                "rpm",
                "add. coverage",
                "add. over runs",
                "add. exact",
                "add. W_delta",
                "mult. coverage",
                "mult. over runs",
                "mult. exact",
                "mult. W_delta",
            ],
            &rows,
        );
        page.figure(
            "uncertainty_speed/additive_bound_surface.svg",
            "The calibrated 99.9% bound of the additive error, one curve per speed (the Fig. 6.2 analogue).",
        );
        page.figure(
            "uncertainty_speed/additive_wdelta_over_speed.svg",
            "The additive W_delta fitted to each speed's slice.",
        );
        if let Some(a) = &r.agreement {
            page.para(&format!(
                "At the design speed ({:.0} rpm) the slice is the single-speed study on the same runs (the same \
                 estimator and calibration runs): {:.2} dB (max) apart additive, {:.2} dB multiplicative.",
                a.rpm, a.additive_db.max, a.multiplicative_db.max
            ));
        }
        Ok(serde_json::to_value(SpeedStudySummary::new(&r, &opt))?)
    }
}
