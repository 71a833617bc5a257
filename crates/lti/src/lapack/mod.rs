//! Safe wrappers around the LAPACK routines faer does not provide: real Schur form with
//! reordering (`dgees` + `dtrsen`), generalized Schur (QZ) with reordering (`dgges` +
//! `dtgsen`), quasi-triangular Sylvester (`dtrsyl`), eigenvalues (`dgeev`, `dggev`),
//! Hessenberg reduction (`dgehrd` + `dorghr`) and Hessenberg eigenvalues (`dhseqr`), diagonal balancing (`dgebal`) and the
//! Cholesky factorisation with solves (`dpotrf` + `dpotrs`, OpenBLAS's blocked and threaded
//! one, for the interior-point method's Schur complements).
//!
//! Reference: Anderson et al., *LAPACK Users' Guide*, 3rd ed., SIAM 1999.

use crate::error::{LtiError, Result};
use crate::matrix::{check_finite, check_square, from_col_major, to_col_major};
use faer::{Mat, MatRef};
use num_complex::Complex64;

mod cholesky;
mod hessenberg;
mod schur;
pub(crate) use cholesky::Cholesky;
pub use hessenberg::{hessenberg, hessenberg_eigenvalues};
pub use schur::{ordered_qz, ordered_schur, QzSchur, Schur};

extern "C" {
    fn openblas_set_num_threads(n: std::ffi::c_int);
    fn openblas_get_num_threads() -> std::ffi::c_int;
}

/// Sets how many threads OpenBLAS may use inside one BLAS or LAPACK call (`n >= 1`).
///
/// A program that runs its own work in parallel (amb's sweeps and grid points run on rayon's
/// pool, one LAPACK call per task) oversubscribes the cores when each call also starts
/// OpenBLAS threads; they wait by spinning. Measured on 2 cores (`amb reproduce`): the LPV
/// stage 106 s with OpenBLAS's default threads against 68-70 s with one, system time 69 s
/// against 3 s.
pub fn set_blas_threads(n: usize) {
    let n = std::ffi::c_int::try_from(n.max(1)).unwrap_or(std::ffi::c_int::MAX);
    // SAFETY: openblas_set_num_threads takes a plain integer and keeps no pointer; OpenBLAS
    // clamps it to its compiled maximum.
    unsafe { openblas_set_num_threads(n) }
}

/// How many threads OpenBLAS uses inside one call.
pub fn blas_threads() -> usize {
    // SAFETY: openblas_get_num_threads reads OpenBLAS's thread count; no arguments.
    let n = unsafe { openblas_get_num_threads() };
    usize::try_from(n).unwrap_or(1).max(1)
}

fn check_info(routine: &'static str, info: i32) -> Result<()> {
    if info != 0 {
        return Err(LtiError::Lapack { routine, info });
    }
    Ok(())
}

fn n_i32(n: usize) -> i32 {
    i32::try_from(n).expect("matrix dimension exceeds i32")
}

/// Eigenvalues of a real square matrix (`dgeev`, no vectors).
pub fn eigenvalues(a: MatRef<'_, f64>) -> Result<Vec<Complex64>> {
    check_square("eigenvalue matrix", a)?;
    check_finite("eigenvalue matrix", a)?;
    let n = a.nrows();
    if n == 0 {
        return Ok(vec![]);
    }
    let ni = n_i32(n);
    let mut buf = to_col_major(a);
    let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
    let (mut vl, mut vr) = (vec![0.0; 1], vec![0.0; 1]);
    let mut info = 0;
    let mut q = [0.0];
    // SAFETY: workspace query of dgeev (lwork = -1): every array argument is a live, exclusively borrowed buffer
    // of the size its dimension argument states (n x n column-major, leading dimension n), the work argument has
    // room for the one optimal-size entry written, and LAPACK keeps no pointer after returning.
    unsafe {
        lapack::dgeev(
            b'N', b'N', ni, &mut buf, ni, &mut wr, &mut wi, &mut vl, 1, &mut vr, 1, &mut q, -1, &mut info,
        )
    };
    let lwork = (q[0] as usize).max(4 * n);
    let mut work = vec![0.0; lwork];
    // SAFETY: dgeev: every array argument is a live, exclusively borrowed buffer of at least the size its
    // dimension argument states (column-major, leading dimension = the row count, work of lwork entries from the
    // query), so LAPACK reads and writes only inside them; it keeps no pointer after returning, and info is
    // checked below.
    unsafe {
        lapack::dgeev(
            b'N',
            b'N',
            ni,
            &mut buf,
            ni,
            &mut wr,
            &mut wi,
            &mut vl,
            1,
            &mut vr,
            1,
            &mut work,
            n_i32(lwork),
            &mut info,
        )
    };
    check_info("dgeev", info)?;
    Ok(wr.iter().zip(&wi).map(|(&r, &i)| Complex64::new(r, i)).collect())
}

