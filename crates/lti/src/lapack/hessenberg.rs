//! Hessenberg reduction (`dgehrd` + `dorghr`) and the eigenvalues of a matrix already in
//! upper Hessenberg form (`dhseqr`, eigenvalues only).

use super::{check_info, n_i32};
use crate::error::Result;
use crate::matrix::{check_square, from_col_major, to_col_major};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Orthogonal Hessenberg reduction `A = Q H Q^T` (`dgehrd` + `dorghr`).
pub fn hessenberg(a: MatRef<'_, f64>) -> Result<(Mat<f64>, Mat<f64>)> {
    check_square("Hessenberg matrix", a)?;
    let n = a.nrows();
    if n == 0 {
        return Ok((Mat::zeros(0, 0), Mat::zeros(0, 0)));
    }
    let ni = n_i32(n);
    let mut h = to_col_major(a);
    let mut tau = vec![0.0; n.saturating_sub(1).max(1)];
    let mut info = 0;
    let lwork = 64 * n;
    let mut work = vec![0.0; lwork];
    // SAFETY: dgehrd: every array argument is a live, exclusively borrowed buffer of at least the size its
    // dimension argument states (column-major, leading dimension = the row count, work of lwork entries from the
    // query), so LAPACK reads and writes only inside them; it keeps no pointer after returning, and info is
    // checked below.
    unsafe { lapack::dgehrd(ni, 1, ni, &mut h, ni, &mut tau, &mut work, n_i32(lwork), &mut info) };
    check_info("dgehrd", info)?;
    let mut q = h.clone();
    // SAFETY: dorghr: every array argument is a live, exclusively borrowed buffer of at least the size its
    // dimension argument states (column-major, leading dimension = the row count, work of lwork entries from the
    // query), so LAPACK reads and writes only inside them; it keeps no pointer after returning, and info is
    // checked below.
    unsafe { lapack::dorghr(ni, 1, ni, &mut q, ni, &tau, &mut work, n_i32(lwork), &mut info) };
    check_info("dorghr", info)?;
    let mut hm = from_col_major(n, n, n, &h);
    for j in 0..n {
        for i in (j + 2)..n {
            hm[(i, j)] = 0.0;
        }
    }
    Ok((hm, from_col_major(n, n, n, &q)))
}

/// Eigenvalues of an upper Hessenberg matrix stored column-major in `h[..n * ld]` with
/// leading dimension `ld >= n` (`dhseqr`, job 'E': the Schur form is not kept; `h` is
/// overwritten). Entries below the first subdiagonal are not read.
pub fn hessenberg_eigenvalues(h: &mut [f64], n: usize, ld: usize) -> Result<Vec<Complex64>> {
    if n == 0 {
        return Ok(vec![]);
    }
    assert!(
        ld >= n && h.len() >= ld * (n - 1) + n,
        "hessenberg_eigenvalues: buffer smaller than n x n"
    );
    let (ni, ldi) = (n_i32(n), n_i32(ld));
    let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
    let mut z = [0.0];
    let mut info = 0;
    let mut q = [0.0];
    // SAFETY: workspace query of dhseqr (lwork = -1): h holds n columns of leading dimension ld (asserted
    // above), wr and wi have n entries, z is not referenced (compz 'N'), the work argument has room for the one
    // optimal-size entry written, and LAPACK keeps no pointer after returning.
    unsafe {
        lapack::dhseqr(
            b'E', b'N', ni, 1, ni, h, ldi, &mut wr, &mut wi, &mut z, 1, &mut q, -1, &mut info,
        )
    };
    let lwork = (q[0] as usize).max(n).max(1);
    let mut work = vec![0.0; lwork];
    // SAFETY: dhseqr: the same buffers as the query, work of lwork entries from it; LAPACK reads and writes only
    // inside them and keeps no pointer after returning; info is checked below.
    unsafe {
        lapack::dhseqr(
            b'E',
            b'N',
            ni,
            1,
            ni,
            h,
            ldi,
            &mut wr,
            &mut wi,
            &mut z,
            1,
            &mut work,
            n_i32(lwork),
            &mut info,
        )
    };
    check_info("dhseqr", info)?;
    Ok(wr.into_iter().zip(wi).map(|(r, i)| Complex64::new(r, i)).collect())
}
