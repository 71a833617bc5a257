//! The nominal robust-control study (seed Sec. 3.1-3.3): the three nominal H-infinity
//! controllers (analytic, FE, SysId design models at the design speed, the weights of
//! `synthesis::mixsyn`), a diagnostic design on the rig's own linearisation, controller
//! order reduction, the sampled loop on the rig over 0-10 krpm with the ISO 14839-3
//! sensitivity zone, the 0-10 krpm sweeps of every controller that is stable on the rig at
//! all test speeds (Table 3.1, Fig. 3.5, orbits), and the seed's findings on them.

use crate::context::Study;
use crate::controller::ControllerSpec;
use crate::design::{sampling_lag, DesignModel};
use crate::error::Result;
use crate::experiments::{run_sweep, seed_sweep};
use crate::findings::{evaluate, Controller, Findings, Swept};
use crate::nominal::{design_on, load_weights, loop_over_speed, nominal_design, rig_loop_plant, Design, SpeedCheck};
use synthesis::mixsyn::NominalWeights;
use synthesis::realize::{check_loop, realize};

/// States of the rig's linearisation kept for the diagnostic design: rigid body, bending
/// modes to 900 Hz and the current amplifiers. On the full 60 states (modes to 27 kHz) the
/// controller certifies only at 2 % suboptimality and has poles far above the Nyquist
/// frequency that Tustin cannot map.
pub const DIAGNOSTIC_STATES: usize = 28;

/// A controller of the study with its rig checks over speed.
#[derive(Debug, Clone)]
pub struct Checked {
    /// Which controller.
    pub controller: Controller,
    /// Label.
    pub label: String,
    /// The design (`None` for the PID).
    pub design: Option<Design>,
    /// The discrete rig-convention controller.
    pub discrete: lti::StateSpace,
    /// The sampled rig loop at every test speed.
    pub checks: Vec<SpeedCheck>,
}

impl Checked {
    /// Stable on the rig's linearisation at every test speed.
    pub fn stable_everywhere(&self) -> bool {
        self.checks.iter().all(|c| c.check.spectral_radius < 1.0)
    }

    /// Largest closed-loop |z| over the test speeds.
    pub fn worst_radius(&self) -> f64 {
        self.checks.iter().map(|c| c.check.spectral_radius).fold(0.0, f64::max)
    }
}

/// One order-reduction experiment.
#[derive(Debug, Clone)]
pub struct ReductionRow {
    /// Design label.
    pub label: String,
    /// Full and reduced order.
    pub orders: (usize, usize),
    /// Relative L-infinity loss and the rig loop's |z| at the design speed, or why the
    /// reduction failed.
    pub outcome: std::result::Result<(f64, f64), String>,
}

/// The nominal study's results.
#[derive(Debug, Clone)]
pub struct NominalStudy {
    /// The weights used.
    pub weights: NominalWeights,
    /// Seed PID first, then the three nominal designs, then the diagnostic one.
    pub controllers: Vec<Checked>,
    /// States of the diagnostic design's plant.
    pub diagnostic_states: usize,
    /// Controller order reduction.
    pub reduction: Vec<ReductionRow>,
    /// Sweeps of the PID and of every controller stable at all test speeds.
    pub sweeps: Vec<Swept>,
    /// The seed's findings on the sweeps.
    pub findings: Findings,
    /// The rig's speeds the findings are about.
    pub speeds: crate::findings::SpeedsOfInterest,
}

impl NominalStudy {
    /// The checked controller of `c`.
    pub fn controller(&self, c: Controller) -> Option<&Checked> {
        self.controllers.iter().find(|k| k.controller == c)
    }

    /// The sweep of `c`, if it was swept.
    pub fn sweep(&self, c: Controller) -> Option<&Swept> {
        self.sweeps.iter().find(|s| s.controller == c)
    }
}

/// Runs the nominal study; `progress(label)` when each sweep starts, `tick` per speed.
pub fn run(study: &Study, progress: &dyn Fn(&str), tick: &(dyn Fn() + Sync)) -> Result<NominalStudy> {
    let cfg = study.config();
    let weights = load_weights(None)?;
    let mut designs: Vec<(Controller, String, Design)> = DesignModel::ALL
        .iter()
        .map(|&m| {
            Ok((
                Controller::Nominal(m),
                m.label().to_string(),
                nominal_design(study, m, &weights, None)?,
            ))
        })
        .collect::<Result<_>>()?;
    // Diagnostic: the same weights on the rig's own linearisation (what no designer has).
    let truth = lti::balred::modal_truncation(
        &study.plant()?.linearisation(cfg.design_speed_rad_s())?,
        DIAGNOSTIC_STATES,
    )?;
    let diagnostic_plant = lti::connect::series(&sampling_lag(study, truth.inputs())?, &truth)?;
    designs.push((
        Controller::Diagnostic,
        "rig model (diagnostic)".into(),
        design_on(study, &diagnostic_plant, &weights, None, "the rig's linearisation")?,
    ));
    let g_design = rig_loop_plant(study, cfg.rig.design_speed_rpm)?;
    let mut reduction = Vec::new();
    for (_, label, d) in &designs {
        let n = d.hinf.controller.order();
        for order in [n * 3 / 4, n / 2] {
            let outcome = match realize(
                &d.hinf.controller,
                cfg.rig.sample_time_s,
                Some(order),
                d.hinf.certificate.peak_rad_s,
            ) {
                Ok(r) => Ok((r.reduction_loss, check_loop(&g_design, &r.discrete)?.spectral_radius)),
                Err(e) => Err(e.to_string()),
            };
            reduction.push(ReductionRow {
                label: label.clone(),
                orders: (n, order),
                outcome,
            });
        }
    }
    let pid = ControllerSpec::SeedPid.state_space(cfg)?;
    let mut controllers = vec![Checked {
        controller: Controller::SeedPid,
        label: "seed PID".into(),
        design: None,
        checks: loop_over_speed(study, &pid)?,
        discrete: pid,
    }];
    for (controller, label, d) in designs {
        controllers.push(Checked {
            controller,
            label: format!("H-inf ({label})"),
            checks: loop_over_speed(study, &d.realized.discrete)?,
            discrete: d.realized.discrete.clone(),
            design: Some(d),
        });
    }
    let plant = study.plant()?;
    let spec = seed_sweep(cfg, plant, 0.0)?;
    let mut sweeps = Vec::new();
    for c in controllers
        .iter()
        .filter(|c| c.controller == Controller::SeedPid || c.stable_everywhere())
    {
        progress(&format!("{} sweep", c.label));
        let k = match c.controller {
            Controller::SeedPid => ControllerSpec::SeedPid,
            _ => ControllerSpec::StateSpace(Box::new(c.discrete.clone())),
        };
        let points = run_sweep(cfg, plant, &k, &spec, tick)?;
        sweeps.push(Swept {
            controller: c.controller,
            label: c.label.clone(),
            points,
        });
    }
    let speeds = crate::rig_study::speeds_of_interest(study)?;
    let findings = evaluate(&sweeps, &speeds, cfg.rig.sample_time_s);
    Ok(NominalStudy {
        weights,
        controllers,
        diagnostic_states: truth.order(),
        reduction,
        sweeps,
        findings,
        speeds,
    })
}
