//! Dense matrix helpers: the one home of small matrix utilities used across the workspace
//! (construction from rows, block assembly, norms, checks, conversions to LAPACK buffers).
//!
//! Matrices are `faer::Mat<f64>` throughout; LAPACK calls go through column-major copies
//! with leading dimension equal to the row count ([`to_col_major`] / [`from_col_major`]).

use crate::error::{LtiError, Result};
use faer::{Mat, MatRef};

mod complex;
mod solve;
pub use complex::{complex_right_divide, complex_sigma_max, complex_singular_values, complex_solve, CMat};
pub use solve::{inverse, least_squares, rank, singular_values, solve, symmetric_generalized_eigen};

/// Builds a matrix from row-major nested rows; every row must have the same length.
pub fn from_rows(what: &str, rows: &[Vec<f64>]) -> Result<Mat<f64>> {
    let r = rows.len();
    let c = rows.first().map_or(0, |x| x.len());
    for (i, row) in rows.iter().enumerate() {
        if row.len() != c {
            return Err(LtiError::dims(
                format!("{what} row {i}"),
                format!("{c} columns"),
                format!("{} columns", row.len()),
            ));
        }
    }
    Ok(Mat::from_fn(r, c, |i, j| rows[i][j]))
}

/// Converts a matrix to row-major nested rows (the JSON layout of this project).
pub fn to_rows(m: MatRef<'_, f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// Column-major copy with leading dimension `nrows` (for LAPACK).
pub fn to_col_major(m: MatRef<'_, f64>) -> Vec<f64> {
    let (r, c) = (m.nrows(), m.ncols());
    let mut v = Vec::with_capacity(r * c);
    for j in 0..c {
        for i in 0..r {
            v.push(m[(i, j)]);
        }
    }
    v
}

/// Row-major copy (for allocation-free stepping kernels).
pub fn to_row_major(m: MatRef<'_, f64>) -> Vec<f64> {
    let (r, c) = (m.nrows(), m.ncols());
    let mut v = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            v.push(m[(i, j)]);
        }
    }
    v
}

/// Matrix from a column-major buffer with leading dimension `ld >= rows`.
pub fn from_col_major(rows: usize, cols: usize, ld: usize, data: &[f64]) -> Mat<f64> {
    Mat::from_fn(rows, cols, |i, j| data[i + j * ld])
}

/// Scalar factor for `matrix * scale(k)` (re-export of faer's `Scale`).
pub type ScaleFactor = faer::Scale<f64>;

/// `Scale(k)`, so callers need not depend on faer for scalar products.
pub fn scale(k: f64) -> ScaleFactor {
    faer::Scale(k)
}

/// Identity of order `n`.
pub fn eye(n: usize) -> Mat<f64> {
    Mat::identity(n, n)
}

/// Zero matrix.
pub fn zeros(r: usize, c: usize) -> Mat<f64> {
    Mat::zeros(r, c)
}

/// Diagonal matrix from entries.
pub fn diag(d: &[f64]) -> Mat<f64> {
    Mat::from_fn(d.len(), d.len(), |i, j| if i == j { d[i] } else { 0.0 })
}

