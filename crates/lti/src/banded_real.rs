//! Real banded matrices for repeated use: LU factors by LAPACK's `dgbtrf` solved by `dgbtrs`
//! (Anderson et al., *LAPACK Users' Guide*, 3rd ed., 1999, Sec. 2.3), and products with a
//! matrix kept as its band, `O(n (kl + ku))` each. For FE rotor matrices (half-bandwidth 7)
//! this makes a shift-invert step cost microseconds instead of the dense `O(n^2)`.

use crate::error::{LtiError, Result};
use faer::MatRef;

/// Lower and upper bandwidths of a real matrix: the largest `i - j` and `j - i` over its
/// non-zeros.
pub fn real_bandwidths(a: MatRef<'_, f64>) -> (usize, usize) {
    let (mut kl, mut ku) = (0, 0);
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if a[(i, j)] != 0.0 {
                if i > j {
                    kl = kl.max(i - j);
                } else {
                    ku = ku.max(j - i);
                }
            }
        }
    }
    (kl, ku)
}

fn i32_of(what: &str, v: usize) -> Result<i32> {
    i32::try_from(v).map_err(|_| LtiError::invalid(what, v, "a dimension below 2^31"))
}

/// A square matrix stored by its band (column-major, `AB(ku + i - j, j) = A(i, j)`).
#[derive(Debug, Clone)]
pub struct BandMatrix {
    n: usize,
    kl: usize,
    ku: usize,
    ab: Vec<f64>,
}

impl BandMatrix {
    /// The band of square `a` (bandwidths found from its non-zeros).
    pub fn new(what: &str, a: MatRef<'_, f64>) -> Result<Self> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(LtiError::dims(format!("{what} (square)"), n, a.ncols()));
        }
        let (kl, ku) = real_bandwidths(a);
        let ld = kl + ku + 1;
        let mut ab = vec![0.0; ld * n];
        for j in 0..n {
            for i in j.saturating_sub(ku)..(j + kl + 1).min(n) {
                ab[ku + i - j + j * ld] = a[(i, j)];
            }
        }
        Ok(BandMatrix { n, kl, ku, ab })
    }

    /// `y += s A x`.
    pub fn mul_add(&self, s: f64, x: &[f64], y: &mut [f64]) {
        let ld = self.kl + self.ku + 1;
        for (j, &xj) in x.iter().enumerate().take(self.n) {
            let c = s * xj;
            if c == 0.0 {
                continue;
            }
            let lo = j.saturating_sub(self.ku);
            let hi = (j + self.kl + 1).min(self.n);
            let col = &self.ab[j * ld..(j + 1) * ld];
            for (i, yi) in y.iter_mut().enumerate().take(hi).skip(lo) {
                *yi += c * col[self.ku + i - j];
            }
        }
    }
}

/// The LU factors of a square real banded matrix, for many solves.
#[derive(Debug, Clone)]
pub struct BandedLu {
    n: usize,
    kl: usize,
    ku: usize,
    ab: Vec<f64>,
    ipiv: Vec<i32>,
}

