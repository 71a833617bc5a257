//! The design models of the seed (Sec. 2.1-2.3) and the design plant the controllers are
//! synthesised on: one policy for every chapter.
//!
//! - Analytic: the seed's rigid-rotor model, Eq. (2.1)-(2.2), with its printed parameters.
//! - FE: the modal reduction of the FE rotor, Eq. (2.16), to the rigid-body modes and the
//!   first bending mode ([`FE_DESIGN_MODES`] modes).
//! - SysId: the model identified from the rig's identification experiment (Eq. 2.22; rigid
//!   body and first bending, `ident`'s default order), estimated on the estimation part of
//!   the record ([`crate::Study::identified`]).
//!
//! The design plant adds the loop's known electronics at their nominal (data-sheet) values:
//! on each control input a first-order Pade approximation of the digital lag,
//! `(1 - s tau / 2) / (1 + s tau / 2)` with `tau = (delay + 1/2) T` (computation delay plus
//! the half sample of the zero-order hold; Franklin, Powell & Workman, *Digital Control of
//! Dynamic Systems*, 3rd ed., Sec. 4.3.2), and the first-order current amplifier; on each
//! measurement the second-order Butterworth anti-alias filter. The identified model already
//! maps commanded currents to sensor readings (amplifier and filter inside); it gets the lag
//! only.

use crate::context::Study;
use crate::error::Result;
use lti::StateSpace;
use serde::Serialize;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// Modes of the FE design model, as the seed built it (Sec. 2.2): the rigid-body modes and
/// the lowest flexible mode. In two planes that is four rigid-body modes and the first bending
/// mode in x and y: six modes, twelve states (the seed's eighth order counts one plane pair
/// less; `rotor::reduction::SEED_EIGHTH_ORDER_MODES` keeps the rigid-body part only).
pub const FE_DESIGN_MODES: usize = rotor::reduction::DEFAULT_MODES;

/// Damping ratio the FE design model assumes for its flexible modes (the reduction itself is
/// undamped; a design model needs some, and an undamped pair on the imaginary axis violates
/// the H-infinity assumptions): 2 %, the value documented for laminated journals and fitted
/// disks in rigs/mbrotor.toml.
pub const FE_DESIGN_DAMPING: f64 = 0.02;

/// The FE design model: the reduction to [`FE_DESIGN_MODES`] modes at `w` rad/s with
/// [`FE_DESIGN_DAMPING`] on its flexible (positive-stiffness) modes.
fn fe_model(cfg: &crate::RigConfig, w: f64) -> Result<StateSpace> {
    let red = rotor::reduction::ReducedPlant::new(&rotor::fe::FeRotor::new(&cfg.fe)?, FE_DESIGN_MODES)?;
    let (mut a, b, c, d) = red.state_space(w)?.into_parts();
    let r = red.modal_lambda.len();
    for (i, lam) in red.modal_lambda.iter().enumerate() {
        if *lam > 0.0 {
            a[(r + i, r + i)] -= 2.0 * FE_DESIGN_DAMPING * lam.sqrt();
        }
    }
    Ok(StateSpace::continuous(a, b, c, d)?)
}

/// Which design model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DesignModel {
    /// The seed's analytic rigid-rotor model.
    Analytic,
    /// The reduced FE model.
    Fe,
    /// The identified eighth-order model.
    SysId,
}

impl DesignModel {
    /// All three, in the seed's order.
    pub const ALL: [DesignModel; 3] = [DesignModel::Analytic, DesignModel::Fe, DesignModel::SysId];

