//! Typed controller specifications: what runs in the rig's loop.

use crate::config::RigConfig;
use crate::error::{Result, StudyError};
use rig::controller::{DecentralizedPid, DiscreteController, PidGains, ScheduledController, StateSpaceController};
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
    /// A controller scheduled on the rotor speed: discrete vertex controllers (rig
    /// convention) at equally spaced speeds of the range (rad/s), from an LPV controller file.
    Scheduled {
        /// The vertex controllers (at least two; the first and last at the range's ends).
        vertices: Vec<lti::StateSpace>,
        /// Speed range (rad/s).
        range_rad_s: (f64, f64),
        /// The largest rate of the speed (rad/s^2) the design's guarantee covers (`None`:
        /// any rate, or no guarantee at all for an interpolated design).
        rate_bound_rad_s2: Option<f64>,
    },
}

impl ControllerSpec {
    /// Reads a controller file: a discrete state-space JSON (`{"a", "b", "c", "d", "dt"}`,
    /// as `amb synth nominal --out` writes it), or an LPV controller file (`amb synth lpv
    /// --out`; its continuous vertices are discretised by Tustin at `dt` and turned to the
    /// rig's convention, as `amb export` does).
    pub fn from_file(path: &Path, dt: f64) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| StudyError::file("controller", path, e))?;
        // A file with `vertices` is an LPV controller file: its own error, not the state
        // space's.
        let lpv = serde_json::from_str::<serde_json::Value>(&text)
            .map(|v| v.get("vertices").is_some())
            .unwrap_or(false);
        if lpv {
            let k: synthesis::lpv::LpvController =
                serde_json::from_str(&text).map_err(|e| StudyError::file("controller", path, e))?;
            return Self::scheduled(&k, dt).map_err(|e| StudyError::file("controller", path, e));
        }
        let k: lti::StateSpace = serde_json::from_str(&text).map_err(|e| StudyError::file("controller", path, e))?;
        Ok(ControllerSpec::StateSpace(Box::new(k)))
    }

    /// The scheduled controller of an LPV controller: its continuous vertices discretised
    /// by Tustin at `dt` and turned to the rig's convention, as `amb export` does.
    pub fn scheduled(k: &synthesis::lpv::LpvController, dt: f64) -> Result<Self> {
        k.validate()?;
        let vertices = k
            .vertices
            .iter()
            .map(|v| Ok(synthesis::realize::realize(v, dt, None, None)?.discrete))
            .collect::<Result<_>>()?;
        Ok(ControllerSpec::Scheduled {
            vertices,
            range_rad_s: (k.range[0], k.range[1]),
            rate_bound_rad_s2: k.rate_bound,
        })
    }

    /// The rate bound of a rate-bounded scheduled controller (rad/s^2).
    pub fn rate_bound_rad_s2(&self) -> Option<f64> {
        match self {
            ControllerSpec::Scheduled { rate_bound_rad_s2, .. } => *rate_bound_rad_s2,
            _ => None,
        }
    }

    /// A short name for tables and logs.
    pub fn label(&self) -> String {
        match self {
            ControllerSpec::SeedPid => "seed PID".into(),
            ControllerSpec::StateSpace(k) => format!("state space ({} states)", k.order()),
            ControllerSpec::Scheduled {
                vertices, range_rad_s, ..
            } => format!(
                "scheduled on speed ({} vertices of {} states, {:.0}-{:.0} rad/s)",
                vertices.len(),
                vertices[0].order(),
                range_rad_s.0,
                range_rad_s.1
            ),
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
            ControllerSpec::Scheduled { .. } => Err(StudyError::invalid(
                "controller",
                "a scheduled controller",
                "a single state space (a scheduled controller has one per speed)",
            )),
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
            ControllerSpec::Scheduled {
                vertices, range_rad_s, ..
            } => {
                StateSpaceController::<f64>::new(&vertices[0], dt)?.check_dims(ns, na)?;
                let refs: Vec<&lti::StateSpace> = vertices.iter().collect();
                ScheduledController::new(&refs, *range_rad_s, dt)?;
                let (v, r) = (vertices.clone(), *range_rad_s);
                Ok(Box::new(move || {
                    let refs: Vec<&lti::StateSpace> = v.iter().collect();
                    Ok(Box::new(ScheduledController::new(&refs, r, dt)?) as Box<dyn DiscreteController>)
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
        let e = ControllerSpec::from_file(&missing, 1e-4).unwrap_err();
        assert!(matches!(e, StudyError::File { what: "controller", .. }), "{e:?}");
        assert!(e.to_string().contains("missing.json"), "{e}");
        let bad = dir.path().join("bad.json");
        std::fs::write(
            &bad,
            r#"{"a": [[1, 2]], "b": [[1]], "c": [[1]], "d": [[0]], "dt": 1e-4}"#,
        )
        .unwrap();
        let e = ControllerSpec::from_file(&bad, 1e-4).unwrap_err().to_string();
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
