//! The report crate's one error type.

use std::path::PathBuf;
use thiserror::Error;

/// Errors of rendering and writing reports.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A study failed.
    #[error(transparent)]
    Study(#[from] study::StudyError),
    /// A file or folder could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The output path is not usable.
    #[error("{path}: {reason}")]
    Output {
        /// The path.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A plot could not be drawn.
    #[error("plot {what}: {reason}")]
    Plot {
        /// Which plot.
        what: String,
        /// The plotting library's message.
        reason: String,
    },
    /// JSON encoding.
    #[error("JSON encoding: {0}")]
    Json(#[from] serde_json::Error),
    /// A CSV table could not be written.
    #[error("CSV table {what}: {source}")]
    Csv {
        /// Which table.
        what: String,
        /// The csv crate's error.
        source: csv::Error,
    },
    /// Linear systems (numbers computed for a figure).
    #[error(transparent)]
    Lti(#[from] lti::LtiError),
}

/// Result alias of the report crate.
pub type Result<T> = std::result::Result<T, ReportError>;

impl ReportError {
    /// An I/O error at `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        ReportError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