    /// The name in tables ("analytic", "FE", "SysId").
    pub fn label(self) -> &'static str {
        match self {
            DesignModel::Analytic => "analytic",
            DesignModel::Fe => "FE",
            DesignModel::SysId => "SysId",
        }
    }

    /// The model at the design speed, continuous, control currents to displacements.
    pub fn model(self, study: &Study) -> Result<StateSpace> {
        match self {
            DesignModel::SysId => Ok(study.identified()?.continuous.clone()),
            _ => self.model_at(study, study.config().design_speed_rad_s()),
        }
    }

    /// The model at `omega_rad_s`: the analytic and FE models are affine in the speed
    /// (`A0 + Omega A1`, the gyroscopic term); the identified model exists at the speed of
    /// its experiment only, so it is refused here.
    pub fn model_at(self, study: &Study, omega_rad_s: f64) -> Result<StateSpace> {
        let cfg = study.config();
        Ok(match self {
            DesignModel::Analytic => rotor::AnalyticModel::new(&cfg.analytic)?.state_space(omega_rad_s)?,
            DesignModel::Fe => fe_model(cfg, omega_rad_s)?,
            DesignModel::SysId => {
                return Err(crate::StudyError::invalid(
                    "model",
                    "sysid",
                    "analytic or fe (the identified model exists only at the identification speed)",
                ))
            }
        })
    }

    /// The design plant: the model with the loop's electronics (see the module docs).
    pub fn design_plant(self, study: &Study) -> Result<StateSpace> {
        let g0 = self.model(study)?;
        with_electronics(study, &g0, self != DesignModel::SysId)
    }

    /// The design plant at `omega_rad_s` ([`DesignModel::model_at`] with the electronics).
    pub fn design_plant_at(self, study: &Study, omega_rad_s: f64) -> Result<StateSpace> {
        let g0 = self.model_at(study, omega_rad_s)?;
        with_electronics(study, &g0, true)
    }

    /// [`DesignModel::electronics_model`] at the speed of `at` (`study` at another speed,
    /// [`Study::at_speed`]): the analytic and FE models at that speed, the identified model
    /// `study`'s own at every speed (it has no speed term, and identifying again at each
    /// speed would make it another model at each speed).
    pub fn electronics_model_at(self, study: &Study, at: &Study) -> Result<StateSpace> {
        match self {
            DesignModel::SysId => self.electronics_model(study),
            _ => self.electronics_model(at),
        }
    }

    /// The design plant without its Pade lag: the model with the current amplifier and the
    /// anti-alias filter (the identified model has them inside), continuous. Sampled with
    /// the rig's delay ([`sampled_model`]) it is what the design plant approximates, so the
    /// model error measured against it is the error the synthesis has to cover.
    pub fn electronics_model(self, study: &Study) -> Result<StateSpace> {
        let g0 = self.model(study)?;
        if self == DesignModel::SysId {
            return Ok(g0);
        }
        let vr = &study.config().virtual_rig;
        let (amp, aa) = electronics(vr)?;
        let g = lti::connect::series(&g0, &lti::weights::diagonal_weight(&aa, g0.outputs())?)?;
        Ok(lti::connect::series(
            &lti::weights::diagonal_weight(&amp, g0.inputs())?,
            &g,
        )?)
    }
}

/// `g0` (continuous) with the sampling lag on every input and, when `amplifier_and_filter`,
/// the current amplifier on every input and the anti-alias filter on every output.
pub fn with_electronics(study: &Study, g0: &StateSpace, amplifier_and_filter: bool) -> Result<StateSpace> {
    let vr = &study.config().virtual_rig;
    let mut input = sampling_lag(study, g0.inputs())?;
    let mut g = g0.clone();
    if amplifier_and_filter {
        let (amp, aa) = electronics(vr)?;
        input = lti::connect::series(&input, &lti::weights::diagonal_weight(&amp, g.inputs())?)?;
        g = lti::connect::series(&g, &lti::weights::diagonal_weight(&aa, g.outputs())?)?;
    }
    Ok(lti::connect::series(&input, &g)?)
}

/// The nominal first-order current amplifier and second-order Butterworth anti-alias filter
/// (SISO, continuous).
fn electronics(vr: &rig::VirtualRigConfig) -> Result<(StateSpace, StateSpace)> {
    let wa = 2.0 * PI * vr.amplifier_bandwidth_hz;
    let amp = lti::weights::tf(&[1.0], &[1.0 / wa, 1.0], lti::TimeDomain::Continuous)?;
    let aa = lti::weights::second_order_lowpass(1.0, 2.0 * PI * vr.anti_alias_hz, FRAC_1_SQRT_2)?;
    Ok((amp, aa))
}

/// The computation delay plus the ZOH's half sample as a first-order Pade lag per input:
/// `(1 - s tau / 2) / (1 + s tau / 2)`, `tau = (delay + 1/2) T`.
pub fn sampling_lag(study: &Study, inputs: usize) -> Result<StateSpace> {
    let tau = lag_s(study);
    let pade = lti::weights::tf(&[-tau / 2.0, 1.0], &[tau / 2.0, 1.0], lti::TimeDomain::Continuous)?;
    Ok(lti::weights::diagonal_weight(&pade, inputs)?)
}

/// The digital lag `tau = (delay + 1/2) T` (s).
pub fn lag_s(study: &Study) -> f64 {
    let cfg = study.config();
    (cfg.virtual_rig.delay_samples as f64 + 0.5) * cfg.rig.sample_time_s
}

