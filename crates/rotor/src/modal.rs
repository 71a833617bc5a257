//! Modal analysis of FE rotors: free-free modes (mass-normalised), modes of the supported
//! rotor at speed (damped natural frequency, damping ratio, forward/backward whirl), and
//! Campbell diagrams with critical speeds.
//!
//! Supported modes solve the first-order form of `M q'' + (C + Omega G) q' + K q = 0`.
//! The Campbell diagram solves each speed in a reduced basis — the lowest non-rotating
//! undamped modes of the supported rotor — as rotordynamics codes do (Friswell et al. 2010,
//! Sec. 6.6); [`CampbellOptions::basis_modes`] sets its size and the error it costs is
//! measured against the full model in the tests and the report.

use crate::error::{Result, RotorError};
use crate::fe::FeRotor;
use lti::matrix::{block, eye, symmetric_generalized_eigen, zeros};
use lti::{Complex64, Mat};
use rayon::prelude::*;
use serde::Serialize;

/// Whirl direction of a mode relative to the spin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Whirl {
    /// Orbit turns with the spin.
    Forward,
    /// Orbit turns against the spin.
    Backward,
    /// No definite direction (planar orbit, e.g. at standstill or anisotropic supports).
    Mixed,
}

/// One mode at a speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mode {
    /// Eigenvalue (1/s).
    pub eigenvalue: [f64; 2],
    /// Undamped natural frequency |lambda| (Hz).
    pub natural_frequency_hz: f64,
    /// Damped natural frequency Im(lambda) (Hz).
    pub frequency_hz: f64,
    /// Damping ratio -Re(lambda)/|lambda|.
    pub damping_ratio: f64,
    /// Whirl direction.
    pub whirl: Whirl,
}

/// Free-free bending modes: eigenvalues `omega^2` ascending and mass-normalised shapes
/// (`Phi^T M Phi = I`, `Phi^T K Phi = diag(omega^2)`) of the shaft without supports.
pub fn free_free(rotor: &FeRotor) -> Result<(Vec<f64>, Mat<f64>)> {
    Ok(symmetric_generalized_eigen(rotor.k_shaft.as_ref(), rotor.m.as_ref())?)
}

/// Free-free natural frequencies in Hz, each distinct frequency once (the two bending planes
/// of an axisymmetric rotor give identical pairs), rigid-body modes included as 0.
pub fn free_free_hz(rotor: &FeRotor) -> Result<Vec<f64>> {
    let (lam, _) = free_free(rotor)?;
    // Planes are decoupled and identical without supports: take every other value.
    let scale = lam.last().copied().unwrap_or(1.0).abs().max(1.0);
    Ok(lam
        .iter()
        .step_by(2)
        .map(|&l| {
            if l.abs() <= 1e-10 * scale {
                0.0
            } else {
                l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
            }
        })
        .collect())
}

pub(crate) fn whirl_of(v: &[Complex64], nnodes: usize) -> Whirl {
    // Sum over nodes of Im(conj(X) Y): negative for x -> y (counter-clockwise, the spin's
    // sense) orbits of X e^{i w t} with w > 0.
    let (mut s, mut norm) = (0.0, 0.0);
    for n in 0..nnodes {
        let (x, y) = (v[4 * n], v[4 * n + 2]);
        s += (x.conj() * y).im;
        norm += x.norm_sqr() + y.norm_sqr();
    }
    if s.abs() <= 1e-6 * norm {
        Whirl::Mixed
    } else if s < 0.0 {
        Whirl::Forward
    } else {
        Whirl::Backward
    }
}

pub(crate) fn mode_of(l: Complex64, whirl: Whirl) -> Mode {
    let tau = 2.0 * std::f64::consts::PI;
    Mode {
        eigenvalue: [l.re, l.im],
        natural_frequency_hz: l.norm() / tau,
        frequency_hz: l.im / tau,
        damping_ratio: if l.norm() > 0.0 { -l.re / l.norm() } else { 0.0 },
        whirl,
    }
}

/// Mass, stiffness and damping of the rotor on its bearings and coupling at `omega_rad_s`
/// (speed-dependent bearings at that speed); an error for an unsupported rotor.
pub fn supported_matrices(rotor: &FeRotor, omega_rad_s: f64) -> Result<(Mat<f64>, Mat<f64>, Mat<f64>)> {
    if !rotor.is_supported() {
        return Err(RotorError::Unsupported {
            what: "supported modes".into(),
            reason: "the rotor has no bearings or coupling ([[fe.bearings]]): it is unconstrained; use free-free modes"
                .into(),
        });
    }
    rotor.supported_at(omega_rad_s)
}

