//! Rate-bounded parameter-dependent Lyapunov synthesis (Wu, Yang, Packard & Becker 1996) on
//! Skogestad & Postlethwaite's Example 2.11 (optimal gamma 1.365925 by python-control 0.10.2
//! / slycot SB10AD) and on a polytope of it: a segment whose ends are the same plant is the
//! LTI problem; on a genuine segment the design costs at least the worse end's LTI optimum
//! (every grid point is a frozen LTI problem) and at most the polytopic optimum (a constant
//! `X` is a feasible point), and more rate costs more.

use lti::{Mat, TimeDomain};
use synthesis::lpv::{certify_frozen, polytopic_hinf, ScheduleMethod};
use synthesis::pdl::{pdl_hinf, PdlSynthesis};
use synthesis::{hinfsyn, GeneralizedPlant, HinfOptions, Method, SynthesisError};

mod common;
use common::sp_example_2_11;

/// SB10AD's optimum for S&P Ex. 2.11.
const SP_2_11_GAMMA: f64 = 1.365925;

/// The interior-point accuracy of the LMI optima on this plant (as in lpv_polytopic.rs).
const LMI_TOL: f64 = 1e-3;

/// The rate-bounded lemma holds at the returned point (its largest scaled eigenvalue, on the
/// scale of -1, below `tol`) and every grid controller is certified.
fn assert_holds(r: &PdlSynthesis, row: &str, tol: f64) {
    assert!(
        r.lemma_residual < tol,
        "{row}: lemma at the returned point {}",
        r.lemma_residual
    );
    for c in &r.certificates {
        assert!(
            c.norm <= r.controller.gamma * (1.0 + 1e-6) && c.spectral_abscissa < 0.0,
            "{row}: {c:?}"
        );
    }
}

fn lmi() -> HinfOptions {
    HinfOptions {
        method: Method::Lmi,
        ..Default::default()
    }
}

#[test]
fn constant_segment_is_the_lti_problem() {
    let p = sp_example_2_11();
    let r = pdl_hinf(&[p.clone(), p.clone()], "none", [0.0, 1.0], 10.0, 6, &lmi()).unwrap();
    let g = r.controller.gamma_opt;
    assert!(
        (g / SP_2_11_GAMMA - 1.0).abs() < LMI_TOL,
        "Wu et al. 1996 on S&P Ex. 2.11, constant segment: gamma_opt {g} vs {SP_2_11_GAMMA}"
    );
    assert_eq!(r.controller.method, ScheduleMethod::Pdl);
    assert_eq!(r.controller.rate_bound, Some(10.0));
    assert_eq!(r.controller.vertices.len(), 6);
    // On this plant the returned point's inequality is singular to rounding: its largest
    // scaled eigenvalue measured +8.4e-11 (the structured method's points) and -1.9e-11
    // (clarabel's), on the scale of -1, so its sign is rounding's. What can be asserted is
    // that it holds to rounding (1e-9); the grid controllers' certificates checked with it
    // are strict.
    assert_holds(&r, "Wu et al. 1996 on S&P Ex. 2.11, constant segment", 1e-9);
}

/// Magnetic levitation's negative stiffness growing along the segment: `G(s) = 1 / (s^2 - a)`,
/// `a` from 1 to 4 (unstable pole 1 to 2 rad/s; only `A` varies, `B` and `C` are constant),
/// in Ex. 2.11's S/KS set-up with `W_P = (s / 2 + 1) / (s + 1e-3)`, `W_u = 0.1`.
fn levitated(a: f64) -> GeneralizedPlant {
    let c = TimeDomain::Continuous;
    let g = lti::StateSpace::new(
        Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => 1.0,
            (1, 0) => a,
            _ => 0.0,
        }),
        Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 }),
        Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 }),
        Mat::zeros(1, 1),
        c,
    )
    .unwrap();
    let wp = lti::weights::tf(&[0.5, 1.0], &[1.0, 1e-3], c).unwrap();
    let wu = lti::weights::tf(&[0.1], &[1.0], c).unwrap();
    GeneralizedPlant::new(lti::connect::augw(&g, Some(&wp), Some(&wu), None).unwrap(), 1, 1).unwrap()
}

#[test]
fn segment_costs_between_its_worst_end_and_the_polytope_and_rate_costs() {
    let (p0, p1) = (levitated(1.0), levitated(4.0));
    let v = [p0.clone(), p1.clone()];
    let worst_end = [&p0, &p1]
        .iter()
        .map(|p| hinfsyn(p, &HinfOptions::default()).unwrap().gamma_opt)
        .fold(0.0, f64::max);
    let poly = polytopic_hinf(&v, "a", [0.0, 1.0], &lmi())
        .unwrap()
        .controller
        .gamma_opt;
    let mut last = 0.0;
    // Measured: gamma_opt 2.5902 (rate 0), 2.5955 (0.3), 2.6426 (3, 30); polytopic 2.6426;
    // Riccati optimum of the worse end 2.5435.
    for rate in [0.0, 0.3, 3.0, 30.0] {
        let r = pdl_hinf(&v, "a", [0.0, 1.0], rate, 6, &lmi()).unwrap();
        let g = r.controller.gamma_opt;
        let row = format!("Wu et al. 1996, levitated mass, rate {rate}: gamma_opt {g}");
        assert!(
            g >= worst_end * (1.0 - LMI_TOL),
            "{row} below the worse end's LTI optimum {worst_end}"
        );
        assert!(g <= poly * (1.0 + LMI_TOL), "{row} above the polytopic optimum {poly}");
        assert!(
            (r.gamma_polytopic / poly - 1.0).abs() < LMI_TOL,
            "{row}: its polytopic comparison {} vs the polytopic design's {poly}",
            r.gamma_polytopic
        );
        assert!(g >= last * (1.0 - LMI_TOL), "{row} below the smaller rate's {last}");
        if rate == 0.0 {
            // A parameter-dependent X buys at least 0.5 % here (measured 2 %).
            assert!(g <= poly * (1.0 - 5e-3), "{row}: no better than the polytopic {poly}");
        }
        last = g;
        assert_holds(&r, &row, 0.0);
        for f in certify_frozen(&v, &r.controller, 50).unwrap() {
            assert!(f.holds, "{row}: frozen point {f:?} above gamma {}", r.controller.gamma);
        }
    }
}

#[test]
fn bad_grids_and_rates_are_typed_errors() {
    let p = sp_example_2_11();
    let v = [p.clone(), p.clone()];
    for (points, rate, want) in [
        (1, 1.0, "grid points"),
        (6, -1.0, "rate bound"),
        (6, f64::NAN, "rate bound"),
    ] {
        let e = pdl_hinf(&v, "none", [0.0, 1.0], rate, points, &lmi()).unwrap_err();
        assert!(matches!(e, SynthesisError::InvalidArgument { .. }), "{e}");
        assert!(e.to_string().contains(want), "{e}");
    }
}
