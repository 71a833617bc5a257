//! The gain-scheduling study over speed (seed Ch. 6, the part amb can do today): for the
//! analytic and the FE design model, the LTI H-infinity controller designed at the design
//! speed (the nominal study's) against conventional gain scheduling (the same synthesis at
//! 0, 1, ..., 10 krpm, interpolated; `crate::lpv_design`), both on the rig's sampled loop at
//! every 500 rpm, in constant-speed sweeps without and with the 1 g test mass (the layout of
//! seed Tables 6.1 / 6.2) and on run-ups at three rates (`crate::ramps`); then the intelligent
//! schedule on the FE model (`crate::scheduling_intelligent`). The LMI designs are in it too
//! ([`LmiSchedule`]): the polytopic LPV controller (Apkarian, Gahinet & Becker 1995) on the
//! analytic model with the loop's electronics, and the rate-bounded one (Wu et al. 1996) on
//! the analytic model without them (its LMIs take about 3 s there, about 30 s with the
//! electronics, 2026-12-25, 2 cores: beyond the stage's time budget with its sweeps and
//! run-ups).

use crate::context::Study;
use crate::controller::ControllerSpec;
use crate::design::DesignModel;
use crate::error::Result;
use crate::experiments::{run_sweep, seed_sweep};
use crate::lpv::LpvPlant;
use crate::lpv_design::{rig_speeds, LpvDesign, ScheduleDesign, FROZEN_POINTS, GRID_POINTS};
use crate::nominal::{load_weights, loop_at_speeds, nominal_design, SpeedCheck};
use crate::ramps::{ramp_runs, RampRun, RAMP_DURATIONS_S, RAMP_TEST_MASSES_G};
use crate::scheduling_intelligent::IntelligentSchedule;
use rig::sweep::SpeedPoint;

/// Design models of the study (the identified model exists at one speed only).
pub const MODELS: [DesignModel; 2] = [DesignModel::Analytic, DesignModel::Fe];

/// One controller's constant-speed sweep.
#[derive(Debug, Clone)]
pub struct ScheduleSweep {
    /// Which controller.
    pub label: String,
    /// Test mass (g).
    pub test_mass_g: f64,
    /// The sweep points, ascending speed.
    pub points: Vec<SpeedPoint>,
}

impl ScheduleSweep {
    /// Speeds levitated without a touchdown, of all.
    pub fn held(&self) -> (usize, usize) {
        let ok = self
            .points
            .iter()
            .filter(|p| p.touchdowns == 0 && p.stop.is_none())
            .count();
        (ok, self.points.len())
    }

    /// Mean SSE per cycle over the sweep's rotating speeds (m^2, both bearings; standstill
    /// has no cycle), when every speed levitated without a touchdown (`None` otherwise: a
    /// mean over the speeds that held would flatter a controller that lost some).
    pub fn mean_sse(&self) -> Option<f64> {
        let (ok, all) = self.held();
        let v: Vec<f64> = self.points.iter().filter_map(|p| p.sse_sum).collect();
        (ok == all && !v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    }
}

/// The sweep of controller `label` with test mass `mass` (g) among `sweeps`.
pub fn find_sweep<'a>(sweeps: &'a [ScheduleSweep], label: &str, mass: f64) -> Option<&'a ScheduleSweep> {
    sweeps.iter().find(|w| w.label == label && w.test_mass_g == mass)
}

/// The study on one design model.
#[derive(Debug, Clone)]
pub struct ModelSchedule {
    /// Which model.
    pub model: DesignModel,
    /// The gain-scheduled design and its checks.
    pub schedule: LpvDesign,
    /// The LTI controller at the design speed on the rig at every [`rig_speeds`] speed.
    pub lti_rig: Vec<SpeedCheck>,
    /// Sweeps: LTI and gain-scheduled, each without and with the test mass.
    pub sweeps: Vec<ScheduleSweep>,
}

/// An LMI-designed LPV controller (polytopic or rate-bounded) on [`LMI_MODEL`], and its
/// sweeps with that model's LTI controller's.
#[derive(Debug, Clone)]
pub struct LmiSchedule {
    /// The design and its checks.
    pub design: LpvDesign,
    /// Sweeps: the model's LTI controller and the LPV one, each without and with the test
    /// mass.
    pub sweeps: Vec<ScheduleSweep>,
}

/// The model of the LMI designs: the analytic one (36 states with the electronics and the
/// nominal weights, the polytopic LMIs 11 s on 2 cores; the FE model's 40 states take 16 s,
/// and its rate-bounded design 41-49 s, 2026-12-25: `amb synth lpv --model fe` designs them).
pub const LMI_MODEL: DesignModel = DesignModel::Analytic;

/// The label of the polytopic LPV controller.
pub fn polytopic_label() -> String {
    format!("polytopic LPV ({})", LMI_MODEL.label())
}

/// The label of the rate-bounded LPV controller (designed on the bare model).
pub fn rate_bounded_label() -> String {
    format!("rate-bounded LPV ({}, bare model)", LMI_MODEL.label())
}

