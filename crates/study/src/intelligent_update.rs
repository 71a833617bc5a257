//! The updated uncertainty identification (seed Sec. 5.4, Figs. 5.23-5.27): the
//! identification experiment repeated with the intelligent controller in the loop instead of
//! the PID, the bound (the seed's CIN, or location and scale per grid frequency) and W_delta
//! re-estimated from those runs alone (the previous bound is not used: no leakage), the
//! controller redesigned, until the bound moves less than
//! [`BOUND_TOLERANCE_DB`] at every grid frequency or [`MAX_UPDATES`] updates were made.
//!
//! The loop stops early when the controller in the loop is not stable on the rig's sampled
//! linearisation at the design speed (the experiment would not levitate).

use crate::context::Study;
use crate::controller::ControllerSpec;
use crate::design::DesignModel;
use crate::error::{Result, StudyError};
use crate::experiments::{run_sweep, seed_sweep, ID_EXCITATION_A, UPDATE_EXCITATION_A};
use crate::intelligent::{design, DesignWeight, IntelligentDesign, IntelligentSummary};
use crate::uncertainty::{analyse, measure_excited, report_options, BoundEstimator, ErrorBound, StudyOptions};
use serde::Serialize;

/// Largest number of updates (seed: the identification was repeated until the bound settled).
pub const MAX_UPDATES: usize = 3;
/// The bound has settled when it moves less than this at every grid frequency (dB).
pub const BOUND_TOLERANCE_DB: f64 = 1.0;

/// Largest excitation amplitude of the update runs (A): under the rig's 1.61 A bias current,
/// so the linearisation the error is measured against still holds.
pub const MAX_UPDATE_EXCITATION_A: f64 = 1.0;

/// What the update loop runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdatePlan {
    /// Design model.
    pub model: DesignModel,
    /// What every iteration's bound is computed from.
    pub estimator: BoundEstimator,
    /// Updates after the first design (`0..=MAX_UPDATES`).
    pub updates: usize,
    /// Sweep every design stable on the rig 0-10 krpm for its mean SSE.
    pub sweep: bool,
    /// Excitation amplitude of the runs with an intelligent controller in the loop (A,
    /// `(0, MAX_UPDATE_EXCITATION_A]`); the first design's runs with the PID use the
    /// identification experiment's [`ID_EXCITATION_A`].
    pub excitation_a: f64,
}

impl UpdatePlan {
    /// [`MAX_UPDATES`] updates on `model` with `estimator`, swept, at [`UPDATE_EXCITATION_A`].
    pub fn new(model: DesignModel, estimator: BoundEstimator) -> Self {
        UpdatePlan {
            model,
            estimator,
            updates: MAX_UPDATES,
            sweep: true,
            excitation_a: UPDATE_EXCITATION_A,
        }
    }
}

/// One row of the update table (iteration 0: the first design, from the PID's data).
#[derive(Debug, Clone, Serialize)]
pub struct UpdateRow {
    /// Iteration (0: PID data).
    pub iteration: usize,
    /// The controller in the loop during the identification runs.
    pub identified_with: String,
    /// Design gamma.
    pub gamma: f64,
    /// `||W_delta K S||_inf` on the design model.
    pub small_gain_norm: f64,
    /// W_delta order.
    pub wdelta_order: usize,
    /// Largest change of the bound against the previous iteration's over the grid (dB).
    pub bound_change_db: Option<f64>,
    /// Stable on the rig at every test speed.
    pub stable_on_rig: bool,
    /// Worst output-sensitivity peak over the stable test speeds (dB).
    pub worst_sensitivity_db: Option<f64>,
    /// Mean SSE per cycle over the 0-10 krpm sweep (um^2), when swept.
    pub mean_sse_um2: Option<f64>,
}

/// Why the updates stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UpdateStop {
    /// The bound moved less than [`BOUND_TOLERANCE_DB`] everywhere.
    Settled,
    /// The iteration limit was reached.
    IterationLimit,
    /// The last controller is unstable on the rig at the design speed.
    UnstableInLoop,
}

impl std::fmt::Display for UpdateStop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            UpdateStop::Settled => "the bound settled",
            UpdateStop::IterationLimit => "iteration limit reached",
            UpdateStop::UnstableInLoop => "the last controller is unstable on the rig at the design speed",
        })
    }
}

/// The updates' results.
#[derive(Debug, Clone)]
pub struct Update {
    /// One row per iteration.
    pub rows: Vec<UpdateRow>,
    /// Why it stopped.
    pub stop: UpdateStop,
    /// The last design.
    pub last: IntelligentDesign,
}

