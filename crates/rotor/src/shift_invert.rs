//! The modes of smallest eigenvalue magnitude of a supported FE rotor without solving the
//! full eigenproblem: Arnoldi's method ([`lti::krylov`]) on the shift-invert operator about 0
//! of the first-order form `x' = A x`, `x = [q; v]`, as ROSS's `run_modal` does through
//! ARPACK. With `D = C + Omega G`, `A^-1 [y1; y2] = [-K^-1 (M y2 + D y1); y1]`: one banded LU
//! of the supported stiffness `K` per speed and banded products with `M` and `D`, all real.
//!
//! Every returned eigenvalue has converged (Ritz residual below 1e-12 of its magnitude;
//! Saad 2011, Prop. 6.8); when too few have, `None` tells the caller to solve in full.

use crate::error::Result;
use crate::fe::FeRotor;
use crate::modal::{mode_of, supported_matrices, whirl_of, Mode};
use lti::banded_real::{BandMatrix, BandedLu};
use lti::Complex64;

/// Relative Ritz residual accepted as converged.
const CONVERGED: f64 = 1e-12;

/// At least the `count` eigenvalue pairs of smallest magnitude at `omega_rad_s` as modes
/// (oscillatory ones only, sorted by damped frequency), together with the magnitude (rad/s)
/// below which every eigenvalue is among them; `None` when Arnoldi did not converge or the
/// model is small enough for the full eigenproblem.
pub fn lowest_supported_modes(rotor: &FeRotor, omega_rad_s: f64, count: usize) -> Result<Option<(Vec<Mode>, f64)>> {
    let n = rotor.ndof();
    if 2 * n <= 8 * count.max(25) {
        // A Krylov space of 6 count vectors would be most of the space: solve in full.
        return Ok(None);
    }
    let (m, k, c) = supported_matrices(rotor, omega_rad_s)?;
    let d = &c + &rotor.g * lti::matrix::scale(omega_rad_s);
    // FE matrices are banded (four DOFs per node, elements between neighbours): the LU of K
    // and the products with M and D cost O(n) per step.
    let lu = BandedLu::new("supported stiffness K (shift-invert about 0)", k.as_ref())?;
    let (mb, db) = (
        BandMatrix::new("mass matrix", m.as_ref())?,
        BandMatrix::new("damping and gyroscopic matrix", d.as_ref())?,
    );
    // Velocities scaled by a frequency of the rotor, sqrt(|K| / |M|), so that both halves of
    // the state have one size (the operator is then far closer to normal).
    let w0 = (k.norm_max() / m.norm_max()).sqrt().max(1.0);
    let op = |x: &[f64], y: &mut [f64]| -> lti::Result<()> {
        let (x1, x2) = x.split_at(n);
        let (u, v) = y.split_at_mut(n);
        // u = -K^-1 (D x1 + w0 M x2), v = x1 / w0.
        u.iter_mut().for_each(|e| *e = 0.0);
        db.mul_add(-1.0, x1, u);
        mb.mul_add(-w0, x2, u);
        lu.solve_in_place(u)?;
        v.iter_mut().zip(x1).for_each(|(a, b)| *a = b / w0);
        Ok(())
    };
    // A fixed, generic block of two start vectors (deterministic): two, because the planes
    // of an axisymmetric rotor give double eigenvalues at standstill.
    let start = |a: usize, b: usize| -> Vec<f64> { (0..2 * n).map(|i| 1.0 + 0.1 * ((i * a) % b) as f64).collect() };
    // 2 count eigenvalues wanted; the Krylov space is three times that.
    let ritz = lti::krylov::arnoldi(&[start(7919, 13), start(104_729, 11)], (6 * count).max(40), op)?;
    let mut idx: Vec<usize> = (0..ritz.values.len()).collect();
    idx.sort_by(|&a, &b| ritz.values[b].norm().total_cmp(&ritz.values[a].norm()));
    // The leading converged run of Ritz values (largest |theta| = smallest |lambda|).
    let converged: Vec<usize> = idx
        .iter()
        .copied()
        .take_while(|&i| ritz.residuals[i] <= CONVERGED * ritz.values[i].norm())
        .collect();
    if converged.len() < 2 * count || converged.len() == idx.len() && idx.len() < 2 * n {
        return Ok(None);
    }
    let theta_last = ritz.values[*converged.last().unwrap_or(&0)].norm();
    let radius = if theta_last > 0.0 { 1.0 / theta_last } else { 0.0 };
    let mut modes: Vec<Mode> = converged
        .iter()
        .filter_map(|&i| {
            let lambda = Complex64::new(1.0, 0.0) / ritz.values[i];
            (lambda.im > 1e-9 * lambda.norm().max(1.0)).then(|| {
                let v = ritz.vector(i);
                mode_of(lambda, whirl_of(&v[..n], rotor.nodes.len()))
            })
        })
        .collect();
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Ok(Some((modes, radius)))
}

/// The first `count` resonant modes (damping ratio at most `limit`) by damped frequency, as
/// the Campbell diagram lists them, from the lowest modes; `None` when Arnoldi cannot show
/// that none is missing: every resonant mode of damped frequency `w` has
/// `|lambda| = w / sqrt(1 - zeta^2) <= sqrt(2) w`, so the list is complete when the
/// converged radius exceeds `sqrt(2)` times the last listed damped frequency.
pub fn first_resonant_modes(rotor: &FeRotor, omega_rad_s: f64, count: usize, limit: f64) -> Result<Option<Vec<Mode>>> {
    let tau = 2.0 * std::f64::consts::PI;
    let mut wanted = count.max(1) + 4;
    for _ in 0..3 {
        if let Some((modes, radius)) = lowest_supported_modes(rotor, omega_rad_s, wanted)? {
            let mut resonant: Vec<Mode> = modes.into_iter().filter(|m| m.damping_ratio <= limit).collect();
            resonant.truncate(count);
            if let Some(last) = resonant.last() {
                if resonant.len() == count && std::f64::consts::SQRT_2 * tau * last.frequency_hz < radius {
                    return Ok(Some(resonant));
                }
            }
        }
        wanted *= 2;
    }
    Ok(None)
}
