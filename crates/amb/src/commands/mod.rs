//! The subcommands, one file per group.

pub mod cin;
pub mod export;
pub mod fe;
pub mod ident;
pub mod intelligent;
pub mod lpv;
pub mod lti;
pub mod model;
pub mod reproduce;
pub mod response;
pub mod rig;
pub mod synth;
pub mod uncertainty;
pub mod uncertainty_speeds;
pub mod uncertainty_time;

use clap::ValueEnum;
use study::DesignModel;

/// `--model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    /// The seed's analytic rigid-rotor model.
    Analytic,
    /// The reduced FE model (the seed's eighth-order form).
    Fe,
    /// The eighth-order model identified from the rig.
    Sysid,
}

impl From<ModelArg> for DesignModel {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Analytic => DesignModel::Analytic,
            ModelArg::Fe => DesignModel::Fe,
            ModelArg::Sysid => DesignModel::SysId,
        }
    }
}

/// A speed given by its rpm flag or its rad/s flag (clap makes them conflict), in rpm.
pub(crate) fn rpm_of(rpm: Option<f64>, rad_s: Option<f64>) -> Option<f64> {
    rad_s.map(|w| w * 30.0 / std::f64::consts::PI).or(rpm)
}
