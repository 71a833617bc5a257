//! Bounds over speed (the Ch. 6 analogue of the seed's Fig. 6.2): the identification experiment
//! repeated at every speed of a grid (the seed's PID in the loop, or any controller, e.g. a
//! speed-scheduled one for the updated identification of seed Figs. 6.18-6.21,
//! [`run_speed_study_in_loop`]; the same noise streams at every speed), the model error at each
//! speed against the design model at that speed (the analytic and FE models with their gyroscopic
//! term at that speed; the SysId model, which has no speed term, is the one identified at the
//! design speed, so its slices bound the error against one model at every speed), one CIN over
//! `(log10 f, speed)` for the whole grid, its bound surface, and a W_delta per speed fitted to the
//! surface's slice at that speed (for the LPV design).
//!
//! The CIN over (frequency, speed) is one residual CIN ([`super::residual_cin`]) with the
//! speed as its second input: at each grid speed the location `m(f)` of that speed's fitting
//! runs (it carries the bending-mode peaks, which move with speed); one pair of networks (0.95
//! and median) over `(log10 f, speed / top speed)` on the residuals of every speed's fitting
//! runs, pooled (the spread varies slowly over both); and each speed calibrated on its own
//! calibration runs, whole runs, Mondrian over frequency bands. The guarantee is per speed and
//! band, under runs exchangeable within the speed: the same as the location-scale surface's.
//! The surface used to pool the calibration scores over the speeds; run `k` has the same noise
//! streams at every speed, so pooled scores are not independent (see below). Between grid
//! speeds the surface is to be read linearly in dB (what an LPV design on the grid
//! interpolates); off the grid nothing was measured. Each slice is checked per speed
//! on its held-out runs and against the exact model error at that speed; at the rig's design
//! speed it is compared with the single-speed study ([`super::analyse`]) on the same runs
//! ([`SliceAgreement`]). Several design models' studies can share one set of runs
//! ([`run_speed_study_models`]).
//!
//! With `--estimator location-scale` ([`super::location_scale`]) each speed has the
//! single-speed location-scale bound of its own runs, calibrated on its own calibration runs
//! (per speed, per band, under runs exchangeable within the speed): one pooled calibration
//! was tried and undercovered at every speed, because run `k` has the same noise streams at
//! every speed and the pooled scores are not independent.
//!
//! The CIN surface's earlier pooled calibration (networks per speed on `log10 e`) shared that
//! dependence; its held-out coverage (0.9936-1.0 per speed, 40 runs) was held up by the
//! networks' conservatism, not by the independence the pooled guarantee assumes.
//!
//! One Gaussian network over `(log10 f, speed)` on `log10 e` itself (not the residual) was
//! tried first: 150 k-means-placed neurons cannot follow bending-mode peaks that move with
//! speed; its slices sat 14-34 dB above the largest held-out run (40 runs per speed, 11
//! speeds), and with 8-12 runs per speed on the FE model it overshot by five decades at a
//! mode, where no W_delta LP was feasible.

mod affine;
mod anchored;
mod covering;
mod surface;

pub use affine::{AffineWeightFile, SpeedAffineWeight, SpeedTightness};
pub use covering::CoveringWeight;

pub use surface::SPEED_LEVELS;

use super::location_scale::checked_calibration_runs;
use super::weight_max_order;
use super::{
    analyse, error_samples, exact_error, median_max, BoundEstimator, ErrorBound, ErrorSamples, IdentificationLoop,
    Measurements, MedianMax, StudyOptions, StudyResult,
};
use crate::context::Study;
use crate::design::sampled_model;
use crate::error::{Result, StudyError};
use surface::form_surface;
use synthesis::mixsyn::UncertaintyForm::{Additive, Multiplicative};

/// Largest number of speeds in a grid.
pub const MAX_SPEEDS: usize = 41;
/// The speeds `from, from + step, ...` up to `to` (rpm, inclusive within rounding); errors
/// name `option`.
pub fn speed_grid(option: &'static str, from: f64, to: f64, step: f64) -> Result<Vec<f64>> {
    if !(from.is_finite() && to.is_finite() && step.is_finite() && step > 0.0 && to >= from) {
        return Err(StudyError::invalid(
            option,
            format!("{from}:{to}:{step}"),
            "FROM:TO:STEP in rpm with FROM <= TO and STEP > 0",
        ));
    }
    let n = ((to - from) / step + 1e-9).floor() as usize + 1;
    if n > MAX_SPEEDS {
        return Err(StudyError::invalid(
            option,
            format!("{from}:{to}:{step} ({n} speeds)"),
            format!("at most {MAX_SPEEDS} speeds"),
        ));
    }
    Ok((0..n).map(|k| from + k as f64 * step).collect())
}

