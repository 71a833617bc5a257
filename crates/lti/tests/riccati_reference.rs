//! Riccati equations: textbook closed forms and residual property tests.
//! Sources: the double-integrator LQR (Anderson & Moore, *Optimal Control*, 1990, Sec. 3.3:
//! X = [[sqrt3, 1], [1, sqrt3]]); the scalar DARE x^2 - x - 1 = 0 (golden ratio).

mod common;
use common::Rng;
use lti::riccati::{care, care_g, dare};
use lti::{LtiError, Mat};
use proptest::prelude::*;

#[test]
fn care_double_integrator_closed_form() {
    let a = Mat::from_fn(2, 2, |i, j| if i == 0 && j == 1 { 1.0 } else { 0.0 });
    let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
    let s = care(
        a.as_ref(),
        b.as_ref(),
        Mat::<f64>::identity(2, 2).as_ref(),
        Mat::<f64>::identity(1, 1).as_ref(),
    )
    .unwrap();
    let r3 = 3f64.sqrt();
    let want = [[r3, 1.0], [1.0, r3]];
    for (i, row) in want.iter().enumerate() {
        for (j, w) in row.iter().enumerate() {
            // 1e-12: the closed form is exact; the Schur method is backward stable.
            assert!(
                (s.x[(i, j)] - w).abs() < 1e-12,
                "Anderson-Moore double integrator X[{i}{j}] = {}",
                s.x[(i, j)]
            );
        }
    }
    assert!(s.residual < 1e-14, "residual {}", s.residual);
    assert!(s.closed_loop_eigenvalues.iter().all(|z| z.re < 0.0));
    // K = R^-1 B^T X = [1, sqrt3]
    assert!((s.gain[(0, 0)] - 1.0).abs() < 1e-12 && (s.gain[(0, 1)] - r3).abs() < 1e-12);
}

#[test]
fn dare_scalar_golden_ratio() {
    let one = Mat::<f64>::identity(1, 1);
    let s = dare(one.as_ref(), one.as_ref(), one.as_ref(), one.as_ref()).unwrap();
    let phi = 0.5 * (1.0 + 5f64.sqrt());
    assert!(
        (s.x[(0, 0)] - phi).abs() < 1e-13,
        "scalar DARE x = {}, golden ratio {phi}",
        s.x[(0, 0)]
    );
    assert!(s.closed_loop_eigenvalues[0].norm() < 1.0);
}

#[test]
fn care_unstabilisable_is_a_typed_error() {
    // Unstable mode 1 not reachable from B: no stabilising solution.
    let a = Mat::from_fn(2, 2, |i, j| if i == j { 1.0 } else { 0.0 });
    let b = Mat::from_fn(2, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
    let e = care(
        a.as_ref(),
        b.as_ref(),
        Mat::<f64>::identity(2, 2).as_ref(),
        Mat::<f64>::identity(1, 1).as_ref(),
    )
    .unwrap_err();
    assert!(
        matches!(e, LtiError::NoStabilizingSolution { equation: "CARE", .. }),
        "{e}"
    );
}

#[test]
fn care_indefinite_hinf_type_weighting() {
    // H-infinity state-feedback Riccati A^T X + X A + X (B1 B1^T / g^2 - B2 B2^T) X + C^T C = 0
    // for a stable scalar plant: closed form x = (a + sqrt(a^2 + c^2 k)) / k, k = b2^2 - b1^2/g^2.
    let (a, b1, b2, c, g) = (-1.0f64, 1.0f64, 1.0f64, 1.0f64, 2.0f64);
    let k = b2 * b2 - b1 * b1 / (g * g);
    let gm = Mat::from_fn(1, 1, |_, _| k);
    let s = care_g(
        Mat::from_fn(1, 1, |_, _| a).as_ref(),
        gm.as_ref(),
        Mat::from_fn(1, 1, |_, _| c * c).as_ref(),
    )
    .unwrap();
    let want = (a + (a * a + c * c * k).sqrt()) / k;
    assert!(
        (s.x[(0, 0)] - want).abs() < 1e-13,
        "indefinite CARE x = {} vs {want}",
        s.x[(0, 0)]
    );
}

#[test]
fn bad_input_named() {
    let a = Mat::<f64>::zeros(2, 3);
    let e = care(
        a.as_ref(),
        Mat::<f64>::zeros(2, 1).as_ref(),
        Mat::<f64>::zeros(2, 2).as_ref(),
        Mat::<f64>::identity(1, 1).as_ref(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("Riccati A must be square"), "{e}");
    let mut q = Mat::<f64>::identity(2, 2);
    q[(0, 1)] = f64::NAN;
    let e = care(
        Mat::<f64>::identity(2, 2).as_ref(),
        Mat::<f64>::identity(2, 2).as_ref(),
        q.as_ref(),
        Mat::<f64>::identity(2, 2).as_ref(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("Riccati Q has a non-finite entry"), "{e}");
}

/// Well-conditioned random problems: either a stable `A` (shifted so its spectral abscissa
/// is at most -0.1) with few inputs, or an arbitrary `A` with as many inputs as states.
/// (Random unstable `A` with few inputs is nearly unstabilisable for large n: ||X|| ~ 1e13
/// was seen at n = 31, m = 1, which no method solves to 1e-10.)
fn random_problem(seed: u64, n: usize, m: usize, full_b: bool) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let mut rng = Rng::new(seed | 1);
    let mut a = rng.mat(n, n) * faer::Scale(1.0 / (n as f64).sqrt());
    let m = if full_b { n } else { m };
    if !full_b {
        let alpha = lti::eig::eigenvalues(a.as_ref())
            .unwrap()
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        for i in 0..n {
            a[(i, i)] -= alpha.max(0.0) + 0.1;
        }
    }
    let b = rng.mat(n, m);
    let cq = rng.mat(n, n);
    let q = &cq * cq.transpose() * faer::Scale(1.0 / n as f64) + Mat::<f64>::identity(n, n) * faer::Scale(0.1);
    let cr = rng.mat(m, m);
    let r = &cr * cr.transpose() * faer::Scale(1.0 / m as f64) + Mat::<f64>::identity(m, m);
    (a, b, q, r)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]
    /// Issue 2: relative residual below 1e-10 on random well-conditioned problems up to n = 200.
    #[test]
    fn care_residual_random(seed in any::<u64>(), n in 1usize..=200, m in 1usize..6, full_b in any::<bool>()) {
        let (a, b, q, r) = random_problem(seed, n, m, full_b);
        let s = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        prop_assert!(s.residual < 1e-10, "CARE n={} residual {}", n, s.residual);
        prop_assert!(s.closed_loop_eigenvalues.iter().all(|z| z.re < 0.0));
    }

    #[test]
    fn dare_residual_random(seed in any::<u64>(), n in 1usize..=120, m in 1usize..6, full_b in any::<bool>()) {
        let (mut a, b, q, r) = random_problem(seed, n, m, full_b);
        if !full_b {
            // discrete analogue of "stable": scale into the unit disc
            let rho = lti::eig::eigenvalues(a.as_ref()).unwrap().iter().map(|z| z.norm()).fold(0.0, f64::max);
            a *= faer::Scale(0.9 / rho.max(1e-3));
        }
        let s = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        prop_assert!(s.residual < 1e-10, "DARE n={} residual {}", n, s.residual);
        prop_assert!(s.closed_loop_eigenvalues.iter().all(|z| z.norm() < 1.0));
    }
}
