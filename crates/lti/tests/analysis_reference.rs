//! Poles, zeros, controllability, minimal realisation, Lyapunov equations, balanced
//! truncation, serde and simulation: closed forms and identities.

mod common;
use common::{random_stable, Rng};
use lti::analysis::{
    controllability_rank, is_stable, minimal_realization, observability_rank, poles, transmission_zeros,
    DEFAULT_RANK_TOL,
};
use lti::balred::{balanced_reduction, balanced_truncation, modal_truncation, Reduction};
use lti::connect::{append, series};
use lti::lyap::{dlyap, lyap};
use lti::norms::hinf_norm;
use lti::weights::{makeweight, tf};
use lti::{Complex64, LtiError, Mat, StateSpace, TimeDomain};

fn has(v: &[Complex64], z: Complex64, tol: f64) -> bool {
    v.iter().any(|w| (w - z).norm() <= tol * (1.0 + z.norm()))
}

#[test]
fn zeros_of_known_systems() {
    // (s + 2) / ((s + 1)(s + 3)): zero at -2.
    let g = tf(&[1.0, 2.0], &[1.0, 4.0, 3.0], TimeDomain::Continuous).unwrap();
    let z = transmission_zeros(&g).unwrap();
    assert_eq!(z.len(), 1);
    assert!(
        (z[0] - Complex64::new(-2.0, 0.0)).norm() < 1e-12,
        "zero of (s+2)/((s+1)(s+3)): {:?}",
        z[0]
    );
    // diag((s-1)/(s+2), (s+5)/(s+1)): zeros 1 and -5 (MIMO, square).
    let g1 = tf(&[1.0, -1.0], &[1.0, 2.0], TimeDomain::Continuous).unwrap();
    let g2 = tf(&[1.0, 5.0], &[1.0, 1.0], TimeDomain::Continuous).unwrap();
    let z = transmission_zeros(&append(&[&g1, &g2]).unwrap()).unwrap();
    assert!(
        z.len() == 2 && has(&z, Complex64::new(1.0, 0.0), 1e-12) && has(&z, Complex64::new(-5.0, 0.0), 1e-12),
        "{z:?}"
    );
    // Non-square: [1/(s+1); (s+3)/(s+1)] shares no zero across rows -> none;
    // [(s+2)/(s+1); (s+2)/(s+3)] has the common zero -2.
    let a = tf(&[1.0, 2.0], &[1.0, 1.0], TimeDomain::Continuous).unwrap();
    let b = tf(&[1.0, 2.0], &[1.0, 3.0], TimeDomain::Continuous).unwrap();
    let stacked = StateSpace::continuous(
        lti::matrix::block_diag(&[a.a().as_ref(), b.a().as_ref()]),
        lti::matrix::stack_rows(a.b().as_ref(), b.b().as_ref()),
        lti::matrix::block_diag(&[a.c().as_ref(), b.c().as_ref()]),
        lti::matrix::stack_rows(a.d().as_ref(), b.d().as_ref()),
    )
    .unwrap();
    let z = transmission_zeros(&stacked).unwrap();
    assert!(
        z.len() == 1 && has(&z, Complex64::new(-2.0, 0.0), 1e-8),
        "non-square zeros {z:?}"
    );
}

#[test]
fn minimal_realization_removes_cancellation() {
    // (s+1)/(s+1) * 1/(s+2): the series realisation has 2 states, minimal has 1.
    let g1 = tf(&[1.0, 1.0], &[1.0, 1.0], TimeDomain::Continuous).unwrap();
    let g2 = tf(&[1.0], &[1.0, 2.0], TimeDomain::Continuous).unwrap();
    let g = series(&g1, &g2).unwrap();
    let m = minimal_realization(&g, DEFAULT_RANK_TOL).unwrap();
    assert_eq!(m.order(), 1, "minreal of (s+1)/(s+1) * 1/(s+2)");
    assert!((poles(&m).unwrap()[0] - Complex64::new(-2.0, 0.0)).norm() < 1e-10);
    // Uncontrollable mode: block-diagonal A with a zero row in B.
    let a = lti::matrix::diag(&[-1.0, -2.0, -3.0]);
    let b = Mat::from_fn(3, 1, |i, _| if i == 1 { 0.0 } else { 1.0 });
    let c = Mat::from_fn(1, 3, |_, _| 1.0);
    let s = StateSpace::continuous(a, b, c, Mat::zeros(1, 1)).unwrap();
    assert_eq!(controllability_rank(&s, DEFAULT_RANK_TOL).unwrap(), 2);
    assert_eq!(observability_rank(&s, DEFAULT_RANK_TOL).unwrap(), 3);
}