/// Assembles a block matrix from a grid of blocks. `None` is a zero block whose size is
/// taken from the other blocks of its row and column. Sizes are checked.
pub fn block(grid: &[Vec<Option<MatRef<'_, f64>>>]) -> Result<Mat<f64>> {
    let nr = grid.len();
    let nc = grid.first().map_or(0, |r| r.len());
    let mut heights = vec![None::<usize>; nr];
    let mut widths = vec![None::<usize>; nc];
    for (i, row) in grid.iter().enumerate() {
        if row.len() != nc {
            return Err(LtiError::dims(
                format!("block row {i}"),
                format!("{nc} blocks"),
                format!("{} blocks", row.len()),
            ));
        }
        for (j, b) in row.iter().enumerate() {
            if let Some(b) = b {
                for (slot, val, name) in [
                    (&mut heights[i], b.nrows(), "rows"),
                    (&mut widths[j], b.ncols(), "cols"),
                ] {
                    match slot {
                        None => *slot = Some(val),
                        Some(v) if *v != val => {
                            return Err(LtiError::dims(format!("block ({i},{j}) {name}"), *v, val));
                        }
                        _ => {}
                    }
                }
            }
        }
    }
    let h: Vec<usize> = heights.iter().map(|x| x.unwrap_or(0)).collect();
    let w: Vec<usize> = widths.iter().map(|x| x.unwrap_or(0)).collect();
    let mut out = Mat::zeros(h.iter().sum(), w.iter().sum());
    let mut r0 = 0;
    for (i, row) in grid.iter().enumerate() {
        let mut c0 = 0;
        for (j, b) in row.iter().enumerate() {
            if let Some(b) = b {
                out.as_mut().submatrix_mut(r0, c0, h[i], w[j]).copy_from(b);
            }
            c0 += w[j];
        }
        r0 += h[i];
    }
    Ok(out)
}

/// Block-diagonal matrix.
pub fn block_diag(blocks: &[MatRef<'_, f64>]) -> Mat<f64> {
    let r: usize = blocks.iter().map(|b| b.nrows()).sum();
    let c: usize = blocks.iter().map(|b| b.ncols()).sum();
    let mut out = Mat::zeros(r, c);
    let (mut r0, mut c0) = (0, 0);
    for b in blocks {
        out.as_mut().submatrix_mut(r0, c0, b.nrows(), b.ncols()).copy_from(b);
        r0 += b.nrows();
        c0 += b.ncols();
    }
    out
}

/// `[X; Y]` (the wider operand sets the column count; the other is zero-padded, which
/// only matters for zero-width blocks of empty systems).
pub fn stack_rows(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> Mat<f64> {
    let c = x.ncols().max(y.ncols());
    let mut out = Mat::zeros(x.nrows() + y.nrows(), c);
    out.as_mut().submatrix_mut(0, 0, x.nrows(), x.ncols()).copy_from(x);
    out.as_mut()
        .submatrix_mut(x.nrows(), 0, y.nrows(), y.ncols())
        .copy_from(y);
    out
}

/// `[X, Y]` (the taller operand sets the row count, as in [`stack_rows`]).
pub fn stack_cols(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> Mat<f64> {
    let r = x.nrows().max(y.nrows());
    let mut out = Mat::zeros(r, x.ncols() + y.ncols());
    out.as_mut().submatrix_mut(0, 0, x.nrows(), x.ncols()).copy_from(x);
    out.as_mut()
        .submatrix_mut(0, x.ncols(), y.nrows(), y.ncols())
        .copy_from(y);
    out
}

/// `M[r.., c..] += X` (the block must fit).
pub fn add_block(m: &mut Mat<f64>, r: usize, c: usize, x: MatRef<'_, f64>) {
    let mut s = m.as_mut().submatrix_mut(r, c, x.nrows(), x.ncols());
    s += x;
}

/// Inner product summed in four interleaved partial sums (entries `i mod 4`), added at the
/// end: the order a 4-wide vector unit can follow, so the loop vectorises (a single running
/// sum is a dependency chain the compiler must keep in order). Deterministic for given
/// slices; rounds differently from a left-to-right sum.
#[inline(always)]
pub(crate) fn dot_interleaved(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Frobenius norm.
pub fn norm_fro(m: MatRef<'_, f64>) -> f64 {
    m.norm_l2()
}

/// Induced 1-norm (max column sum).
pub fn norm_1(m: MatRef<'_, f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Largest absolute entry.
pub fn norm_max(m: MatRef<'_, f64>) -> f64 {
    m.norm_max()
}

/// `(M + M^T)/2`.
pub fn symmetrize(m: MatRef<'_, f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| 0.5 * (m[(i, j)] + m[(j, i)]))
}

/// Checks that every entry is finite.
pub fn check_finite(what: &str, m: MatRef<'_, f64>) -> Result<()> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(LtiError::NonFinite {
                    what: what.to_string(),
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

/// Checks that a matrix is square.
pub fn check_square(what: &str, m: MatRef<'_, f64>) -> Result<()> {
    if m.nrows() != m.ncols() {
        return Err(LtiError::NotSquare {
            what: what.to_string(),
            rows: m.nrows(),
            cols: m.ncols(),
        });
    }
    Ok(())
}

/// Checks a matrix has the given shape.
pub fn check_shape(what: &str, m: MatRef<'_, f64>, rows: usize, cols: usize) -> Result<()> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(LtiError::dims(
            what,
            format!("{rows}x{cols}"),
            format!("{}x{}", m.nrows(), m.ncols()),
        ));
    }
    Ok(())
}
