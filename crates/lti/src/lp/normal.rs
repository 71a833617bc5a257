//! What both interior-point methods share: the weighted normal matrix `R^T diag(w) R` of a
//! tall row-major matrix `R` (rows many, columns few), its Cholesky factor, and the dense
//! vector kernels. Allocated once per program: the iterations allocate nothing.

use crate::error::{LtiError, Result};
use faer::Mat;

/// The normal matrix of a tall matrix and its Cholesky factor.
pub(super) struct Normal {
    /// `diag(sqrt w) R`, column-major, and `R^T diag(w) R` from it (faer's kernel).
    scaled: Mat<f64>,
    product: Mat<f64>,
    /// `sqrt w`.
    sqrt_w: Vec<f64>,
    /// The Cholesky factor (lower, row-major).
    factor: Vec<f64>,
}

impl Normal {
    /// Work for a `rows x cols` matrix `R`.
    pub(super) fn new(rows: usize, cols: usize) -> Self {
        Normal {
            scaled: Mat::zeros(rows, cols),
            product: Mat::zeros(cols, cols),
            sqrt_w: vec![0.0; rows],
            factor: vec![0.0; cols * cols],
        }
    }

    /// Factors `R^T diag(w) R` (regularised at rounding level) for `R` stored column-major
    /// (`cols`, from [`column_major`]): `diag(sqrt w) R` is formed a contiguous column at a
    /// time.
    #[inline(always)]
    pub(super) fn factor(&mut self, cols: &[f64], w: &[f64], what: &str) -> Result<()> {
        let n = self.product.ncols();
        let rows = w.len();
        for (sw, wi) in self.sqrt_w.iter_mut().zip(w) {
            *sw = wi.sqrt();
        }
        for (j, col) in cols.chunks_exact(rows).enumerate().take(n) {
            let dst = self.scaled.col_as_slice_mut(j);
            for ((d, v), sw) in dst.iter_mut().zip(col).zip(&self.sqrt_w) {
                *d = sw * v;
            }
        }
        faer::linalg::matmul::matmul(
            self.product.as_mut(),
            faer::Accum::Replace,
            self.scaled.as_ref().transpose(),
            self.scaled.as_ref(),
            1.0,
            faer::Par::Seq,
        );
        let a = &mut self.factor;
        for p in 0..n {
            for q in 0..=p {
                a[p * n + q] = self.product[(p, q)];
            }
        }
        let trace: f64 = (0..n).map(|p| a[p * n + p]).sum();
        let reg = 1e-13 * trace / n as f64;
        for p in 0..n {
            a[p * n + p] += reg;
        }
        for j in 0..n {
            let d = a[j * n + j] - (0..j).map(|k| a[j * n + k] * a[j * n + k]).sum::<f64>();
            if !(d > 0.0 && d.is_finite()) {
                return Err(LtiError::Solver {
                    what: what.to_string(),
                    status: format!("interior point: normal matrix not positive definite at column {j}"),
                });
            }
            let d = d.sqrt();
            a[j * n + j] = d;
            for i in j + 1..n {
                let v = a[i * n + j] - (0..j).map(|k| a[i * n + k] * a[j * n + k]).sum::<f64>();
                a[i * n + j] = v / d;
            }
        }
        Ok(())
    }

    /// `y <- (R^T diag(w) R)^{-1} y` with the last factor.
    #[inline(always)]
    pub(super) fn solve(&self, y: &mut [f64]) {
        let (n, l) = (y.len(), &self.factor);
        for i in 0..n {
            for k in 0..i {
                y[i] -= l[i * n + k] * y[k];
            }
            y[i] /= l[i * n + i];
        }
        for i in (0..n).rev() {
            for k in i + 1..n {
                y[i] -= l[k * n + i] * y[k];
            }
            y[i] /= l[i * n + i];
        }
    }
}

/// `R v` from `cols`, `R` stored column-major ([`column_major`]; `out.len()` rows): the
/// stepper's row-blocked kernel, which vectorises over the rows (row-major dot products are
/// a chain of dependent adds per row). Each `out[i]` is still summed over the columns in
/// order.
#[inline(always)]
pub(super) fn mul(cols: &[f64], v: &[f64], out: &mut [f64]) {
    crate::sim::matvec(cols, v, out)
}

/// The column-major copy of row-major `r` with `cols` columns (for [`mul`]).
pub(super) fn column_major(r: &[f64], cols: usize) -> Vec<f64> {
    let rows = r.len() / cols.max(1);
    let mut out = vec![0.0; r.len()];
    for (i, row) in r.chunks_exact(cols).enumerate() {
        for (j, v) in row.iter().enumerate() {
            out[j * rows + i] = *v;
        }
    }
    out
}

/// `R^T v` for row-major `r` with `out.len()` columns. Each `out[j]` is summed over the
/// rows in order. A matrix that stays in cache is read once per block of columns, the
/// block's sums in registers; a larger one (the CIN's dual, 5000 x 48) once in all, a row
/// AXPY at a time.
#[inline(always)]
pub(super) fn mul_t(r: &[f64], v: &[f64], out: &mut [f64]) {
    if r.len() > MUL_T_BLOCKED_MAX {
        out.iter_mut().for_each(|o| *o = 0.0);
        for (vi, row) in v.iter().zip(r.chunks_exact(out.len())) {
            for (o, a) in out.iter_mut().zip(row) {
                *o += a * vi;
            }
        }
        return;
    }
    let mut j0 = mul_t_block::<8>(r, v, out, 0);
    j0 = mul_t_block::<4>(r, v, out, j0);
    mul_t_block::<1>(r, v, out, j0);
}

/// Largest matrix (entries) [`mul_t`] reads once per block of columns: 256 kB.
const MUL_T_BLOCKED_MAX: usize = 32 * 1024;

/// Columns `j0..` of `R^T v` in blocks of `B` while a whole block fits; returns the first
/// column left.
#[inline(always)]
fn mul_t_block<const B: usize>(r: &[f64], v: &[f64], out: &mut [f64], mut j0: usize) -> usize {
    let n = out.len();
    while j0 + B <= n {
        let mut acc = [0.0f64; B];
        for (row, vi) in r.chunks_exact(n).zip(v) {
            let block: &[f64; B] = row[j0..j0 + B].try_into().expect("block inside the row");
            for (a, x) in acc.iter_mut().zip(block) {
                *a += x * vi;
            }
        }
        out[j0..j0 + B].copy_from_slice(&acc);
        j0 += B;
    }
    j0
}

/// Euclidean norm.
#[inline(always)]
pub(super) fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

/// Inner product.
#[inline(always)]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Largest step in `(0, 1]` keeping `v + a dv >= 0` for every pair `(v, dv)`: the step to
/// the boundary of the positive orthant.
#[inline(always)]
pub(super) fn max_step<'v>(pairs: impl Iterator<Item = (&'v f64, f64)>) -> f64 {
    pairs.fold(1.0f64, |a, (v, dv)| if dv < 0.0 { a.min(-v / dv) } else { a })
}

/// `1 / ||v||` (1 for a zero vector): an equilibration factor.
pub(super) fn inverse_norm(v: impl Iterator<Item = f64>) -> f64 {
    let s = v.map(|a| a * a).sum::<f64>().sqrt();
    if s > 0.0 {
        1.0 / s
    } else {
        1.0
    }
}
