//! Frequency response `G(s) = C (sI - A)^-1 B + D` at many points.
//!
//! `A` is first reduced to upper Hessenberg form `H = Q^T A Q` (once); each frequency then
//! needs one complex Hessenberg solve, O(n^2 m) instead of O(n^3)
//! (Laub, "Efficient multivariable frequency response computations", IEEE TAC 26, 1981).
//! Before the reduction the state is scaled by `dgebal`'s diagonal balancing (powers of two,
//! so exact): modal structural models carry entries from 1 to `w_max^2` in one matrix, and
//! without balancing the Hessenberg solve loses `eps ||A||` relative accuracy.

use crate::error::{LtiError, Result};
use crate::lapack::hessenberg;
use crate::matrix::{complex_sigma_max, complex_singular_values, CMat};
use crate::ss::{StateSpace, TimeDomain};
use num_complex::Complex64;

/// Precomputed Hessenberg form of a system for repeated evaluation.
#[derive(Debug, Clone)]
pub struct FrequencyEvaluator {
    n: usize,
    m: usize,
    p: usize,
    h: Vec<Complex64>,  // Hessenberg, column-major n x n (real values stored as complex)
    bt: Vec<Complex64>, // Q^T B, column-major n x m
    ct: Vec<f64>,       // C Q, row-major p x n
    d: Vec<f64>,        // row-major p x m
    domain: TimeDomain,
    work: Vec<Complex64>,
    x: Vec<Complex64>,
    g: CMat, // the last response of `sigma_max` (p x m), kept to allocate nothing per point
}

impl FrequencyEvaluator {
    /// Reduces `sys` to Hessenberg form.
    pub fn new(sys: &StateSpace) -> Result<Self> {
        let (n, m, p) = (sys.order(), sys.inputs(), sys.outputs());
        let dsc = crate::lapack::balance_scaling(sys.a().as_ref())?;
        let a = faer::Mat::from_fn(n, n, |i, j| sys.a()[(i, j)] * dsc[j] / dsc[i]);
        let b = faer::Mat::from_fn(n, m, |i, j| sys.b()[(i, j)] / dsc[i]);
        let c = faer::Mat::from_fn(p, n, |i, j| sys.c()[(i, j)] * dsc[j]);
        let (h, q) = hessenberg(a.as_ref())?;
        let bt = q.transpose() * &b;
        let ct = &c * &q;
        Ok(FrequencyEvaluator {
            n,
            m,
            p,
            h: (0..n * n).map(|k| Complex64::new(h[(k % n, k / n)], 0.0)).collect(),
            bt: (0..n * m)
                .map(|k| Complex64::new(bt[(k % n.max(1), k / n.max(1))], 0.0))
                .collect(),
            ct: crate::matrix::to_row_major(ct.as_ref()),
            d: crate::matrix::to_row_major(sys.d().as_ref()),
            domain: sys.domain(),
            work: vec![Complex64::new(0.0, 0.0); n * n],
            x: vec![Complex64::new(0.0, 0.0); n * m],
            g: CMat::zeros(p, m),
        })
    }

    /// The Laplace/z variable for angular frequency `w` (rad/s): `jw` or `e^{jwT}`.
    pub fn point(&self, w: f64) -> Complex64 {
        match self.domain {
            TimeDomain::Continuous => Complex64::new(0.0, w),
            TimeDomain::Discrete(t) => Complex64::from_polar(1.0, w * t),
        }
    }

