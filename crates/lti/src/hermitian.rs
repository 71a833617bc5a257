//! The largest singular value of a small complex matrix without an SVD: the largest
//! eigenvalue of its Gram matrix (`G^H G` or `G G^H`, whichever is smaller) by cyclic Jacobi
//! rotations on a stack array, with no allocation. This is the hot step of the H-infinity
//! norm's frequency search (hundreds of evaluations of a p x m response with p, m <= 8).
//!
//! Accuracy: forming the Gram matrix squares the condition number, which costs the *small*
//! singular values their relative accuracy but not the largest: its square is computed with
//! an absolute error of a few `eps ||G||^2` (Golub & Van Loan, *Matrix Computations*, 4th ed.,
//! Sec. 8.6.3 on the normal-equations route and Sec. 8.5 on Jacobi's method, whose computed
//! eigenvalues are exact for a matrix within `eps ||M||` of the given one), so `sigma_max`
//! has a relative error of a few `eps`.

use faer::MatRef;
use num_complex::Complex64;

/// Largest order of the Gram matrix handled here; larger matrices go to the SVD.
pub const MAX_GRAM: usize = 8;

/// `sigma_max(G)` for `min(rows, cols) <= MAX_GRAM` (else `None`); 0 for an empty matrix.
pub fn sigma_max_small(g: MatRef<'_, Complex64>) -> Option<f64> {
    let (p, m) = (g.nrows(), g.ncols());
    let k = p.min(m);
    if k > MAX_GRAM {
        return None;
    }
    if k == 0 {
        return Some(0.0);
    }
    // The Gram matrix of the shorter side: M = G^H G (m <= p) or G G^H.
    let zero = Complex64::new(0.0, 0.0);
    let mut a = [[zero; MAX_GRAM]; MAX_GRAM];
    for i in 0..k {
        for j in i..k {
            let mut acc = zero;
            if m <= p {
                for r in 0..p {
                    acc += g[(r, i)].conj() * g[(r, j)];
                }
            } else {
                for c in 0..m {
                    acc += g[(i, c)] * g[(j, c)].conj();
                }
            }
            a[i][j] = acc;
            a[j][i] = acc.conj();
        }
        a[i][i].im = 0.0;
    }
    Some(largest_eigenvalue(&mut a, k).max(0.0).sqrt())
}

/// Largest eigenvalue of the Hermitian `a[..k][..k]` (overwritten) by cyclic Jacobi: each
/// rotation first turns the pivot real by a phase on column/row `q`, then annihilates it with
/// the real symmetric rotation of Golub & Van Loan Alg. 8.5.1 (sym.schur2).
fn largest_eigenvalue(a: &mut [[Complex64; MAX_GRAM]; MAX_GRAM], k: usize) -> f64 {
    let scale: f64 = (0..k).map(|i| a[i][i].re.abs()).sum::<f64>().max(f64::MIN_POSITIVE);
    for _sweep in 0..30 {
        let off: f64 = (0..k)
            .flat_map(|i| (0..k).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j].norm_sqr())
            .sum();
        if off.sqrt() <= f64::EPSILON * scale {
            break;
        }
        for pp in 0..k {
            for q in (pp + 1)..k {
                let apq = a[pp][q];
                let r = apq.norm();
                if r == 0.0 {
                    continue;
                }
                // Phase: with u = conj(apq)/r on q, the (p, q) entry becomes r (real).
                let u = apq.conj() / r;
                for row in a.iter_mut().take(k) {
                    row[q] *= u;
                }
                for x in a[q].iter_mut().take(k) {
                    *x *= u.conj();
                }
                let (app, aqq) = (a[pp][pp].re, a[q][q].re);
                let theta = (aqq - app) / (2.0 * r);
                let t = theta.signum() / (theta.abs() + theta.hypot(1.0));
                let c = 1.0 / t.hypot(1.0);
                let s = t * c;
                for row in a.iter_mut().take(k) {
                    let (xp, xq) = (row[pp], row[q]);
                    row[pp] = xp * c - xq * s;
                    row[q] = xp * s + xq * c;
                }
                let (head, tail) = a.split_at_mut(q);
                for (xp, xq) in head[pp].iter_mut().zip(tail[0].iter_mut()).take(k) {
                    let (vp, vq) = (*xp, *xq);
                    *xp = vp * c - vq * s;
                    *xq = vp * s + vq * c;
                }
                a[pp][q] = Complex64::new(0.0, 0.0);
                a[q][pp] = Complex64::new(0.0, 0.0);
                a[pp][pp].im = 0.0;
                a[q][q].im = 0.0;
            }
        }
    }
    (0..k).map(|i| a[i][i].re).fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matrix::complex_singular_values;
    use crate::rng::Xorshift64 as Rng;

    #[test]
    fn sigma_max_equals_the_svd_on_random_and_graded_matrices() {
        let mut rng = Rng::new(7);
        for case in 0..400 {
            let (p, m) = (1 + case % 6, 1 + (case / 6) % 7);
            // Graded columns (1 .. 1e6) and a rank-one case among them.
            let grade = |j: usize| 10f64.powi(((case + j) % 7) as i32);
            let rank_one = case % 13 == 0;
            let (x, y): (Vec<Complex64>, Vec<Complex64>) = (
                (0..p).map(|_| Complex64::new(rng.normal(), rng.normal())).collect(),
                (0..m).map(|_| Complex64::new(rng.normal(), rng.normal())).collect(),
            );
            let g = faer::Mat::from_fn(p, m, |i, j| {
                if rank_one {
                    x[i] * y[j]
                } else {
                    Complex64::new(rng.normal(), rng.normal()) * grade(j)
                }
            });
            let svd = complex_singular_values(g.as_ref()).unwrap()[0];
            let fast = sigma_max_small(g.as_ref()).unwrap();
            // A few eps relative (module docs); 1e-13 leaves a margin of ~100 eps.
            assert!(
                (fast - svd).abs() <= 1e-13 * svd,
                "Gram/Jacobi sigma_max, case {case} ({p} x {m}): {fast:e} vs SVD {svd:e}"
            );
        }
    }

    #[test]
    fn empty_and_too_large_matrices() {
        assert_eq!(sigma_max_small(faer::Mat::<Complex64>::zeros(0, 3).as_ref()), Some(0.0));
        assert_eq!(sigma_max_small(faer::Mat::<Complex64>::zeros(9, 9).as_ref()), None);
        assert_eq!(sigma_max_small(faer::Mat::<Complex64>::zeros(2, 2).as_ref()), Some(0.0));
    }
}
