//! The intelligent gain-scheduled controller: seed Ch. 5's measured W_delta in Ch. 6's
//! schedule, on the FE model. The uncertainty identification is repeated over the speed
//! range (location-scale bounds, the tighter of the two estimators; seed's PID in the loop,
//! [`crate::uncertainty::speeds`]), one W_delta covering the bound at every speed is taken
//! ([`CoveringWeight`]), and the Ch. 5 interconnection with it is synthesised at
//! [`GRID_POINTS`] speeds and interpolated ([`crate::lpv_design`]). It is compared with the
//! Ch. 5 LTI intelligent controller designed at the design speed with that speed's own
//! W_delta (the seed's Ch. 5 design on the same runs), and with the Ch. 5 LTI design whose
//! W_delta covers the error against the design speed's model at every identification speed
//! ([`crate::uncertainty::speeds::SpeedStudyResult::anchored_covering_weight`]): swept, not
//! run up. The same over-speed LTI design is made on the identified model
//! ([`OVER_SPEED_MODELS`]), from its own identification over speed: the identified model has
//! no speed term, so its slices already bound the error against the one model at every
//! speed.
//!
//! Why one covering W_delta and not the design speed's: with the 6 krpm W_delta the
//! schedule's rig sensitivity rises from 8.8 dB at standstill to 13.4 dB at 10 krpm (zone C
//! above 9.5 krpm), because the rig's error grows with speed (the 10 krpm bound sets the
//! envelope over 82 % of the band). With the covering W_delta (order 16) it is flat: measured
//! 11.6 dB at 0-9.5 krpm and 12.0 dB at 10 krpm (zone B), and it levitates at every sweep
//! speed without the test mass (with it, not at two of 21).
//!
//! The same schedule is also designed with the W_delta affine in the speed
//! ([`SpeedAffineWeight`], on the covering one's poles, each speed's own bound): tighter at
//! low speed (mean excess 3.5 against 4.7 dB at standstill), looser at 8-10 krpm (3.4
//! against 2.9 dB at 10 krpm), and so is the rig's sensitivity: measured 10.6 dB at
//! standstill rising to 12.2 dB at 10 krpm (zone C above 9.5 krpm). It is designed and
//! checked on the rig's loop, not swept.

use crate::context::Study;
use crate::controller::ControllerSpec;
use crate::design::DesignModel;
use crate::error::{Result, StudyError};
use crate::intelligent::{design, DesignWeight, IntelligentDesign, INTELLIGENT_FORM};
use crate::lpv::LpvPlant;
use crate::lpv_design::{rig_speeds, LpvDesign, ScheduleDesign, FROZEN_POINTS, GRID_POINTS};
use crate::nominal::{load_weights, loop_at_speeds, SpeedCheck};
use crate::scheduling_study::{sweeps_of, ScheduleSweep};
use crate::uncertainty::speeds::{run_speed_study_models, CoveringWeight, SpeedAffineWeight, SpeedStudyResult};
use crate::uncertainty::{report_options, BoundEstimator, IdentificationLoop, StudyOptions};

/// The design model of the intelligent schedule (the analytic model's LTI intelligent
/// design already holds on the rig, seed Ch. 5 stage; the FE model's does not).
pub const MODEL: DesignModel = DesignModel::Fe;

/// The design models of the LTI intelligent designs with a W_delta over speed
/// ([`OverSpeedDesign`]): the FE model (the schedule's) and the identified model.
pub const OVER_SPEED_MODELS: [DesignModel; 2] = [DesignModel::Fe, DesignModel::SysId];

/// Speeds of the uncertainty identification over the range (0 to the rig's maximum in
/// equal steps; 6 points put the design speed 6000 rpm of the default rig on the grid).
pub const IDENT_SPEEDS: usize = 6;