/// Generalized eigenvalues `(alpha, beta)` of the pencil `A - lambda B` (`dggev`).
/// Finite eigenvalues are `alpha / beta` for `beta != 0`.
pub fn generalized_eigenvalues(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Result<Vec<(Complex64, f64)>> {
    check_square("pencil A", a)?;
    check_square("pencil B", b)?;
    let n = a.nrows();
    if b.nrows() != n {
        return Err(LtiError::dims("pencil B", n, b.nrows()));
    }
    if n == 0 {
        return Ok(vec![]);
    }
    let ni = n_i32(n);
    let (mut aa, mut bb) = (to_col_major(a), to_col_major(b));
    let (mut ar, mut ai, mut be) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut vl, mut vr) = ([0.0], [0.0]);
    let mut info = 0;
    let mut q = [0.0];
    // SAFETY: workspace query of dggev (lwork = -1): every array argument is a live, exclusively borrowed buffer
    // of the size its dimension argument states (n x n column-major, leading dimension n), the work argument has
    // room for the one optimal-size entry written, and LAPACK keeps no pointer after returning.
    unsafe {
        lapack::dggev(
            b'N', b'N', ni, &mut aa, ni, &mut bb, ni, &mut ar, &mut ai, &mut be, &mut vl, 1, &mut vr, 1, &mut q, -1,
            &mut info,
        )
    };
    let lwork = (q[0] as usize).max(8 * n);
    let mut work = vec![0.0; lwork];
    // SAFETY: dggev: every array argument is a live, exclusively borrowed buffer of at least the size its
    // dimension argument states (column-major, leading dimension = the row count, work of lwork entries from the
    // query), so LAPACK reads and writes only inside them; it keeps no pointer after returning, and info is
    // checked below.
    unsafe {
        lapack::dggev(
            b'N',
            b'N',
            ni,
            &mut aa,
            ni,
            &mut bb,
            ni,
            &mut ar,
            &mut ai,
            &mut be,
            &mut vl,
            1,
            &mut vr,
            1,
            &mut work,
            n_i32(lwork),
            &mut info,
        )
    };
    check_info("dggev", info)?;
    Ok((0..n).map(|k| (Complex64::new(ar[k], ai[k]), be[k])).collect())
}

/// Solves the quasi-triangular Sylvester equation `op(A) X + sign X op(B) = C` (`dtrsyl`),
/// returning `X` (the LAPACK scale factor is divided out).
pub fn sylvester_quasi_triangular(
    a: MatRef<'_, f64>,
    transpose_a: bool,
    b: MatRef<'_, f64>,
    transpose_b: bool,
    sign: i32,
    c: MatRef<'_, f64>,
) -> Result<Mat<f64>> {
    let (m, n) = (a.nrows(), b.nrows());
    if m == 0 || n == 0 {
        return Ok(Mat::zeros(m, n));
    }
    let (aa, bb) = (to_col_major(a), to_col_major(b));
    let mut cc = to_col_major(c);
    let mut scale = [1.0];
    let mut info = 0;
    let ta = if transpose_a { b'T' } else { b'N' };
    let tb = if transpose_b { b'T' } else { b'N' };
    // SAFETY: dtrsyl: every array argument is a live, exclusively borrowed buffer of at least the size its
    // dimension argument states (column-major, leading dimension = the row count, work of lwork entries from the
    // query), so LAPACK reads and writes only inside them; it keeps no pointer after returning, and info is
    // checked below.
    unsafe {
        lapack::dtrsyl(
            ta,
            tb,
            &[sign],
            n_i32(m),
            n_i32(n),
            &aa,
            n_i32(m),
            &bb,
            n_i32(n),
            &mut cc,
            n_i32(m),
            &mut scale,
            &mut info,
        )
    };
    if info == 1 {
        return Err(LtiError::SingularEquation {
            equation: "Sylvester",
            reason: "A and -sign*B have (nearly) common eigenvalues; perturbed values were used".into(),
        });
    }
    check_info("dtrsyl", info)?;
    let mut x = from_col_major(m, n, m, &cc);
    if scale[0] != 1.0 {
        x *= faer::Scale(1.0 / scale[0]);
    }
    Ok(x)
}