/// One speed's slice of the surface.
#[derive(Debug, Clone)]
pub struct SpeedSlice {
    /// Speed (rpm).
    pub rpm: f64,
    /// Frequency grid at this speed (Hz; without its rotor harmonics).
    pub freqs: Vec<f64>,
    /// Additive error and its slice of the surface.
    pub additive: ErrorBound,
    /// Multiplicative error and its slice of the surface.
    pub multiplicative: ErrorBound,
}

impl SpeedSlice {
    /// The `multiplicative` or the additive error and bound.
    pub fn form(&self, multiplicative: bool) -> &ErrorBound {
        if multiplicative {
            &self.multiplicative
        } else {
            &self.additive
        }
    }
}

/// The surface's slice at the design speed against the single-speed study on the same runs:
/// `|20 log10(slice / single)|` over the grid.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SliceAgreement {
    /// Speed (rpm).
    pub rpm: f64,
    /// Additive bound.
    pub additive_db: MedianMax,
    /// Multiplicative bound.
    pub multiplicative_db: MedianMax,
}

/// The study over speed.
#[derive(Debug, Clone)]
pub struct SpeedStudyResult {
    /// Slices, by ascending speed.
    pub slices: Vec<SpeedSlice>,
    /// Runs per speed that trained the surface (the rest are held out).
    pub train_runs: usize,
    /// The single-speed study at the design speed, when it is on the grid.
    pub single: Option<StudyResult>,
    /// The design speed's slice against it.
    pub agreement: Option<SliceAgreement>,
}

/// One speed's W_delta in a W_delta-over-speed file.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SpeedWeight<'a> {
    /// Speed (rpm).
    pub rpm: f64,
    /// W_delta fitted to that speed's slice.
    pub weight: &'a lti::StateSpace,
}

/// The W_delta-over-speed file (`amb uncertainty identify --speeds --out`, the report's
/// `uncertainty_speed/wdelta_*_speeds.json`): one W_delta per speed for the LPV design.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SpeedWeights<'a> {
    /// Error form (`additive` or `multiplicative`).
    pub form: &'static str,
    /// Design model.
    pub model: crate::DesignModel,
    /// Bound quantile.
    pub quantile: f64,
    /// What the bound was computed from.
    pub estimator: BoundEstimator,
    /// By ascending speed.
    pub speeds: Vec<SpeedWeight<'a>>,
}

impl<'a> SpeedWeights<'a> {
    /// The `multiplicative` (or additive) W_delta of every slice of `r`, made with `opt`.
    pub fn new(r: &'a SpeedStudyResult, opt: &StudyOptions, multiplicative: bool) -> Self {
        SpeedWeights {
            form: if multiplicative { "multiplicative" } else { "additive" },
            model: opt.model,
            quantile: opt.quantile,
            estimator: opt.estimator,
            speeds: r
                .slices
                .iter()
                .map(|s| SpeedWeight {
                    rpm: s.rpm,
                    weight: &s.form(multiplicative).fit.weight,
                })
                .collect(),
        }
    }
}

/// One speed's measurements and errors.
struct AtSpeed {
    rpm: f64,
    m: Measurements,
    e: ErrorSamples,
    truth: ErrorSamples,
}

/// The errors of one speed's measurements against `opt.model` (`at`: `study` at that speed).
fn errors_at(study: &Study, at: &Study, rpm: f64, m: Measurements, opt: &StudyOptions) -> Result<AtSpeed> {
    let g0d = sampled_model(at, &opt.model.electronics_model_at(study, at)?)?;
    let e = error_samples(&m, &g0d)?;
    let truth = exact_error(at, &m.freqs, &g0d)?;
    Ok(AtSpeed { rpm, m, e, truth })
}

