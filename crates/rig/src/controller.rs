//! Controllers in the loop: the [`DiscreteController`] trait (allocation-free stepping with a
//! speed input for scheduled controllers), the seed's decentralised PID, and discrete
//! state-space controllers (JSON as `lti` serialises them).
//!
//! PID sign convention (seed Sec. 2.3: KP = -145, KI = -120, KD = -0.3, total gain 3e-5,
//! error in micrometres): the error is `e = (y - r) * 1e6` (measured minus reference, in um)
//! and the command `u = gain (KP e + KI int e dt + KD de/dt)` in amperes. With the seed's
//! negative gains a positive displacement then gives a negative (restoring) current:
//! `gain KP 1e6 = -4350 A/m`, beyond the `|ks|/ki = 3227 A/m` needed to levitate, and
//! `gain KD 1e6 = -9 A s/m` of damping.

use crate::error::{Result, RigError};
use lti::StateSpace;
use runtime::pid::{PidChannel, PidParams};
use runtime::state_space::{Controller, Dims};

/// A sampled controller: `u[k] = K(y[k], ...)`, called once per sample.
pub trait DiscreteController: Send {
    /// Number of measurements it reads.
    fn inputs(&self) -> usize;
    /// Number of commands it writes.
    fn outputs(&self) -> usize;
    /// One sample: reads `y` (m), the rotor speed (rad/s, for scheduled controllers), writes
    /// `u` (A). Must not allocate.
    fn step(&mut self, y: &[f64], speed_rad_s: f64, u: &mut [f64]);
    /// Back to the initial state.
    fn reset(&mut self);
}

/// Gains of one PID channel in the seed's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains {
    /// Proportional gain (A per um, before `total_gain`).
    pub kp: f64,
    /// Integral gain (per um s).
    pub ki: f64,
    /// Derivative gain (per um/s).
    pub kd: f64,
    /// Overall gain multiplying the three terms.
    pub total_gain: f64,
    /// Time constant of the derivative filter (s); 0 = plain backward difference.
    pub derivative_filter_s: f64,
}

impl PidGains {
    /// The seed's stabilising gains (Sec. 2.3), with a derivative filter at 2 kHz.
    pub fn seed() -> Self {
        PidGains {
            kp: -145.0,
            ki: -120.0,
            kd: -0.3,
            total_gain: 3e-5,
            derivative_filter_s: 1.0 / (2.0 * std::f64::consts::PI * 2000.0),
        }
    }
}

/// Decentralised PID: one independent loop per channel (`y_k -> u_k`), each a
/// [`runtime::pid::PidChannel`] (what is deployed is what the rig runs).
#[derive(Debug, Clone)]
pub struct DecentralizedPid {
    gains: PidGains,
    dt: f64,
    channels: Vec<PidChannel<f64>>,
}

impl DecentralizedPid {
    /// `channels` loops sampled every `dt` seconds.
    pub fn new(gains: PidGains, channels: usize, dt: f64) -> Result<Self> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(RigError::InvalidParameter {
                field: "sample_time_s".into(),
                value: dt.to_string(),
                allowed: "> 0 s".into(),
            });
        }
        if !(gains.derivative_filter_s >= 0.0) {
            return Err(RigError::InvalidParameter {
                field: "derivative_filter_s".into(),
                value: gains.derivative_filter_s.to_string(),
                allowed: ">= 0 s".into(),
            });
        }
        let params = PidParams {
            kp: gains.kp,
            ki: gains.ki,
            kd: gains.kd,
            total_gain: gains.total_gain,
            derivative_filter_s: gains.derivative_filter_s,
            dt,
            error_scale: 1e6,
        };
        let channel = PidChannel::new(&params, None).map_err(|e| RigError::InvalidParameter {
            field: "PID gains".into(),
            value: format!("{gains:?}"),
            allowed: e.to_string(),
        })?;
        Ok(DecentralizedPid {
            gains,
            dt,
            channels: vec![channel; channels],
        })
    }
}

