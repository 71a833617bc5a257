//! The cubic smoothing spline of FITPACK (P. Dierckx, *Curve and Surface Fitting with
//! Splines*, 1993, ch. 5; routine `curfit`/`fpcurf` with `iopt = 0`), which scipy's
//! `UnivariateSpline(x, y)` calls with unit weights and the smoothing factor `s = m` (the
//! number of points): the spline with the fewest knots, then the smoothest, whose residual
//! `sum (y_i - s(x_i))^2` is `s`. ROSS 2.3 interpolates tabulated bearing coefficients with
//! it, so an imported table is evaluated as ROSS evaluates it.
//!
//! Knots are added as `fpcurf` adds them (`fpknot`: in the knot interval with the largest
//! residual sum, at its middle data point; the count per round from the residual's
//! progress); when the count reaches `m + 4` the knots are those of interpolation. With a
//! knot set whose least-squares spline has a residual below `s`, the smoothing parameter
//! `p` of `min sum residual^2 + (1/p^2) sum (jumps of s''')^2` is found so that the residual
//! is `s` (FITPACK stops within `0.001 s` by rational interpolation; here a bisection in
//! `log p` to `1e-9 s`, which moves the spline by a few parts in 1e3 of its smoothing
//! correction, itself about `sqrt(s / m)` = 1 unit of the coefficient).

use crate::error::{Result, RotorError};
use lti::Mat;

/// A cubic B-spline: knots `t` (4 equal at each end) and coefficients `c`
/// (`c.len() = t.len() - 4`).
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    /// Knots.
    pub t: Vec<f64>,
    /// B-spline coefficients.
    pub c: Vec<f64>,
}

/// The four non-zero cubic B-splines at `x` on knot interval `l` (`t[l] <= x < t[l + 1]`),
/// by the Cox-de Boor recurrence (FITPACK `fpbspl`).
fn basis(t: &[f64], l: usize, x: f64) -> [f64; 4] {
    let mut h = [1.0, 0.0, 0.0, 0.0];
    for j in 1..=3 {
        let mut hh = [0.0; 4];
        hh[..j].copy_from_slice(&h[..j]);
        h[0] = 0.0;
        for i in 1..=j {
            let (li, lj) = (t[l + i], t[l + i - j]);
            let f = hh[i - 1] / (li - lj);
            h[i - 1] += f * (li - x);
            h[i] = f * (x - lj);
        }
    }
    h
}

impl CubicSpline {
    /// The knot interval holding `x` (the end intervals continue beyond the knots: FITPACK's
    /// `splev` with `ext = 0` extrapolates the end polynomial pieces).
    fn interval(&self, x: f64) -> usize {
        let n = self.t.len();
        let l = self.t.partition_point(|&v| v <= x);
        l.saturating_sub(1).clamp(3, n - 5)
    }

    /// The value at `x`.
    pub fn at(&self, x: f64) -> f64 {
        let l = self.interval(x);
        let b = basis(&self.t, l, x);
        (0..4).map(|j| self.c[l - 3 + j] * b[j]).sum()
    }
}

/// Least-squares cubic spline on knots `t` through `(x, y)`, with penalty rows
/// `w jumps / max|jumps|` when `w = 1/p` is given; returns the coefficients and the data
/// residual terms.
fn fit(t: &[f64], x: &[f64], y: &[f64], w: Option<f64>) -> Result<(Vec<f64>, Vec<f64>)> {
    let nk1 = t.len() - 4;
    let interior = t.len() - 8;
    let rows = x.len() + if w.is_some() { interior } else { 0 };
    let mut a = Mat::<f64>::zeros(rows, nk1);
    let mut b = Mat::<f64>::zeros(rows, 1);
    let probe = CubicSpline {
        t: t.to_vec(),
        c: vec![0.0; nk1],
    };
    for (i, (&xi, &yi)) in x.iter().zip(y).enumerate() {
        let l = probe.interval(xi);
        for (j, v) in basis(t, l, xi).iter().enumerate() {
            a[(i, l - 3 + j)] = *v;
        }
        b[(i, 0)] = yi;
    }
    if let Some(w) = w {
        // Jump of B_j''' at a simple interior knot t_q (j <= q <= j + 4):
        // 6 (t_{j+4} - t_j) / prod_{r != q, j <= r <= j+4} (t_q - t_r) (the divided-difference
        // form of a B-spline, de Boor 1978, ch. IX; FITPACK fpdisc up to a constant factor).
        for k in 0..interior {
            let q = 4 + k;
            for j in q.saturating_sub(4)..=q.min(nk1 - 1) {
                let prod: f64 = (j..=j + 4).filter(|&r| r != q).map(|r| t[q] - t[r]).product();
                a[(x.len() + k, j)] = 6.0 * (t[j + 4] - t[j]) / prod;
            }
        }
        // Normalised so that w = 1 weighs the jumps like the data rows (B-splines <= 1).
        let big = (x.len()..rows)
            .flat_map(|i| (0..nk1).map(move |j| (i, j)))
            .map(|(i, j)| a[(i, j)].abs())
            .fold(0.0, f64::max);
        for i in x.len()..rows {
            for j in 0..nk1 {
                a[(i, j)] *= w / big;
            }
        }
    }
    let c = lti::matrix::least_squares("coefficient table spline", a.as_ref(), b.as_ref())?;
    let c: Vec<f64> = (0..nk1).map(|i| c[(i, 0)]).collect();
    let s = CubicSpline { t: t.to_vec(), c };
    let res = x.iter().zip(y).map(|(&xi, &yi)| (yi - s.at(xi)).powi(2)).collect();
    Ok((s.c, res))
}

