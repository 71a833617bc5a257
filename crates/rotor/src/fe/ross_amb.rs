//! ROSS's `MagneticBearingElement` as an AMB: the electromagnet's linearisation, its PID, the
//! equivalent bearing coefficients ROSS saves, and the closed loop with the PID's own states.
//!
//! A ROSS 2.3.0 file keeps the physical parameters (`g0, i0, ag, nw, alpha, k_amp, k_sense,
//! kp_pid, ki_pid, kd_pid, n_f`) beside the coefficient tables it derived from them (and names
//! the table `BearingElement_<tag>`). ROSS's linearisation (Schweitzer & Maslen, *Magnetic
//! Bearings*, 2009, p. 343, with the pole angle `alpha`, `mu0 = 4 pi 1e-7`):
//! `ks = -4 i0^2 cos(alpha) mu0 nw^2 ag / (4 g0^3)` (negative: the open-loop stiffness),
//! `ki = 4 i0 cos(alpha) mu0 nw^2 ag / (4 g0^2)`; the controller
//! `C(s) = kp + ki_pid / s + kd s / (1 + s / n_f)` from sensed displacement to current
//! (negative feedback), and at frequency `w` the equivalent coefficients
//! `k(w) = ks + ki k_amp k_sense Re C(jw)`, `c(w) = ki k_amp k_sense Im C(jw) / w`
//! (the same on both axes; ROSS's axis rotation of an isotropic pair is the identity).
//!
//! ROSS's modal analysis evaluates `k, c` at the spin speed for every mode; the closed loop
//! here ([`closed_loop_modes`]) keeps the PID's integrator and derivative filter as states,
//! so each mode sees the controller at its own frequency.

use super::assembly::{dof, FeRotor, X, Y};
use crate::error::{Result, RotorError};
use crate::modal::{first_order, first_order_modes, Mode};
use lti::{Complex64, Mat};
use serde::Serialize;
use toml::{Table, Value};

/// ROSS's default pole angle (rad): 22.5 degrees written to 8 decimals, kept as written so
/// that a file without `alpha` gives ROSS's numbers.
#[allow(clippy::approx_constant)]
const ROSS_POLE_ANGLE: f64 = 0.392_699_08;

/// Permeability of vacuum (H/m), as ROSS writes it.
const MU0: f64 = 4.0 * std::f64::consts::PI * 1e-7;

/// A magnetic bearing read from a ROSS file: electromagnet, sensor, amplifier and PID.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RossAmb {
    /// Element name (the TOML table).
    pub name: String,
    /// Node.
    pub node: usize,
    /// Nominal air gap (m).
    pub g0: f64,
    /// Bias current (A).
    pub i0: f64,
    /// Pole area (m^2).
    pub ag: f64,
    /// Turns per coil.
    pub nw: f64,
    /// Pole angle (rad).
    pub alpha: f64,
    /// Amplifier gain (A per controller unit).
    pub k_amp: f64,
    /// Sensor gain (controller units per m).
    pub k_sense: f64,
    /// PID proportional gain.
    pub kp: f64,
    /// PID integral gain (1/s).
    pub ki_pid: f64,
    /// PID derivative gain (s).
    pub kd: f64,
    /// Derivative filter corner (rad/s).
    pub n_f: f64,
}

fn field(name: &str, t: &Table, key: &str, default: Option<f64>) -> Result<f64> {
    let bad = |v: String| RotorError::InvalidParameter {
        field: format!("\"{name}\".{key}"),
        value: v,
        allowed: "a finite number (or a list of two equal ones, one per axis)".into(),
    };
    let v = match t.get(key) {
        None => return default.ok_or_else(|| bad("missing".into())),
        Some(Value::Array(a)) if a.len() == 2 && a[0] == a[1] => a[0].clone(),
        Some(v) => v.clone(),
    };
    match v {
        Value::Float(x) if x.is_finite() => Ok(x),
        Value::Integer(x) => Ok(x as f64),
        other => Err(bad(other.to_string())),
    }
}

impl RossAmb {
    /// The AMB of a ROSS bearing table that carries magnetic-bearing parameters (`g0`);
    /// `None` for an ordinary bearing.
    pub(crate) fn from_table(name: &str, node: usize, t: &Table) -> Result<Option<Self>> {
        if !t.contains_key("g0") {
            return Ok(None);
        }
        let f = |k: &str, d: Option<f64>| field(name, t, k, d);
        let amb = RossAmb {
            name: name.to_string(),
            node,
            g0: f("g0", None)?,
            i0: f("i0", None)?,
            ag: f("ag", None)?,
            nw: f("nw", None)?,
            alpha: f("alpha", Some(ROSS_POLE_ANGLE))?,
            k_amp: f("k_amp", Some(1.0))?,
            k_sense: f("k_sense", Some(1.0))?,
            kp: f("kp_pid", Some(0.0))?,
            ki_pid: f("ki_pid", Some(0.0))?,
            kd: f("kd_pid", Some(0.0))?,
            n_f: f("n_f", Some(10_000.0))?,
        };
        let positive = [("g0", amb.g0), ("ag", amb.ag), ("nw", amb.nw), ("n_f", amb.n_f)];
        if let Some((k, v)) = positive.iter().find(|(_, v)| *v <= 0.0) {
            return Err(RotorError::InvalidParameter {
                field: format!("\"{name}\".{k}"),
                value: v.to_string(),
                allowed: "> 0".into(),
            });
        }
        Ok(Some(amb))
    }

