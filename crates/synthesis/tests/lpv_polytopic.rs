//! Polytopic self-scheduled H-infinity (Apkarian, Gahinet & Becker 1995) on Skogestad &
//! Postlethwaite's Example 2.11 (*Multivariable Feedback Control*, 2nd ed., 2005; optimal
//! gamma 1.365925 by python-control 0.10.2 / slycot SB10AD): a polytope whose two vertices
//! are the same plant is the LTI problem and must give its gamma; a genuine polytope must
//! cost at least the worse vertex and hold at every frozen point in between.

use lti::{Mat, TimeDomain};
use synthesis::lpv::{certify_frozen, check_polytope, polytopic_hinf, LpvController};
use synthesis::plant::Blocks;
use synthesis::{hinfsyn, GeneralizedPlant, HinfOptions, Method, SynthesisError};

mod common;
use common::sp_example_2_11;

/// SB10AD's optimum for S&P Ex. 2.11.
const SP_2_11_GAMMA: f64 = 1.365925;

/// The plant with `A` shifted by `shift I` (only `A` varies, as for the rotor's speed; a
/// shift to the left keeps every vertex stabilisable and detectable).
fn shifted(p: &GeneralizedPlant, shift: f64) -> GeneralizedPlant {
    let b = p.blocks();
    let n = b.a.nrows();
    let a = &b.a + Mat::from_fn(n, n, |i, j| if i == j { shift } else { 0.0 });
    GeneralizedPlant::from_blocks(Blocks { a, ..b }, TimeDomain::Continuous).unwrap()
}

fn lmi() -> HinfOptions {
    HinfOptions {
        method: Method::Lmi,
        ..Default::default()
    }
}

#[test]
fn one_point_polytope_is_the_lti_problem() {
    let p = sp_example_2_11();
    let r = polytopic_hinf(&[p.clone(), p.clone()], "none", [0.0, 1.0], &lmi()).unwrap();
    // 1e-3: the interior-point accuracy of the LTI LMI test on this plant (hinf_reference.rs).
    assert!(
        (r.controller.gamma_opt / SP_2_11_GAMMA - 1.0).abs() < 1e-3,
        "S&P Ex. 2.11 as a one-point polytope: gamma_opt {} vs {SP_2_11_GAMMA}",
        r.controller.gamma_opt
    );
    for c in &r.certificates {
        assert!(
            c.norm <= r.controller.gamma * (1.0 + 1e-6) && c.spectral_abscissa < 0.0,
            "{c:?}"
        );
    }
}

#[test]
fn polytope_costs_at_least_its_worst_vertex_and_holds_in_between() {
    let p0 = sp_example_2_11();
    let p1 = shifted(&p0, -0.3);
    let vertex_gammas: Vec<f64> = [&p0, &p1]
        .iter()
        .map(|p| hinfsyn(p, &HinfOptions::default()).unwrap().gamma_opt)
        .collect();
    let r = polytopic_hinf(&[p0.clone(), p1.clone()], "shift", [0.0, 1.0], &lmi()).unwrap();
    let worst = vertex_gammas.iter().cloned().fold(0.0, f64::max);
    assert!(
        r.controller.gamma_opt >= worst * (1.0 - 1e-3),
        "S&P Ex. 2.11 polytope: gamma_opt {} below the worse vertex's LTI optimum {worst}",
        r.controller.gamma_opt
    );
    let frozen = certify_frozen(&[p0, p1], &r.controller, 50).unwrap();
    for f in &frozen {
        assert!(
            f.holds,
            "S&P Ex. 2.11 polytope: frozen point {f:?} above gamma {}",
            r.controller.gamma
        );
    }
    // The file round trip keeps the controller.
    let text = serde_json::to_string(&r.controller).unwrap();
    let back: LpvController = serde_json::from_str(&text).unwrap();
    back.validate().unwrap();
    assert_eq!(back.at(0.15).unwrap().a(), r.controller.at(0.15).unwrap().a());
}

#[test]
fn bad_polytopes_and_parameters_are_typed_errors() {
    let p = sp_example_2_11();
    let b = p.blocks();
    let other_b2 = GeneralizedPlant::from_blocks(
        Blocks {
            b2: &b.b2 * faer::Scale(2.0),
            ..b.clone()
        },
        TimeDomain::Continuous,
    )
    .unwrap();
    let e = check_polytope(&[p.clone(), other_b2]).unwrap_err();
    assert!(e.to_string().contains("vertex 2 B2"), "{e}");
    let r = polytopic_hinf(&[p.clone(), p.clone()], "none", [0.0, 1.0], &lmi()).unwrap();
    let e = r.controller.at(1.5).unwrap_err();
    assert!(matches!(e, SynthesisError::InvalidArgument { .. }), "{e}");
    assert!(e.to_string().contains("[0, 1]"), "{e}");
}
