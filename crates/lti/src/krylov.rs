//! Arnoldi's method for a few eigenvalues of a large real operator given only by its action
//! `y = Op x`, in its band (block) form for repeated eigenvalues (Ruhe, Math. Comp. 33
//! (1979) 680-687): the Krylov basis with classical Gram-Schmidt applied twice ("twice is
//! enough": Giraud, Langou & Rozloznik, Comput. Math. Appl. 50 (2005) 1069-1075), the Ritz
//! pairs of the Hessenberg matrix and their residual norms `|h_{m+1,m}| |e_m^T y|` (Saad,
//! *Numerical Methods for Large Eigenvalue Problems*, 2nd ed., SIAM 2011, Alg. 6.2 and
//! Prop. 6.8). With a shift-invert operator the Ritz values of largest magnitude converge
//! first, as in ARPACK's mode 3 (which ROSS's `run_modal` uses through scipy).

use crate::error::{LtiError, Result};
use crate::matrix::CMat;
use faer::Mat;
use num_complex::Complex64;

/// Ritz pairs of an `m`-step Arnoldi factorisation.
#[derive(Debug, Clone)]
pub struct Ritz {
    /// Ritz values.
    pub values: Vec<Complex64>,
    /// Residual norm of each pair, `||Op x - theta x||` for the unit Ritz vector `x`.
    pub residuals: Vec<f64>,
    basis: Mat<f64>,
    coords: CMat,
}

