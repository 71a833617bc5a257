//! Rig configuration: the TOML rig file (default `rigs/mbrotor.toml`, embedded in the
//! binary), parsed into typed sections and validated with errors that name the field.

use rotor::AnalyticParams;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The default rig, embedded at build time.
pub const DEFAULT_RIG_TOML: &str = include_str!("../../../rigs/mbrotor.toml");

/// Configuration errors.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read rig config {path}: {source}")]
    Read {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax error, unknown or missing field (the message names it and the line).
    #[error("rig config {origin}: {message}")]
    Parse {
        /// File path or "embedded default".
        origin: String,
        /// toml's message, flattened to one line.
        message: String,
    },
    /// A field outside its allowed range.
    #[error("rig config {origin}: invalid {field} = {value}: allowed {allowed}")]
    Invalid {
        /// File path or "embedded default".
        origin: String,
        /// Dotted field name.
        field: String,
        /// Value given.
        value: String,
        /// Allowed range.
        allowed: String,
    },
}

/// `[rig]`: identification and operating envelope.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigMeta {
    /// Human-readable name.
    pub name: String,
    /// Design speed of the nominal controllers (rpm).
    pub design_speed_rpm: f64,
    /// Top of the speed range (rpm).
    pub max_speed_rpm: f64,
    /// Controller sample time (s).
    pub sample_time_s: f64,
}

/// A whole rig file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigConfig {
    /// `[rig]`.
    pub rig: RigMeta,
    /// `[analytic]`: seed Eq. (2.1)-(2.2) parameters.
    pub analytic: AnalyticParams,
    /// `[fe]`: the finite-element rotor (seed Sec. 2.2).
    pub fe: rotor::fe::FeRotorConfig,
    /// `[virtual_rig]`: the simulated rig's extra physics.
    pub virtual_rig: rig::VirtualRigConfig,
    /// `[as_built]`: how the simulated rig deviates from the nominal `[fe]` description.
    pub as_built: rig::AsBuilt,
    /// The TOML text this config was read from (its hash labels data logs).
    #[serde(skip)]
    pub source_text: String,
}

impl RigConfig {
    /// Parses and validates TOML text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let mut cfg: RigConfig = toml::from_str(text).map_err(|e| ConfigError::Parse {
            origin: origin.to_string(),
            message: e.to_string().split_whitespace().collect::<Vec<_>>().join(" "),
        })?;
        cfg.source_text = text.to_string();
        cfg.fe.name_unnamed();
        cfg.validate(origin)?;
        Ok(cfg)
    }

    /// Loads `path`, or the embedded default when `None`.
    pub fn load(path: Option<&Path>) -> Result<Self, ConfigError> {
        match path {
            None => Self::from_toml(DEFAULT_RIG_TOML, "embedded default (rigs/mbrotor.toml)"),
            Some(p) => {
                let text = std::fs::read_to_string(p).map_err(|source| ConfigError::Read {
                    path: p.to_path_buf(),
                    source,
                })?;
                Self::from_toml(&text, &p.display().to_string())
            }
        }
    }

    fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let inv = |field: &str, value: f64, allowed: String| ConfigError::Invalid {
            origin: origin.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            allowed,
        };
        let r = &self.rig;
        if !(r.max_speed_rpm.is_finite() && r.max_speed_rpm > 0.0 && r.max_speed_rpm <= 2e5) {
            return Err(inv(
                "rig.max_speed_rpm",
                r.max_speed_rpm,
                "0 < max <= 200000 rpm".into(),
            ));
        }
        if !(r.design_speed_rpm.is_finite() && r.design_speed_rpm >= 0.0 && r.design_speed_rpm <= r.max_speed_rpm) {
            return Err(inv(
                "rig.design_speed_rpm",
                r.design_speed_rpm,
                format!("0 <= design <= rig.max_speed_rpm = {}", r.max_speed_rpm),
            ));
        }
        if !(r.sample_time_s.is_finite() && r.sample_time_s > 0.0 && r.sample_time_s <= 1.0) {
            return Err(inv("rig.sample_time_s", r.sample_time_s, "0 < Ts <= 1 s".into()));
        }
        // The pipeline crates name the field of a range error; anything else becomes a parse error.
        let field_error = |invalid: Option<(String, String, String)>, other: String| match invalid {
            Some((field, value, allowed)) => ConfigError::Invalid {
                origin: origin.to_string(),
                field,
                value,
                allowed,
            },
            None => ConfigError::Parse {
                origin: origin.to_string(),
                message: other,
            },
        };
        let conv = |e: rotor::RotorError| match e {
            rotor::RotorError::InvalidParameter { field, value, allowed } => {
                field_error(Some((field, value, allowed)), String::new())
            }
            other => field_error(None, other.to_string()),
        };
        self.analytic.validate("analytic").map_err(conv)?;
        self.fe.validate("fe").map_err(conv)?;
        let conv_rig = |e: rig::RigError| match e {
            rig::RigError::InvalidParameter { field, value, allowed } => {
                field_error(Some((field, value, allowed)), String::new())
            }
            other => field_error(None, other.to_string()),
        };
        self.virtual_rig.validate().map_err(conv_rig)?;
        self.as_built
            .validate(self.fe.actuators.len(), self.fe.sensors.len(), self.fe.disks.len())
            .map_err(conv_rig)?;
        if !self.fe.disks.iter().any(|d| d.name == self.virtual_rig.balancing_disk) {
            return Err(ConfigError::Invalid {
                origin: origin.to_string(),
                field: "virtual_rig.balancing_disk".into(),
                value: self.virtual_rig.balancing_disk.clone(),
                allowed: format!(
                    "one of the [[fe.disks]] names {:?}",
                    self.fe.disks.iter().map(|d| d.name.as_str()).collect::<Vec<_>>()
                ),
            });
        }
        Ok(())
    }

    /// Checks a requested speed (rpm) against the configured range; `name` is the option
    /// that gave it.
    pub fn check_speed(&self, name: &'static str, rpm: f64) -> crate::Result<()> {
        if !(rpm.is_finite() && rpm >= 0.0 && rpm <= self.rig.max_speed_rpm) {
            return Err(crate::StudyError::invalid(
                name,
                rpm,
                format!("0 to rig.max_speed_rpm = {} rpm", self.rig.max_speed_rpm),
            ));
        }
        Ok(())
    }

    /// Sensor channels (x and y per sensor plane).
    pub fn sensor_channels(&self) -> usize {
        2 * self.fe.sensors.len()
    }

    /// Actuator channels (x and y per bearing).
    pub fn actuator_channels(&self) -> usize {
        2 * self.fe.actuators.len()
    }

    /// The design speed in rad/s.
    pub fn design_speed_rad_s(&self) -> f64 {
        rotor::rpm_to_rad_s(self.rig.design_speed_rpm)
    }
}