/// Diagonal scaling (no permutation) that balances row and column norms (`dgebal`, job 'S'):
/// returns `d` with `D^-1 A D` balanced, `D = diag(d)`.
pub fn balance_scaling(a: MatRef<'_, f64>) -> Result<Vec<f64>> {
    check_square("balancing matrix", a)?;
    let n = a.nrows();
    if n == 0 {
        return Ok(vec![]);
    }
    let ni = n_i32(n);
    let mut buf = to_col_major(a);
    let (mut ilo, mut ihi) = (0, 0);
    let mut scale = vec![1.0; n];
    let mut info = 0;
    // SAFETY: dgebal: every array argument is a live, exclusively borrowed buffer of at least the size its
    // dimension argument states (column-major, leading dimension = the row count, work of lwork entries from the
    // query), so LAPACK reads and writes only inside them; it keeps no pointer after returning, and info is
    // checked below.
    unsafe { lapack::dgebal(b'S', ni, &mut buf, ni, &mut ilo, &mut ihi, &mut scale, &mut info) };
    check_info("dgebal", info)?;
    Ok(scale)
}

/// Eigenvalues and right eigenvectors of a real matrix (`dgeev`); column `k` of the
/// returned complex matrix belongs to
/// eigenvalue `k`, normalised to unit 2-norm.
pub fn eigen_vectors(a: MatRef<'_, f64>) -> Result<(Vec<Complex64>, crate::matrix::CMat)> {
    check_square("eigenvector matrix", a)?;
    check_finite("eigenvector matrix", a)?;
    let n = a.nrows();
    let mut out = crate::matrix::CMat::zeros(n, n);
    if n == 0 {
        return Ok((vec![], out));
    }
    let ni = n_i32(n);
    let mut buf = to_col_major(a);
    let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
    let mut vl = vec![0.0; 1];
    let mut vr = vec![0.0; n * n];
    let mut info = 0;
    let mut q = [0.0];
    // SAFETY: workspace query of dgeev (lwork = -1): every array argument is a live, exclusively borrowed buffer
    // of the size its dimension argument states (n x n column-major, leading dimension n), the work argument has
    // room for the one optimal-size entry written, and LAPACK keeps no pointer after returning.
    unsafe {
        lapack::dgeev(
            b'N', b'V', ni, &mut buf, ni, &mut wr, &mut wi, &mut vl, 1, &mut vr, ni, &mut q, -1, &mut info,
        )
    };
    let lwork = (q[0] as usize).max(4 * n);
    let mut work = vec![0.0; lwork];
    // SAFETY: dgeev: every array argument is a live, exclusively borrowed buffer of at least the size its
    // dimension argument states (column-major, leading dimension = the row count, work of lwork entries from the
    // query), so LAPACK reads and writes only inside them; it keeps no pointer after returning, and info is
    // checked below.
    unsafe {
        lapack::dgeev(
            b'N',
            b'V',
            ni,
            &mut buf,
            ni,
            &mut wr,
            &mut wi,
            &mut vl,
            1,
            &mut vr,
            ni,
            &mut work,
            n_i32(lwork),
            &mut info,
        )
    };
    check_info("dgeev", info)?;
    let mut k = 0;
    while k < n {
        if wi[k] == 0.0 {
            for i in 0..n {
                out[(i, k)] = Complex64::new(vr[i + k * n], 0.0);
            }
            k += 1;
        } else {
            // LAPACK stores the pair as columns k (real part) and k+1 (imaginary part).
            for i in 0..n {
                let (re, im) = (vr[i + k * n], vr[i + (k + 1) * n]);
                out[(i, k)] = Complex64::new(re, im);
                out[(i, k + 1)] = Complex64::new(re, -im);
            }
            k += 2;
        }
    }
    Ok((wr.iter().zip(&wi).map(|(&r, &i)| Complex64::new(r, i)).collect(), out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blas_thread_count_is_set() {
        let before = blas_threads();
        set_blas_threads(1);
        assert_eq!(blas_threads(), 1, "OpenBLAS thread count after set_blas_threads(1)");
        set_blas_threads(before);
        assert_eq!(blas_threads(), before, "OpenBLAS thread count restored");
    }
}