    /// Open-loop (negative) position stiffness ks (N/m).
    pub fn ks(&self) -> f64 {
        -4.0 * self.i0.powi(2) * self.alpha.cos() * MU0 * self.nw.powi(2) * self.ag / (4.0 * self.g0.powi(3))
    }

    /// Current gain ki (N/A).
    pub fn ki(&self) -> f64 {
        4.0 * self.i0 * self.alpha.cos() * MU0 * self.nw.powi(2) * self.ag / (4.0 * self.g0.powi(2))
    }

    /// The PID's frequency response `C(jw)`.
    pub fn controller(&self, w: f64) -> Complex64 {
        let s = Complex64::new(0.0, w);
        self.kp + self.ki_pid / s + self.kd * s / (1.0 + s / self.n_f)
    }

    /// Equivalent stiffness (N/m) and damping (N s/m) at `w` (rad/s, > 0), as ROSS derives
    /// its tables.
    pub fn equivalent(&self, w: f64) -> (f64, f64) {
        let g = self.ki() * self.k_amp * self.k_sense;
        let c = self.controller(w);
        (self.ks() + g * c.re, g * c.im / w)
    }
}

/// Modes at spin `omega` (rad/s) of the rotor with its AMBs in closed loop: each AMB as its
/// actuator (ks, ki at its node on both axes) with its PID's integrator and filtered
/// derivative as states; the rotor's other bearings at `omega`, the AMBs' equivalent
/// coefficient tables (same name) left out. Oscillatory modes sorted by damped frequency;
/// whirl from the rotor part of each eigenvector.
pub fn closed_loop_modes(rotor: &FeRotor, ambs: &[RossAmb], omega: f64) -> Result<Vec<Mode>> {
    let mut plain = rotor.clone();
    plain.speed_bearings.retain(|b| !ambs.iter().any(|a| a.name == b.name));
    let (m, mut k, c) = plain.supported_at(omega)?;
    let n = rotor.ndof();
    let na = 2 * ambs.len();
    // Actuator axes [a1 x, a1 y, a2 x, ..]: DOF and AMB of each.
    let axes: Vec<(usize, &RossAmb)> = ambs
        .iter()
        .flat_map(|a| [(dof(a.node, X), a), (dof(a.node, Y), a)])
        .collect();
    for &(d, a) in &axes {
        k[(d, d)] += a.ks();
    }
    let d = &c + &rotor.g * lti::matrix::scale(omega);
    let rotor_part = first_order(&m, &k, &d)?;
    // States [q, v, z1 (integrators), z2 (derivative filters)]; per axis, with the error
    // e = -k_sense q_axis: z1' = e, z2' = -n_f z2 + e, current
    // i = k_amp (ki_pid z1 - kd n_f^2 z2 + (kp + kd n_f) e), force ki i on the axis DOF.
    let ns = 2 * n + 2 * na;
    let mut a_cl = Mat::<f64>::zeros(ns, ns);
    for i in 0..2 * n {
        for j in 0..2 * n {
            a_cl[(i, j)] = rotor_part[(i, j)];
        }
    }
    // M^-1 B: the acceleration per unit force at each axis DOF.
    let mut b = Mat::<f64>::zeros(n, na);
    for (j, &(dd, _)) in axes.iter().enumerate() {
        b[(dd, j)] = 1.0;
    }
    let mb = lti::matrix::solve("mass matrix", m.as_ref(), b.as_ref())?;
    for (j, &(dd, a)) in axes.iter().enumerate() {
        let force_per_unit = a.ki() * a.k_amp;
        let direct = -force_per_unit * (a.kp + a.kd * a.n_f) * a.k_sense;
        let (z1, z2) = (2 * n + j, 2 * n + na + j);
        for i in 0..n {
            a_cl[(n + i, dd)] += mb[(i, j)] * direct;
            a_cl[(n + i, z1)] = mb[(i, j)] * force_per_unit * a.ki_pid;
            a_cl[(n + i, z2)] = -mb[(i, j)] * force_per_unit * a.kd * a.n_f * a.n_f;
        }
        a_cl[(z1, dd)] = -a.k_sense;
        a_cl[(z2, dd)] = -a.k_sense;
        a_cl[(z2, z2)] = -a.n_f;
    }
    first_order_modes(&a_cl, n, rotor.nodes.len())
}
