//! # study — the studies of the dissertation as a library
//!
//! H. Choi's 2005 dissertation, chapter by chapter, on the virtual MBRotor rig: the rig
//! configuration ([`config`], embedded default `rigs/mbrotor.toml`), the shared state of a
//! study ([`Study`]: the rig as built, the identification data set, the identified model),
//! the design models with one policy ([`design`]), typed controller specifications
//! ([`controller`]), the experiments ([`experiments`]: identification run, sweeps, test-mass
//! runs), and the studies: the analytic model ([`analytic`], Sec. 2.1), the FE rotor
//! ([`fe`], Sec. 2.2), the rig ([`rig_study`], Sec. 2.3 and 3.3), identification
//! ([`identification`], Sec. 2.3), CINs on synthetic data ([`cin_synthetic`], Ch. 4) and
//! on the rig ([`uncertainty`], Ch. 4), the nominal H-infinity controllers ([`nominal`],
//! [`nominal_study`], Sec. 3.2-3.3), and the seed's findings as typed values
//! ([`findings`]).
//!
//! No CLI, no plotting: the `report` crate renders these results and the `amb` binary calls
//! them.

#![warn(missing_docs)]

pub mod analytic;
pub mod calibration;
pub mod cin_synthetic;
pub mod config;
pub mod context;
pub mod controller;
pub mod design;
pub mod error;
pub mod experiments;
pub mod fe;
pub mod findings;
pub mod identification;
pub mod intelligent;
pub mod intelligent_study;
pub mod intelligent_update;
pub mod logs;
pub mod lpv;
pub mod lpv_design;
pub mod nominal;
pub mod nominal_study;
pub mod ramps;
pub mod rig_study;
pub mod rotor_models;
pub mod scheduling_intelligent;
pub mod scheduling_study;
pub mod uncertainty;

pub use config::{ConfigError, RigConfig};
pub use context::Study;
pub use controller::ControllerSpec;
pub use design::DesignModel;
pub use error::{Result, StudyError};
