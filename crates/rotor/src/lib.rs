//! # rotor — rotor models for AMB rigs
//!
//! The analytic rigid-rotor model of the seed (H. Choi, 2005 dissertation, Sec. 2.1,
//! Eq. (2.1)-(2.4)) as a function of rotor speed, with the speed dependence exposed as
//! `A(Omega) = A0 + Omega A1` for LPV design.

#![warn(missing_docs)]

pub mod analytic;
pub mod error;
pub mod fe;
pub mod modal;
pub mod reduction;
pub mod response;
pub mod shift_invert;

pub use analytic::{AnalyticModel, AnalyticParams, CouplingSign};
pub use error::RotorError;

/// Converts rotor speed from rpm to rad/s.
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * std::f64::consts::PI / 30.0
}