/// The study's results.
#[derive(Debug, Clone)]
pub struct IntelligentSchedule {
    /// Speeds (rpm) of the identification over speed.
    pub ident_speeds_rpm: Vec<f64>,
    /// The W_delta covering every speed's bound.
    pub covering: CoveringWeight,
    /// The Ch. 5 LTI intelligent design at the design speed (its own speed's W_delta).
    pub lti: IntelligentDesign,
    /// Speed (rpm) whose W_delta the LTI design used (the grid speed nearest the design
    /// speed).
    pub lti_wdelta_rpm: f64,
    /// The LTI design on the rig at every [`rig_speeds`] speed.
    pub lti_rig: Vec<SpeedCheck>,
    /// The Ch. 5 LTI designs with a W_delta over speed, one per [`OVER_SPEED_MODELS`].
    pub over_speed: Vec<OverSpeedDesign>,
    /// The intelligent schedule and its checks.
    pub schedule: LpvDesign,
    /// The W_delta affine in the speed, from the same bounds on the covering W_delta's poles.
    pub affine: SpeedAffineWeight,
    /// The intelligent schedule with it in place of the covering W_delta (designed and
    /// checked on the rig's loop, not swept).
    pub affine_schedule: LpvDesign,
    /// Sweeps: the seed's PID, the LTI intelligent controller and the intelligent schedule,
    /// each without and with the test mass.
    pub sweeps: Vec<ScheduleSweep>,
}

/// A Ch. 5 LTI intelligent design at the design speed whose W_delta covers, at every
/// identification speed, the error against its design model at the design speed.
#[derive(Debug, Clone)]
pub struct OverSpeedDesign {
    /// The design model.
    pub model: DesignModel,
    /// The W_delta ([`SpeedStudyResult::anchored_covering_weight`]).
    pub weight: CoveringWeight,
    /// The design with it.
    pub design: IntelligentDesign,
    /// That design on the rig at every [`rig_speeds`] speed.
    pub rig: Vec<SpeedCheck>,
}

impl OverSpeedDesign {
    /// Designs on `model` with the W_delta over speed of `r` (an identification over speed
    /// against `model`, made with `opt`).
    pub fn new(study: &Study, model: DesignModel, r: &SpeedStudyResult, opt: &StudyOptions) -> Result<Self> {
        let weight = r.anchored_covering_weight(study, model, opt)?;
        let design = design(study, model, &DesignWeight::given(weight.weight().clone())?)?;
        let rig = loop_at_speeds(study, &design.design.realized.discrete, &rig_speeds(study))?;
        Ok(OverSpeedDesign {
            model,
            weight,
            design,
            rig,
        })
    }

    /// The sweeps' label and controller.
    pub fn spec(&self) -> (String, ControllerSpec) {
        (
            anchored_label(self.model),
            ControllerSpec::StateSpace(Box::new(self.design.design.realized.discrete.clone())),
        )
    }
}

/// The speeds of the identification over speed (rpm): [`IDENT_SPEEDS`] from 0 to the rig's
/// maximum in equal steps.
pub fn ident_speeds(study: &Study) -> Vec<f64> {
    let max = study.config().rig.max_speed_rpm;
    (0..IDENT_SPEEDS)
        .map(|k| max * k as f64 / (IDENT_SPEEDS - 1) as f64)
        .collect()
}

/// The options of the identification over speed against `model`: the report's, with the
/// location-scale bound.
pub fn ident_options(model: DesignModel) -> StudyOptions {
    StudyOptions {
        estimator: BoundEstimator::LocationScale,
        ..report_options(model)
    }
}

/// The label of the LTI intelligent controller.
pub fn lti_label() -> String {
    format!("LTI intelligent ({}, design speed)", MODEL.label())
}

/// The label of the LTI intelligent controller on `model` whose W_delta covers every speed.
pub fn anchored_label(model: DesignModel) -> String {
    format!("LTI intelligent ({}, W_delta over speed)", model.label())
}

/// The label of the intelligent schedule.
pub fn scheduled_label() -> String {
    format!("intelligent gain-scheduled ({}, {GRID_POINTS} speeds)", MODEL.label())
}