/// FITPACK's smoothing spline through `m >= 4` points `(x, y)` (`x` strictly increasing)
/// with smoothing factor `s`.
pub fn smoothing_spline(x: &[f64], y: &[f64], s: f64) -> Result<CubicSpline> {
    let m = x.len();
    if m < 4 || y.len() != m {
        return Err(RotorError::InvalidParameter {
            field: "smoothing spline".into(),
            value: format!("{m} points"),
            allowed: "at least 4 points, one value each".into(),
        });
    }
    let (xb, xe) = (x[0], x[m - 1]);
    let nmax = m + 4;
    let acc = 1e-3 * s;
    let ends = |interior: &[f64]| -> Vec<f64> {
        let mut t = vec![xb; 4];
        t.extend_from_slice(interior);
        t.extend(std::iter::repeat_n(xe, 4));
        t
    };
    let interpolation_knots = || ends(&x[2..m - 2]);
    let mut t = ends(&[]);
    // Interior data points per knot interval (fpcurf's nrdata), and the residual sums.
    let mut nrdata = vec![m - 2];
    let (mut nplus, mut fpold, mut first) = (0usize, 0.0, true);
    let sum = |r: &[f64]| r.iter().sum::<f64>();
    loop {
        let (c, res) = fit(&t, x, y, None)?;
        let fp = sum(&res);
        let fpms = fp - s;
        if fpms.abs() < acc || (first && fpms < 0.0) {
            // Residual already s, or the cubic polynomial fits within s (FITPACK ier = -2).
            return Ok(CubicSpline { t, c });
        }
        if fpms < 0.0 || t.len() == nmax {
            break;
        }
        nplus = if first {
            1
        } else {
            let mut npl1 = nplus * 2;
            if fpold - fp > acc {
                npl1 = (nplus as f64 * fpms / (fpold - fp)) as usize;
            }
            (nplus * 2).min(npl1.max(nplus / 2).max(1))
        };
        fpold = fp;
        first = false;
        // Residual per knot interval; a data point on a knot counts half to each side.
        let interior: Vec<f64> = t[4..t.len() - 4].to_vec();
        let mut fpint = vec![0.0; interior.len() + 1];
        let mut iv = 0;
        for (i, &xi) in x.iter().enumerate() {
            if iv < interior.len() && xi >= interior[iv] {
                fpint[iv] += 0.5 * res[i];
                iv += 1;
                fpint[iv] += 0.5 * res[i];
            } else {
                fpint[iv] += res[i];
            }
        }
        let mut knots = interior;
        for _ in 0..nplus {
            // fpknot: the interval with the largest residual sum holding data points; the new
            // knot at its middle interior point.
            let mut best: Option<(usize, usize)> = None; // (interval, first data index)
            let mut begin = 0;
            for (j, &np) in nrdata.iter().enumerate() {
                if np > 0 && best.is_none_or(|(b, _)| fpint[j] > fpint[b]) {
                    best = Some((j, begin));
                }
                begin += np + 1;
            }
            let Some((j, begin)) = best else { break };
            let maxpt = nrdata[j];
            let ihalf = maxpt / 2 + 1;
            let fpmax = fpint[j];
            knots.insert(j, x[begin + ihalf]);
            nrdata[j] = ihalf - 1;
            nrdata.insert(j + 1, maxpt - ihalf);
            fpint[j] = fpmax * nrdata[j] as f64 / maxpt as f64;
            fpint.insert(j + 1, fpmax * nrdata[j + 1] as f64 / maxpt as f64);
            t = ends(&knots);
            if t.len() == nmax {
                t = interpolation_knots();
                break;
            }
        }
    }
    // Smoothing on the final knots: the residual rises from the knots' least-squares value
    // (< s) to the cubic polynomial's (> s) as the jump weight w = 1/p grows; bracket
    // log10 w (widening while the least-squares problem stays well conditioned) and bisect.
    let resid = |lw: f64| -> Result<f64> { Ok(sum(&fit(&t, x, y, Some(10f64.powf(lw)))?.1)) };
    let (mut lo, mut hi) = (-4.0_f64, 4.0_f64);
    while lo > -12.0 && resid(lo)? > s {
        lo -= 2.0;
    }
    while hi < 12.0 && resid(hi)? < s {
        hi += 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let fp = resid(mid)?;
        if (fp - s).abs() <= 1e-9 * s || hi - lo < 1e-12 {
            lo = mid;
            hi = mid;
            break;
        }
        if fp > s {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let (c, _) = fit(&t, x, y, Some(10f64.powf(0.5 * (lo + hi))))?;
    Ok(CubicSpline { t, c })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smoothing_residual_is_s_and_a_cubic_is_kept_whole() {
        let x: Vec<f64> = (0..9).map(|i| 400.0 + 100.0 * i as f64 + (i * i) as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 1e8 + 2e5 * (v / 300.0).sin() * v).collect();
        let s = smoothing_spline(&x, &y, 9.0).unwrap();
        let fp: f64 = x.iter().zip(&y).map(|(a, b)| (b - s.at(*a)).powi(2)).sum();
        assert!((fp - 9.0).abs() < 1e-3 * 9.0, "residual {fp}");
        // Data on a cubic: the least-squares cubic has zero residual and is returned.
        let f = |v: f64| 3.0 + v * (0.2 + v * (1e-3 - 1e-7 * v));
        let yc: Vec<f64> = x.iter().map(|v| f(*v)).collect();
        let s = smoothing_spline(&x, &yc, 9.0).unwrap();
        assert_eq!(s.t.len(), 8);
        for v in [300.0, 650.0, 1300.0] {
            assert!((s.at(v) - f(v)).abs() < 1e-8 * f(v).abs(), "{v}");
        }
    }
}
