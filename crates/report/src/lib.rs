//! # report — `amb reproduce` and the figures of the study
//!
//! The stages of the reproduction, one file each ([`stages`]), behind a common interface
//! ([`stage::Stage`]); the HTML page ([`html`]), the SVG plots ([`plot`], [`figures`]) and
//! the writer that loses nothing and records every file it writes ([`files`]). It reports;
//! the numbers come from the `study` crate.

#![warn(missing_docs)]

pub mod csv_table;
pub mod error;
pub mod figures;
pub mod files;
pub mod html;
pub mod plot;
pub mod reproduce;
pub mod response_figures;
pub mod speed_figures;
pub mod stage;
pub mod stages;
pub mod tables;

pub use error::{ReportError, Result};
pub use reproduce::{reproduce, Manifest};
pub use stage::{Progress, Quiet};
