//! The linear program of one round of the affine weight's fit, and the responses it is
//! built from (`super` explains the method).

use super::SlicedBound;
use crate::error::Result;
use lti::freq::FrequencyEvaluator;
use lti::matrix::CMat;
use lti::{Complex64, Mat, StateSpace};

/// Bound on `|Im| / Re` of the anchored response (`1 / cos(atan 0.5)` = 0.97 dB at most
/// between the real part the LP sees and the magnitude).
const TAN: f64 = 0.5;
/// Sub-intervals of each segment whose end points the LP constrains.
const SUB: usize = 4;
/// Weight of the largest ratio in the objective (as `super::super::lp`'s callers).
const T_WEIGHT: f64 = 0.1;

/// `(sI - A)^-1 B` of `base` at `freqs_hz` (one complex row of `n` per frequency).
pub(super) fn state_responses(base: &StateSpace, freqs_hz: &[f64]) -> Result<Vec<Vec<Complex64>>> {
    let n = base.order();
    let states = StateSpace::continuous(
        base.a().clone(),
        base.b().clone(),
        Mat::identity(n, n),
        Mat::zeros(n, 1),
    )?;
    let mut ev = FrequencyEvaluator::new(&states)?;
    let mut out = CMat::zeros(n, 1);
    freqs_hz
        .iter()
        .map(|&f| {
            ev.eval(2.0 * std::f64::consts::PI * f, &mut out)?;
            Ok((0..n).map(|m| out[(m, 0)]).collect())
        })
        .collect()
}

/// `W(jw_i, l)` for coefficients `x = [c0, c1, d]`.
pub(super) fn response(x: &[f64], g: &[Complex64], l: f64) -> Complex64 {
    let n = g.len();
    let mut w = Complex64::new(x[2 * n], 0.0);
    for (m, gm) in g.iter().enumerate() {
        w += gm * (x[m] + l * x[n + m]);
    }
    w
}

/// Sample points of the segments between the coordinates of `b`, each with its segment's
/// target over frequency: `(l, target)`.
pub(super) fn samples(b: &SlicedBound<'_>) -> Vec<(f64, Vec<f64>)> {
    let mut out = Vec::new();
    for k in 0..b.coords.len() - 1 {
        let target: Vec<f64> = b.bounds[k]
            .iter()
            .zip(&b.bounds[k + 1])
            .map(|(x, y)| x.max(*y))
            .collect();
        let (lo, hi) = (b.coords[k], b.coords[k + 1]);
        for j in 0..=SUB {
            out.push((lo + (hi - lo) * j as f64 / SUB as f64, target.clone()));
        }
    }
    out
}

/// Mean of `log |W| / target` and the smallest `|W| / target` over the sample points.
pub(super) fn ratios(x: &[f64], g: &[Vec<Complex64>], pts: &[(f64, Vec<f64>)]) -> (f64, f64) {
    let (mut sum, mut min, mut count) = (0.0, f64::INFINITY, 0.0);
    for (l, target) in pts {
        for (gi, bi) in g.iter().zip(target) {
            let r = response(x, gi, *l).norm() / bi;
            (sum, min, count) = (sum + r.ln(), min.min(r), count + 1.0);
        }
    }
    (sum / count, min)
}

