//! The seed's decentralised PID (Sec. 2.3), one channel: the error in micrometres
//! `e = (y - r) 1e6`, backward-Euler integral, derivative filtered by `tau d' + d = e'`
//! (backward Euler), `u = g (KP e + KI int e + KD d)` in amperes.
//!
//! Anti-windup: conditional integration (Astrom & Hagglund, *Advanced PID Control*, 2006,
//! Sec. 3.5): while the command is clamped to its limits the integral is held (the step's
//! increment is undone), so it cannot wind up; without limits the channel is the linear PID.

use crate::{Real, RuntimeError, StepStatus};

/// One PID channel.
#[derive(Debug, Clone, Copy)]
pub struct PidChannel<T> {
    kp: T,
    ki: T,
    kd: T,
    dt: T,
    e_scale: T,
    /// `tau / (tau + dt)`.
    a_d: T,
    /// `1 / (tau + dt)`.
    b_d: T,
    limits: Option<(T, T)>,
    integ: T,
    prev_e: T,
    deriv: T,
}

/// The gains of a channel in the seed's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidParams {
    /// Proportional gain (per um, before `total_gain`).
    pub kp: f64,
    /// Integral gain (per um s).
    pub ki: f64,
    /// Derivative gain (per um/s).
    pub kd: f64,
    /// Overall gain.
    pub total_gain: f64,
    /// Derivative filter time constant (s); 0: plain backward difference.
    pub derivative_filter_s: f64,
    /// Sample time (s).
    pub dt: f64,
    /// Measurement to error scale (1e6: metres to micrometres).
    pub error_scale: f64,
}

impl<T: Real> PidChannel<T> {
    /// A channel at rest; `limits` clamps the command (`lower <= upper`).
    pub fn new(p: &PidParams, limits: Option<(f64, f64)>) -> Result<Self, RuntimeError> {
        let all = [
            p.kp,
            p.ki,
            p.kd,
            p.total_gain,
            p.derivative_filter_s,
            p.dt,
            p.error_scale,
        ];
        if all.iter().any(|v| !v.is_finite()) {
            return Err(RuntimeError::NotFinite { what: "PID parameters" });
        }
        if !(p.dt > 0.0) || !(p.derivative_filter_s >= 0.0) {
            return Err(RuntimeError::Range {
                what: "PID dt (> 0) or derivative filter (>= 0)",
            });
        }
        if let Some((lo, hi)) = limits {
            if lo.is_nan() || hi.is_nan() {
                return Err(RuntimeError::NotFinite { what: "PID limits" });
            }
            if lo > hi {
                return Err(RuntimeError::Limits { channel: 0 });
            }
        }
        let tau = p.derivative_filter_s;
        Ok(PidChannel {
            kp: T::from_f64(p.total_gain * p.kp),
            ki: T::from_f64(p.total_gain * p.ki),
            kd: T::from_f64(p.total_gain * p.kd),
            dt: T::from_f64(p.dt),
            e_scale: T::from_f64(p.error_scale),
            a_d: T::from_f64(tau / (tau + p.dt)),
            b_d: T::from_f64(1.0 / (tau + p.dt)),
            limits: limits.map(|(a, b)| (T::from_f64(a), T::from_f64(b))),
            integ: T::ZERO,
            prev_e: T::ZERO,
            deriv: T::ZERO,
        })
    }

    /// One sample with measurement `y` (reference 0): the command.
    #[inline]
    pub fn step(&mut self, y: T) -> (T, StepStatus) {
        let e = y * self.e_scale;
        let increment = e * self.dt;
        self.integ += increment;
        self.deriv = self.a_d * self.deriv + self.b_d * (e - self.prev_e);
        self.prev_e = e;
        let u = self.kp * e + self.ki * self.integ + self.kd * self.deriv;
        let mut status = StepStatus::default();
        let u = match self.limits {
            Some((lo, hi)) if u < lo || u > hi => {
                status.saturated = true;
                self.integ = self.integ - increment;
                if u < lo {
                    lo
                } else {
                    hi
                }
            }
            _ => u,
        };
        (u, status)
    }

    /// Back to rest.
    pub fn reset(&mut self) {
        self.integ = T::ZERO;
        self.prev_e = T::ZERO;
        self.deriv = T::ZERO;
    }
}
