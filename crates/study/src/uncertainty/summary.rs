//! The uncertainty study's summary (`amb uncertainty identify --json`, the report's JSON).

use super::{median_max, ErrorBound, StudyOptions, StudyResult};
use crate::design::DesignModel;
use serde::Serialize;

/// The median and the largest of a per-frequency quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MedianMax {
    /// Median over the grid.
    pub median: f64,
    /// Largest over the grid.
    pub max: f64,
}

/// Held-out coverage, tightness and W_delta excess of one error form (JSON).
#[derive(Debug, Clone, Serialize)]
pub struct FormSummary {
    /// Coverage of the raw 0.95 network on the held-out runs.
    pub raw_coverage_held_out: f64,
    /// Coverage of the bound on the held-out runs.
    pub coverage_held_out: f64,
    /// The bound over the largest held-out run per frequency (dB).
    pub bound_over_runs_db: MedianMax,
    /// Fraction of grid frequencies where the bound covers the exact model error (`null` for
    /// logs, where it is not known).
    pub truth_coverage: Option<f64>,
    /// Smallest margin of the bound over the exact error (dB; negative where it misses;
    /// `null` for logs).
    pub truth_min_margin_db: Option<f64>,
    /// Mean W_delta excess over the bound on the check grid (dB).
    pub mean_excess_db: f64,
    /// Largest W_delta excess over the bound on the check grid (dB).
    pub max_excess_db: f64,
    /// Whether W_delta meets mean <= 2 dB and max <= 6 dB.
    pub meets_excess_target: bool,
    /// Order of the W_delta returned (its state dimension).
    pub order: usize,
    /// Points of the check grid the excess is measured on.
    pub check_points: usize,
    /// The conformal calibration, if any.
    pub calibration: Option<uncertainty::cin::Calibration>,
}

impl From<&ErrorBound> for FormSummary {
    fn from(b: &ErrorBound) -> Self {
        let (median, max) = median_max(&b.bound_over_runs_db());
        FormSummary {
            raw_coverage_held_out: b.raw_coverage,
            coverage_held_out: b.coverage,
            bound_over_runs_db: MedianMax { median, max },
            truth_coverage: b.truth_coverage(),
            truth_min_margin_db: b.truth_margin_db().map(|m| m.into_iter().fold(f64::INFINITY, f64::min)),
            mean_excess_db: b.fit.mean_excess_db,
            max_excess_db: b.fit.max_excess_db,
            meets_excess_target: b.fit.meets_target,
            order: b.fit.weight.order(),
            check_points: b.fit.check_points,
            calibration: b.model.calibration().cloned(),
        }
    }
}

/// The study's summary (JSON).
#[derive(Debug, Clone, Serialize)]
pub struct StudySummary {
    /// Design model.
    pub model: DesignModel,
    /// Runs.
    pub runs: usize,
    /// Training runs.
    pub train_runs: usize,
    /// Grid frequencies.
    pub frequencies: usize,
    /// Bound quantile.
    pub quantile: f64,
    /// Whether the bounds are calibrated.
    pub calibrated: bool,
    /// What the bounds are computed from.
    pub estimator: super::BoundEstimator,
    /// Additive error.
    pub additive: FormSummary,
    /// Multiplicative error.
    pub multiplicative: FormSummary,
}

impl StudySummary {
    /// The summary of `r` made with `opt`.
    pub fn new(r: &StudyResult, opt: &StudyOptions) -> Self {
        StudySummary {
            model: opt.model,
            runs: opt.runs,
            train_runs: r.train_runs,
            frequencies: r.freqs.len(),
            quantile: opt.quantile,
            calibrated: r.calibrated,
            estimator: opt.estimator,
            additive: (&r.additive).into(),
            multiplicative: (&r.multiplicative).into(),
        }
    }
}

/// One speed of the study over speed (JSON).
#[derive(Debug, Clone, Serialize)]
pub struct SpeedSliceSummary {
    /// Speed (rpm).
    pub rpm: f64,
    /// Grid frequencies at this speed.
    pub frequencies: usize,
    /// Additive error: the surface's slice at this speed, its W_delta.
    pub additive: FormSummary,
    /// Multiplicative error.
    pub multiplicative: FormSummary,
}

/// The study over speed's summary (JSON).
#[derive(Debug, Clone, Serialize)]
pub struct SpeedStudySummary {
    /// Design model.
    pub model: DesignModel,
    /// Runs per speed.
    pub runs: usize,
    /// Training runs per speed.
    pub train_runs: usize,
    /// Bound quantile.
    pub quantile: f64,
    /// What the bound is computed from.
    pub estimator: super::BoundEstimator,
    /// Per speed, ascending.
    pub speeds: Vec<SpeedSliceSummary>,
    /// The single-speed study at the design speed, when it is on the grid.
    pub single_speed: Option<StudySummary>,
    /// The design speed's slice against the single-speed bound (dB), when it is on the grid.
    pub design_speed_agreement: Option<super::speeds::SliceAgreement>,
}

impl SpeedStudySummary {
    /// The summary of `r` made with `opt`.
    pub fn new(r: &super::speeds::SpeedStudyResult, opt: &StudyOptions) -> Self {
        SpeedStudySummary {
            model: opt.model,
            runs: opt.runs,
            train_runs: r.train_runs,
            quantile: opt.quantile,
            estimator: opt.estimator,
            speeds: r
                .slices
                .iter()
                .map(|s| SpeedSliceSummary {
                    rpm: s.rpm,
                    frequencies: s.freqs.len(),
                    additive: (&s.additive).into(),
                    multiplicative: (&s.multiplicative).into(),
                })
                .collect(),
            single_speed: r.single.as_ref().map(|s| StudySummary::new(s, opt)),
            design_speed_agreement: r.agreement,
        }
    }
}
