//! Safe wrappers around the LAPACK routines faer does not provide: real Schur form with
//! reordering (`dgees` + `dtrsen`), generalized Schur (QZ) with reordering (`dgges` +
//! `dtgsen`), quasi-triangular Sylvester (`dtrsyl`), eigenvalues (`dgeev`, `dggev`),
//! Hessenberg reduction (`dgehrd` + `dorghr`), diagonal balancing (`dgebal`) and the
//! Cholesky factorisation with solves (`dpotrf` + `dpotrs`, OpenBLAS's blocked and threaded
//! one, for the interior-point method's Schur complements).
//!
//! Reference: Anderson et al., *LAPACK Users' Guide*, 3rd ed., SIAM 1999.

use crate::error::{LtiError, Result};
use crate::matrix::{check_finite, check_square, from_col_major, to_col_major};
use faer::{Mat, MatRef};
use num_complex::Complex64;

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

/// A Cholesky factor `A = L L^T` (`dpotrf`, lower, column-major) for repeated solves.
pub(crate) struct Cholesky {
    n: i32,
    factor: Vec<f64>,
}

impl Cholesky {
    /// The factor of a symmetric `a` (its lower triangle is read); `None` when `a` is not
    /// numerically positive definite.
    pub(crate) fn new(a: MatRef<'_, f64>) -> Option<Self> {
        let n = n_i32(a.nrows());
        let mut factor = to_col_major(a);
        let mut info = 0;
        // SAFETY: dpotrf: factor holds the n x n matrix column-major with leading dimension n;
        // LAPACK writes only inside it, keeps no pointer, and info is checked below.
        unsafe { lapack::dpotrf(b'L', n, &mut factor, n.max(1), &mut info) };
        (info == 0).then_some(Cholesky { n, factor })
    }

    /// Solves `A x = b` in place (`dpotrs`, one right-hand side of length `n`).
    pub(crate) fn solve_in_place(&self, b: &mut [f64]) {
        assert_eq!(b.len(), self.n as usize, "Cholesky solve: right-hand side length");
        let mut info = 0;
        // SAFETY: dpotrs: the factor from dpotrf (n x n, leading dimension n) and b of n
        // entries (one column, leading dimension n); info is 0 for valid arguments.
        unsafe {
            lapack::dpotrs(
                b'L',
                self.n,
                1,
                &self.factor,
                self.n.max(1),
                b,
                self.n.max(1),
                &mut info,
            )
        };
        debug_assert_eq!(info, 0);
    }
}