    /// `G(s)` at a complex point `s` into `out` (p x m). Returns an error when `sI - A` is
    /// exactly singular (a pole at `s`).
    pub fn eval_at(&mut self, s: Complex64, out: &mut CMat) -> Result<()> {
        let (n, m, p) = (self.n, self.m, self.p);
        if out.nrows() != p || out.ncols() != m {
            *out = CMat::zeros(p, m);
        }
        // work = s I - H (column-major), x = Q^T B
        for k in 0..n * n {
            self.work[k] = -self.h[k];
        }
        for i in 0..n {
            self.work[i + i * n] += s;
        }
        self.x.copy_from_slice(&self.bt);
        // Gaussian elimination with partial pivoting on the upper Hessenberg matrix: only
        // rows k and k+1 compete at step k.
        for k in 0..n {
            // Pivot by |re| + |im| (LAPACK's cabs1, as izamax): no square roots.
            let cabs1 = |z: Complex64| z.re.abs() + z.im.abs();
            if k + 1 < n && cabs1(self.work[k + 1 + k * n]) > cabs1(self.work[k + k * n]) {
                for j in k..n {
                    self.work.swap(k + j * n, k + 1 + j * n);
                }
                for j in 0..m {
                    self.x.swap(k + j * n, k + 1 + j * n);
                }
            }
            let piv = self.work[k + k * n];
            if piv == Complex64::new(0.0, 0.0) {
                return Err(LtiError::Singular {
                    what: format!("sI - A at s = {s}"),
                    rcond: 0.0,
                });
            }
            if k + 1 < n {
                let l = self.work[k + 1 + k * n] / piv;
                if l != Complex64::new(0.0, 0.0) {
                    for j in (k + 1)..n {
                        let v = self.work[k + j * n];
                        self.work[k + 1 + j * n] -= l * v;
                    }
                    for j in 0..m {
                        let v = self.x[k + j * n];
                        self.x[k + 1 + j * n] -= l * v;
                    }
                }
            }
        }
        // Back substitution (upper triangular now), by columns of U: each step is an axpy on
        // contiguous memory, one reciprocal per pivot for all right-hand sides.
        for l in (0..n).rev() {
            let col = &self.work[l * n..l * n + l];
            let inv = Complex64::new(1.0, 0.0) / self.work[l + l * n];
            for j in 0..m {
                let xj = &mut self.x[j * n..(j + 1) * n];
                let xl = xj[l] * inv;
                xj[l] = xl;
                for (xi, u) in xj[..l].iter_mut().zip(col) {
                    *xi -= *u * xl;
                }
            }
        }
        for i in 0..p {
            for j in 0..m {
                let mut acc = Complex64::new(self.d[i * m + j], 0.0);
                for l in 0..n {
                    acc += self.x[l + j * n] * self.ct[i * n + l];
                }
                out[(i, j)] = acc;
            }
        }
        Ok(())
    }

    /// `G` at angular frequency `w` (rad/s).
    pub fn eval(&mut self, w: f64, out: &mut CMat) -> Result<()> {
        let s = self.point(w);
        self.eval_at(s, out)
    }

    /// Largest singular value of `G(jw)` (or `G(e^{jwT})`).
    pub fn sigma_max(&mut self, w: f64) -> Result<f64> {
        let mut g = std::mem::replace(&mut self.g, CMat::zeros(0, 0));
        let r = self.eval(w, &mut g);
        self.g = g;
        r?;
        complex_sigma_max(self.g.as_ref())
    }
}

/// Frequency response at each angular frequency (rad/s).
pub fn freqresp(sys: &StateSpace, omegas: &[f64]) -> Result<Vec<CMat>> {
    let mut ev = FrequencyEvaluator::new(sys)?;
    omegas
        .iter()
        .map(|&w| {
            let mut out = CMat::zeros(sys.outputs(), sys.inputs());
            ev.eval(w, &mut out)?;
            Ok(out)
        })
        .collect()
}

/// Singular values of the frequency response at each frequency (rows: frequencies).
pub fn sigma(sys: &StateSpace, omegas: &[f64]) -> Result<Vec<Vec<f64>>> {
    freqresp(sys, omegas)?
        .iter()
        .map(|h| complex_singular_values(h.as_ref()))
        .collect()
}

/// Bode data of one channel: magnitude (absolute) and phase in degrees, unwrapped.
#[derive(Debug, Clone, PartialEq)]
pub struct Bode {
    /// Angular frequencies (rad/s).
    pub omega: Vec<f64>,
    /// |G|.
    pub magnitude: Vec<f64>,
    /// Phase (deg), continuous across the grid.
    pub phase_deg: Vec<f64>,
}

/// Bode data from input `input` to output `output`.
pub fn bode(sys: &StateSpace, omegas: &[f64], input: usize, output: usize) -> Result<Bode> {
    if input >= sys.inputs() || output >= sys.outputs() {
        return Err(LtiError::invalid(
            "Bode channel",
            format!("({output}, {input})"),
            format!("outputs < {}, inputs < {}", sys.outputs(), sys.inputs()),
        ));
    }
    let r = freqresp(sys, omegas)?;
    let mut phase = Vec::with_capacity(r.len());
    let mut prev: Option<f64> = None;
    for g in &r {
        let mut ph = g[(output, input)].arg().to_degrees();
        if let Some(p) = prev {
            ph -= 360.0 * ((ph - p) / 360.0).round();
        }
        prev = Some(ph);
        phase.push(ph);
    }
    Ok(Bode {
        omega: omegas.to_vec(),
        magnitude: r.iter().map(|g| g[(output, input)].norm()).collect(),
        phase_deg: phase,
    })
}

/// `n` logarithmically spaced points from `10^lo` to `10^hi`.
pub fn logspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![10f64.powf(lo)];
    }
    (0..n)
        .map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / (n - 1) as f64))
        .collect()
}