/// Modes of the supported rotor at `omega_rad_s` from the full model, sorted by damped
/// frequency; only oscillatory modes (Im > 0) are returned.
pub fn supported_modes(rotor: &FeRotor, omega_rad_s: f64) -> Result<Vec<Mode>> {
    let (m, k, c) = supported_matrices(rotor, omega_rad_s)?;
    let n = rotor.ndof();
    let a = first_order(&m, &k, &(&c + &rotor.g * lti::matrix::scale(omega_rad_s)))?;
    first_order_modes(&a, n, rotor.nodes.len())
}

/// The oscillatory modes (Im > 0) of a first-order state matrix whose first `n` states are
/// the rotor's DOFs (whirl from them), sorted by damped frequency.
pub(crate) fn first_order_modes(a: &Mat<f64>, n: usize, nnodes: usize) -> Result<Vec<Mode>> {
    let (ev, vecs) = lti::eig::eigenvectors(a.as_ref())?;
    let mut modes: Vec<Mode> = ev
        .iter()
        .enumerate()
        .filter(|(_, l)| l.im > 1e-9 * l.norm().max(1.0))
        .map(|(j, &l)| {
            let v: Vec<Complex64> = (0..n).map(|i| vecs[(i, j)]).collect();
            mode_of(l, whirl_of(&v, nnodes))
        })
        .collect();
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Ok(modes)
}

/// The `count` modes of smallest eigenvalue magnitude, sorted by damped frequency: ROSS's
/// selection in `Rotor.run_modal` (a shift-invert eigensolver about 0), which leaves out
/// heavily damped high modes that sorting by damped frequency alone would list first.
pub fn lowest_modes(mut modes: Vec<Mode>, count: usize) -> Vec<Mode> {
    modes.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
    modes.truncate(count);
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    modes
}

/// `[[0, I], [-M^-1 K, -M^-1 D]]`.
pub fn first_order(m: &Mat<f64>, k: &Mat<f64>, d: &Mat<f64>) -> Result<Mat<f64>> {
    let n = m.nrows();
    let mk = lti::matrix::solve("mass matrix", m.as_ref(), k.as_ref())?;
    let md = lti::matrix::solve("mass matrix", m.as_ref(), d.as_ref())?;
    Ok(block(&[
        vec![Some(zeros(n, n).as_ref()), Some(eye(n).as_ref())],
        vec![Some((-mk).as_ref()), Some((-md).as_ref())],
    ])?)
}

/// Options of a Campbell diagram. Only resonant modes (damping ratio at most
/// [`CRITICAL_DAMPING_LIMIT`]) are tracked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CampbellOptions {
    /// Number of modes (by damped frequency) reported per speed.
    pub modes: usize,
    /// Size of the reduced basis (non-rotating supported modes); `None` solves the full model.
    pub basis_modes: Option<usize>,
}

/// A Campbell diagram: modes per speed and the critical speeds.
#[derive(Debug, Clone, Serialize)]
pub struct Campbell {
    /// Speeds (rpm).
    pub speeds_rpm: Vec<f64>,
    /// `modes[s][k]`: mode `k` at speed `s`.
    pub modes: Vec<Vec<Mode>>,
    /// Critical speeds (rpm) where a mode's damped frequency crosses the 1x line, with the
    /// mode index and whirl.
    pub critical_speeds: Vec<CriticalSpeed>,
}

/// Modes damped above this ratio (1/sqrt(2): no resonant peak of a second-order mode) are
/// not reported as critical speeds.
pub const CRITICAL_DAMPING_LIMIT: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// A crossing of a mode with the synchronous (1x) excitation line (modes damped below
/// [`CRITICAL_DAMPING_LIMIT`] only).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriticalSpeed {
    /// Speed (rpm).
    pub speed_rpm: f64,
    /// Index of the mode (by frequency order).
    pub mode: usize,
    /// Its whirl at the crossing.
    pub whirl: Whirl,
}

/// Modal basis for the per-speed solves: lowest `count` undamped non-rotating modes of the
/// supported rotor (at standstill).
struct ReducedBasis {
    phi: Mat<f64>,
    gr: Mat<f64>,
    /// Projected `(M, K, C)`, the same at every speed (only rotors whose bearings do not
    /// depend on speed are solved in the basis).
    fixed: (Mat<f64>, Mat<f64>, Mat<f64>),
}

