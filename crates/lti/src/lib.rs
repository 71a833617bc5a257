//! # lti — linear time-invariant systems for amb
//!
//! State-space systems in continuous and discrete time, interconnection (series, feedback,
//! LFTs, `augw`), weights, frequency response, discretisation, Lyapunov and Riccati
//! equations, H2 and H-infinity norms, balanced truncation and simulation.
//!
//! Numerical sources are cited per module; the core references are
//! Laub (1979) and Arnold & Laub (1984) for Riccati equations, Bartels & Stewart (1972)
//! for Lyapunov equations, Bruinsma & Steinbuch (1990) for the H-infinity norm,
//! Higham (2005) for the matrix exponential, and Zhou, Doyle & Glover (1996) for
//! interconnections and balanced truncation.

#![warn(missing_docs)]

pub mod analysis;
pub mod balred;
pub mod banded;
pub mod banded_real;
pub mod conic;
pub mod connect;
pub mod discretize;
pub mod eig;
pub mod error;
pub mod freq;
pub mod hamiltonian;
pub mod hermitian;
pub mod interconnect;
pub mod krylov;
mod lapack;
pub use lapack::{blas_threads, set_blas_threads};
pub mod lp;
pub mod lyap;
pub mod matrix;
pub mod norms;
pub mod range;
pub mod riccati;
pub mod rng;
pub mod sdp;
pub mod sim;
pub mod ss;
pub mod weights;

pub use error::{LtiError, Result};
pub use faer::Mat;
pub use num_complex::Complex64;
pub use ss::{SignalNames, StateSpace, TimeDomain};