impl SpeedStudyResult {
    /// Per speed, how far this study's bounds are from `earlier`'s on the same grid (`|dB|`
    /// median and max over the frequencies, additive and multiplicative): the bound change
    /// of an updated identification (seed Figs. 6.18-6.21). `None` when the speed grids or
    /// frequency grids differ.
    pub fn bound_change_db(&self, earlier: &SpeedStudyResult) -> Option<Vec<(f64, MedianMax, MedianMax)>> {
        if self.slices.len() != earlier.slices.len() {
            return None;
        }
        self.slices
            .iter()
            .zip(&earlier.slices)
            .map(|(a, b)| {
                (a.rpm == b.rpm && a.freqs == b.freqs).then(|| {
                    (
                        a.rpm,
                        db_gap(&a.additive.bound, &b.additive.bound),
                        db_gap(&a.multiplicative.bound, &b.multiplicative.bound),
                    )
                })
            })
            .collect()
    }
}

fn db_gap(a: &[f64], b: &[f64]) -> MedianMax {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| (20.0 * (x / y).log10()).abs()).collect();
    let (median, max) = median_max(&d);
    MedianMax { median, max }
}

/// Measures at every speed of `speeds_rpm` with the seed's PID in the loop (`opt.runs` runs
/// each; `progress` once per run), trains the surface for both error forms, and compares the
/// design speed's slice with the single-speed study.
pub fn run_speed_study(
    study: &Study,
    opt: &StudyOptions,
    speeds_rpm: &[f64],
    progress: &(dyn Fn() + Sync),
) -> Result<SpeedStudyResult> {
    run_speed_study_in_loop(study, opt, speeds_rpm, &IdentificationLoop::seed(), progress)
}

/// [`run_speed_study`] with `lp` in the loop of every identification run.
pub fn run_speed_study_in_loop(
    study: &Study,
    opt: &StudyOptions,
    speeds_rpm: &[f64],
    lp: &IdentificationLoop,
    progress: &(dyn Fn() + Sync),
) -> Result<SpeedStudyResult> {
    let mut r = run_speed_study_models(study, std::slice::from_ref(opt), speeds_rpm, lp, progress)?;
    r.pop()
        .ok_or_else(|| StudyError::invalid("options", "none", "one set of study options"))
}

