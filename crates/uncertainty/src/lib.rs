//! # uncertainty — model error and Confidence Interval Networks
//!
//! The core idea of the seed (H. Choi 2005, Ch. 4 and Appendices D-E): learn statistical
//! bounds of a model error from data with RBF networks trained by an asymmetric bilinear
//! cost, so that they estimate quantiles ([`rbf`], [`train`]); a pair of such networks is a
//! Confidence Interval Network ([`cin`]), here with split-conformal calibration that makes
//! its coverage a finite-sample guarantee; closed-loop frequency responses ([`frf`]) give
//! the model-error samples, and [`weight`] fits a stable minimum-phase overbound W_delta.

#![warn(missing_docs)]

pub mod cin;
pub mod conformal;
pub mod error;
pub mod frf;
pub mod rbf;
pub mod train;
pub mod weight;

pub use error::UncertaintyError;
