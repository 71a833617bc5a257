//! Ordered real Schur (`dgees` + `dtrsen`) and ordered generalized Schur (QZ, `dgges` +
//! `dtgsen`) factorisations.

use super::{check_info, n_i32};
use crate::error::{LtiError, Result};
use crate::matrix::{check_finite, check_square, from_col_major, to_col_major};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Real Schur factorisation `A = U T U^T`, `T` quasi-upper-triangular, with the eigenvalues
/// satisfying `select` moved to the leading block.
#[derive(Debug, Clone)]
pub struct Schur {
    /// Quasi-upper-triangular factor.
    pub t: Mat<f64>,
    /// Orthogonal factor.
    pub u: Mat<f64>,
    /// Eigenvalues in the order of the diagonal of `t`.
    pub eigenvalues: Vec<Complex64>,
    /// How many leading eigenvalues satisfy the selection.
    pub n_selected: usize,
}

/// Ordered real Schur form: eigenvalues for which `select(lambda)` is true come first.
/// Complex pairs are selected together (by the eigenvalue with positive imaginary part).
pub fn ordered_schur(a: MatRef<'_, f64>, select: impl Fn(Complex64) -> bool) -> Result<Schur> {
    check_square("Schur matrix", a)?;
    check_finite("Schur matrix", a)?;
    let n = a.nrows();
    if n == 0 {
        return Ok(Schur {
            t: Mat::zeros(0, 0),
            u: Mat::zeros(0, 0),
            eigenvalues: vec![],
            n_selected: 0,
        });
    }
    let ni = n_i32(n);
    let mut t = to_col_major(a);
    let mut u = vec![0.0; n * n];
    let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
    let mut sdim = 0;
    let mut bwork = vec![0i32; n];
    let mut info = 0;
    let mut q = [0.0];
    // SAFETY: workspace query of dgees (lwork = -1): every array argument is a live, exclusively borrowed buffer
    // of the size its dimension argument states (n x n column-major, leading dimension n), the work argument has
    // room for the one optimal-size entry written, and LAPACK keeps no pointer after returning.
    unsafe {
        lapack::dgees(
            b'V', b'N', None, ni, &mut t, ni, &mut sdim, &mut wr, &mut wi, &mut u, ni, &mut q, -1, &mut bwork,
            &mut info,
        )
    };
    let lwork = (q[0] as usize).max(3 * n);
    let mut work = vec![0.0; lwork];
    // SAFETY: dgees: every array argument is a live, exclusively borrowed buffer of at least the size its
    // dimension argument states (column-major, leading dimension = the row count, work of lwork entries from the
    // query), so LAPACK reads and writes only inside them; it keeps no pointer after returning, and info is
    // checked below.
    unsafe {
        lapack::dgees(
            b'V',
            b'N',
            None,
            ni,
            &mut t,
            ni,
            &mut sdim,
            &mut wr,
            &mut wi,
            &mut u,
            ni,
            &mut work,
            n_i32(lwork),
            &mut bwork,
            &mut info,
        )
    };
    check_info("dgees", info)?;
    let sel: Vec<i32> = wr
        .iter()
        .zip(&wi)
        .map(|(&r, &i)| i32::from(select(Complex64::new(r, i.abs()))))
        .collect();
    let mut m = 0;
    let (mut s, mut sep) = ([0.0], [0.0]);
    let mut iwork = [0i32; 1];
    let lwork2 = n.max(1);
    let mut work2 = vec![0.0; lwork2];
    // SAFETY: dtrsen: every array argument is a live, exclusively borrowed buffer of at least the size its
    // dimension argument states (column-major, leading dimension = the row count, work of lwork entries from the
    // query), so LAPACK reads and writes only inside them; it keeps no pointer after returning, and info is
    // checked below.
    unsafe {
        lapack::dtrsen(
            b'N',
            b'V',
            &sel,
            ni,
            &mut t,
            ni,
            &mut u,
            ni,
            &mut wr,
            &mut wi,
            &mut m,
            &mut s,
            &mut sep,
            &mut work2,
            n_i32(lwork2),
            &mut iwork,
            1,
            &mut info,
        )
    };
    if info == 1 {
        return Err(LtiError::NoConvergence {
            what: "Schur reordering (dtrsen): eigenvalues too close to swap".into(),
            iterations: 0,
        });
    }
    check_info("dtrsen", info)?;
    Ok(Schur {
        t: from_col_major(n, n, n, &t),
        u: from_col_major(n, n, n, &u),
        eigenvalues: wr.iter().zip(&wi).map(|(&r, &i)| Complex64::new(r, i)).collect(),
        n_selected: m as usize,
    })
}