/// Runs the study; returns it and its three controllers (labelled: the seed's PID, the LTI
/// intelligent controller, the intelligent schedule) for the run-ups.
pub fn run(
    study: &Study,
    progress: &dyn Fn(&str),
    tick: &(dyn Fn() + Sync),
) -> Result<(IntelligentSchedule, Vec<(String, ControllerSpec)>)> {
    let cfg = study.config();
    let ident_speeds_rpm = ident_speeds(study);
    progress(&format!(
        "uncertainty identification over speed ({} models)",
        OVER_SPEED_MODELS.map(DesignModel::label).join(" and ")
    ));
    // One option set per over-speed model, the schedule's model first; the runs are made
    // once for all of them.
    let opts: Vec<StudyOptions> = OVER_SPEED_MODELS.iter().map(|&m| ident_options(m)).collect();
    // No ticks here: `tick` counts sweep speeds, the identification counts runs.
    let studies = run_speed_study_models(study, &opts, &ident_speeds_rpm, &IdentificationLoop::seed(), &|| {})?;
    let (r, opt) = (&studies[0], &opts[0]);
    let covering = r.covering_weight(false, opt)?;
    let affine = r.affine_weight_on(covering.clone(), false)?;
    let design_rpm = cfg.rig.design_speed_rpm;
    let nearest = r
        .slices
        .iter()
        .min_by(|a, b| (a.rpm - design_rpm).abs().total_cmp(&(b.rpm - design_rpm).abs()))
        .ok_or_else(|| StudyError::invalid("speeds", "none", "at least two speeds"))?;
    progress("LTI intelligent design");
    let lti = design(study, MODEL, &DesignWeight::from_bound(&nearest.additive))?;
    let lti_k = lti.design.realized.discrete.clone();
    let lti_rig = loop_at_speeds(study, &lti_k, &rig_speeds(study))?;
    let mut over_speed = Vec::new();
    for ((m, rm), o) in OVER_SPEED_MODELS.into_iter().zip(&studies).zip(&opts) {
        progress(&format!(
            "LTI intelligent design, W_delta over speed ({} model)",
            m.label()
        ));
        over_speed.push(OverSpeedDesign::new(study, m, rm, o)?);
    }
    progress("intelligent gain scheduling");
    let weights = load_weights(None)?;
    let plant = LpvPlant::intelligent_over_rig_range(study, MODEL, &weights, covering.weight())?;
    let schedule = LpvDesign::new(
        study,
        plant,
        ScheduleDesign::Interpolated { points: GRID_POINTS },
        &synthesis::HinfOptions::default(),
        FROZEN_POINTS,
    )?;
    progress("intelligent gain scheduling, W_delta affine in the speed");
    let affine_schedule = LpvDesign::new(
        study,
        LpvPlant::intelligent_affine_over_rig_range(study, MODEL, &weights, &affine.file(INTELLIGENT_FORM))?,
        ScheduleDesign::Interpolated { points: GRID_POINTS },
        &synthesis::HinfOptions::default(),
        FROZEN_POINTS,
    )?;
    let specs = vec![
        (ControllerSpec::SeedPid.label(), ControllerSpec::SeedPid),
        (lti_label(), ControllerSpec::StateSpace(Box::new(lti_k))),
        (
            scheduled_label(),
            ControllerSpec::scheduled(&schedule.controller, cfg.rig.sample_time_s)?,
        ),
    ];
    // The over-speed LTI design is swept but not run up (the run-ups compare the schedule
    // with the Ch. 5 design; `crate::ramps`).
    let mut swept = specs.clone();
    swept.extend(over_speed.iter().map(OverSpeedDesign::spec));
    let sweeps = sweeps_of(study, &swept, progress, tick)?;
    Ok((
        IntelligentSchedule {
            ident_speeds_rpm,
            covering,
            lti,
            lti_wdelta_rpm: nearest.rpm,
            lti_rig,
            over_speed,
            schedule,
            affine,
            affine_schedule,
            sweeps,
        },
        specs,
    ))
}
