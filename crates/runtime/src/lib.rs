//! # runtime — controllers as they run on the machine
//!
//! `#![no_std]`, no allocation, generic over `f32` and `f64` ([`Real`]). What the virtual
//! rig steps is what is deployed: the rig's closed loop runs every controller through this
//! crate, and `amb export` writes the same arithmetic as C99.
//!
//! - [`state_space`]: the discrete controller `x+ = A x + B y`, `u = C x + D y` with output
//!   saturation and observer-form anti-windup, bumpless start and reset; a slice-backed
//!   variant ([`state_space::Controller`]) and a fixed-size one with const generics
//!   ([`state_space::FixedController`]).
//! - [`pid`]: the seed's decentralised PID (Sec. 2.3) with conditional integration.
//! - [`lpv`]: a controller scheduled on one parameter, its matrices interpolated between
//!   two vertices every step.
//!
//! Matrices are stored column-major as the fused block `[[C, D], [A, B]]` (`(p + n) x (n +
//! m)`), so one pass of column AXPYs gives `[u; x+]` from `[x; y]`.

#![no_std]
#![warn(missing_docs)]
// Small dense linear algebra reads as the formulas with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod lpv;
pub mod pid;
pub mod state_space;

use core::ops::{Add, AddAssign, Mul, Neg, Sub};

/// The floating-point types a controller runs in.
pub trait Real:
    Copy + PartialOrd + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self> + AddAssign
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// From `f64` (rounded for `f32`).
    fn from_f64(v: f64) -> Self;
    /// To `f64` (exact).
    fn to_f64(self) -> f64;
    /// Finite (not NaN or infinite).
    fn finite(self) -> bool;
    /// NaN.
    fn nan(self) -> bool;
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    fn from_f64(v: f64) -> Self {
        v
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn nan(self) -> bool {
        self.is_nan()
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    fn to_f64(self) -> f64 {
        self as f64
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn nan(self) -> bool {
        self.is_nan()
    }
}

/// Why a controller could not be built or started (no allocation: static texts and sizes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RuntimeError {
    /// A buffer or matrix has the wrong length.
    Length {
        /// Which buffer.
        what: &'static str,
        /// Length needed.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// A matrix entry, limit or parameter is NaN or infinite.
    NotFinite {
        /// Which one.
        what: &'static str,
    },
    /// A saturation limit has `lower > upper`.
    Limits {
        /// The output channel.
        channel: usize,
    },
    /// The bumpless start's `C C^T` is singular (an output the state cannot reach).
    Unreachable,
    /// A parameter outside its allowed range.
    Range {
        /// Which one.
        what: &'static str,
    },
}

impl core::fmt::Display for RuntimeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RuntimeError::Length { what, expected, found } => {
                write!(f, "{what}: length {found}, expected {expected}")
            }
            RuntimeError::NotFinite { what } => write!(f, "{what}: not finite"),
            RuntimeError::Limits { channel } => write!(f, "saturation limits of output {channel}: lower > upper"),
            RuntimeError::Unreachable => write!(f, "bumpless start: C C^T is singular"),
            RuntimeError::Range { what } => write!(f, "{what}: out of range"),
        }
    }
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StepStatus {
    /// An output was clamped to its limits (anti-windup acted).
    pub saturated: bool,
    /// The scheduling parameter was outside the controller's range and was clamped to it
    /// (LPV controllers only).
    pub schedule_clamped: bool,
}

pub(crate) fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), RuntimeError> {
    if expected != found {
        return Err(RuntimeError::Length { what, expected, found });
    }
    Ok(())
}

pub(crate) fn check_finite<T: Real>(what: &'static str, v: &[T]) -> Result<(), RuntimeError> {
    if v.iter().any(|x| !x.finite()) {
        return Err(RuntimeError::NotFinite { what });
    }
    Ok(())
}

/// `out = M v` for column-major `M` with `out.len()` rows (column AXPYs; allocation-free).
#[inline]
pub(crate) fn matvec<T: Real>(m: &[T], v: &[T], out: &mut [T]) {
    out.iter_mut().for_each(|o| *o = T::ZERO);
    let rows = out.len();
    if rows == 0 {
        return;
    }
    for (col, &vj) in m.chunks_exact(rows).zip(v) {
        for (o, &c) in out.iter_mut().zip(col) {
            *o += c * vj;
        }
    }
}

/// `out += k M v` for column-major `M`.
#[inline]
pub(crate) fn matvec_acc<T: Real>(m: &[T], v: &[T], k: T, out: &mut [T]) {
    let rows = out.len();
    if rows == 0 {
        return;
    }
    for (col, &vj) in m.chunks_exact(rows).zip(v) {
        let kv = k * vj;
        for (o, &c) in out.iter_mut().zip(col) {
            *o += c * kv;
        }
    }
}

/// Clamps `u` into `[lower, upper]` channel by channel; writes `u_sat - u` into `excess`
/// and says whether any channel was clamped.
#[inline]
pub(crate) fn saturate<T: Real>(u: &mut [T], lower: &[T], upper: &[T], excess: &mut [T]) -> bool {
    let mut any = false;
    for i in 0..u.len() {
        let v = u[i];
        let s = if v < lower[i] {
            lower[i]
        } else if v > upper[i] {
            upper[i]
        } else {
            v
        };
        excess[i] = s - v;
        if s != v {
            any = true;
            u[i] = s;
        }
    }
    any
}