/// Generalized real Schur form `(A, B) = (Q S Z^T, Q T Z^T)` with selected generalized
/// eigenvalues `alpha / beta` first.
#[derive(Debug, Clone)]
pub struct QzSchur {
    /// Quasi-triangular `S`.
    pub s: Mat<f64>,
    /// Triangular `T`.
    pub t: Mat<f64>,
    /// Left orthogonal factor `Q`.
    pub q: Mat<f64>,
    /// Right orthogonal factor `Z`.
    pub z: Mat<f64>,
    /// `(alpha, beta)` pairs in diagonal order.
    pub eigenvalues: Vec<(Complex64, f64)>,
    /// How many leading eigenvalues satisfy the selection.
    pub n_selected: usize,
}

/// Ordered QZ: `select(alpha, beta)` true comes first (pairs selected together).
pub fn ordered_qz(a: MatRef<'_, f64>, b: MatRef<'_, f64>, select: impl Fn(Complex64, f64) -> bool) -> Result<QzSchur> {
    check_square("QZ matrix A", a)?;
    check_square("QZ matrix B", b)?;
    check_finite("QZ matrix A", a)?;
    check_finite("QZ matrix B", b)?;
    let n = a.nrows();
    if b.nrows() != n {
        return Err(LtiError::dims("QZ pencil B", n, b.nrows()));
    }
    let ni = n_i32(n);
    let (mut sa, mut tb) = (to_col_major(a), to_col_major(b));
    let (mut q, mut z) = (vec![0.0; n * n], vec![0.0; n * n]);
    let (mut ar, mut ai, mut be) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut sdim = 0;
    let mut bwork = vec![0i32; n];
    let mut info = 0;
    let mut qw = [0.0];
    // SAFETY: workspace query of dgges (lwork = -1): every array argument is a live, exclusively borrowed buffer
    // of the size its dimension argument states (column-major, leading dimension = the row count), the work
    // argument has room for the one optimal-size entry written, and LAPACK keeps no pointer after returning.
    unsafe {
        lapack::dgges(
            b'V', b'V', b'N', None, ni, &mut sa, ni, &mut tb, ni, &mut sdim, &mut ar, &mut ai, &mut be, &mut q, ni,
            &mut z, ni, &mut qw, -1, &mut bwork, &mut info,
        )
    };
    let lwork = (qw[0] as usize).max(8 * n + 16);
    let mut work = vec![0.0; lwork];
    // SAFETY: dgges: every array argument is a live, exclusively borrowed buffer of at least the size its
    // dimension argument states (column-major, leading dimension = the row count, work of lwork entries from the
    // query), so LAPACK reads and writes only inside them; it keeps no pointer after returning, and info is
    // checked below.
    unsafe {
        lapack::dgges(
            b'V',
            b'V',
            b'N',
            None,
            ni,
            &mut sa,
            ni,
            &mut tb,
            ni,
            &mut sdim,
            &mut ar,
            &mut ai,
            &mut be,
            &mut q,
            ni,
            &mut z,
            ni,
            &mut work,
            n_i32(lwork),
            &mut bwork,
            &mut info,
        )
    };
    check_info("dgges", info)?;
    let sel: Vec<i32> = (0..n)
        .map(|k| i32::from(select(Complex64::new(ar[k], ai[k].abs()), be[k])))
        .collect();
    let mut m = 0;
    let (mut pl, mut pr, mut dif) = ([0.0], [0.0], [0.0; 2]);
    let lwork2 = 4 * n + 16;
    let mut work2 = vec![0.0; lwork2];
    let mut iwork = [0i32; 1];
    // SAFETY: dtgsen: every array argument is a live, exclusively borrowed buffer of at least the size its
    // dimension argument states (column-major, leading dimension = the row count, work of lwork entries from the
    // query), so LAPACK reads and writes only inside them; it keeps no pointer after returning, and info is
    // checked below.
    unsafe {
        lapack::dtgsen(
            &[0],
            &[1],
            &[1],
            &sel,
            ni,
            &mut sa,
            ni,
            &mut tb,
            ni,
            &mut ar,
            &mut ai,
            &mut be,
            &mut q,
            ni,
            &mut z,
            ni,
            &mut m,
            &mut pl,
            &mut pr,
            &mut dif,
            &mut work2,
            n_i32(lwork2),
            &mut iwork,
            1,
            &mut info,
        )
    };
    if info == 1 {
        return Err(LtiError::NoConvergence {
            what: "QZ reordering (dtgsen): eigenvalues too close to swap".into(),
            iterations: 0,
        });
    }
    check_info("dtgsen", info)?;
    Ok(QzSchur {
        s: from_col_major(n, n, n, &sa),
        t: from_col_major(n, n, n, &tb),
        q: from_col_major(n, n, n, &q),
        z: from_col_major(n, n, n, &z),
        eigenvalues: (0..n).map(|k| (Complex64::new(ar[k], ai[k]), be[k])).collect(),
        n_selected: m as usize,
    })
}