/// Largest `|20 log10(b / prev)|` over the grid (dB).
pub fn bound_change_db(b: &[f64], prev: &[f64]) -> f64 {
    b.iter()
        .zip(prev)
        .map(|(x, y)| (20.0 * (x / y).log10()).abs())
        .fold(0.0, f64::max)
}

/// Runs the first design on the PID's data and up to `plan.updates` (<= [`MAX_UPDATES`])
/// updates on `plan.model`, every bound by `plan.estimator` on the report's run count; with
/// `plan.sweep`, every design stable on the rig everywhere is swept 0-10 krpm for its mean
/// SSE. `progress(label)` when a step starts, `tick` per run or speed.
pub fn update(
    study: &Study,
    plan: &UpdatePlan,
    progress: &dyn Fn(&str, usize),
    tick: &(dyn Fn() + Sync),
) -> Result<Update> {
    let UpdatePlan {
        model,
        estimator,
        updates,
        sweep,
        excitation_a,
    } = *plan;
    if updates > MAX_UPDATES {
        return Err(StudyError::invalid("iterations", updates, format!("0..={MAX_UPDATES}")));
    }
    if !(excitation_a > 0.0 && excitation_a <= MAX_UPDATE_EXCITATION_A) {
        return Err(StudyError::invalid(
            "excitation-a",
            excitation_a,
            format!("(0, {MAX_UPDATE_EXCITATION_A}] A"),
        ));
    }
    let opt = StudyOptions {
        estimator,
        ..report_options(model)
    };
    opt.validate()?;
    let mut controller = ControllerSpec::SeedPid;
    let mut in_loop = "seed PID".to_string();
    let mut rows = Vec::new();
    let mut previous: Option<(ErrorBound, IntelligentDesign)> = None;
    let mut stop = UpdateStop::IterationLimit;
    for iteration in 0..=updates {
        if let Some((_, d)) = &previous {
            if d.design.design_loop.spectral_radius >= 1.0 {
                stop = UpdateStop::UnstableInLoop;
                break;
            }
        }
        progress(&format!("identification runs, iteration {iteration}"), opt.runs);
        let a = if iteration == 0 { ID_EXCITATION_A } else { excitation_a };
        let m = measure_excited(study, &controller, opt.runs, a, tick)?;
        let bound = analyse(study, &m, &opt)?.additive;
        let d = design(study, model, &DesignWeight::from_bound(&bound))?;
        let change = previous.as_ref().map(|(b, _)| bound_change_db(&bound.bound, &b.bound));
        let s = IntelligentSummary::from(&d);
        let k = ControllerSpec::StateSpace(Box::new(d.design.realized.discrete.clone()));
        let mean_sse_um2 = if sweep && s.stable_on_rig {
            let cfg = study.config();
            let spec = seed_sweep(cfg, study.plant()?, 0.0)?;
            progress(&format!("sweep, iteration {iteration}"), spec.speeds_rpm.len());
            let pts = run_sweep(cfg, study.plant()?, &k, &spec, tick)?;
            let v: Vec<f64> = pts.iter().filter_map(|p| p.sse_sum).collect();
            (!v.is_empty()).then(|| 1e12 * v.iter().sum::<f64>() / v.len() as f64)
        } else {
            None
        };
        rows.push(UpdateRow {
            iteration,
            identified_with: in_loop.clone(),
            gamma: s.gamma,
            small_gain_norm: s.robust_stability.norm,
            wdelta_order: d.wdelta.order(),
            bound_change_db: change,
            stable_on_rig: s.stable_on_rig,
            worst_sensitivity_db: s.worst_sensitivity_db,
            mean_sse_um2,
        });
        controller = k;
        in_loop = format!("intelligent controller of iteration {iteration}");
        previous = Some((bound, d));
        if change.is_some_and(|c| c < BOUND_TOLERANCE_DB) {
            stop = UpdateStop::Settled;
            break;
        }
    }
    let (_, last) = previous.ok_or_else(|| StudyError::Experiment {
        what: "updated uncertainty identification".into(),
        reason: "no iteration ran".into(),
    })?;
    Ok(Update { rows, stop, last })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_change_is_the_largest_move_in_either_direction() {
        // 2x up at one point (+6.02 dB), 1/4 at another (-12.04 dB): the change is 12.04 dB.
        let c = bound_change_db(&[2.0, 1.0, 0.25], &[1.0, 1.0, 1.0]);
        assert!((c - 40.0 * 2f64.log10()).abs() < 1e-12, "{c}");
        assert_eq!(bound_change_db(&[3.0; 4], &[3.0; 4]), 0.0);
    }
}
