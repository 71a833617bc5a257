//! # rig — the virtual MBRotor test rig
//!
//! The simulated rig that plays the Revolve MBRotor of the seed (H. Choi, 2005, Sec. 2.3 and
//! Ch. 3): a fine-mesh FE rotor as built ([`config::AsBuilt`]) reduced to its modes up to
//! 5 kHz, nonlinear differential bias-current AMBs, current amplifiers, anti-aliased noisy
//! quantised sensors with runout, touchdown bearings with contact and friction, unbalance,
//! gravity, a sampled controller with computation delay ([`sim`]); speed profiles and
//! sweeps ([`profile`], [`sweep`]); the seed's metrics ([`metrics`], SSE per cycle of Eq.
//! 3.3); the controllers in the loop ([`controller`]); and the CSV data log ([`log`]).

#![warn(missing_docs)]

pub mod actuator;
pub mod config;
pub mod controller;
pub mod error;
pub mod log;
pub mod metrics;
pub mod plant;
pub mod profile;
pub mod sim;
pub mod sweep;

pub use config::{AsBuilt, VirtualRigConfig};
pub use error::RigError;