/// The study's results.
#[derive(Debug, Clone)]
pub struct SchedulingStudy {
    /// Per design model.
    pub models: Vec<ModelSchedule>,
    /// The polytopic LPV controller (with the loop's electronics).
    pub polytopic: LmiSchedule,
    /// The rate-bounded LPV controller at the drive's rate (on the bare model).
    pub rate_bounded: LmiSchedule,
    /// The intelligent schedule on the FE model against the LTI intelligent controller.
    pub intelligent: IntelligentSchedule,
    /// Every controller on every run-up.
    pub ramps: Vec<RampRun>,
}

/// The label of model `m`'s LTI controller.
pub fn lti_label(m: DesignModel) -> String {
    format!("LTI ({}, design speed)", m.label())
}

/// The label of model `m`'s gain-scheduled controller.
pub fn scheduled_label(m: DesignModel) -> String {
    format!("gain-scheduled ({}, {GRID_POINTS} speeds)", m.label())
}

/// Every controller of `specs` (labelled) in the seed's sweep without and with the test mass
/// ([`RAMP_TEST_MASSES_G`]); `progress(label)` when each sweep starts, `tick` per speed.
pub fn sweeps_of(
    study: &Study,
    specs: &[(String, ControllerSpec)],
    progress: &dyn Fn(&str),
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<ScheduleSweep>> {
    let (cfg, plant) = (study.config(), study.plant()?);
    let mut sweeps = Vec::new();
    for (label, spec) in specs {
        for &mass in &RAMP_TEST_MASSES_G {
            progress(&format!("{label} sweep, {mass} g"));
            let points = run_sweep(cfg, plant, spec, &seed_sweep(cfg, plant, mass)?, tick)?;
            sweeps.push(ScheduleSweep {
                label: label.clone(),
                test_mass_g: mass,
                points,
            });
        }
    }
    Ok(sweeps)
}

/// Runs the study; `progress(label)` when each sweep starts, `tick` per speed.
pub fn run(study: &Study, progress: &dyn Fn(&str), tick: &(dyn Fn() + Sync)) -> Result<SchedulingStudy> {
    let cfg = study.config();
    let weights = load_weights(None)?;
    let dt = cfg.rig.sample_time_s;
    let mut models = Vec::new();
    let mut controllers = Vec::new();
    for m in MODELS {
        progress(&format!("gain scheduling on the {} model", m.label()));
        let lpv = LpvPlant::over_rig_range(study, m, &weights, true)?;
        let schedule = LpvDesign::new(
            study,
            lpv,
            ScheduleDesign::Interpolated { points: GRID_POINTS },
            &synthesis::HinfOptions::default(),
            FROZEN_POINTS,
        )?;
        let lti = nominal_design(study, m, &weights, None)?.realized.discrete;
        let lti_rig = loop_at_speeds(study, &lti, &rig_speeds(study))?;
        let specs = [
            (lti_label(m), ControllerSpec::StateSpace(Box::new(lti))),
            (scheduled_label(m), ControllerSpec::scheduled(&schedule.controller, dt)?),
        ];
        let sweeps = sweeps_of(study, &specs, progress, tick)?;
        controllers.extend(specs);
        models.push(ModelSchedule {
            model: m,
            schedule,
            lti_rig,
            sweeps,
        });
    }
    let lti_sweeps: Vec<ScheduleSweep> = models
        .iter()
        .flat_map(|m| &m.sweeps)
        .filter(|w| w.label == lti_label(LMI_MODEL))
        .cloned()
        .collect();
    let mut lmi = |label: String, design: ScheduleDesign, electronics: bool| -> Result<LmiSchedule> {
        progress(&format!("{label} design"));
        let design = LpvDesign::new(
            study,
            LpvPlant::over_rig_range(study, LMI_MODEL, &weights, electronics)?,
            design,
            &synthesis::HinfOptions::default(),
            FROZEN_POINTS,
        )?;
        let spec = (label, ControllerSpec::scheduled(&design.controller, dt)?);
        let mut sweeps = sweeps_of(study, std::slice::from_ref(&spec), progress, tick)?;
        sweeps.extend(lti_sweeps.iter().cloned());
        controllers.push(spec);
        Ok(LmiSchedule { design, sweeps })
    };
    let polytopic = lmi(polytopic_label(), ScheduleDesign::Polytopic, true)?;
    let rate = ScheduleDesign::Pdl {
        points: synthesis::pdl::DEFAULT_POINTS,
        rate_rad_s2: crate::lpv_design::drive_rate_rad_s2(study),
    };
    let rate_bounded = lmi(rate_bounded_label(), rate, false)?;
    let (intelligent, specs) = crate::scheduling_intelligent::run(study, progress, tick)?;
    controllers.extend(specs);
    progress("run-ups");
    let ramps = ramp_runs(study, &controllers, &RAMP_DURATIONS_S, &RAMP_TEST_MASSES_G)?;
    Ok(SchedulingStudy {
        models,
        polytopic,
        rate_bounded,
        intelligent,
        ramps,
    })
}
