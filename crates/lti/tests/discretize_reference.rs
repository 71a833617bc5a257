//! Discretisation against closed forms. ZOH of 1/(s+a): Ad = e^{-aT}, Bd = (1 - e^{-aT})/a
//! (Franklin, Powell & Workman, *Digital Control*, Sec. 4.3). Tustin: G_d(e^{jwT}) =
//! G_c(j (2/T) tan(wT/2)); with prewarping at w0 the two agree at w0 exactly.

mod common;
use common::{random_stable, Rng};
use lti::discretize::{c2d, d2c_bilinear, expm, Discretization};
use lti::freq::freqresp;
use lti::weights::tf;
use lti::{Complex64, Mat, TimeDomain};

#[test]
fn zoh_first_order_closed_form() {
    let a = 3.0;
    let t = 0.01;
    let g = tf(&[1.0], &[1.0, a], TimeDomain::Continuous).unwrap();
    let gd = c2d(&g, t, Discretization::Zoh).unwrap();
    let ad = (-a * t).exp();
    assert!((gd.a()[(0, 0)] - ad).abs() < 1e-15);
    // tf realises C = 1, B = 1.
    assert!((gd.b()[(0, 0)] * gd.c()[(0, 0)] - (1.0 - ad) / a).abs() < 1e-15);
    assert_eq!(gd.domain(), TimeDomain::Discrete(t));
}

#[test]
fn expm_rotation_and_large_norm() {
    for &(w, t) in &[(1.0, 0.3), (50.0, 2.0), (1e3, 1.0)] {
        let m = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => w * t,
            (1, 0) => -w * t,
            _ => 0.0,
        });
        let e = expm(m.as_ref()).unwrap();
        let (c, s) = ((w * t).cos(), (w * t).sin());
        // Squaring s times amplifies rounding by about 2^s ~ ||M||: allow 1e-15 * ||M||.
        let tol = 1e-14 * (w * t).max(1.0);
        assert!(
            (e[(0, 0)] - c).abs() < tol && (e[(0, 1)] - s).abs() < tol && (e[(1, 0)] + s).abs() < tol,
            "expm rotation wt={}",
            w * t
        );
    }
}

fn close(a: Complex64, b: Complex64, tol: f64) -> bool {
    (a - b).norm() <= tol * (1.0 + b.norm())
}

#[test]
fn tustin_frequency_warping_and_prewarp() {
    let mut rng = Rng::new(3);
    let g = random_stable(&mut rng, 4, 2, 2, true);
    let t = 0.02;
    let gd = c2d(&g, t, Discretization::Tustin { prewarp_rad_s: None }).unwrap();
    for &w in &[0.1, 1.0, 10.0, 100.0] {
        let wc = 2.0 / t * (w * t / 2.0).tan();
        let (rd, rc) = (&freqresp(&gd, &[w]).unwrap()[0], &freqresp(&g, &[wc]).unwrap()[0]);
        for k in 0..4 {
            assert!(
                close(rd[(k / 2, k % 2)], rc[(k / 2, k % 2)], 1e-11),
                "Tustin warping at w={w}"
            );
        }
    }
    let w0 = 60.0;
    let gp = c2d(
        &g,
        t,
        Discretization::Tustin {
            prewarp_rad_s: Some(w0),
        },
    )
    .unwrap();
    let (rd, rc) = (&freqresp(&gp, &[w0]).unwrap()[0], &freqresp(&g, &[w0]).unwrap()[0]);
    for k in 0..4 {
        assert!(
            close(rd[(k / 2, k % 2)], rc[(k / 2, k % 2)], 1e-11),
            "prewarped Tustin at w0"
        );
    }
    // Round trip through the inverse bilinear map.
    let back = d2c_bilinear(&gd).unwrap();
    let (r1, r2) = (&freqresp(&back, &[3.0]).unwrap()[0], &freqresp(&g, &[3.0]).unwrap()[0]);
    for k in 0..4 {
        assert!(close(r1[(k / 2, k % 2)], r2[(k / 2, k % 2)], 1e-10), "d2c(c2d(G)) = G");
    }
}

