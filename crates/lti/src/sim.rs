//! Time response: allocation-free discrete stepping and `lsim`.
//!
//! Continuous systems are simulated through their exact zero-order-hold discretisation
//! (inputs piecewise constant over each step), so no integration error is added.

use crate::discretize::{c2d, Discretization};
use crate::error::{LtiError, Result};
use crate::matrix::to_row_major;
use crate::ss::{StateSpace, TimeDomain};

/// A discrete system prepared for fast stepping: row-major `[A B; C D]` and state buffers.
/// [`DiscreteStepper::step`] performs no allocation.
#[derive(Debug, Clone)]
pub struct DiscreteStepper {
    n: usize,
    m: usize,
    p: usize,
    ab: Vec<f64>, // n x (n + m), row-major
    cd: Vec<f64>, // p x (n + m), row-major
    xu: Vec<f64>, // [x; u]
    xn: Vec<f64>,
}

impl DiscreteStepper {
    /// Prepares a discrete system (errors for continuous ones).
    pub fn new(sys: &StateSpace) -> Result<Self> {
        if sys.domain().is_continuous() {
            return Err(LtiError::WrongTimeDomain { what: "DiscreteStepper".into(), needed: "discrete" });
        }
        let (n, m, p) = (sys.order(), sys.inputs(), sys.outputs());
        let ab = crate::matrix::stack_cols(sys.a().as_ref(), sys.b().as_ref());
        let cd = crate::matrix::stack_cols(sys.c().as_ref(), sys.d().as_ref());
        Ok(DiscreteStepper {
            n,
            m,
            p,
            ab: to_row_major(ab.as_ref()),
            cd: to_row_major(cd.as_ref()),
            xu: vec![0.0; n + m],
            xn: vec![0.0; n],
        })
    }

    /// Sets the state (length checked).
    pub fn set_state(&mut self, x: &[f64]) -> Result<()> {
        if x.len() != self.n {
            return Err(LtiError::dims("initial state length", self.n, x.len()));
        }
        self.xu[..self.n].copy_from_slice(x);
        Ok(())
    }

    /// Zeroes the state.
    pub fn reset(&mut self) {
        self.xu.iter_mut().for_each(|v| *v = 0.0);
    }

    /// The current state.
    pub fn state(&self) -> &[f64] {
        &self.xu[..self.n]
    }

    /// One step: writes `y[k] = C x[k] + D u[k]` and advances `x[k+1] = A x[k] + B u[k]`.
    /// Slices must have lengths `m` and `p` (debug-checked only, this is the hot loop).
    #[inline]
    pub fn step(&mut self, u: &[f64], y: &mut [f64]) {
        let (n, m, w) = (self.n, self.m, self.n + self.m);
        debug_assert_eq!(u.len(), m);
        debug_assert_eq!(y.len(), self.p);
        self.xu[n..].copy_from_slice(u);
        for (yi, row) in y.iter_mut().zip(self.cd.chunks_exact(w)) {
            *yi = dot(row, &self.xu);
        }
        for (xi, row) in self.xn.iter_mut().zip(self.ab.chunks_exact(w)) {
            *xi = dot(row, &self.xu);
        }
        self.xu[..n].copy_from_slice(&self.xn);
    }
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    // Four independent accumulators let the compiler vectorise without reassociation.
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// Simulated response: `y[k]` for each input sample (row-major `steps x p`) and the final state.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Outputs, `steps x p` row-major.
    pub y: Vec<f64>,
    /// Number of outputs per step.
    pub outputs: usize,
    /// State after the last step.
    pub final_state: Vec<f64>,
}

/// Simulates a discrete system for inputs `u` (row-major `steps x m`) from `x0` (zero if
/// `None`).
pub fn lsim_discrete(sys: &StateSpace, u: &[f64], x0: Option<&[f64]>) -> Result<Response> {
    let (m, p) = (sys.inputs(), sys.outputs());
    let steps = if m == 0 {
        return Err(LtiError::invalid("lsim input count", 0, ">= 1 input"));
    } else {
        u.len() / m
    };
    if u.len() != steps * m {
        return Err(LtiError::dims("lsim input samples (multiple of the input count)", format!("k * {m}"), u.len()));
    }
    if let Some((k, v)) = u.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(LtiError::invalid(format!("lsim input sample {} channel {}", k / m, k % m), v, "finite values"));
    }
    let mut st = DiscreteStepper::new(sys)?;
    if let Some(x0) = x0 {
        st.set_state(x0)?;
    }
    let mut y = vec![0.0; steps * p];
    for (uk, yk) in u.chunks_exact(m).zip(y.chunks_exact_mut(p.max(1))) {
        st.step(uk, yk);
    }
    Ok(Response { y, outputs: p, final_state: st.state().to_vec() })
}

/// Simulates a system with samples `dt` apart: discrete systems must have sample time `dt`,
/// continuous ones are discretised exactly with a zero-order hold on `u`.
pub fn lsim(sys: &StateSpace, u: &[f64], dt: f64, x0: Option<&[f64]>) -> Result<Response> {
    match sys.domain() {
        TimeDomain::Continuous => lsim_discrete(&c2d(sys, dt, Discretization::Zoh)?, u, x0),
        TimeDomain::Discrete(t) => {
            if (t - dt).abs() > 1e-12 * t {
                return Err(LtiError::invalid("lsim time step", dt, format!("the system's sample time {t}")));
            }
            lsim_discrete(sys, u, x0)
        }
    }
}
