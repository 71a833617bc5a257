//! Finite-element flexible rotor: Timoshenko shaft elements, rigid disks, sleeves,
//! bearings, AMB actuators and sensors (Friswell et al., *Dynamics of Rotating Machines*,
//! 2010, ch. 5; the seed's Sec. 2.2 used ANSYS solid elements instead).

pub mod assembly;
pub mod bearing_config;
pub mod config;
pub mod element;
pub mod elements;
mod mesh;
pub mod ross;
pub mod ross_amb;
pub mod ross_convert;
pub mod smoothing;
pub mod table;
pub mod taper;
mod validate;

pub use assembly::{FeRotor, RigidBody};
pub use config::FeRotorConfig;
pub use element::ShearCoefficient;
pub use table::{SpeedBearing, TableRange};