#[test]
fn lyapunov_residuals_and_gramian_identity() {
    let mut rng = Rng::new(21);
    for n in [1usize, 2, 7, 30, 80] {
        let g = random_stable(&mut rng, n, 3, 2, false);
        let q = g.b() * g.b().transpose();
        let s = lyap(g.a().as_ref(), q.as_ref()).unwrap();
        assert!(s.residual < 1e-13, "lyap n={n} residual {}", s.residual);
        let gd = lti::discretize::c2d(&g, 0.05, lti::discretize::Discretization::Zoh).unwrap();
        let sd = dlyap(gd.a().as_ref(), q.as_ref()).unwrap();
        assert!(sd.residual < 1e-13, "dlyap n={n} residual {}", sd.residual);
    }
    // Scalar closed forms: a x + x a + q = 0 -> x = -q/(2a); a x a - x + q = 0 -> q/(1-a^2).
    let one = |v: f64| Mat::from_fn(1, 1, |_, _| v);
    assert!((lyap(one(-2.0).as_ref(), one(3.0).as_ref()).unwrap().x[(0, 0)] - 0.75).abs() < 1e-15);
    assert!((dlyap(one(0.5).as_ref(), one(3.0).as_ref()).unwrap().x[(0, 0)] - 4.0).abs() < 1e-14);
    assert!(matches!(
        lyap(one(0.0).as_ref(), one(1.0).as_ref()),
        Err(LtiError::SingularEquation { .. })
    ));
}

#[test]
fn balanced_truncation_obeys_error_bound() {
    let mut rng = Rng::new(77);
    let g = random_stable(&mut rng, 12, 2, 2, true);
    for r in [2usize, 6, 10] {
        let bt = balanced_truncation(&g, r).unwrap();
        assert_eq!(bt.reduced.order(), r);
        assert!(
            is_stable(&bt.reduced).unwrap(),
            "balanced truncation preserves stability"
        );
        let err = hinf_norm(&lti::connect::parallel(&g, &scale(&bt.reduced, -1.0)).unwrap())
            .unwrap()
            .norm;
        let tail = bt.hankel_singular_values[r];
        // Glover/Enns: sigma_{r+1} <= ||G - Gr||_inf <= 2 sum_{k>r} sigma_k.
        assert!(
            err <= bt.error_bound * (1.0 + 1e-8),
            "r={r}: error {err} > bound {}",
            bt.error_bound
        );
        assert!(err >= tail * (1.0 - 1e-6), "r={r}: error {err} < sigma_(r+1) {tail}");
    }
    let hsv = balanced_truncation(&g, 12).unwrap().hankel_singular_values;
    assert!(hsv.windows(2).all(|w| w[0] >= w[1]));
}

#[test]
fn singular_perturbation_matches_dc_and_obeys_the_bound() {
    // Liu & Anderson 1989: same bound 2 sum sigma_k as truncation, and G_r(0) = G(0).
    let mut rng = Rng::new(78);
    let g = random_stable(&mut rng, 12, 2, 2, true);
    let dc = |s: &StateSpace| lti::freq::freqresp(s, &[0.0]).unwrap()[0].clone();
    for r in [2usize, 6, 10] {
        let sp = balanced_reduction(&g, r, Reduction::SingularPerturbation).unwrap();
        assert_eq!(sp.reduced.order(), r);
        assert!(
            is_stable(&sp.reduced).unwrap(),
            "Liu & Anderson 1989: SPA preserves stability (r = {r})"
        );
        let err = hinf_norm(&lti::connect::parallel(&g, &scale(&sp.reduced, -1.0)).unwrap())
            .unwrap()
            .norm;
        assert!(
            err <= sp.error_bound * (1.0 + 1e-8),
            "Liu & Anderson 1989 bound, r={r}: error {err} > {}",
            sp.error_bound
        );
        let (a, b) = (dc(&g), dc(&sp.reduced));
        let gap = (&a - &b).norm_max();
        // Exact in exact arithmetic; 1e-9 of the DC gain covers the balancing's rounding.
        let size = a.norm_max();
        assert!(
            gap <= 1e-9 * size,
            "Liu & Anderson 1989: DC gain kept, r={r}: gap {gap:e} of {size:e}"
        );
    }
    // The discrete form: steady state (z = 1) kept.
    let gd = lti::discretize::c2d(&g, 0.05, lti::discretize::Discretization::Zoh).unwrap();
    let sp = balanced_reduction(&gd, 4, Reduction::SingularPerturbation)
        .unwrap()
        .reduced;
    let (a, b) = (dc(&gd), dc(&sp));
    let gap = (&a - &b).norm_max();
    assert!(gap <= 1e-9 * a.norm_max(), "discrete SPA keeps G(1): gap {gap:e}");
}

