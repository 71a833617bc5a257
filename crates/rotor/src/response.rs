//! Steady-state forced response of an FE rotor (what ROSS users run beside the Campbell
//! diagram): the response to unbalances over a speed range, and the frequency response
//! between two DOFs at a fixed speed.
//!
//! With `q(t) = Re(Q e^{i w t})`, `M q'' + (C + Omega G) q' + K q = f` gives
//! `(K - w^2 M + i w (C + Omega G)) Q = F` (Friswell et al. 2010, Sec. 7.2). An unbalance
//! `m e` at angle `phi` spinning at `Omega` loads its node with
//! `f_x = m e Omega^2 cos(Omega t + phi)`, `f_y = m e Omega^2 sin(Omega t + phi)` (turning
//! from x to y, the spin's sense), so `w = Omega`, `F_x = m e Omega^2 e^{i phi}` and
//! `F_y = -i F_x`. Bearings with coefficient tables are taken at the excitation frequency
//! (for unbalance: the speed), as ROSS does. Each frequency is one banded complex solve
//! (`lti::banded`, half-bandwidth 7): 1000 speeds of the 224-DOF compressor take 0.35 s.

use crate::error::{Result, RotorError};
use crate::fe::assembly::{dof, X, Y};
use crate::fe::FeRotor;
use lti::banded::complex_banded_solve;
use lti::matrix::CMat;
use lti::Complex64;
use rayon::prelude::*;
use serde::Serialize;

/// An unbalance at a node.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Unbalance {
    /// Node index.
    pub node: usize,
    /// Magnitude `m e` (kg m).
    pub magnitude_kg_m: f64,
    /// Angular position at `t = 0` (rad, from x towards y).
    pub phase_rad: f64,
}

/// A translational direction at a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Horizontal `x`.
    X,
    /// Vertical `y`.
    Y,
}

impl Direction {
    fn offset(self) -> usize {
        match self {
            Direction::X => X,
            Direction::Y => Y,
        }
    }
}

/// Complex amplitudes per speed at the requested nodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnbalanceResponse {
    /// Speeds (rad/s).
    pub speeds_rad_s: Vec<f64>,
    /// The nodes.
    pub nodes: Vec<usize>,
    /// `x[k][s]`: x amplitude at `nodes[k]`, speed `s` (m), as `[re, im]`.
    pub x: Vec<Vec<[f64; 2]>>,
    /// `y[k][s]`, the same for y.
    pub y: Vec<Vec<[f64; 2]>>,
}

fn check_node(rotor: &FeRotor, node: usize, what: &str) -> Result<()> {
    if node >= rotor.nodes.len() {
        return Err(RotorError::InvalidParameter {
            field: what.into(),
            value: node.to_string(),
            allowed: format!("a node 0..={}", rotor.nodes.len() - 1),
        });
    }
    Ok(())
}

/// Largest number of speeds or frequencies of one response (each is one complex solve).
pub const MAX_POINTS: usize = 100_000;

fn check_points(v: &[f64], what: &str) -> Result<()> {
    if v.is_empty() || v.len() > MAX_POINTS || v.iter().any(|w| !w.is_finite()) {
        return Err(RotorError::InvalidParameter {
            field: what.into(),
            value: format!("{} values", v.len()),
            allowed: format!("1..={MAX_POINTS} finite values"),
        });
    }
    Ok(())
}

/// The dynamic stiffness `K - w^2 M + i w (C + Omega G)` with the bearings at `w`.
fn dynamic_stiffness(rotor: &FeRotor, w: f64, spin: f64) -> Result<CMat> {
    let (m, k, c) = rotor.supported_at(w)?;
    let n = rotor.ndof();
    Ok(CMat::from_fn(n, n, |i, j| {
        Complex64::new(k[(i, j)] - w * w * m[(i, j)], w * (c[(i, j)] + spin * rotor.g[(i, j)]))
    }))
}

