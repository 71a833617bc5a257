//! Van Loan (1984) square-reduced method against LAPACK's general eigensolver, and the
//! structural guarantee it exists for (imaginary eigenvalues computed on the axis).

use super::SquareReduced;
use crate::lapack::eigenvalues;
use crate::matrix::{block, symmetrize};
use crate::rng::Xorshift64;
use faer::Mat;

fn random_hamiltonian(rng: &mut Xorshift64, n: usize) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let a = Mat::from_fn(n, n, |_, _| rng.normal());
    let g0 = Mat::from_fn(n, n, |_, _| rng.normal());
    let q0 = Mat::from_fn(n, n, |_, _| rng.normal());
    let g = Mat::from_fn(n, n, |i, j| g0[(i, j)] + g0[(j, i)]);
    let q = Mat::from_fn(n, n, |i, j| q0[(i, j)] + q0[(j, i)]);
    (a, g, q)
}

fn full(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>) -> Mat<f64> {
    let at = -a.transpose().to_owned();
    block(&[
        vec![Some(a.as_ref()), Some(g.as_ref())],
        vec![Some(q.as_ref()), Some(at.as_ref())],
    ])
    .unwrap()
}

/// Every eigenvalue `lambda` of `H` (dgeev) has `lambda^2` among the `mu` and every `mu` is
/// some `lambda^2`, within the method's `eps ||H||^2` accuracy (1e-10 ||H||_F^2 leaves a
/// factor of about 5e5 for eigenvalue conditioning of random matrices of order <= 24).
#[test]
fn squared_eigenvalues_match_the_general_eigensolver() {
    let mut rng = Xorshift64::new(1984);
    for n in [1usize, 2, 3, 5, 8, 12] {
        for trial in 0..4 {
            let (a, g, q) = random_hamiltonian(&mut rng, n);
            let h = full(&a, &g, &q);
            let hn2 = h.norm_l2().powi(2);
            let mu = SquareReduced::new(n)
                .squared_eigenvalues(a.as_ref(), g.as_ref(), q.as_ref())
                .unwrap();
            let lam = eigenvalues(h.as_ref()).unwrap();
            assert_eq!(mu.len(), n);
            for l in &lam {
                let d = mu.iter().map(|m| (l * l - m).norm()).fold(f64::INFINITY, f64::min);
                assert!(
                    d <= 1e-10 * hn2,
                    "Van Loan 1984, n = {n}, trial {trial}: lambda^2 = {} missing ({d:.2e})",
                    l * l
                );
            }
            for m in &mu {
                let d = lam.iter().map(|l| (l * l - m).norm()).fold(f64::INFINITY, f64::min);
                assert!(
                    d <= 1e-10 * hn2,
                    "Van Loan 1984, n = {n}, trial {trial}: mu = {m} is no lambda^2 ({d:.2e})"
                );
            }
        }
    }
}

/// The reduction leaves `W21 = 0` and `W11` upper Hessenberg (Van Loan 1984, Alg. 3.1),
/// to rounding relative to `||W||`.
#[test]
fn reduction_reaches_the_square_reduced_form() {
    let mut rng = Xorshift64::new(7);
    let n = 9;
    let (a, g, q) = random_hamiltonian(&mut rng, n);
    let mut sr = SquareReduced::new(n);
    sr.square(a.as_ref(), g.as_ref(), q.as_ref());
    let wn = sr.w.iter().map(|x| x * x).sum::<f64>().sqrt();
    sr.reduce();
    let nn = 2 * n;
    for j in 0..n {
        for i in 0..n {
            let w21 = sr.w[n + i + j * nn];
            assert!(w21.abs() <= 1e-13 * wn, "W21[{i},{j}] = {w21:.2e} after the reduction");
            if i > j + 1 {
                let w11 = sr.w[i + j * nn];
                assert!(
                    w11.abs() <= 1e-13 * wn,
                    "W11[{i},{j}] = {w11:.2e} below the subdiagonal"
                );
            }
        }
    }
}

/// Imaginary eigenvalues `+-j w_k` (a lossless Hamiltonian `A = 0, G = I, Q = -diag(w^2)`
/// moved by a random symplectic similarity `[[X, X S], [0, X^-T]]`) come out as real
/// negative `mu` exactly (`Im mu == 0`): `M` is real and the eigenvalues are simple.
#[test]
fn imaginary_eigenvalues_stay_on_the_axis() {
    let mut rng = Xorshift64::new(11);
    let n = 6;
    let w: Vec<f64> = (0..n).map(|k| 0.5 + 1.7 * k as f64).collect();
    let z = Mat::<f64>::zeros(n, n);
    let h0 = full(
        &z,
        &Mat::identity(n, n),
        &Mat::from_fn(n, n, |i, j| if i == j { -w[i] * w[i] } else { 0.0 }),
    );
    let x = Mat::from_fn(n, n, |i, j| if i == j { 2.0 } else { 0.0 } + 0.3 * rng.normal());
    let s0 = Mat::from_fn(n, n, |_, _| 0.2 * rng.normal());
    let s = Mat::from_fn(n, n, |i, j| s0[(i, j)] + s0[(j, i)]);
    let xinv = crate::matrix::inverse("X", x.as_ref()).unwrap();
    let xs = &x * &s;
    let t = block(&[
        vec![Some(x.as_ref()), Some(xs.as_ref())],
        vec![None, Some(xinv.transpose())],
    ])
    .unwrap();
    let tinv = crate::matrix::inverse("T", t.as_ref()).unwrap();
    let h = &tinv * &h0 * &t;
    let a = h.as_ref().submatrix(0, 0, n, n).to_owned();
    let g = symmetrize(h.as_ref().submatrix(0, n, n, n));
    let q = symmetrize(h.as_ref().submatrix(n, 0, n, n));
    let hn2 = full(&a, &g, &q).norm_l2().powi(2);
    let mut mu = SquareReduced::new(n)
        .squared_eigenvalues(a.as_ref(), g.as_ref(), q.as_ref())
        .unwrap();
    mu.sort_by(|p, q| q.re.total_cmp(&p.re));
    for (k, m) in mu.iter().enumerate() {
        assert_eq!(m.im, 0.0, "Van Loan 1984: mu = {m} of +-j{} left the real axis", w[k]);
        let err = (m.re + w[k] * w[k]).abs();
        assert!(
            err <= 1e-10 * hn2,
            "Van Loan 1984: mu = {} against -w^2 = {} ({err:.2e})",
            m.re,
            -w[k] * w[k]
        );
    }
}
