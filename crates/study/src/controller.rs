//! Typed controller specifications: what runs in the rig's loop.

use crate::config::RigConfig;
use crate::error::{Result, StudyError};
use rig::controller::{DecentralizedPid, DiscreteController, PidGains, StateSpaceController};
use std::path::Path;

/// Builds fresh controllers for the rig (sweeps build one per speed).
pub type ControllerFactory = Box<dyn Fn() -> rig::sim::ControllerResult + Sync>;

/// A controller for the rig.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerSpec {
    /// The seed's decentralised PID (Sec. 2.3).
    SeedPid,
    /// A discrete state-space controller `u = K y` at the rig's sample time.
    StateSpace(Box<lti::StateSpace>),
}

impl ControllerSpec {
    /// Reads a discrete state-space controller from a JSON file (`{"a", "b", "c", "d",
    /// "dt"}`, as `amb synth nominal --out` writes it).
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| StudyError::file("controller", path, e))?;
        let k: lti::StateSpace = serde_json::from_str(&text).map_err(|e| StudyError::file("controller", path, e))?;
        Ok(ControllerSpec::StateSpace(Box::new(k)))
    }

    /// A short name for tables and logs.
    pub fn label(&self) -> String {
        match self {
            ControllerSpec::SeedPid => "seed PID".into(),
            ControllerSpec::StateSpace(k) => format!("state space ({} states)", k.order()),
        }
    }

    /// The controller as a linear system (the PID as its discrete state space).
    pub fn state_space(&self, cfg: &RigConfig) -> Result<lti::StateSpace> {
        match self {
            ControllerSpec::SeedPid => {
                Ok(
                    DecentralizedPid::new(PidGains::seed(), cfg.sensor_channels(), cfg.rig.sample_time_s)?
                        .state_space()?,
                )
            }
            ControllerSpec::StateSpace(k) => Ok((**k).clone()),
        }
    }

    /// A factory of fresh controllers, checked once against the rig's sample time and
    /// channels.
    pub fn factory(&self, cfg: &RigConfig) -> Result<ControllerFactory> {
        let dt = cfg.rig.sample_time_s;
        let (ns, na) = (cfg.sensor_channels(), cfg.actuator_channels());
        match self {
            ControllerSpec::SeedPid => {
                if ns != na {
                    return Err(StudyError::invalid(
                        "controller",
                        "the seed PID",
                        format!("a rig with as many sensor as actuator channels (has {ns} and {na})"),
                    ));
                }
                DecentralizedPid::new(PidGains::seed(), ns, dt)?;
                Ok(Box::new(move || {
                    Ok(Box::new(DecentralizedPid::new(PidGains::seed(), ns, dt)?) as Box<dyn DiscreteController>)
                }))
            }
            ControllerSpec::StateSpace(k) => {
                StateSpaceController::<f64>::new(k, dt)?.check_dims(ns, na)?;
                let k = k.clone();
                Ok(Box::new(move || {
                    Ok(Box::new(StateSpaceController::<f64>::new(&k, dt)?) as Box<dyn DiscreteController>)
                }))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_controller_files_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("missing.json");
        let e = ControllerSpec::from_file(&missing).unwrap_err();
        assert!(matches!(e, StudyError::File { what: "controller", .. }), "{e:?}");
        assert!(e.to_string().contains("missing.json"), "{e}");
        let bad = dir.path().join("bad.json");
        std::fs::write(
            &bad,
            r#"{"a": [[1, 2]], "b": [[1]], "c": [[1]], "d": [[0]], "dt": 1e-4}"#,
        )
        .unwrap();
        let e = ControllerSpec::from_file(&bad).unwrap_err().to_string();
        assert!(e.starts_with("controller ") && e.contains("bad.json"), "{e}");
    }

    #[test]
    fn factories_check_rate_and_channels() {
        let cfg = RigConfig::load(None).unwrap();
        let pid = ControllerSpec::SeedPid.factory(&cfg).unwrap();
        let k = pid().unwrap();
        assert_eq!((k.inputs(), k.outputs()), (4, 4));
        // A 2x2 controller does not fit the 4x4 rig; a continuous one has no sample time.
        let small = lti::StateSpace::gain(lti::Mat::zeros(2, 2), lti::TimeDomain::Discrete(1e-4)).unwrap();
        assert!(ControllerSpec::StateSpace(Box::new(small)).factory(&cfg).is_err());
        let cont = lti::StateSpace::gain(lti::Mat::zeros(4, 4), lti::TimeDomain::Continuous).unwrap();
        assert!(ControllerSpec::StateSpace(Box::new(cont)).factory(&cfg).is_err());
        let ok = lti::StateSpace::gain(lti::Mat::zeros(4, 4), lti::TimeDomain::Discrete(1e-4)).unwrap();
        assert!(ControllerSpec::StateSpace(Box::new(ok)).factory(&cfg).is_ok());
    }
}