#[test]
fn modal_truncation_keeps_unstable_and_slowest_modes() {
    // Block-diagonal: unstable 3, stable -1, pair -0.5 +- 20i, -10, -50 (1 input, 1 output).
    let a = Mat::from_fn(6, 6, |i, j| match (i, j) {
        (0, 0) => 3.0,
        (1, 1) => -50.0,
        (2, 2) | (3, 3) => -0.5,
        (2, 3) => 20.0,
        (3, 2) => -20.0,
        (4, 4) => -1.0,
        (5, 5) => -10.0,
        _ => 0.0,
    });
    let g = StateSpace::continuous(
        a,
        Mat::from_fn(6, 1, |_, _| 1.0),
        Mat::from_fn(1, 6, |_, _| 1.0),
        Mat::zeros(1, 1),
    )
    .unwrap();
    let sorted = |s: &StateSpace| {
        let mut p = poles(s).unwrap();
        p.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        p
    };
    // Order 3: the unstable pole, -1, then -10 (|s| = 10 < 20); order 5 adds the pair.
    let r3 = sorted(&modal_truncation(&g, 3).unwrap());
    for z in [
        Complex64::new(3.0, 0.0),
        Complex64::new(-1.0, 0.0),
        Complex64::new(-10.0, 0.0),
    ] {
        assert!(has(&r3, z, 1e-12), "order 3 keeps {z}: {r3:?}");
    }
    let r5 = sorted(&modal_truncation(&g, 5).unwrap());
    assert!(
        has(&r5, Complex64::new(-0.5, 20.0), 1e-12) && !has(&r5, Complex64::new(-50.0, 0.0), 1e-12),
        "order 5: {r5:?}"
    );
    // Order 4: after 3, -1, -10 the pair does not fit; -50 is taken instead.
    let r4 = sorted(&modal_truncation(&g, 4).unwrap());
    assert!(
        has(&r4, Complex64::new(-50.0, 0.0), 1e-12),
        "order 4 skips the pair: {r4:?}"
    );
    // The kept part is the exact modal component: its residue at 3 is the original's (1).
    let kept = modal_truncation(&g, 1).unwrap();
    let residue = kept.c()[(0, 0)] * kept.b()[(0, 0)];
    assert!(
        (residue - 1.0).abs() < 1e-12 && (kept.a()[(0, 0)] - 3.0).abs() < 1e-12,
        "modal component of the pole at 3: residue {residue}"
    );
    assert!(
        matches!(modal_truncation(&g, 0), Err(LtiError::InvalidArgument { .. })),
        "below the unstable count"
    );
}

fn scale(g: &StateSpace, k: f64) -> StateSpace {
    StateSpace::new(
        g.a().clone(),
        g.b().clone(),
        g.c() * faer::Scale(k),
        g.d() * faer::Scale(k),
        g.domain(),
    )
    .unwrap()
}

#[test]
fn makeweight_meets_its_specification() {
    for order in [1usize, 2] {
        let w = makeweight(100.0, 10.0, 1.0, 0.01, order).unwrap();
        let f = |x: f64| lti::freq::freqresp(&w, &[x]).unwrap()[0].get(0, 0).norm();
        assert!((f(0.0) - 100.0).abs() < 1e-9 * 100.0, "makeweight dc, order {order}");
        assert!(
            (f(10.0) - 1.0).abs() < 1e-12,
            "makeweight |W(j wc)| = 1, order {order}: {}",
            f(10.0)
        );
        assert!((f(1e9) - 0.01).abs() < 1e-6, "makeweight hf, order {order}");
    }
    assert!(
        makeweight(1.0, 10.0, 2.0, 0.1, 1).is_err(),
        "mag outside (hf, dc) must be rejected"
    );
}