/// The steady response to `unbalances` at each speed of `speeds_rad_s`, at `nodes`.
pub fn unbalance_response(
    rotor: &FeRotor,
    unbalances: &[Unbalance],
    speeds_rad_s: &[f64],
    nodes: &[usize],
) -> Result<UnbalanceResponse> {
    check_points(speeds_rad_s, "speeds")?;
    for u in unbalances {
        check_node(rotor, u.node, "unbalance node")?;
        if !(u.magnitude_kg_m.is_finite() && u.phase_rad.is_finite()) {
            return Err(RotorError::InvalidParameter {
                field: "unbalance".into(),
                value: format!("{} kg m at {} rad", u.magnitude_kg_m, u.phase_rad),
                allowed: "finite magnitude and phase".into(),
            });
        }
    }
    for &n in nodes {
        check_node(rotor, n, "response node")?;
    }
    let per_speed: Vec<Vec<(Complex64, Complex64)>> = speeds_rad_s
        .par_iter()
        .map(|&w| -> Result<Vec<(Complex64, Complex64)>> {
            if w == 0.0 {
                // No force at standstill: the response is zero (and the free rotor's
                // dynamic stiffness at 0 may be singular).
                return Ok(nodes.iter().map(|_| (Complex64::ZERO, Complex64::ZERO)).collect());
            }
            let d = dynamic_stiffness(rotor, w, w)?;
            let mut f = CMat::zeros(rotor.ndof(), 1);
            for u in unbalances {
                let fx = Complex64::from_polar(u.magnitude_kg_m * w * w, u.phase_rad);
                f[(dof(u.node, X), 0)] += fx;
                f[(dof(u.node, Y), 0)] += Complex64::new(0.0, -1.0) * fx;
            }
            let q = complex_banded_solve("dynamic stiffness", d.as_ref(), f.as_ref())?;
            Ok(nodes.iter().map(|&n| (q[(dof(n, X), 0)], q[(dof(n, Y), 0)])).collect())
        })
        .collect::<Result<_>>()?;
    let pick = |sel: fn(&(Complex64, Complex64)) -> Complex64| -> Vec<Vec<[f64; 2]>> {
        (0..nodes.len())
            .map(|k| {
                per_speed
                    .iter()
                    .map(|s| {
                        let z = sel(&s[k]);
                        [z.re, z.im]
                    })
                    .collect()
            })
            .collect()
    };
    Ok(UnbalanceResponse {
        speeds_rad_s: speeds_rad_s.to_vec(),
        nodes: nodes.to_vec(),
        x: pick(|p| p.0),
        y: pick(|p| p.1),
    })
}

/// The frequency response `Q_out / F_in` (m/N) between two translational DOFs at a fixed
/// rotor speed `spin_rad_s`, over excitation frequencies `freqs_rad_s`, as `[re, im]`.
pub fn frequency_response(
    rotor: &FeRotor,
    spin_rad_s: f64,
    input: (usize, Direction),
    output: (usize, Direction),
    freqs_rad_s: &[f64],
) -> Result<Vec<[f64; 2]>> {
    check_points(freqs_rad_s, "frequencies")?;
    check_node(rotor, input.0, "input node")?;
    check_node(rotor, output.0, "output node")?;
    if !spin_rad_s.is_finite() {
        return Err(RotorError::InvalidParameter {
            field: "speed".into(),
            value: spin_rad_s.to_string(),
            allowed: "a finite speed".into(),
        });
    }
    let (i_in, i_out) = (dof(input.0, input.1.offset()), dof(output.0, output.1.offset()));
    freqs_rad_s
        .par_iter()
        .map(|&w| {
            let d = dynamic_stiffness(rotor, w, spin_rad_s)?;
            let mut f = CMat::zeros(rotor.ndof(), 1);
            f[(i_in, 0)] = Complex64::new(1.0, 0.0);
            let q = complex_banded_solve("dynamic stiffness", d.as_ref(), f.as_ref())?;
            Ok([q[(i_out, 0)].re, q[(i_out, 0)].im])
        })
        .collect()
}
