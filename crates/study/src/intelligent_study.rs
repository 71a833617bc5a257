//! The seed's Ch. 5 tests on the rig (Tables 5.1-5.3, Figs. 5.2-5.22): the intelligent
//! controllers of [`crate::intelligent`] next to the nominal ones and the seed's PID, swept
//! 0-10 krpm without and with the 1 g test mass on the balancing disk.
//!
//! Where the small-gain floor allows it, a robust-first design (the performance weight scaled
//! down until the small-gain condition holds, `crate::intelligent::robust_first`) is added.
//! Only controllers stable on the rig's sampled linearisation at every test speed are swept
//! (as in the nominal study); the others are reported with where they are unstable.

use crate::context::Study;
use crate::controller::ControllerSpec;
use crate::design::DesignModel;
use crate::error::Result;
use crate::experiments::{run_sweep, seed_sweep};
use crate::findings::{Controller, Swept};
use crate::intelligent::{design, robust_first, DesignWeight, IntelligentDesign};
use crate::nominal::{load_weights, loop_over_speed, nominal_design, SpeedCheck};
use crate::uncertainty::ModelResults;

/// The test mass of the robustness tests (g), seed Sec. 5.3.
pub const TEST_MASS_G: f64 = 1.0;

/// A nominal controller with its rig checks (for the comparison).
#[derive(Debug, Clone)]
pub struct NominalCheck {
    /// Design model.
    pub model: DesignModel,
    /// The discrete rig-convention controller.
    pub discrete: lti::StateSpace,
    /// The sampled rig loop at every test speed.
    pub checks: Vec<SpeedCheck>,
}

impl NominalCheck {
    /// Stable on the rig at every test speed.
    pub fn stable_everywhere(&self) -> bool {
        self.checks.iter().all(|c| c.check.spectral_radius < 1.0)
    }
}

/// The Ch. 5 study's results.
#[derive(Debug, Clone)]
pub struct IntelligentStudy {
    /// One intelligent design per design model, or why it failed.
    pub designs: Vec<(DesignModel, std::result::Result<IntelligentDesign, String>)>,
    /// The robust-first designs, for the models where one exists.
    pub robust: Vec<IntelligentDesign>,
    /// The designs on the location-scale bound's W_delta, for the models it was given for.
    pub location_scale: Vec<IntelligentDesign>,
    /// The nominal controllers.
    pub nominal: Vec<NominalCheck>,
    /// Sweeps without test mass: the PID, then every nominal and intelligent controller
    /// stable on the rig everywhere.
    pub sweeps: Vec<Swept>,
    /// The same controllers with the [`TEST_MASS_G`] test mass.
    pub mass_sweeps: Vec<Swept>,
}

impl IntelligentStudy {
    /// The intelligent design on `m`, if it succeeded.
    pub fn design(&self, m: DesignModel) -> Option<&IntelligentDesign> {
        self.designs
            .iter()
            .find(|(d, _)| *d == m)
            .and_then(|(_, r)| r.as_ref().ok())
    }

    /// The sweep of `c` without (`mass = false`) or with the test mass.
    pub fn sweep(&self, c: Controller, mass: bool) -> Option<&Swept> {
        let v = if mass { &self.mass_sweeps } else { &self.sweeps };
        v.iter().find(|s| s.controller == c)
    }
}

/// Runs the study on the uncertainty results `uncertainty` (one per design model, from
/// `crate::uncertainty::all_models`) and the location-scale results `location_scale` (any
/// models, `crate::uncertainty::all_models_and_location_scale`); `progress(label)` when
/// each sweep starts, `tick` per speed.
pub fn run(
    study: &Study,
    uncertainty: &ModelResults,
    location_scale: &ModelResults,
    progress: &dyn Fn(&str),
    tick: &(dyn Fn() + Sync),
) -> Result<IntelligentStudy> {
    let cfg = study.config();
    let designs: Vec<(DesignModel, std::result::Result<IntelligentDesign, String>)> = uncertainty
        .iter()
        .map(|(m, r)| {
            (
                *m,
                design(study, *m, &DesignWeight::from_bound(&r.additive)).map_err(|e| e.to_string()),
            )
        })
        .collect();
    let robust: Vec<IntelligentDesign> = uncertainty
        .iter()
        .filter_map(|(m, r)| robust_first(study, *m, &DesignWeight::from_bound(&r.additive)).transpose())
        .collect::<Result<_>>()?;
    let location_scale: Vec<IntelligentDesign> = location_scale
        .iter()
        .map(|(m, r)| design(study, *m, &DesignWeight::from_bound(&r.additive)))
        .collect::<Result<_>>()?;
    let weights = load_weights(None)?;
    let nominal: Vec<NominalCheck> = DesignModel::ALL
        .iter()
        .map(|&m| {
            let d = nominal_design(study, m, &weights, None)?;
            Ok(NominalCheck {
                model: m,
                checks: loop_over_speed(study, &d.realized.discrete)?,
                discrete: d.realized.discrete,
            })
        })
        .collect::<Result<_>>()?;
    let mut swept: Vec<(Controller, String, ControllerSpec)> =
        vec![(Controller::SeedPid, "seed PID".into(), ControllerSpec::SeedPid)];
    for n in nominal.iter().filter(|n| n.stable_everywhere()) {
        swept.push((
            Controller::Nominal(n.model),
            format!("nominal H-inf ({})", n.model.label()),
            ControllerSpec::StateSpace(Box::new(n.discrete.clone())),
        ));
    }
    for (m, d) in &designs {
        if let Some(d) = d.as_ref().ok().filter(|d| d.stable_everywhere()) {
            swept.push((
                Controller::Intelligent(*m),
                format!("intelligent H-inf ({})", m.label()),
                ControllerSpec::StateSpace(Box::new(d.design.realized.discrete.clone())),
            ));
        }
    }
    for d in robust.iter().filter(|d| d.stable_everywhere()) {
        swept.push((
            Controller::RobustIntelligent(d.model),
            format!("robust-first intelligent H-inf ({})", d.model.label()),
            ControllerSpec::StateSpace(Box::new(d.design.realized.discrete.clone())),
        ));
    }
    for d in location_scale.iter().filter(|d| d.stable_everywhere()) {
        swept.push((
            Controller::LocationScaleIntelligent(d.model),
            format!("intelligent H-inf, location-scale W_delta ({})", d.model.label()),
            ControllerSpec::StateSpace(Box::new(d.design.realized.discrete.clone())),
        ));
    }
    let plant = study.plant()?;
    let mut sweeps = Vec::new();
    let mut mass_sweeps = Vec::new();
    for (mass, out) in [(0.0, &mut sweeps), (TEST_MASS_G, &mut mass_sweeps)] {
        let spec = seed_sweep(cfg, plant, mass)?;
        for (c, label, k) in &swept {
            progress(&format!(
                "{label} sweep{}",
                if mass > 0.0 { ", 1 g test mass" } else { "" }
            ));
            out.push(Swept {
                controller: *c,
                label: label.clone(),
                points: run_sweep(cfg, plant, k, &spec, tick)?,
            });
        }
    }
    Ok(IntelligentStudy {
        designs,
        robust,
        location_scale,
        nominal,
        sweeps,
        mass_sweeps,
    })
}
