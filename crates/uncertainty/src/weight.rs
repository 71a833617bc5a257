//! Uncertainty weights: a stable, minimum-phase, proper rational `W(s)` whose magnitude
//! overbounds a given bound `b(w)` at every grid frequency, as tightly as a convex program
//! allows (seed Sec. 3.1: `|W_delta(jw)| >= |G(jw) - G0(jw)|`).
//!
//! Method: with `x = w^2` and poles `p_j` fixed on a log grid over the band, the squared
//! magnitude is written `|W|^2 = c_0 + sum_j c_j / (x + p_j^2)`, linear in `c`. The linear
//! program `min sum_i |W(jw_i)|^2 / b_i^2  s.t.  |W(jw_i)|^2 >= b_i^2` (plus `c_0 >= 0` and
//! positivity at `w = 0`) gives the tightest such overbound in the mean ratio sense;
//! clarabel solves it. The spectral factor `W(s)` takes the left-half-plane roots of
//! `N(-s^2)` where `|W|^2 = N(x) / D(x)` (Youla's spectral factorisation; Zhou, Doyle &
//! Glover 1996, Sec. 13.4), so `W` is stable and minimum phase by construction, proper
//! since `deg N <= deg D`. Frequencies are scaled by their geometric mean first.

use crate::error::{Result, UncertaintyError};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};
use lti::{Complex64, StateSpace, TimeDomain};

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

/// Polynomial (ascending coefficients) times `(x + a)`.
fn mul_linear(p: &[f64], a: f64) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + 1];
    for (k, c) in p.iter().enumerate() {
        out[k] += a * c;
        out[k + 1] += c;
    }
    out
}

/// Roots of an ascending-coefficient polynomial (companion-matrix eigenvalues).
fn roots(p: &[f64]) -> Result<Vec<Complex64>> {
    let p: Vec<f64> = { let mut v = p.to_vec(); while v.last() == Some(&0.0) { v.pop(); } v };
    let n = p.len().saturating_sub(1);
    if n == 0 {
        return Ok(vec![]);
    }
    let lead = p[n];
    let comp = lti::Mat::from_fn(n, n, |i, j| if i == 0 { -p[n - 1 - j] / lead } else if i == j + 1 { 1.0 } else { 0.0 });
    Ok(lti::lapack::eigenvalues(comp.as_ref())?)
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
                Err(e @ (UncertaintyError::InvalidParameter { .. } | UncertaintyError::NotEnoughData { .. } | UncertaintyError::BadData { .. })) => return Err(e),
                Err(e) => last_err = Some(e),
            }
        }
    }
    best.ok_or_else(|| last_err.unwrap_or(UncertaintyError::Solver { what: "weight fit".into(), status: "no placement succeeded".into() }))
}

