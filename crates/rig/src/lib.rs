//! # rig — the virtual MBRotor test rig (work in progress, issue 4)
//!
//! Building blocks of the simulated rig that plays the Revolve MBRotor of the seed
//! (H. Choi, 2005): the nonlinear differential bias-current AMB actuator, current amplifiers
//! with bandwidth and saturation, and the controllers in the loop (the seed's decentralised
//! PID and discrete state-space controllers). The closed-loop simulator, experiments and
//! metrics are not built yet.

#![warn(missing_docs)]

pub mod actuator;
pub mod controller;
pub mod error;

pub use error::RigError;
