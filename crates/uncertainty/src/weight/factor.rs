//! From `|W(jw)|^2 = N(x) / D(x)`, `x = w^2`, to a stable minimum-phase `W(s)`: Youla's
//! spectral factorisation (Zhou, Doyle & Glover 1996, Sec. 13.4): every root `x_r` of `N`
//! or `D` gives the left-half-plane root `s = -sqrt(-x_r)` of `N(-s^2)` or `D(-s^2)`.

use crate::error::{Result, UncertaintyError};
use lti::{Complex64, StateSpace};

/// Product of ascending-coefficient polynomials.
pub(crate) fn mul_poly(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + q.len() - 1];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in q.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
    out
}

/// Value of an ascending-coefficient polynomial at `x` (Horner).
pub(crate) fn eval_poly(p: &[f64], x: f64) -> f64 {
    p.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

/// The left-half-plane `s` with `-s^2 = x` (`s = -sqrt(-x)`): a root `x = w^2` of a
/// polynomial in `w^2` as a root of the spectral factor.
fn left_half_plane_root(x: &Complex64) -> Complex64 {
    let s = (-x).sqrt();
    if s.re > 0.0 {
        -s
    } else {
        s
    }
}

/// Roots of an ascending-coefficient polynomial (companion-matrix eigenvalues).
pub(crate) fn roots(p: &[f64]) -> Result<Vec<Complex64>> {
    let mut p = p.to_vec();
    while p.last() == Some(&0.0) {
        p.pop();
    }
    let n = p.len().saturating_sub(1);
    if n == 0 {
        return Ok(vec![]);
    }
    let lead = p[n];
    let comp = lti::Mat::from_fn(n, n, |i, j| {
        if i == 0 {
            -p[n - 1 - j] / lead
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    Ok(lti::eig::eigenvalues(comp.as_ref())?)
}

fn factor_error(status: &str) -> UncertaintyError {
    UncertaintyError::Solver {
        what: "weight spectral factor".into(),
        status: status.into(),
    }
}

/// The stable minimum-phase `W(s)` with `|W(j w0 v)|^2 = gain^2 N(v^2) / D(v^2)` (the
/// polynomials in the normalised frequency `v = w / w0`). Refuses a `N` with a root on the
/// non-negative real axis (a zero of `|W|` at a real frequency: `W` would not be minimum
/// phase) and a non-positive leading coefficient.
pub(crate) fn spectral_factor(num: &[f64], den: &[f64], w0: f64) -> Result<Factor> {
    let zr = roots(num)?;
    if zr
        .iter()
        .any(|z| z.re >= 0.0 && z.im.abs() <= 1e-9 * z.norm().max(1e-300))
    {
        return Err(factor_error("|W|^2 has a zero at a real frequency"));
    }
    let lead_n = num.iter().rev().find(|v| **v != 0.0).copied().unwrap_or(0.0);
    let lead_d = den.iter().rev().find(|v| **v != 0.0).copied().unwrap_or(0.0);
    if !(lead_n * lead_d > 0.0) {
        return Err(factor_error("non-positive leading coefficient"));
    }
    let zeros: Vec<Complex64> = zr.iter().map(left_half_plane_root).map(|z| z * w0).collect();
    let poles: Vec<Complex64> = roots(den)?.iter().map(left_half_plane_root).map(|p| p * w0).collect();
    if zeros.iter().chain(&poles).any(|z| !(z.re < 0.0)) {
        return Err(factor_error("a root on the imaginary axis"));
    }
    // Unit-gain cascade with these roots; its gain is fixed by the caller on the grid.
    let unit = lti::weights::zpk(&zeros, &poles, 1.0)?;
    if lti::analysis::poles(&unit)?.iter().any(|p| !(p.re < 0.0)) {
        return Err(factor_error("a pole ended on the wrong side of the axis"));
    }
    Ok(Factor { unit, zeros, poles })
}

/// A spectral factor: the realised unit-gain cascade and the roots it was built from.
pub(crate) struct Factor {
    /// `W(s)` up to its gain.
    pub unit: StateSpace,
    /// Zeros (rad/s, left half-plane).
    pub zeros: Vec<Complex64>,
    /// Poles (rad/s, left half-plane).
    pub poles: Vec<Complex64>,
}

impl Factor {
    /// `prod |jw - z| / prod |jw - p|` at each `w` (rad/s): the factor's magnitude up to a
    /// constant, from its roots in `O(order)` per point (for ranking candidates; the
    /// realisation's own response decides what is reported).
    pub fn magnitude_shape(&self, w: &[f64]) -> Vec<f64> {
        let dist = |r: &Complex64, w: f64| (r.re * r.re + (w - r.im) * (w - r.im)).sqrt();
        w.iter()
            .map(|&w| {
                let num: f64 = self.zeros.iter().map(|z| dist(z, w)).product();
                let den: f64 = self.poles.iter().map(|p| dist(p, w)).product();
                num / den
            })
            .collect()
    }
}