impl BandedLu {
    /// Factors square `a` (bandwidths from its non-zeros); an error naming `what` when it is
    /// singular or not finite.
    pub fn new(what: &str, a: MatRef<'_, f64>) -> Result<Self> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(LtiError::dims(format!("{what} (square)"), n, a.ncols()));
        }
        if (0..n).any(|j| (0..n).any(|i| !a[(i, j)].is_finite())) {
            return Err(LtiError::invalid(what, "non-finite entries", "finite numbers"));
        }
        let (kl, ku) = real_bandwidths(a);
        let ldab = 2 * kl + ku + 1;
        // The first kl rows are room for the fill-in of the pivoting.
        let mut ab = vec![0.0; ldab * n.max(1)];
        for j in 0..n {
            for i in j.saturating_sub(ku)..(j + kl + 1).min(n) {
                ab[kl + ku + i - j + j * ldab] = a[(i, j)];
            }
        }
        let mut ipiv = vec![0i32; n];
        let mut info = 0;
        let (ni, kli, kui, ldabi) = (
            i32_of(what, n)?,
            i32_of(what, kl)?,
            i32_of(what, ku)?,
            i32_of(what, ldab)?,
        );
        if n > 0 {
            // SAFETY: dgbtrf: ab holds ldab x n entries (column-major, ldab = 2 kl + ku + 1
            // as the routine requires) and ipiv n; live, exclusively borrowed buffers of those
            // sizes; LAPACK writes only inside them and keeps no pointer; info checked below.
            unsafe {
                lapack::dgbtrf(ni, ni, kli, kui, &mut ab, ldabi, &mut ipiv, &mut info);
            }
        }
        if info > 0 {
            return Err(LtiError::Singular {
                what: what.to_string(),
                rcond: 0.0,
            });
        }
        if info < 0 {
            return Err(LtiError::Lapack {
                routine: "dgbtrf",
                info,
            });
        }
        Ok(BandedLu { n, kl, ku, ab, ipiv })
    }

    /// Overwrites `b` (length n) with `A^-1 b`.
    pub fn solve_in_place(&self, b: &mut [f64]) -> Result<()> {
        if b.len() != self.n {
            return Err(LtiError::dims(
                "banded solve right-hand side".to_string(),
                self.n,
                b.len(),
            ));
        }
        if self.n == 0 {
            return Ok(());
        }
        let mut info = 0;
        let ldab = 2 * self.kl + self.ku + 1;
        let w = "banded solve";
        let (ni, kli, kui, ldabi) = (
            i32_of(w, self.n)?,
            i32_of(w, self.kl)?,
            i32_of(w, self.ku)?,
            i32_of(w, ldab)?,
        );
        // SAFETY: dgbtrs with the factors of dgbtrf above (same n, kl, ku, ldab, ipiv), one
        // right-hand side of length n with leading dimension n; LAPACK reads ab and ipiv,
        // writes only b, and keeps no pointer.
        unsafe {
            lapack::dgbtrs(b'N', ni, kli, kui, 1, &self.ab, ldabi, &self.ipiv, b, ni, &mut info);
        }
        if info < 0 {
            return Err(LtiError::Lapack {
                routine: "dgbtrs",
                info,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// Against the dense LU and the dense product on a random-looking banded matrix
    /// (kl = 3, ku = 2): agreement to rounding scaled by the solution.
    #[test]
    fn banded_lu_and_product_match_dense() {
        let n = 50;
        let a = Mat::<f64>::from_fn(n, n, |i, j| {
            let d = i as i64 - j as i64;
            if !(-2..=3).contains(&d) {
                0.0
            } else {
                ((i * 7 + j * 3) % 11) as f64 - 5.0 + if d == 0 { 25.0 } else { 0.0 }
            }
        });
        assert_eq!(real_bandwidths(a.as_ref()), (3, 2));
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let lu = BandedLu::new("test", a.as_ref()).unwrap();
        let mut x = b.clone();
        lu.solve_in_place(&mut x).unwrap();
        let bm = Mat::<f64>::from_fn(n, 1, |i, _| b[i]);
        let y = crate::matrix::solve("test", a.as_ref(), bm.as_ref()).unwrap();
        let scale = (0..n).map(|i| y[(i, 0)].abs()).fold(0.0, f64::max);
        for i in 0..n {
            assert!(
                (x[i] - y[(i, 0)]).abs() <= 1e-12 * scale,
                "LAPACK dgbtrf/dgbtrs vs dense LU, row {i}"
            );
        }
        let band = BandMatrix::new("test", a.as_ref()).unwrap();
        let mut p = vec![0.0; n];
        band.mul_add(1.0, &b, &mut p);
        for i in 0..n {
            let want: f64 = (0..n).map(|j| a[(i, j)] * b[j]).sum();
            assert!(
                (p[i] - want).abs() <= 1e-12 * want.abs().max(1.0),
                "band product row {i}"
            );
        }
        let z = Mat::<f64>::zeros(n, n);
        assert!(BandedLu::new("zero", z.as_ref()).is_err());
    }
}