#[test]
fn serde_round_trip_and_bad_json() {
    let mut rng = Rng::new(4);
    let g = random_stable(&mut rng, 3, 2, 2, true);
    let gd = lti::discretize::c2d(&g, 1e-4, lti::discretize::Discretization::Zoh).unwrap();
    for s in [&g, &gd] {
        let text = serde_json::to_string(s).unwrap();
        let back: StateSpace = serde_json::from_str(&text).unwrap();
        assert_eq!(&back, s, "serde round trip");
    }
    let v: serde_json::Value = serde_json::from_str(&serde_json::to_string(&gd).unwrap()).unwrap();
    assert_eq!(v["dt"], serde_json::json!(1e-4));
    assert!(serde_json::to_value(&g).unwrap()["dt"].is_null());
    let bad = r#"{"a": [[1, 2]], "b": [[1]], "c": [[1]], "d": [[0]], "dt": null}"#;
    let e = serde_json::from_str::<StateSpace>(bad).unwrap_err().to_string();
    assert!(e.contains("A must be square"), "{e}");
    let bad = r#"{"a": [[1]], "b": [[1], [2]], "c": [[1]], "d": [[0]], "dt": null}"#;
    let e = serde_json::from_str::<StateSpace>(bad).unwrap_err().to_string();
    assert!(e.contains("B rows"), "{e}");
    let bad = r#"{"a": [[1]], "b": [[1]], "c": [[1]], "d": [[0]], "dt": -1}"#;
    assert!(serde_json::from_str::<StateSpace>(bad)
        .unwrap_err()
        .to_string()
        .contains("sample time"));
    let bad = r#"{"a": [[1]], "b": [[1]], "c": [[1]], "d": [[0]], "dt": null, "e": 1}"#;
    assert!(
        serde_json::from_str::<StateSpace>(bad).is_err(),
        "unknown fields rejected"
    );
    // NaN cannot be written in JSON; an infinite value built in code is rejected.
    let e = StateSpace::continuous(
        Mat::from_fn(1, 1, |_, _| f64::INFINITY),
        Mat::zeros(1, 1),
        Mat::zeros(1, 1),
        Mat::zeros(1, 1),
    )
    .unwrap_err();
    assert!(matches!(e, LtiError::NonFinite { .. }));
}

#[test]
fn lsim_matches_closed_form_and_stepper_is_consistent() {
    let a = 5.0;
    let g = tf(&[a], &[1.0, a], TimeDomain::Continuous).unwrap();
    let dt = 1e-3;
    let u = vec![1.0; 1000];
    let r = lti::sim::lsim(&g, &u, dt, None).unwrap();
    for k in [1usize, 10, 999] {
        let exact = 1.0 - (-a * dt * k as f64).exp();
        assert!((r.y[k] - exact).abs() < 1e-13, "step response of 5/(s+5) at sample {k}");
    }
    let e = lti::sim::lsim(&g, &[1.0, f64::NAN], dt, None).unwrap_err().to_string();
    assert!(e.contains("lsim input sample 1"), "{e}");
}

#[test]
fn stable_unstable_split_adds_up_and_truncation_keeps_unstable_poles() {
    // Safonov et al. 1987: G = G_u + G_s exactly (frequency response to rounding), G_u holds
    // exactly the unstable poles, G_s the stable ones; the reduced model keeps every
    // unstable pole of G.
    let mut rng = Rng::new(91);
    let mut g = random_stable(&mut rng, 10, 2, 3, true);
    let (mut a, b, c, d) = g.clone().into_parts();
    for i in 0..3 {
        a[(i, i)] += 6.0; // push some poles into the right half plane
    }
    g = StateSpace::continuous(a, b, c, d).unwrap();
    let nu = poles(&g).unwrap().iter().filter(|z| z.re >= 0.0).count();
    assert!(nu > 0);
    let (gu, gs) = lti::balred::stable_unstable_split(&g).unwrap();
    assert_eq!(gu.order(), nu);
    assert!(poles(&gu).unwrap().iter().all(|z| z.re >= 0.0) && is_stable(&gs).unwrap());
    let sum = lti::connect::parallel(&gu, &gs).unwrap();
    for w in [0.1, 1.0, 7.0, 50.0] {
        let (h1, h2) = (
            lti::freq::freqresp(&g, &[w]).unwrap(),
            lti::freq::freqresp(&sum, &[w]).unwrap(),
        );
        for i in 0..3 {
            for j in 0..2 {
                let (x, y) = (h1[0].get(i, j), h2[0].get(i, j));
                assert!(
                    (x - y).norm() <= 1e-9 * (1.0 + x.norm()),
                    "G vs G_u + G_s at {w} rad/s: {x} vs {y}"
                );
            }
        }
    }
    let r = lti::balred::balanced_truncation_unstable(&g, nu + 3).unwrap();
    assert_eq!(r.reduced.order(), nu + 3);
    let pu = poles(&gu).unwrap();
    let pr = poles(&r.reduced).unwrap();
    assert!(
        pu.iter().all(|z| has(&pr, *z, 1e-10)),
        "unstable poles kept exactly: {pu:?} in {pr:?}"
    );
    assert!(
        lti::balred::balanced_truncation_unstable(&g, nu - 1).is_err(),
        "order below the unstable count"
    );
}