impl Ritz {
    /// The unit Ritz vector of pair `i` (length `n`).
    pub fn vector(&self, i: usize) -> Vec<Complex64> {
        let (n, m) = (self.basis.nrows(), self.basis.ncols());
        (0..n)
            .map(|r| (0..m).map(|k| self.coords[(k, i)] * self.basis[(r, k)]).sum())
            .collect()
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `steps` band-Arnoldi steps of `op` (which writes `Op x` into its second argument) from
/// the block `starts` (linearly independent vectors of one length; a block of `b` finds
/// eigenvalues of multiplicity up to `b`, which a single start vector cannot): each step
/// applies `op` to the oldest unused basis vector, so `Op V_m = V_{m+b} H` with `H` banded
/// Hessenberg (`b` subdiagonals); stops early when the space becomes invariant.
pub fn arnoldi(
    starts: &[Vec<f64>],
    steps: usize,
    mut op: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<Ritz> {
    let b = starts.len();
    let n = starts.first().map_or(0, Vec::len);
    if b == 0 || n == 0 || starts.iter().any(|s| s.len() != n) {
        return Err(LtiError::invalid(
            "Arnoldi start block",
            b,
            "non-empty vectors of one length",
        ));
    }
    let m_max = steps.clamp(1, n.saturating_sub(b).max(1));
    // The basis as the columns of one matrix, so that the Gram-Schmidt projections are two
    // matrix-vector products (faer's kernels) per pass.
    let mut basis = Mat::<f64>::zeros(n, m_max + b);
    let mut count = 0;
    // Classical Gram-Schmidt twice against the first `count` columns; coefficients added to
    // `coef`; returns the norm left.
    let orthogonalize = |basis: &Mat<f64>, count: usize, w: &mut [f64], coef: &mut [f64]| {
        let vk = basis.as_ref().subcols(0, count);
        let mut c = vec![0.0; count];
        for _pass in 0..2 {
            faer::linalg::matmul::matmul(
                faer::ColMut::from_slice_mut(&mut c).as_mat_mut(),
                faer::Accum::Replace,
                vk.transpose(),
                faer::ColRef::from_slice(w).as_mat(),
                1.0,
                faer::Par::Seq,
            );
            faer::linalg::matmul::matmul(
                faer::ColMut::from_slice_mut(w).as_mat_mut(),
                faer::Accum::Add,
                vk,
                faer::ColRef::from_slice(&c).as_mat(),
                -1.0,
                faer::Par::Seq,
            );
            coef.iter_mut().zip(&c).for_each(|(a, x)| *a += x);
        }
        dot(w, w).sqrt()
    };
    for s in starts {
        let mut w = s.clone();
        let norm0 = dot(&w, &w).sqrt();
        let mut scratch = vec![0.0; count];
        let beta = orthogonalize(&basis, count, &mut w, &mut scratch);
        if !(beta.is_finite() && beta > 1e-10 * norm0) {
            return Err(LtiError::invalid(
                "Arnoldi start block",
                "dependent or non-finite",
                "independent vectors",
            ));
        }
        for (r, x) in w.iter().enumerate() {
            basis[(r, count)] = x / beta;
        }
        count += 1;
    }
    let mut h = Mat::<f64>::zeros(m_max + b, m_max);
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let mut coef = vec![0.0; m_max + b];
    let mut m = m_max;
    for j in 0..m_max {
        for (r, e) in x.iter_mut().enumerate() {
            *e = basis[(r, j)];
        }
        op(&x, &mut w)?;
        if w.iter().any(|x| !x.is_finite()) {
            return Err(LtiError::invalid(
                "Arnoldi operator",
                "non-finite result",
                "finite values",
            ));
        }
        coef.iter_mut().for_each(|c| *c = 0.0);
        let beta = orthogonalize(&basis, count, &mut w, &mut coef[..count]);
        for (i, c) in coef.iter().enumerate().take(count) {
            h[(i, j)] = *c;
        }
        h[(j + b, j)] = beta;
        let scale = coef.iter().fold(beta, |a, c| a.max(c.abs()));
        if beta <= 1e-14 * scale {
            // Invariant subspace: the Ritz pairs so far are exact.
            m = j + 1;
            break;
        }
        if j + 1 < m_max {
            for (r, e) in w.iter().enumerate() {
                basis[(r, count)] = e / beta;
            }
            count += 1;
        }
    }
    let hm = h.as_ref().submatrix(0, 0, m, m).to_owned();
    let (values, mut coords) = crate::eig::eigenvectors(hm.as_ref())?;
    let mut residuals = Vec::with_capacity(m);
    for i in 0..m {
        let norm: f64 = (0..m).map(|k| coords[(k, i)].norm_sqr()).sum::<f64>().sqrt();
        for k in 0..m {
            coords[(k, i)] /= norm;
        }
        // ||H[m.., :] y||: the part of Op x outside the first m basis vectors.
        let r: f64 = (m..h.nrows())
            .map(|row| {
                (0..m)
                    .map(|k| coords[(k, i)] * h[(row, k)])
                    .sum::<Complex64>()
                    .norm_sqr()
            })
            .sum();
        residuals.push(r.sqrt());
    }
    let basis = basis.as_ref().subcols(0, m).to_owned();
    Ok(Ritz {
        values,
        residuals,
        basis,
        coords,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagonal operator with known eigenvalues 1..=n and a rotation block: the largest
    /// converge to rounding within a few dozen steps and the residual estimates match the
    /// true residuals.
    #[test]
    fn largest_eigenvalues_of_a_known_operator() {
        let n = 300;
        let op = |x: &[f64], y: &mut [f64]| {
            for i in 0..n - 2 {
                y[i] = (i + 1) as f64 * x[i];
            }
            // Eigenvalues 2n +- i n.
            let (a, b) = (x[n - 2], x[n - 1]);
            y[n - 2] = 2.0 * n as f64 * a - n as f64 * b;
            y[n - 1] = n as f64 * a + 2.0 * n as f64 * b;
            Ok(())
        };
        let start: Vec<f64> = (0..n).map(|i| 1.0 + 0.01 * (i % 7) as f64).collect();
        let r = arnoldi(&[start], 80, op).unwrap();
        let mut idx: Vec<usize> = (0..r.values.len()).collect();
        idx.sort_by(|&a, &b| r.values[b].norm().total_cmp(&r.values[a].norm()));
        let want = Complex64::new(2.0 * n as f64, n as f64);
        let top = r.values[idx[0]];
        assert!(
            (top.re - want.re).abs() <= 1e-10 * want.norm() && (top.im.abs() - want.im).abs() <= 1e-10 * want.norm(),
            "Saad Alg. 6.2: largest Ritz value {top} vs {want}"
        );
        // The residual estimate against the true residual of the unit Ritz vector.
        let x = r.vector(idx[0]);
        let (xr, xi): (Vec<f64>, Vec<f64>) = x.iter().map(|z| (z.re, z.im)).unzip();
        let (mut yr, mut yi) = (vec![0.0; n], vec![0.0; n]);
        op(&xr, &mut yr).unwrap();
        op(&xi, &mut yi).unwrap();
        let res: f64 = (0..n)
            .map(|i| (Complex64::new(yr[i], yi[i]) - top * x[i]).norm_sqr())
            .sum::<f64>()
            .sqrt();
        assert!(
            (res - r.residuals[idx[0]]).abs() <= 1e-8 * want.norm(),
            "Saad Prop. 6.8: residual estimate {} vs true {res}",
            r.residuals[idx[0]]
        );
    }
}

#[cfg(test)]
mod block_tests {
    use super::*;

    /// Double eigenvalues (two identical blocks, as a rotor's two planes at standstill): a
    /// block of two start vectors finds both copies.
    #[test]
    fn a_block_of_two_finds_double_eigenvalues() {
        let n = 200;
        let op = |x: &[f64], y: &mut [f64]| {
            for i in 0..n {
                let lambda = if i >= n - 2 { 300.0 } else { (1 + i / 2) as f64 };
                y[i] = lambda * x[i];
            }
            Ok(())
        };
        let s1: Vec<f64> = (0..n).map(|i| 1.0 + 0.01 * (i % 7) as f64).collect();
        let s2: Vec<f64> = (0..n).map(|i| 1.0 - 0.02 * (i % 5) as f64).collect();
        let r = arnoldi(&[s1, s2], 60, op).unwrap();
        let top = 300.0;
        let copies = (0..r.values.len())
            .filter(|&i| (r.values[i].re - top).abs() <= 1e-9 * top && r.residuals[i] <= 1e-9 * top)
            .count();
        assert_eq!(
            copies, 2,
            "Ruhe 1979 band Arnoldi: the double eigenvalue {top} found {copies} times"
        );
    }
}
