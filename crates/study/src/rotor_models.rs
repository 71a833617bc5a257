//! Any rotor, not only the rig's (issue 20): a rig config, a rotor-only TOML (an `[fe]` table
//! alone: shaft, materials, disks, bearings; actuators and sensors optional), or a rotor
//! saved by ROSS (`Rotor.save`), for `amb model fe` and `amb campbell`. Commands that need the
//! rig (experiments, the AMB plant) still take a full rig config.

use crate::config::{RigConfig, DEFAULT_RIG_TOML};
use crate::error::{Result, StudyError};
use rotor::fe::ross::RossSummary;
use rotor::fe::{FeRotor, FeRotorConfig, TableRange};
use std::path::{Path, PathBuf};

/// Where a rotor comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum RotorSource {
    /// A rig config or a rotor-only `[fe]` file (`None`: the embedded rig).
    Config(Option<PathBuf>),
    /// A ROSS rotor file, with what a speed outside a coefficient table does.
    Ross {
        /// The file.
        path: PathBuf,
        /// Out-of-range policy of the bearing tables.
        range: TableRange,
    },
}

/// A rotor read from a [`RotorSource`].
#[derive(Debug, Clone)]
pub struct LoadedRotor {
    /// The `[fe]` description, when the source has one (rig config or rotor-only file).
    pub fe: Option<FeRotorConfig>,
    /// The rig config, when the source is one.
    pub rig: Option<RigConfig>,
    /// What a ROSS import read.
    pub ross: Option<RossSummary>,
    /// The assembled rotor (the `[fe]` description's own mesh).
    pub rotor: FeRotor,
}

impl LoadedRotor {
    /// Reads and assembles `source`; errors name the file.
    pub fn load(source: &RotorSource) -> Result<Self> {
        match source {
            RotorSource::Ross { path, range } => {
                let text = read(path, "ROSS rotor")?;
                let (rotor, summary) =
                    rotor::fe::ross::from_toml(&text, *range).map_err(|e| StudyError::file("ROSS rotor", path, e))?;
                Ok(LoadedRotor {
                    fe: None,
                    rig: None,
                    ross: Some(summary),
                    rotor,
                })
            }
            RotorSource::Config(path) => {
                let text = match path {
                    Some(p) => read(p, "rotor")?,
                    None => DEFAULT_RIG_TOML.to_string(),
                };
                let has_rig = text
                    .parse::<toml::Table>()
                    .map(|t| t.contains_key("rig"))
                    .unwrap_or(true);
                let (fe, rig) = if has_rig {
                    let cfg = RigConfig::load(path.as_deref())?;
                    (cfg.fe.clone(), Some(cfg))
                } else {
                    let p = path.as_deref().unwrap_or(Path::new("rotor"));
                    let fe = FeRotorConfig::from_rig_toml(&text).map_err(|e| StudyError::file("rotor", p, e))?;
                    (fe, None)
                };
                let rotor = FeRotor::new(&fe)?;
                Ok(LoadedRotor {
                    fe: Some(fe),
                    rig,
                    ross: None,
                    rotor,
                })
            }
        }
    }

    /// Whether the rotor has AMB actuators and sensors (a control plant exists).
    pub fn has_plant(&self) -> bool {
        self.rotor.b_current.ncols() > 0 && self.rotor.c_sensors.nrows() > 0
    }

    /// Checks a speed against the rig's range when there is a rig, else against a generous
    /// physical bound; errors name the flag and the value as given.
    pub fn check_speed(&self, speed: &SpeedArg) -> Result<()> {
        let omega = speed.rad_s;
        let rpm = omega * 30.0 / std::f64::consts::PI;
        let (ok, allowed) = match &self.rig {
            Some(cfg) => {
                let max = cfg.rig.max_speed_rpm;
                (
                    rpm.is_finite() && rpm >= 0.0 && rpm <= max,
                    format!(
                        "0 to rig.max_speed_rpm = {max} rpm ({:.1} rad/s)",
                        max * std::f64::consts::PI / 30.0
                    ),
                )
            }
            None => (
                omega.is_finite() && omega.abs() <= MAX_SPEED_RAD_S,
                format!("a finite speed, |speed| <= {MAX_SPEED_RAD_S} rad/s"),
            ),
        };
        if ok {
            Ok(())
        } else {
            Err(StudyError::invalid(speed.flag, speed.given, allowed))
        }
    }
}

/// A rotor speed as the user gave it, in rpm or rad/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedArg {
    /// The option's name (`speed_rpm`, `speed_rad_s`).
    pub flag: &'static str,
    /// The value as given.
    pub given: f64,
    /// The speed (rad/s).
    pub rad_s: f64,
}

impl SpeedArg {
    /// A speed given in rpm.
    pub fn rpm(v: f64) -> Self {
        SpeedArg {
            flag: "speed_rpm",
            given: v,
            rad_s: v * std::f64::consts::PI / 30.0,
        }
    }

    /// A speed given in rad/s.
    pub fn rad_s(v: f64) -> Self {
        SpeedArg {
            flag: "speed_rad_s",
            given: v,
            rad_s: v,
        }
    }
}

/// Largest speed taken for a rotor without a rig (rad/s; about 1e6 rpm).
pub const MAX_SPEED_RAD_S: f64 = 1e5;

fn read(path: &Path, what: &'static str) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| StudyError::file(what, path, e))
}