#[test]
fn zoh_matches_step_response_samples() {
    // Step response of wn^2/(s^2 + 2 z wn s + wn^2) sampled exactly by ZOH simulation.
    let (wn, z): (f64, f64) = (20.0, 0.3);
    let g = lti::weights::second_order_lowpass(1.0, wn, z).unwrap();
    let t = 1e-3;
    let u = vec![1.0; 500];
    let r = lti::sim::lsim(&g, &u, t, None).unwrap();
    let wd = wn * (1.0 - z * z).sqrt();
    for k in [10usize, 100, 499] {
        let tk = k as f64 * t;
        let exact = 1.0 - (-z * wn * tk).exp() * ((wd * tk).cos() + z * wn / wd * (wd * tk).sin());
        assert!(
            (r.y[k] - exact).abs() < 1e-12,
            "step response sample {k}: {} vs {exact}",
            r.y[k]
        );
    }
}

#[test]
fn input_delay_shifts_the_response_by_whole_samples() {
    // Franklin, Powell & Workman, Sec. 4.3.4: y[k] of G with a d-sample input delay equals
    // y[k - d] of G (zero initial state). Exact: only copies are added.
    let g = lti::weights::second_order_lowpass(1.0, 20.0, 0.3).unwrap();
    let gd = lti::discretize::c2d(&g, 1e-3, lti::discretize::Discretization::Zoh).unwrap();
    let u: Vec<f64> = (0..200).map(|k| ((k * 7919) % 13) as f64 - 6.0).collect();
    let base = lti::sim::lsim_discrete(&gd, &u, None).unwrap();
    for d in [1usize, 3] {
        let delayed = lti::discretize::input_delay(&gd, d).unwrap();
        assert_eq!(delayed.order(), gd.order() + d, "d extra states for one input");
        let r = lti::sim::lsim_discrete(&delayed, &u, None).unwrap();
        for k in 0..200 {
            let want = if k >= d { base.y[k - d] } else { 0.0 };
            assert!(
                (r.y[k] - want).abs() <= 1e-15 * want.abs().max(1.0),
                "delay {d}, sample {k}: {} vs {want}",
                r.y[k]
            );
        }
    }
}

#[test]
fn d2c_zoh_inverts_c2d_zoh() {
    // log([[Ad, Bd], [0, I]]) / T = [[A, B], [0, 0]] (Van Loan 1978 read backwards; Higham
    // 2008, Sec. 11.5 for the logarithm): c2d then d2c_zoh returns the system to rounding,
    // here 1e-9 relative to ||A|| for a stable and an unstable lightly damped system.
    let g = lti::weights::second_order_lowpass(1.0, 300.0, 0.05).unwrap();
    let (a, b, c, d) = g.into_parts();
    let mut a2 = a.clone();
    a2[(0, 0)] += 400.0; // make it unstable
    for a in [a, a2] {
        let sys = lti::StateSpace::continuous(a.clone(), b.clone(), c.clone(), d.clone()).unwrap();
        let sd = lti::discretize::c2d(&sys, 1e-3, lti::discretize::Discretization::Zoh).unwrap();
        let back = lti::discretize::d2c_zoh(&sd).unwrap();
        let scale = lti::matrix::norm_max(a.as_ref());
        let ea = lti::matrix::norm_max((back.a() - &a).as_ref());
        let eb = lti::matrix::norm_max((back.b() - &b).as_ref());
        assert!(
            ea <= 1e-9 * scale && eb <= 1e-9 * lti::matrix::norm_max(b.as_ref()).max(1.0),
            "d2c_zoh(c2d(G)): A error {ea:e}, B error {eb:e}"
        );
    }
    // A discrete pole on the negative real axis has no continuous ZOH origin.
    let neg = lti::StateSpace::new(
        Mat::from_fn(1, 1, |_, _| -0.5),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::zeros(1, 1),
        lti::TimeDomain::Discrete(1e-3),
    )
    .unwrap();
    assert!(lti::discretize::d2c_zoh(&neg).is_err());
}
