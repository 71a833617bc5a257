//! Banded linear systems: a dense complex matrix whose non-zeros lie within a band is solved
//! by LAPACK's band LU with partial pivoting (`zgbsv`; Anderson et al., *LAPACK Users'
//! Guide*, 3rd ed., 1999, Sec. 2.3), `O(n (kl + ku)^2)` instead of `O(n^3)`. FE rotor
//! matrices (four DOFs per node, elements between neighbouring nodes) have a half-bandwidth
//! of 7 whatever their size.

use crate::error::{LtiError, Result};
use crate::matrix::CMat;
use faer::MatRef;
use num_complex::Complex64;

/// Lower and upper bandwidths of `a`: the largest `i - j` and `j - i` over its non-zeros.
pub fn bandwidths(a: MatRef<'_, Complex64>) -> (usize, usize) {
    let (mut kl, mut ku) = (0, 0);
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if a[(i, j)] != Complex64::ZERO {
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

/// Solves `A X = B` for square banded `A` (bandwidths found from its non-zeros) by `zgbsv`;
/// an error naming `what` when `A` is singular or not finite.
pub fn complex_banded_solve(what: &str, a: MatRef<'_, Complex64>, b: MatRef<'_, Complex64>) -> Result<CMat> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LtiError::dims(format!("{what} (square)"), n, a.ncols()));
    }
    if b.nrows() != n {
        return Err(LtiError::dims(format!("{what} right-hand side rows"), n, b.nrows()));
    }
    let finite = |m: MatRef<'_, Complex64>| {
        (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m[(i, j)].re.is_finite() && m[(i, j)].im.is_finite()))
    };
    if !finite(a) || !finite(b) {
        return Err(LtiError::invalid(what, "non-finite entries", "finite numbers"));
    }
    let nrhs = b.ncols();
    if n == 0 || nrhs == 0 {
        return Ok(CMat::zeros(n, nrhs));
    }
    let (kl, ku) = bandwidths(a);
    let ldab = 2 * kl + ku + 1;
    // Band storage (column-major): AB(kl + ku + i - j, j) = A(i, j); the first kl rows are
    // room for the fill-in of the pivoting.
    let mut ab = vec![Complex64::ZERO; ldab * n];
    for j in 0..n {
        for i in j.saturating_sub(ku)..(j + kl + 1).min(n) {
            ab[kl + ku + i - j + j * ldab] = a[(i, j)];
        }
    }
    let mut rhs: Vec<Complex64> = (0..nrhs).flat_map(|c| (0..n).map(move |r| b[(r, c)])).collect();
    let mut ipiv = vec![0i32; n];
    let mut info = 0;
    let i32_of = |v: usize| i32::try_from(v).map_err(|_| LtiError::invalid(what, v, "a dimension below 2^31"));
    let (ni, kli, kui, nrhsi, ldabi) = (i32_of(n)?, i32_of(kl)?, i32_of(ku)?, i32_of(nrhs)?, i32_of(ldab)?);
    // SAFETY: zgbsv: ab holds ldab x n entries (column-major, ldab = 2 kl + ku + 1 as the
    // routine requires), rhs holds n x nrhs entries with leading dimension n, ipiv holds n;
    // all are live, exclusively borrowed buffers of those sizes, LAPACK writes only inside
    // them and keeps no pointer after returning; info is checked below.
    unsafe {
        lapack::zgbsv(ni, kli, kui, nrhsi, &mut ab, ldabi, &mut ipiv, &mut rhs, ni, &mut info);
    }
    if info > 0 {
        return Err(LtiError::Singular {
            what: what.to_string(),
            rcond: 0.0,
        });
    }
    if info < 0 {
        return Err(LtiError::Lapack { routine: "zgbsv", info });
    }
    Ok(CMat::from_fn(n, nrhs, |r, c| rhs[r + c * n]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn banded_solve_matches_the_dense_solve() {
        let n = 40;
        let a = CMat::from_fn(n, n, |i, j| {
            let d = i as i64 - j as i64;
            if d.abs() > 3 || d == -3 {
                Complex64::ZERO
            } else {
                Complex64::new(
                    ((i * 7 + j * 3) % 11) as f64 - 5.0 + if d == 0 { 20.0 } else { 0.0 },
                    (i + 2 * j) as f64 * 0.1,
                )
            }
        });
        assert_eq!(bandwidths(a.as_ref()), (3, 2));
        let b = CMat::from_fn(n, 2, |i, c| Complex64::new(i as f64, c as f64 - 1.0));
        let x = complex_banded_solve("test", a.as_ref(), b.as_ref()).unwrap();
        let y = crate::matrix::complex_solve("test", a.as_ref(), b.as_ref()).unwrap();
        let scale = (0..n).map(|i| y[(i, 0)].norm()).fold(0.0, f64::max);
        for i in 0..n {
            for c in 0..2 {
                assert!((x[(i, c)] - y[(i, c)]).norm() <= 1e-12 * scale, "row {i}");
            }
        }
        let z = CMat::zeros(n, n);
        assert!(complex_banded_solve("zero", z.as_ref(), b.as_ref()).is_err());
    }
}
