//! # ident — system identification from closed-loop rig data
//!
//! The seed's third model (H. Choi 2005, Sec. 2.3, Eq. 2.17-2.23): MIMO ARX estimated by
//! batch least squares and by recursive least squares ([`arx`]), realised in state space and
//! reduced to eighth order with its unstable poles kept ([`realize`]); k-step-ahead
//! validation (seed Figs. 3.1-3.2, [`validate`]); the rig's CSV log and any named-column CSV
//! as input ([`data`]).

#![warn(missing_docs)]

pub mod arx;
pub mod data;
pub mod error;
pub mod mat;
pub mod realize;
pub mod rls;
pub mod validate;

pub use error::IdentError;