/// [`run_speed_study_in_loop`] for several option sets (e.g. one per design model) on one
/// set of identification runs: the runs are made once (they depend on the loop and the run
/// count only, which every option set must share) and each set's errors and bounds are
/// formed from them. One result per option set, in order.
pub fn run_speed_study_models(
    study: &Study,
    opts: &[StudyOptions],
    speeds_rpm: &[f64],
    lp: &IdentificationLoop,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SpeedStudyResult>> {
    let Some(first) = opts.first() else {
        return Err(StudyError::invalid(
            "options",
            "none",
            "at least one set of study options",
        ));
    };
    for opt in opts {
        check_options(opt, speeds_rpm)?;
        if opt.runs != first.runs {
            return Err(StudyError::invalid(
                "runs",
                opt.runs,
                format!("the runs of the first option set ({}): the runs are shared", first.runs),
            ));
        }
    }
    let measured = speeds_rpm
        .iter()
        .map(|&rpm| {
            let at = study.at_speed("speeds", rpm)?;
            let m = lp.measure(&at, first.runs, progress)?;
            Ok((rpm, m))
        })
        .collect::<Result<Vec<_>>>()?;
    opts.iter()
        .map(|opt| {
            let at = measured
                .iter()
                .map(|(rpm, m)| errors_at(study, &study.at_speed("speeds", *rpm)?, *rpm, m.clone(), opt))
                .collect::<Result<Vec<_>>>()?;
            surface_study(study, opt, at)
        })
        .collect()
}

/// Validates `opt` for a study at `speeds_rpm` before any run is made.
fn check_options(opt: &StudyOptions, speeds_rpm: &[f64]) -> Result<()> {
    opt.validate()?;
    if speeds_rpm.len() < 2 || speeds_rpm.len() > MAX_SPEEDS || speeds_rpm.windows(2).any(|w| w[1] <= w[0]) {
        return Err(StudyError::invalid(
            "speeds",
            format!("{} speeds", speeds_rpm.len()),
            format!("2..={MAX_SPEEDS} ascending speeds (one speed: leave --speeds out)"),
        ));
    }
    // The surface is always calibrated: checked before any run is made.
    let train_runs = opt.runs - opt.runs / 4;
    // Both estimators calibrate each speed on its own whole runs.
    for &rpm in speeds_rpm {
        checked_calibration_runs(opt, super::grid(rpm).len(), train_runs)?;
    }
    Ok(())
}

/// The surface of one option set from its errors at every speed, and the design speed's
/// slice against the single-speed study.
fn surface_study(study: &Study, opt: &StudyOptions, at: Vec<AtSpeed>) -> Result<SpeedStudyResult> {
    let train_runs = opt.runs - opt.runs / 4;
    let design = study.config().rig.design_speed_rpm;
    let (add_top, mul_top) = (weight_max_order(Additive), weight_max_order(Multiplicative));
    let (add, mul) = rayon::join(
        || form_surface(&at, train_runs, opt, &|e| &e.additive, add_top),
        || form_surface(&at, train_runs, opt, &|e| &e.multiplicative, mul_top),
    );
    let (add, mul) = (add?, mul?);
    let k = at.iter().position(|a| (a.rpm - design).abs() < 1e-6);
    // `study` is at the design speed: the slice's study is the same configuration, and
    // `study` has the identified model already.
    let single = k.map(|k| analyse(study, &at[k].m, opt)).transpose()?;
    let agreement = k.zip(single.as_ref()).map(|(k, s)| SliceAgreement {
        rpm: design,
        additive_db: db_gap(&add[k].bound, &s.additive.bound),
        multiplicative_db: db_gap(&mul[k].bound, &s.multiplicative.bound),
    });
    let slices = at
        .into_iter()
        .zip(add.into_iter().zip(mul))
        .map(|(a, (additive, multiplicative))| SpeedSlice {
            rpm: a.rpm,
            freqs: a.m.freqs,
            additive,
            multiplicative,
        })
        .collect();
    Ok(SpeedStudyResult {
        slices,
        train_runs,
        single,
        agreement,
    })
}

#[cfg(test)]
mod tests {
    use super::{run_speed_study_models, speed_grid, MAX_SPEEDS};
    use crate::uncertainty::{report_options, IdentificationLoop, StudyOptions};
    use crate::{DesignModel, RigConfig, Study};

    #[test]
    fn option_sets_that_cannot_share_the_runs_are_refused_before_any_run() {
        let study = Study::new(RigConfig::load(None).unwrap());
        let fe = report_options(DesignModel::Fe);
        let other = StudyOptions {
            runs: fe.runs + 4,
            ..report_options(DesignModel::SysId)
        };
        let lp = IdentificationLoop::seed();
        let e = run_speed_study_models(&study, &[fe, other], &[0.0, 6000.0], &lp, &|| panic!("a run was made"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("runs"), "{e}");
        let e = run_speed_study_models(&study, &[], &[0.0, 6000.0], &lp, &|| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains("options"), "{e}");
    }

    #[test]
    fn the_grid_holds_both_ends_and_refuses_what_is_not_a_grid() {
        let g = speed_grid("speeds", 0.0, 10_000.0, 1000.0).unwrap();
        assert_eq!(g.len(), 11);
        assert_eq!((g[0], g[10]), (0.0, 10_000.0));
        // An end that is not on a step is left out, never exceeded.
        assert_eq!(
            speed_grid("speeds", 0.0, 2500.0, 1000.0).unwrap(),
            vec![0.0, 1000.0, 2000.0]
        );
        assert_eq!(speed_grid("speeds", 6000.0, 6000.0, 1.0).unwrap(), vec![6000.0]);
        for (from, to, step) in [
            (0.0, 1000.0, 0.0),
            (0.0, 1000.0, -1.0),
            (2000.0, 1000.0, 100.0),
            (f64::NAN, 1000.0, 100.0),
            (0.0, f64::INFINITY, 100.0),
            (0.0, 10_000.0, 10_000.0 / MAX_SPEEDS as f64),
        ] {
            let e = speed_grid("--speeds", from, to, step).unwrap_err().to_string();
            assert!(e.contains("--speeds"), "{from}:{to}:{step}: {e}");
        }
    }
}
