//! # synthesis — robust controller synthesis for amb
//!
//! Seed Sec. 3.1-3.3 (the dissertation designs its "nominal" H-infinity controllers with the
//! MATLAB LMI toolbox): generalized plants ([`plant`]), H-infinity output-feedback synthesis
//! by the Glover-Doyle Riccati formulas for general `D11` ([`riccati`], with the normalisation
//! of `normalize`) and by LMIs ([`lmi`], Gahinet & Apkarian 1994 / Scherer, Gahinet &
//! Chilali 1997, solved by clarabel), independent certificates ([`certificate`]), the seed's
//! Fig. 3.3 interconnection with its nominal weights ([`mixsyn`]), and controllers realised
//! and checked for the sampled rig ([`realize`]). [`hinf`] dispatches between the methods;
//! their shared options and result are in [`options`].

#![warn(missing_docs)]

pub mod certificate;
pub mod error;
pub mod export;
pub mod hinf;
pub mod lmi;
pub mod lpv;
pub mod mixsyn;
mod normalize;
pub mod options;
pub mod pdl;
pub mod plant;
pub mod realize;
pub mod riccati;
pub mod schedule;
mod sdp;
pub mod state_feedback;

pub use certificate::{certify, Certificate};
pub use error::{Assumption, Result, SynthesisError};
pub use hinf::{hinfsyn, ControllerFile, HinfOptions, HinfSynthesis, Method};
pub use plant::{GeneralizedPlant, PlantFile};