fn reduced_basis(rotor: &FeRotor, count: usize) -> Result<ReducedBasis> {
    let (m, k, _) = supported_matrices(rotor, 0.0)?;
    let (_, v) = symmetric_generalized_eigen(k.as_ref(), m.as_ref())?;
    let r = count.min(rotor.ndof());
    let phi = v.as_ref().subcols(0, r).to_owned();
    let p = |x: &Mat<f64>| phi.transpose() * x * &phi;
    let (_, _, c) = supported_matrices(rotor, 0.0)?;
    Ok(ReducedBasis {
        gr: p(&rotor.g),
        fixed: (p(&m), p(&k), p(&c)),
        phi,
    })
}

/// Campbell diagram over `speeds_rpm`, in parallel over speeds. A rotor with bearings that
/// depend on speed is not solved in the basis whatever `opt.basis_modes` says: a basis of
/// standstill modes misses bearings whose stiffness changes by orders of magnitude over the
/// speed range (measured on ROSS's compressor: 9 % frequency error with 40 basis modes, 5 %
/// with 120). Its lowest modes come from shift-invert Arnoldi on the full model
/// ([`crate::shift_invert`]), or the full eigenproblem when Arnoldi cannot show it has them all.
pub fn campbell(rotor: &FeRotor, speeds_rpm: &[f64], opt: CampbellOptions) -> Result<Campbell> {
    let basis = opt
        .basis_modes
        .filter(|_| rotor.speed_bearings.is_empty())
        .map(|k| reduced_basis(rotor, k))
        .transpose()?;
    let modes: Vec<Vec<Mode>> = speeds_rpm
        .par_iter()
        .map(|&rpm| {
            let w = crate::rpm_to_rad_s(rpm);
            let mut ms = match &basis {
                None if !rotor.speed_bearings.is_empty() => {
                    match crate::shift_invert::first_resonant_modes(rotor, w, opt.modes, CRITICAL_DAMPING_LIMIT)? {
                        Some(ms) => ms,
                        None => supported_modes(rotor, w)?,
                    }
                }
                None => supported_modes(rotor, w)?,
                Some(b) => reduced_modes(rotor, b, w)?,
            };
            // Modes damped beyond 1/sqrt(2) have no resonance and may be real (overdamped) at
            // some speeds and barely oscillatory at others, which would shuffle the mode
            // numbering along the speed axis: the diagram tracks the resonant modes only.
            ms.retain(|m| m.damping_ratio <= CRITICAL_DAMPING_LIMIT);
            ms.truncate(opt.modes);
            Ok(ms)
        })
        .collect::<Result<_>>()?;
    let mut critical = Vec::new();
    for k in 0..opt.modes {
        for s in 1..speeds_rpm.len() {
            let (Some(m0), Some(m1)) = (modes[s - 1].get(k), modes[s].get(k)) else {
                continue;
            };
            let f0 = m0.frequency_hz - speeds_rpm[s - 1] / 60.0;
            let f1 = m1.frequency_hz - speeds_rpm[s] / 60.0;
            if f0 > 0.0 && f1 <= 0.0 || f0 < 0.0 && f1 >= 0.0 {
                let t = f0 / (f0 - f1);
                critical.push(CriticalSpeed {
                    speed_rpm: speeds_rpm[s - 1] + t * (speeds_rpm[s] - speeds_rpm[s - 1]),
                    mode: k,
                    whirl: m1.whirl,
                });
            }
        }
    }
    critical.sort_by(|a, b| a.speed_rpm.total_cmp(&b.speed_rpm));
    Ok(Campbell {
        speeds_rpm: speeds_rpm.to_vec(),
        modes,
        critical_speeds: critical,
    })
}

fn reduced_modes(rotor: &FeRotor, b: &ReducedBasis, omega: f64) -> Result<Vec<Mode>> {
    let r = b.phi.ncols();
    let (mr, kr, cr) = &b.fixed;
    let a = first_order(mr, kr, &(cr + &b.gr * lti::matrix::scale(omega)))?;
    let (ev, vecs) = lti::eig::eigenvectors(a.as_ref())?;
    let n = rotor.ndof();
    let mut modes: Vec<Mode> = ev
        .iter()
        .enumerate()
        .filter(|(_, l)| l.im > 1e-9 * l.norm().max(1.0))
        .map(|(j, &l)| {
            // Physical shape q = Phi eta.
            let v: Vec<Complex64> = (0..n)
                .map(|i| (0..r).map(|q| vecs[(q, j)] * b.phi[(i, q)]).sum())
                .collect();
            mode_of(l, whirl_of(&v, rotor.nodes.len()))
        })
        .collect();
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Ok(modes)
}
