//! The study crate's one error type.

use std::path::PathBuf;
use thiserror::Error;

/// Errors of the studies: the pipeline crates' errors, invalid study options (named by the
/// option, so a front end can name its flag), unreadable input files (named by path), and
/// experiments that did not go as an experiment must.
#[derive(Debug, Error)]
pub enum StudyError {
    /// The rig configuration.
    #[error(transparent)]
    Config(#[from] crate::config::ConfigError),
    /// A study option outside its range. `name` is the option's field name
    /// (`runs`, `speed_rpm`, ...).
    #[error("invalid {name} {value}: allowed {allowed}")]
    InvalidArgument {
        /// The option.
        name: &'static str,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// An input file that cannot be read or is not what it should be.
    #[error("{what} file {path}: {reason}")]
    File {
        /// What the file should be ("controller", "weights", ...).
        what: &'static str,
        /// The path given.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// An experiment on the rig that must levitate did not.
    #[error("{what}: {reason}")]
    Experiment {
        /// The experiment.
        what: String,
        /// What happened.
        reason: String,
    },
    /// A controller that is certified on its design plant but destabilises the rig.
    #[error("{0}")]
    DestabilisesRig(String),
    /// Rotor models.
    #[error(transparent)]
    Rotor(#[from] rotor::RotorError),
    /// The virtual rig.
    #[error(transparent)]
    Rig(#[from] rig::RigError),
    /// Identification.
    #[error(transparent)]
    Ident(#[from] ident::IdentError),
    /// Uncertainty identification.
    #[error(transparent)]
    Uncertainty(#[from] uncertainty::UncertaintyError),
    /// Synthesis.
    #[error(transparent)]
    Synthesis(#[from] synthesis::SynthesisError),
    /// Linear systems.
    #[error(transparent)]
    Lti(#[from] lti::LtiError),
}

/// Result alias of the study crate.
pub type Result<T> = std::result::Result<T, StudyError>;

impl StudyError {
    /// Shorthand for [`StudyError::InvalidArgument`].
    pub fn invalid(name: &'static str, value: impl ToString, allowed: impl Into<String>) -> Self {
        StudyError::InvalidArgument {
            name,
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// Shorthand for [`StudyError::File`].
    pub fn file(what: &'static str, path: &std::path::Path, reason: impl ToString) -> Self {
        StudyError::File {
            what,
            path: path.to_path_buf(),
            reason: reason.to_string(),
        }
    }
}
