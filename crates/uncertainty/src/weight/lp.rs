//! The linear program of one W_delta fit with fixed denominator sections.
//!
//! With `x = w^2` and sections `d_j(x)` (a real pole `x + p^2`, a resonant pair
//! `(x - w_r^2)^2 + 4 z^2 w_r^2 x`), `|W|^2 = c_0 + sum_j sum_{m < deg d_j} c_jm x^m / d_j(x)`
//! is a proper rational function of any numerator over `D = prod d_j`, linear in `c` (a
//! partial-fraction basis, free signs). On the fit grid, with `r_i = |W(jw_i)|^2 / b_i^2`:
//! `min (1/n) sum_i r_i + t  s.t.  1 <= r_i <= t`, so the fit overbounds at every fit point
//! and both the mean and the largest excess are pushed down (a log-Chebyshev term as in
//! Boyd & Vandenberghe's magnitude fitting, *Convex Optimization* 2004, Sec. 6.5.4, kept
//! linear by fixing the denominator). `|W|^2 >= 0` is also imposed on a grid two decades
//! beyond the band each side, at `w = 0` and at `w = infinity`; the spectral factor checks it
//! exactly afterwards.

use super::factor::{eval_poly, mul_poly};
use crate::error::Result;
use lti::conic::{Cone, ConicProgram, ConicSettings};

/// `N / D` of `|W|^2` in the normalised frequency (ascending polynomials in `x`).
pub(crate) struct Rational {
    pub num: Vec<f64>,
    pub den: Vec<f64>,
}

impl Rational {
    /// `r_i = N / D / b_i^2` on the grid.
    pub fn ratios(&self, wn: &[f64], bn: &[f64]) -> Vec<f64> {
        wn.iter()
            .zip(bn)
            .map(|(v, b)| eval_poly(&self.num, v * v) / eval_poly(&self.den, v * v) / (b * b))
            .collect()
    }
}

/// Solves the LP on normalised frequencies `wn` and magnitudes `bn` for `sections`, the
/// mean term weighted by `weights` (`None`: all 1) and the largest ratio by `t_weight`.
/// With `weights_i = 1 / r_i` of a previous fit, the mean term is the linear majoriser of
/// `sum log r_i` at that fit (majorise-minimise, Hunter & Lange, Am. Stat. 58, 2004), so
/// repeating it lowers the mean excess in dB, the figure the fit is judged by.
pub(crate) fn fit_sections(
    wn: &[f64],
    bn: &[f64],
    sections: &[Vec<f64>],
    weights: Option<&[f64]>,
    t_weight: f64,
) -> Result<Rational> {
    let terms: Vec<(usize, i32)> = sections
        .iter()
        .enumerate()
        .flat_map(|(j, d)| (0..d.len() as i32 - 1).map(move |m| (j, m)))
        .collect();
    let nv = terms.len() + 1;
    // The basis at x into one buffer (no allocation per grid point).
    let mut phi = vec![0.0; nv];
    let basis = |x: f64, phi: &mut [f64]| {
        phi[0] = 1.0;
        for (p, &(j, m)) in phi[1..].iter_mut().zip(&terms) {
            *p = x.powi(m) / eval_poly(&sections[j], x);
        }
    };
    let t = nv;
    let cols = nv + 1;
    let n = wn.len();
    // G x <= h, row-major over the columns (c, t).
    let mut g = Vec::with_capacity((2 * n + 203) * cols);
    let mut h = Vec::with_capacity(2 * n + 203);
    let mut objective = vec![0.0; cols];
    let wsum: f64 = weights.map_or(n as f64, |w| w.iter().sum());
    for (i, (v, b)) in wn.iter().zip(bn).enumerate() {
        basis(v * v, &mut phi);
        let b2 = b * b;
        let wi = weights.map_or(1.0, |w| w[i]) / wsum;
        for k in 0..nv {
            objective[k] += wi * phi[k] / b2;
        }
        g.extend(phi.iter().map(|p| -p / b2)); // r_i >= 1
        g.push(0.0);
        h.push(-1.0);
        g.extend(phi.iter().map(|p| p / b2)); // r_i <= t
        g.push(-1.0);
        h.push(0.0);
    }
    objective[t] = t_weight;
    let (lo, hi) = wn
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    let wide = lti::freq::logspace((lo / 100.0).log10(), (hi * 100.0).log10(), 200);
    let bmin = bn.iter().cloned().fold(f64::INFINITY, f64::min);
    // Also at w = 0, and at w = infinity, where only c_0 (= |W(j inf)|^2 = D^2 of the
    // proper factor) is left: without them a first-order fit can cross zero below or above
    // the grid and has no spectral factor.
    for v in std::iter::once(0.0).chain(wide) {
        basis(v * v, &mut phi);
        g.extend(phi.iter().map(|p| -p / (bmin * bmin)));
        g.push(0.0);
        h.push(0.0);
    }
    g.extend((0..cols).map(|k| if k == 0 { -1.0 } else { 0.0 }));
    h.push(0.0);
    let x = match lti::lp::solve_dense_lp("W_delta LP", &objective, &g, &h) {
        Ok(sol) => sol.x,
        Err(_) => conic_fallback(&objective, &g, &h)?,
    };
    let c = &x;
    let cmax = c[..nv].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let used: Vec<usize> = (0..sections.len())
        .filter(|&j| {
            terms
                .iter()
                .enumerate()
                .any(|(k, &(jj, _))| jj == j && c[k + 1].abs() > 1e-10 * cmax)
        })
        .collect();
    // N = c0 D + sum_j (sum_m c_jm x^m) prod_{k != j} d_k over the sections in use.
    let mut den = vec![1.0];
    for &j in &used {
        den = mul_poly(&den, &sections[j]);
    }
    let mut num: Vec<f64> = den.iter().map(|v| c[0] * v).collect();
    for &j in &used {
        let mut rest = vec![1.0];
        for &k in used.iter().filter(|&&k| k != j) {
            rest = mul_poly(&rest, &sections[k]);
        }
        let mut sec = vec![0.0; sections[j].len() - 1];
        for (k, &(jj, m)) in terms.iter().enumerate() {
            if jj == j {
                sec[m as usize] += c[k + 1];
            }
        }
        for (k, v) in mul_poly(&rest, &sec).iter().enumerate() {
            num[k] += v;
        }
    }
    Ok(Rational { num, den })
}

/// The same program by the general conic solver, for the rare program the dense
/// interior-point method does not finish.
fn conic_fallback(objective: &[f64], g: &[f64], h: &[f64]) -> Result<Vec<f64>> {
    let cols = objective.len();
    let mut lp = ConicProgram::new(cols);
    for (k, v) in objective.iter().enumerate() {
        lp.set_objective(k, *v)?;
    }
    let entries: Vec<(usize, usize, f64)> = g
        .iter()
        .enumerate()
        .filter(|(_, v)| **v != 0.0)
        .map(|(k, v)| (k / cols, k % cols, *v))
        .collect();
    lp.add_block(Cone::Nonnegative(h.len()), &entries, h)?;
    // A reduced-accuracy solution is accepted with small residuals: the caller checks the
    // fit on a grid ten times finer and scales it to overbound exactly.
    Ok(lp
        .solve("W_delta LP", &ConicSettings::default())?
        .solved_within("W_delta LP", 1e-6)?
        .x)
}