impl DecentralizedPid {
    /// The same controller as a discrete state space (per channel, states
    /// `[int e (k-1), e(k-1), d(k-1)]`, input y in m, output u in A), for linear loop analysis;
    /// [`DiscreteController::step`] and this realisation give the same sequence.
    pub fn state_space(&self) -> Result<StateSpace> {
        let g = self.gains;
        let (n, dt, tau) = (self.channels.len(), self.dt, g.derivative_filter_s);
        let (a_d, b_d) = (tau / (tau + dt), 1.0 / (tau + dt));
        let mut a = lti::Mat::<f64>::zeros(3 * n, 3 * n);
        let mut b = lti::Mat::<f64>::zeros(3 * n, n);
        let mut c = lti::Mat::<f64>::zeros(n, 3 * n);
        let mut d = lti::Mat::<f64>::zeros(n, n);
        for k in 0..n {
            let (i, e, dv) = (3 * k, 3 * k + 1, 3 * k + 2);
            a[(i, i)] = 1.0;
            a[(dv, e)] = -b_d;
            a[(dv, dv)] = a_d;
            b[(i, k)] = 1e6 * dt;
            b[(e, k)] = 1e6;
            b[(dv, k)] = 1e6 * b_d;
            c[(k, i)] = g.total_gain * g.ki;
            c[(k, e)] = -g.total_gain * g.kd * b_d;
            c[(k, dv)] = g.total_gain * g.kd * a_d;
            d[(k, k)] = 1e6 * g.total_gain * (g.kp + g.ki * dt + g.kd * b_d);
        }
        Ok(StateSpace::new(a, b, c, d, lti::TimeDomain::Discrete(dt))?)
    }
}

impl DiscreteController for DecentralizedPid {
    fn inputs(&self) -> usize {
        self.channels.len()
    }
    fn outputs(&self) -> usize {
        self.channels.len()
    }
    fn step(&mut self, y: &[f64], _speed_rad_s: f64, u: &mut [f64]) {
        for ((c, &yk), uk) in self.channels.iter_mut().zip(y).zip(u.iter_mut()) {
            *uk = c.step(yk).0;
        }
    }
    fn reset(&mut self) {
        self.channels.iter_mut().for_each(|c| c.reset());
    }
}

/// A discrete state-space controller `x+ = A x + B y, u = C x + D y` (sign: `u` is the
/// current command, `y` the measured displacement), stepped by
/// [`runtime::state_space::Controller`] in `T` arithmetic (`f64`, or `f32` as on a
/// single-precision target: matrices, measurements and commands rounded to `f32`).
#[derive(Debug, Clone)]
pub struct StateSpaceController<T = f64> {
    runtime: Controller<T, Vec<T>, Vec<T>>,
    y: Vec<T>,
    u: Vec<T>,
    m: usize,
    p: usize,
}

impl<T: runtime::Real> StateSpaceController<T> {
    /// Wraps a discrete system whose sample time must equal the rig's `dt`.
    pub fn new(k: &StateSpace, dt: f64) -> Result<Self> {
        match k.domain().sample_time() {
            Some(t) if (t - dt).abs() <= 1e-12 * dt => {}
            other => {
                return Err(RigError::InvalidParameter {
                    field: "controller dt".into(),
                    value: other.map_or("none (a continuous-time system)".into(), |t| format!("{t} s")),
                    allowed: format!("a discrete controller with dt = {dt} s"),
                })
            }
        }
        let (n, m, p) = (k.order(), k.inputs(), k.outputs());
        let dims = Dims {
            states: n,
            inputs: m,
            outputs: p,
        };
        let fused: Vec<T> = lti::sim::fused_matrix(k).into_iter().map(T::from_f64).collect();
        let runtime = Controller::new(
            dims,
            fused,
            None,
            None,
            vec![T::ZERO; n + m],
            vec![T::ZERO; p + n],
            vec![T::ZERO; p],
        )
        .map_err(|e| RigError::InvalidParameter {
            field: "controller matrices".into(),
            value: format!("{n} states, {m} inputs, {p} outputs"),
            allowed: e.to_string(),
        })?;
        Ok(StateSpaceController {
            runtime,
            y: vec![T::ZERO; m],
            u: vec![T::ZERO; p],
            m,
            p,
        })
    }