/// One LP fit with the poles log-spaced from `lo * lo_factor` to `hi * hi_factor`.
fn fit_with_poles(freqs_hz: &[f64], bound: &[f64], order: usize, lo_factor: f64, hi_factor: f64) -> Result<WeightFit> {
    if freqs_hz.len() != bound.len() || freqs_hz.len() < order + 2 {
        return Err(UncertaintyError::NotEnoughData { what: format!("weight of order {order}"), needed: order + 2, have: freqs_hz.len().min(bound.len()) });
    }
    if order == 0 || order > 8 {
        return Err(UncertaintyError::InvalidParameter { field: "weight order".into(), value: order.to_string(), allowed: "1..=8".into() });
    }
    if freqs_hz.iter().chain(bound).any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(UncertaintyError::BadData { what: "frequencies and bounds must be finite and > 0".into() });
    }
    // Magnitudes scaled by their geometric mean (undone at the end) so the LP is O(1).
    let b0 = (bound.iter().map(|v| v.ln()).sum::<f64>() / bound.len() as f64).exp();
    let bound_n: Vec<f64> = bound.iter().map(|v| v / b0).collect();
    let (bound, bound_orig) = (&bound_n[..], bound);
    let w: Vec<f64> = freqs_hz.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let w0 = (w.iter().map(|v| v.ln()).sum::<f64>() / w.len() as f64).exp(); // geometric mean
    let wn: Vec<f64> = w.iter().map(|v| v / w0).collect();
    let (lo, hi) = wn.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    // Poles log-spaced (normalised frequency), one per order.
    let (plo, phi) = (lo * lo_factor, hi * hi_factor);
    let poles: Vec<f64> = (0..order).map(|j| if order == 1 { (plo * phi).sqrt() } else { plo * (phi / plo).powf(j as f64 / (order - 1) as f64) }).collect();
    let basis = |x: f64| -> Vec<f64> { std::iter::once(1.0).chain(poles.iter().map(|p| 1.0 / (x + p * p))).collect() };
    let nv = order + 1;
    let n = wn.len();
    // Objective: sum_i basis(x_i) . c / b_i^2.
    let mut q = vec![0.0; nv];
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(n + 2);
    for (i, &v) in wn.iter().enumerate() {
        let phi = basis(v * v);
        let b2 = bound[i] * bound[i];
        for k in 0..nv {
            q[k] += phi[k] / b2;
        }
        rows.push(phi.iter().map(|p| -p / b2).collect()); // -phi.c / b^2 <= -1
    }
    let mut rhs = vec![-1.0; n];
    let mut c0 = vec![0.0; nv];
    c0[0] = -1.0;
    rows.push(c0); // c0 >= 0
    rhs.push(0.0);
    // |W|^2 >= floor on a dense grid from w = 0 to a decade beyond the band, so N(x) has no
    // root on x >= 0 and the spectral factor has no zero on the imaginary axis; the floor is
    // 30 dB below the smallest bound.
    let floor = 1e-3 * bound.iter().fold(f64::INFINITY, |m, b| m.min(b * b));
    let dense = std::iter::once(0.0).chain((0..=200).map(|k| lo / 10.0 * (100.0 * hi / lo).powf(k as f64 / 200.0)));
    for v in dense {
        rows.push(basis(v * v).iter().map(|p| -p / floor).collect());
        rhs.push(-1.0);
    }
    let m = rows.len();
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for k in 0..nv {
        for (i, r) in rows.iter().enumerate() {
            if r[k] != 0.0 {
                rowval.push(i);
                nzval.push(r[k]);
            }
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, nv, colptr, rowval, nzval);
    let p = CscMatrix::<f64>::zeros((nv, nv));
    let settings = DefaultSettingsBuilder::default().verbose(false).max_iter(200).build().map_err(|e| UncertaintyError::Solver { what: "weight LP settings".into(), status: format!("{e:?}") })?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &rhs, &[NonnegativeConeT(m)], settings).map_err(|e| UncertaintyError::Solver { what: "weight LP set-up".into(), status: format!("{e:?}") })?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        s => return Err(UncertaintyError::Solver { what: "weight LP".into(), status: format!("{s:?}") }),
    }
    let c = solver.solution.x.clone();
    // |W|^2 = N(x) / D(x), D = prod (x + p_j^2), N = c0 D + sum_j c_j prod_{k != j} (x + p_k^2).
    let mut d = vec![1.0];
    for pj in &poles {
        d = mul_linear(&d, pj * pj);
    }
    let mut num = d.iter().map(|v| c[0] * v).collect::<Vec<_>>();
    for j in 0..order {
        let mut t = vec![1.0];
        for (k, pk) in poles.iter().enumerate() {
            if k != j {
                t = mul_linear(&t, pk * pk);
            }
        }
        for (k, v) in t.iter().enumerate() {
            num[k] += c[j + 1] * v;
        }
    }
    // Spectral factor: each root x_r of N gives s = -sqrt(-x_r) (left half plane).
    let zr = roots(&num)?;
    let mut zeros: Vec<Complex64> = zr.iter().map(|x| { let s = (-x).sqrt(); if s.re > 0.0 { -s } else { s } }).collect();
    if zeros.iter().any(|z| z.re >= 0.0) {
        return Err(UncertaintyError::Solver { what: "weight spectral factor".into(), status: "|W|^2 has a root on the imaginary axis (the bound touches zero)".into() });
    }
    zeros.sort_by(|a, b| a.im.total_cmp(&b.im));
    let lead = num.iter().rev().find(|v| **v != 0.0).copied().unwrap_or(0.0);
    if !(lead > 0.0) {
        return Err(UncertaintyError::Solver { what: "weight spectral factor".into(), status: "non-positive leading coefficient".into() });
    }
    // W(s) = sqrt(lead) prod (s - z) / prod (s + p), in normalised frequency; then s -> s / w0.
    let poly = |r: &[Complex64]| -> Vec<f64> {
        let mut acc = vec![Complex64::new(1.0, 0.0)];
        for z in r {
            let mut next = vec![Complex64::new(0.0, 0.0); acc.len() + 1];
            for (k, a) in acc.iter().enumerate() {
                next[k] -= a * z;
                next[k + 1] += a;
            }
            acc = next;
        }
        acc.iter().map(|v| v.re).collect() // ascending, real (conjugate pairs)
    };
    let nz = poly(&zeros);
    let pz: Vec<Complex64> = poles.iter().map(|p| Complex64::new(-p, 0.0)).collect();
    let dz = poly(&pz);
    // Substitute s_n = s / w0: coefficient k scales by w0^-k.
    let scale = |v: &[f64]| -> Vec<f64> { v.iter().enumerate().map(|(k, c)| c / w0.powi(k as i32)).rev().collect() };
    let (numd, dend) = (scale(&nz), scale(&dz));
    let g = lead.sqrt() * b0;
    let mut weight = lti::weights::tf(&numd.iter().map(|v| v * g).collect::<Vec<_>>(), &dend, TimeDomain::Continuous)?;
    // Guarantee the overbound exactly (the LP meets it to its tolerance).
    let bound = bound_orig;
    let mag: Vec<f64> = lti::freq::freqresp(&weight, &w)?.iter().map(|h| h.get(0, 0).norm()).collect();
    let deficit = mag.iter().zip(bound).map(|(m, b)| b / m).fold(1.0f64, f64::max);
    if deficit > 1.0 {
        let (a, b, cc, dd) = weight.into_parts();
        weight = StateSpace::continuous(a, b, cc * lti::matrix::scale(deficit), dd * lti::matrix::scale(deficit))?;
    }
    let excess: Vec<f64> = mag.iter().zip(bound).map(|(m, b)| 20.0 * (m * deficit.max(1.0) / b).log10()).collect();
    Ok(WeightFit {
        weight,
        mean_excess_db: excess.iter().sum::<f64>() / excess.len() as f64,
        max_excess_db: excess.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        min_excess_db: excess.iter().cloned().fold(f64::INFINITY, f64::min),
    })
}