/// The design model as the rig's controller sees it: sampled (ZOH) at the rig's rate with
/// the rig's computation delay.
pub fn sampled_model(study: &Study, g0: &StateSpace) -> Result<StateSpace> {
    let cfg = study.config();
    let zoh = lti::discretize::c2d(g0, cfg.rig.sample_time_s, lti::discretize::Discretization::Zoh)?;
    Ok(lti::discretize::input_delay(&zoh, cfg.virtual_rig.delay_samples)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::RigConfig;

    fn unstable_real(p: &[lti::Complex64]) -> Vec<f64> {
        let mut v: Vec<f64> = p.iter().filter(|z| z.re > 1e-6 * z.norm()).map(|z| z.re).collect();
        v.sort_by(f64::total_cmp);
        v
    }

    #[test]
    fn analytic_and_fe_design_models_have_the_seed_dimensions() {
        let study = Study::new(RigConfig::load(None).unwrap());
        let a = DesignModel::Analytic.model(&study).unwrap();
        assert_eq!((a.order(), a.inputs(), a.outputs()), (8, 4, 4));
        // Seed Eq. (2.4) at 627 rad/s has real parts +-351 and +-471; at 6000 rpm (628.3 rad/s)
        // the printed parameters give the same to 2 % (reference/p1-amb-mixsyn.json).
        let un = unstable_real(&lti::analysis::poles(&a).unwrap());
        assert_eq!(un.len(), 4, "two unstable pairs: {un:?}");
        assert!(
            (un[0] / 351.0 - 1.0).abs() < 0.02 && (un[3] / 471.0 - 1.0).abs() < 0.02,
            "{un:?}"
        );
        let fe = DesignModel::Fe.model(&study).unwrap();
        assert_eq!((fe.order(), fe.inputs(), fe.outputs()), (2 * FE_DESIGN_MODES, 4, 4));
        assert_eq!(unstable_real(&lti::analysis::poles(&fe).unwrap()).len(), 4);
        // The design plant adds 4 lag, 4 amplifier and 8 filter states to the analytic model.
        let p = DesignModel::Analytic.design_plant(&study).unwrap();
        assert_eq!(p.order(), 8 + 4 + 4 + 8);
    }

    /// Seed Sec. 2.2: the FE design model holds the rigid-body modes and the lowest flexible
    /// mode: a lightly damped pair (the assumed 2 %) within 10 % of the rig's own first bending
    /// pair at the design speed.
    #[test]
    fn fe_design_model_holds_the_first_bending_pair() {
        let study = Study::new(RigConfig::load(None).unwrap());
        let pairs = |p: &[lti::Complex64]| -> Vec<(f64, f64)> {
            p.iter()
                .filter(|z| z.im > 0.0 && -z.re < 0.2 * z.norm() && z.re < 0.0)
                .map(|z| (z.norm(), -z.re / z.norm()))
                .collect()
        };
        let fe = pairs(&lti::analysis::poles(&DesignModel::Fe.model(&study).unwrap()).unwrap());
        assert_eq!(fe.len(), 2, "one bending pair per whirl direction: {fe:?}");
        assert!(fe.iter().all(|(_, z)| (z - FE_DESIGN_DAMPING).abs() < 0.005), "{fe:?}");
        let truth = study
            .plant()
            .unwrap()
            .linearisation(study.config().design_speed_rad_s())
            .unwrap();
        let rig = pairs(&lti::analysis::poles(&truth).unwrap());
        let lowest_rig = rig.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        for (w, _) in &fe {
            assert!(
                (w / lowest_rig - 1.0).abs() < 0.10 || rig.iter().any(|r| (w / r.0 - 1.0).abs() < 0.10),
                "FE pair {w} vs rig {rig:?}"
            );
        }
        // The rigid-only (seed's eighth-order) form has no such pair.
        let rigid =
            rotor::reduction::ReducedPlant::new(&rotor::fe::FeRotor::new(&study.config().fe).unwrap(), 4).unwrap();
        assert!(pairs(
            &lti::analysis::poles(&rigid.state_space(study.config().design_speed_rad_s()).unwrap()).unwrap()
        )
        .is_empty());
    }

    #[test]
    fn sysid_design_model_matches_the_rigs_unstable_poles() {
        let study = Study::new(RigConfig::load(None).unwrap());
        let id = DesignModel::SysId.model(&study).unwrap();
        assert_eq!((id.order(), id.inputs(), id.outputs()), (12, 4, 4));
        // Every unstable pole of the identified model within 10 % of one of the rig's own
        // (its true linearisation at the design speed).
        let truth = study
            .plant()
            .unwrap()
            .linearisation(study.config().design_speed_rad_s())
            .unwrap();
        let rig: Vec<f64> = lti::analysis::poles(&truth)
            .unwrap()
            .iter()
            .filter(|z| z.re > 1e-6 * z.norm())
            .map(|z| z.norm())
            .collect();
        let un: Vec<f64> = lti::analysis::poles(&id)
            .unwrap()
            .iter()
            .filter(|z| z.re > 1e-6 * z.norm())
            .map(|z| z.norm())
            .collect();
        assert_eq!(un.len(), 4, "{un:?}");
        for w in &un {
            let nearest = rig.iter().map(|r| (w / r - 1.0).abs()).fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 0.10,
                "identified unstable pole {w} rad/s vs the rig's {rig:?}"
            );
        }
        // One policy: the SysId plant gets the lag only (8 + 4 states).
        assert_eq!(DesignModel::SysId.design_plant(&study).unwrap().order(), 12 + 4);
    }
}
