//! Uncertainty weights: a stable, minimum-phase, proper rational `W(s)` whose magnitude
//! overbounds a given bound `b(w)` at every grid frequency, as tightly as a convex program
//! allows (seed Sec. 3.1: `|W_delta(jw)| >= |G(jw) - G0(jw)|`).
//!
//! Method: with `x = w^2` and denominator sections `d_j(x)` fixed in advance (`order` real
//! poles `x + p_j^2` on a log grid, and a resonant pair at each peak of the bound), the
//! squared magnitude is written `|W|^2 = c_0 + sum_j sum_m c_jm x^m / d_j(x)` with all
//! `c >= 0`: linear in `c`, and positive for every `x >= 0` by construction. The linear
//! program `min sum_i |W(jw_i)|^2 / b_i^2  s.t.  |W(jw_i)|^2 >= b_i^2, c >= 0` gives the
//! tightest such overbound in the mean ratio sense; clarabel solves it. The weight's order
//! is `order` plus two per resonant section the LP uses. The spectral factor `W(s)` takes the left-half-plane roots of
//! `N(-s^2)` where `|W|^2 = N(x) / D(x)` (Youla's spectral factorisation; Zhou, Doyle &
//! Glover 1996, Sec. 13.4), so `W` is stable and minimum phase by construction, proper
//! since `deg N <= deg D`. Frequencies are scaled by their geometric mean first.

use crate::error::{Result, UncertaintyError};
use lti::conic::{Cone, ConicProgram, ConicSettings};
use lti::{Complex64, StateSpace};

/// A fitted weight.
#[derive(Debug, Clone)]
pub struct WeightFit {
    /// `W(s)` (SISO, continuous).
    pub weight: StateSpace,
    /// Mean of `20 log10(|W| / b)` over the grid (dB, >= 0).
    pub mean_excess_db: f64,
    /// Largest excess (dB).
    pub max_excess_db: f64,
    /// Smallest excess (dB; >= 0 up to the solver tolerance, which is then scaled out).
    pub min_excess_db: f64,
}

