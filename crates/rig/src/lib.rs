//! # rig — the virtual MBRotor test rig (work in progress, issue 4)
//!
//! Building blocks of the simulated rig that plays the Revolve MBRotor of the seed
//! (H. Choi, 2005): the nonlinear differential bias-current AMB actuator, current amplifiers
//! with bandwidth and saturation, and the controllers in the loop (the seed's decentralised
//! PID and discrete state-space controllers), the modal rig plant and a constant-speed
//! closed-loop simulation with SSE per cycle (seed Eq. 3.3). Sweeps, ramps, as-built
//! deviations, CSV logging, plots and the CLI are not built yet.

#![warn(missing_docs)]

pub mod actuator;
pub mod config;
pub mod controller;
pub mod error;
pub mod plant;
pub mod sim;

pub use config::VirtualRigConfig;
pub use error::RigError;