    /// Checks the controller fits a plant with `sensors` outputs and `actuators` inputs.
    pub fn check_dims(&self, sensors: usize, actuators: usize) -> Result<()> {
        if self.m != sensors {
            return Err(RigError::DimensionMismatch {
                what: "controller inputs vs rig sensors".into(),
                expected: sensors,
                found: self.m,
            });
        }
        if self.p != actuators {
            return Err(RigError::DimensionMismatch {
                what: "controller outputs vs rig actuators".into(),
                expected: actuators,
                found: self.p,
            });
        }
        Ok(())
    }
}

impl<T: runtime::Real + Send> DiscreteController for StateSpaceController<T> {
    fn inputs(&self) -> usize {
        self.m
    }
    fn outputs(&self) -> usize {
        self.p
    }
    fn step(&mut self, y: &[f64], _speed_rad_s: f64, u: &mut [f64]) {
        for (t, &v) in self.y.iter_mut().zip(y) {
            *t = T::from_f64(v);
        }
        self.runtime.step(&self.y, &mut self.u);
        for (o, &v) in u.iter_mut().zip(&self.u) {
            *o = v.to_f64();
        }
    }
    fn reset(&mut self) {
        self.runtime.reset();
    }
}

/// A controller scheduled on the measured rotor speed, stepped by
/// [`runtime::lpv::LpvController`]: the fused matrices of `N >= 2` discrete vertex
/// controllers at equally spaced speeds of the range (same state coordinates, rig convention
/// `u = K y`), the two neighbours of the speed interpolated every sample. A speed outside the
/// range is clamped to it and counted ([`ScheduledController::clamped_samples`]).
#[derive(Debug, Clone)]
pub struct ScheduledController {
    runtime: runtime::lpv::LpvController<f64, Vec<f64>, Vec<f64>>,
    m: usize,
    p: usize,
    clamped: usize,
}

impl ScheduledController {
    /// From discrete vertex controllers at the rig's `dt` (at least two, equally spaced over
    /// the speed range, rad/s).
    pub fn new(vertices: &[&StateSpace], range_rad_s: (f64, f64), dt: f64) -> Result<Self> {
        let Some(k0) = vertices.first() else {
            return Err(RigError::InvalidParameter {
                field: "scheduled controller".into(),
                value: "no vertices".into(),
                allowed: "at least two vertex controllers".into(),
            });
        };
        let (n, m, p) = (k0.order(), k0.inputs(), k0.outputs());
        let mut fused = Vec::with_capacity(vertices.len() * (n + p) * (n + m));
        for (i, v) in vertices.iter().enumerate() {
            StateSpaceController::<f64>::new(v, dt)?;
            if (v.order(), v.inputs(), v.outputs()) != (n, m, p) {
                return Err(RigError::InvalidParameter {
                    field: format!("scheduled controller vertex {}", i + 1),
                    value: format!("{:?} (states, inputs, outputs)", (v.order(), v.inputs(), v.outputs())),
                    allowed: format!("{:?} as vertex 1", (n, m, p)),
                });
            }
            fused.extend(lti::sim::fused_matrix(v));
        }
        let runtime = runtime::lpv::LpvController::new(
            Dims {
                states: n,
                inputs: m,
                outputs: p,
            },
            fused,
            range_rad_s,
            vec![0.0; n + m],
            vec![0.0; p + n],
        )
        .map_err(|e| RigError::InvalidParameter {
            field: "scheduled controller".into(),
            value: format!(
                "{} vertices of {:?} (states, inputs, outputs)",
                vertices.len(),
                (n, m, p)
            ),
            allowed: e.to_string(),
        })?;
        Ok(ScheduledController {
            runtime,
            m,
            p,
            clamped: 0,
        })
    }

    /// Samples at which the speed was outside the controller's range (clamped).
    pub fn clamped_samples(&self) -> usize {
        self.clamped
    }
}

impl DiscreteController for ScheduledController {
    fn inputs(&self) -> usize {
        self.m
    }
    fn outputs(&self) -> usize {
        self.p
    }
    fn step(&mut self, y: &[f64], speed_rad_s: f64, u: &mut [f64]) {
        if self.runtime.step(y, speed_rad_s, u).schedule_clamped {
            self.clamped += 1;
        }
    }
    fn reset(&mut self) {
        self.runtime.reset();
        self.clamped = 0;
    }
}