/// Product of ascending-coefficient polynomials.
fn mul_poly(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + q.len() - 1];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in q.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
    out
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
fn roots(p: &[f64]) -> Result<Vec<Complex64>> {
    let p: Vec<f64> = {
        let mut v = p.to_vec();
        while v.last() == Some(&0.0) {
            v.pop();
        }
        v
    };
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

/// Fits an order-`order` overbound of `bound` (magnitudes > 0) at `freqs_hz`: the pole
/// grid is scanned (its ends moved by up to a decade beyond and inside the band, 25
/// placements, one LP each) and the fit with the smallest mean excess in dB is kept.
pub fn fit_overbound(freqs_hz: &[f64], bound: &[f64], order: usize) -> Result<WeightFit> {
    let shifts = [-1.0, -0.5, 0.0, 0.5, 1.0];
    let mut best: Option<WeightFit> = None;
    let mut last_err = None;
    for &a in &shifts {
        for &b in &shifts {
            match fit_with_poles(freqs_hz, bound, order, 10f64.powf(a), 10f64.powf(b)) {
                Ok(f) => {
                    if best.as_ref().is_none_or(|x| f.mean_excess_db < x.mean_excess_db) {
                        best = Some(f);
                    }
                }
                Err(
                    e @ (UncertaintyError::InvalidParameter { .. }
                    | UncertaintyError::NotEnoughData { .. }
                    | UncertaintyError::BadData { .. }),
                ) => return Err(e),
                Err(e) => last_err = Some(e),
            }
        }
    }
    best.ok_or_else(|| {
        last_err.unwrap_or(UncertaintyError::Solver {
            what: "weight fit".into(),
            status: "no placement succeeded".into(),
        })
    })
}

/// One LP fit with the poles log-spaced from `lo * lo_factor` to `hi * hi_factor`.
fn fit_with_poles(freqs_hz: &[f64], bound: &[f64], order: usize, lo_factor: f64, hi_factor: f64) -> Result<WeightFit> {
    if freqs_hz.len() != bound.len() || freqs_hz.len() < order + 2 {
        return Err(UncertaintyError::NotEnoughData {
            what: format!("weight of order {order}"),
            needed: order + 2,
            have: freqs_hz.len().min(bound.len()),
        });
    }
    if order == 0 || order > 8 {
        return Err(UncertaintyError::InvalidParameter {
            field: "weight order".into(),
            value: order.to_string(),
            allowed: "1..=8".into(),
        });
    }
    if freqs_hz.iter().chain(bound).any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(UncertaintyError::BadData {
            what: "frequencies and bounds must be finite and > 0".into(),
        });
    }
    // Magnitudes scaled by their geometric mean (undone at the end) so the LP is O(1).
    let b0 = (bound.iter().map(|v| v.ln()).sum::<f64>() / bound.len() as f64).exp();
    let bound_n: Vec<f64> = bound.iter().map(|v| v / b0).collect();
    let (bound, bound_orig) = (&bound_n[..], bound);
    let w: Vec<f64> = freqs_hz.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let w0 = (w.iter().map(|v| v.ln()).sum::<f64>() / w.len() as f64).exp(); // geometric mean
    let wn: Vec<f64> = w.iter().map(|v| v / w0).collect();
    let (lo, hi) = wn
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    // Denominator sections d_j(x), ascending polynomials in x = w^2: `order` real poles
    // log-spaced over the (shifted) band, and a resonant pair (x - w^2)^2 + 4 z^2 w^2 x
    // (z = 0.1; three dampings per peak gained < 0.5 dB on the rig and made the
    // factorisation fail for some placements) at every peak of the bound standing 6 dB above
    // the valleys on both sides.
    let (plo, phi) = (lo * lo_factor, hi * hi_factor);
    let mut sections: Vec<Vec<f64>> = (0..order)
        .map(|j| {
            if order == 1 {
                (plo * phi).sqrt()
            } else {
                plo * (phi / plo).powf(j as f64 / (order - 1) as f64)
            }
        })
        .map(|p| vec![p * p, 1.0])
        .collect();
    for i in 1..wn.len().saturating_sub(1) {
        let left = bound[i.saturating_sub(8)..i]
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        let right = bound[i + 1..(i + 9).min(wn.len())]
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        if bound[i] > bound[i - 1] && bound[i] >= bound[i + 1] && bound[i] >= 2.0 * left.max(right) {
            let w2 = wn[i] * wn[i];
            sections.push(vec![w2 * w2, 0.04 * w2 - 2.0 * w2, 1.0]);
        }
    }
    // Basis of |W|^2: 1 and x^m / d_j(x) for m = 0..deg d_j, all with nonnegative
    // coefficients, so |W|^2 > 0 for every x >= 0 by construction (no zero can reach the
    // imaginary axis) and deg N <= deg D (proper).
    let terms: Vec<(usize, i32)> = sections
        .iter()
        .enumerate()
        .flat_map(|(j, d)| (0..d.len() as i32).map(move |m| (j, m)))
        .collect();
    let eval = |p: &[f64], x: f64| p.iter().rev().fold(0.0, |acc, c| acc * x + c);
    let basis = |x: f64| -> Vec<f64> {
        std::iter::once(1.0)
            .chain(terms.iter().map(|&(j, m)| x.powi(m) / eval(&sections[j], x)))
            .collect()
    };
    let nv = terms.len() + 1;
    let n = wn.len();
    // Objective: sum_i basis(x_i) . c / b_i^2; constraints basis . c >= b_i^2, c >= 0.
    let mut q = vec![0.0; nv];
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(n + nv);
    for (i, &v) in wn.iter().enumerate() {
        let phi = basis(v * v);
        let b2 = bound[i] * bound[i];
        for k in 0..nv {
            q[k] += phi[k] / b2;
        }
        rows.push(phi.iter().map(|p| -p / b2).collect()); // -phi.c / b^2 <= -1
    }
    let mut rhs = vec![-1.0; n];
    for k in 0..nv {
        let mut r = vec![0.0; nv];
        r[k] = -1.0;
        rows.push(r); // c_k >= 0
        rhs.push(0.0);
    }
    let mut lp = ConicProgram::new(nv);
    for (k, qk) in q.iter().enumerate() {
        lp.set_objective(k, *qk)?;
    }
    let entries: Vec<(usize, usize, f64)> = rows
        .iter()
        .enumerate()
        .flat_map(|(i, r)| r.iter().enumerate().map(move |(k, v)| (i, k, *v)))
        .collect();
    lp.add_block(Cone::Nonnegative(rows.len()), &entries, &rhs)?;
    // A reduced-accuracy LP solution is accepted with small residuals: the fit is checked on
    // the grid afterwards (the excess columns) and scaled to overbound exactly.
    let sol = lp
        .solve("W_delta LP", &ConicSettings::default())?
        .solved_within("W_delta LP", 1e-6)?;
    let c: Vec<f64> = sol.x.iter().map(|v| v.max(0.0)).collect();
    // Keep the sections the LP uses (the others would cancel in N / D).
    let cmax = c.iter().fold(0.0f64, |mm, v| mm.max(*v));
    let used = |j: usize| {
        terms
            .iter()
            .enumerate()
            .any(|(t, &(jj, _))| jj == j && c[t + 1] > 1e-10 * cmax)
    };
    let active: Vec<usize> = (0..sections.len()).filter(|&j| used(j)).collect();
    // |W|^2 = N(x) / D(x), D = prod d_j, N = c0 D + sum_j (sum_m c_jm x^m) prod_{k != j} d_k.
    let mut d = vec![1.0];
    for &j in &active {
        d = mul_poly(&d, &sections[j]);
    }
    let mut num: Vec<f64> = d.iter().map(|v| c[0] * v).collect();
    for &j in &active {
        let mut rest = vec![1.0];
        for &k in &active {
            if k != j {
                rest = mul_poly(&rest, &sections[k]);
            }
        }
        let mut sec_num = vec![0.0; sections[j].len()];
        for (t, &(jj, mm)) in terms.iter().enumerate() {
            if jj == j {
                sec_num[mm as usize] += c[t + 1];
            }
        }
        for (k, v) in mul_poly(&rest, &sec_num).iter().enumerate() {
            num[k] += v;
        }
    }
    // Spectral factor: each root x_r of N gives s = -sqrt(-x_r) (left half plane).
    let zr = roots(&num)?;
    let zeros: Vec<Complex64> = zr.iter().map(left_half_plane_root).collect();
    if zeros.iter().any(|z| z.re >= 0.0) {
        return Err(UncertaintyError::Solver {
            what: "weight spectral factor".into(),
            status: "|W|^2 has a root on the imaginary axis (the bound touches zero)".into(),
        });
    }
    let lead = num.iter().rev().find(|v| **v != 0.0).copied().unwrap_or(0.0);
    if !(lead > 0.0) {
        return Err(UncertaintyError::Solver {
            what: "weight spectral factor".into(),
            status: "non-positive leading coefficient".into(),
        });
    }
    let poles: Vec<Complex64> = roots(&d)?.iter().map(left_half_plane_root).collect();
    if poles.iter().any(|p| p.re >= 0.0) {
        return Err(UncertaintyError::Solver {
            what: "weight spectral factor".into(),
            status: "a denominator section has a root on the imaginary axis".into(),
        });
    }
    // W(s) as a cascade of sections with exactly these left-half-plane roots (frequency
    // scaled back by w0), so stability and minimum phase hold by construction. Its gain
    // follows from |W|^2 = N / D on the grid (all ratios agree up to rounding; the geometric
    // mean is taken).
    let scaled = |r: &[Complex64]| r.iter().map(|z| z * w0).collect::<Vec<_>>();
    let unit = lti::weights::zpk(&scaled(&zeros), &scaled(&poles), 1.0)?;
    let eval = |p: &[f64], x: f64| p.iter().rev().fold(0.0, |acc, c| acc * x + c);
    let h_unit = lti::freq::freqresp(&unit, &w)?;
    let log_gain = wn
        .iter()
        .zip(&h_unit)
        .map(|(v, h)| 0.5 * (eval(&num, v * v) / eval(&d, v * v)).ln() - h[(0, 0)].norm().ln())
        .sum::<f64>()
        / wn.len() as f64;
    let g = log_gain.exp() * b0;
    let (a, b, cc, dd) = unit.into_parts();
    let mut weight = StateSpace::continuous(a, b, cc * lti::matrix::scale(g), dd * lti::matrix::scale(g))?;
    // Guarantee the overbound exactly (the LP meets it to its tolerance).
    let bound = bound_orig;
    let mag: Vec<f64> = lti::freq::freqresp(&weight, &w)?
        .iter()
        .map(|h| h.get(0, 0).norm())
        .collect();
    let deficit = mag.iter().zip(bound).map(|(m, b)| b / m).fold(1.0f64, f64::max);
    if deficit > 1.0 {
        let (a, b, cc, dd) = weight.into_parts();
        weight = StateSpace::continuous(a, b, cc * lti::matrix::scale(deficit), dd * lti::matrix::scale(deficit))?;
    }
    // The sections' poles: a check that the realisation kept them in the left half plane.
    if lti::analysis::poles(&weight)?.iter().any(|p| p.re >= 0.0) {
        return Err(UncertaintyError::Solver {
            what: "weight spectral factor".into(),
            status: "a pole ended on the wrong side of the axis".into(),
        });
    }
    let excess: Vec<f64> = mag
        .iter()
        .zip(bound)
        .map(|(m, b)| 20.0 * (m * deficit.max(1.0) / b).log10())
        .collect();
    Ok(WeightFit {
        weight,
        mean_excess_db: excess.iter().sum::<f64>() / excess.len() as f64,
        max_excess_db: excess.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        min_excess_db: excess.iter().cloned().fold(f64::INFINITY, f64::min),
    })
}