/// Smallest `|W(jw, l)| / max(b_k, b_k+1)` over every segment `[l_k, l_k+1]` and frequency
/// of `b` (`g` its state responses), exactly in `l`.
pub(super) fn segment_margin(x: &[f64], g: &[Vec<Complex64>], b: &SlicedBound<'_>) -> f64 {
    let mut min = f64::INFINITY;
    for k in 0..b.coords.len() - 1 {
        let (lo, hi) = (b.coords[k], b.coords[k + 1]);
        for (i, gi) in g.iter().enumerate() {
            // W = p + t q, t = (l - lo) / (hi - lo) in [0, 1]; t of the nearest point to 0.
            let (p, q) = (response(x, gi, lo), response(x, gi, hi) - response(x, gi, lo));
            let t = if q.norm_sqr() > 0.0 {
                (-(p.conj() * q).re / q.norm_sqr()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let target = b.bounds[k][i].max(b.bounds[k + 1][i]);
            min = min.min((p + q * t).norm() / target);
        }
    }
    min
}

/// One LP at phasors `u` (per sample point, per frequency); `None` when it does not solve
/// (the caller keeps its last point).
pub(super) fn round(
    g: &[Vec<Complex64>],
    u: &[Vec<Complex64>],
    pts: &[(f64, Vec<f64>)],
    x: &[f64],
) -> Option<Vec<f64>> {
    let n = g[0].len();
    let nv = 2 * n + 1; // c0, c1, d
    let cols = nv + 1; // and t
    let rows = 4 * pts.len() * g.len();
    // Coefficient rows of the anchored real and imaginary parts over the target, per (k, i).
    let anchored = |k: usize, i: usize| -> (Vec<f64>, Vec<f64>) {
        let (l, bi) = (pts[k].0, pts[k].1[i]);
        let mut re = vec![0.0; nv];
        let mut im = vec![0.0; nv];
        for m in 0..n {
            let a = u[k][i].conj() * g[i][m] / bi;
            (re[m], im[m]) = (a.re, a.im);
            (re[n + m], im[n + m]) = (l * a.re, l * a.im);
        }
        let e = u[k][i].conj() / bi;
        (re[2 * n], im[2 * n]) = (e.re, e.im);
        (re, im)
    };
    // Column scales: the largest entry of each column (the coefficients span decades).
    let mut scale = vec![f64::MIN_POSITIVE; nv];
    for k in 0..pts.len() {
        for i in 0..g.len() {
            let (re, im) = anchored(k, i);
            for v in 0..nv {
                scale[v] = scale[v].max(re[v].abs()).max(im[v].abs());
            }
        }
    }
    let mut gm = Vec::with_capacity(rows * cols);
    let mut h = Vec::with_capacity(rows);
    let mut objective = vec![0.0; cols];
    // The mean term weighted by 1 / r at the current point: the linear majoriser of the
    // mean of log r there (majorise-minimise, as `super::lp`), so a round lowers the mean
    // excess in dB, not the mean ratio, which the few largest ratios would dominate.
    let weights: Vec<Vec<f64>> = pts
        .iter()
        .map(|(l, target)| {
            g.iter()
                .zip(target)
                .map(|(gi, b)| b / response(x, gi, *l).norm())
                .collect()
        })
        .collect();
    let count: f64 = weights.iter().flatten().sum();
    let mut row = |coef: &[f64], t: f64, rhs: f64| {
        gm.extend(coef.iter().zip(&scale).map(|(c, s)| c / s));
        gm.push(t);
        h.push(rhs);
    };
    for (k, wk) in weights.iter().enumerate() {
        for (i, wki) in wk.iter().enumerate() {
            let (re, im) = anchored(k, i);
            let neg: Vec<f64> = re.iter().map(|v| -v).collect();
            row(&neg, 0.0, -1.0); // Re / target >= 1
            row(&re, -1.0, 0.0); // Re / target <= t
            let up: Vec<f64> = im.iter().zip(&re).map(|(i, r)| i - TAN * r).collect();
            let down: Vec<f64> = im.iter().zip(&re).map(|(i, r)| -i - TAN * r).collect();
            row(&up, 0.0, 0.0); // |Im| <= TAN Re
            row(&down, 0.0, 0.0);
            for v in 0..nv {
                objective[v] += wki * re[v] / scale[v] / count;
            }
        }
    }
    // The largest ratio relative to the current one: scale-free against the mean term.
    let t_now = weights.iter().flatten().fold(0.0f64, |m, w| m.max(1.0 / w));
    objective[nv] = T_WEIGHT / t_now;
    let sol = lti::lp::solve_dense_lp("affine W_delta LP", &objective, &gm, &h).ok()?;
    Some(sol.x[..nv].iter().zip(&scale).map(|(x, s)| x / s).collect())
}

/// `z / |z|` (1 for `z = 0`).
pub(super) fn phasor(z: Complex64) -> Complex64 {
    let r = z.norm();
    if r > 0.0 {
        z / r
    } else {
        Complex64::new(1.0, 0.0)
    }
}
