//! Standing assumptions (Glover & Doyle 1988, A1-A4; ZDG 1996 Sec. 17.1), infeasible targets,
//! and random generalized plants (seeded property tests).

use lti::{Mat, StateSpace, TimeDomain};
use proptest::prelude::*;
use synthesis::plant::random_plant;
use synthesis::plant::Blocks;
use synthesis::{certify, hinfsyn, Assumption, GeneralizedPlant, HinfOptions, SynthesisError};

/// A small plant meeting every assumption: unstable first-order G = 1 / (s - 1) in a
/// weighted loop, z = [x; u], y = x + w2.
fn good_blocks() -> Blocks {
    let m = |r: &[&[f64]]| Mat::from_fn(r.len(), r[0].len(), |i, j| r[i][j]);
    Blocks {
        a: m(&[&[1.0]]),
        b1: m(&[&[1.0, 0.0]]),
        b2: m(&[&[1.0]]),
        c1: m(&[&[1.0], &[0.0]]),
        c2: m(&[&[1.0]]),
        d11: m(&[&[0.0, 0.0], &[0.0, 0.0]]),
        d12: m(&[&[0.0], &[1.0]]),
        d21: m(&[&[0.0, 1.0]]),
        d22: m(&[&[0.0]]),
    }
}

fn plant(b: Blocks) -> GeneralizedPlant {
    GeneralizedPlant::from_blocks(b, TimeDomain::Continuous).unwrap()
}

fn violated(b: Blocks) -> Assumption {
    match hinfsyn(&plant(b), &HinfOptions::default()) {
        Err(SynthesisError::AssumptionViolated { assumption, .. }) => assumption,
        other => panic!("expected an assumption error, got {other:?}"),
    }
}

#[test]
fn the_good_plant_synthesises() {
    let r = hinfsyn(&plant(good_blocks()), &HinfOptions::default()).unwrap();
    assert!(r.certificate.norm <= r.gamma * (1.0 + 1e-6));
}

#[test]
fn each_violated_assumption_is_named() {
    let mut b = good_blocks();
    b.b2 = Mat::zeros(1, 1);
    assert_eq!(violated(b), Assumption::Stabilisable, "unstable mode not reached by u");
    let mut b = good_blocks();
    b.c2 = Mat::zeros(1, 1);
    assert_eq!(violated(b), Assumption::Detectable, "unstable mode not seen by y");
    let mut b = good_blocks();
    b.d12 = Mat::zeros(2, 1);
    assert_eq!(violated(b), Assumption::D12FullColumnRank, "control not weighted");
    let mut b = good_blocks();
    b.d21 = Mat::zeros(1, 2);
    assert_eq!(violated(b), Assumption::D21FullRowRank, "measurement without noise");
    // A stable plant with a zero of P12 at the origin: z = [s/(s+1) x-channel], i.e. C1
    // sees the state derivative only through a zero at s = 0.
    let mut b = good_blocks();
    b.a = Mat::from_fn(1, 1, |_, _| -1.0);
    b.c1 = Mat::from_fn(2, 1, |i, _| if i == 1 { -1.0 } else { 0.0 });
    // P12 = [0; 1 - 1/(s+1)] = [0; s/(s+1)]: zero at s = 0.
    assert_eq!(violated(b), Assumption::NoImaginaryAxisZerosP12, "P12 zero at s = 0");
    let mut b = good_blocks();
    b.a = Mat::from_fn(1, 1, |_, _| -1.0);
    b.b1 = Mat::from_fn(1, 2, |_, j| if j == 1 { -1.0 } else { 0.0 });
    assert_eq!(violated(b), Assumption::NoImaginaryAxisZerosP21, "P21 zero at s = 0");
    let d = plant(good_blocks()).system().clone();
    let dd = lti::discretize::c2d(&d, 0.01, lti::discretize::Discretization::Zoh).unwrap();
    let e = hinfsyn(&GeneralizedPlant::new(dd, 1, 1).unwrap(), &HinfOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            SynthesisError::AssumptionViolated {
                assumption: Assumption::ContinuousTime,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn infeasible_target_reports_the_bracket() {
    let p = plant(good_blocks());
    let opt = hinfsyn(&p, &HinfOptions::default()).unwrap();
    let e = hinfsyn(
        &p,
        &HinfOptions {
            target_gamma: Some(0.5 * opt.gamma_opt),
            ..Default::default()
        },
    )
    .unwrap_err();
    match e {
        SynthesisError::InfeasibleGamma {
            requested,
            lower,
            upper,
        } => {
            assert!(
                requested < lower && lower <= opt.gamma_opt && upper >= opt.gamma_lower,
                "bracket [{lower}, {upper}] vs optimum {}",
                opt.gamma_opt
            );
            assert!(
                upper <= lower * (1.0 + 1e-4),
                "bracket [{lower}, {upper}] not converged"
            );
        }
        other => panic!("expected InfeasibleGamma, got {other:?}"),
    }
    // A feasible target is honoured exactly.
    let t = 1.2 * opt.gamma_opt;
    let r = hinfsyn(
        &p,
        &HinfOptions {
            target_gamma: Some(t),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.gamma, t);
    assert!(r.certificate.norm <= t * (1.0 + 1e-6));
}

#[test]
fn bad_options_and_shapes_are_typed_errors() {
    let p = plant(good_blocks());
    let e = hinfsyn(
        &p,
        &HinfOptions {
            gamma_tol: 0.0,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("gamma_tol"), "{e}");
    let mut b = good_blocks();
    b.d12 = Mat::zeros(3, 1);
    let e = GeneralizedPlant::from_blocks(b, TimeDomain::Continuous).unwrap_err();
    assert!(e.to_string().contains("D12"), "{e}");
    let k = StateSpace::gain(Mat::zeros(2, 1), TimeDomain::Continuous).unwrap();
    let e = certify(&p, &k, 1.0, 1e-6).unwrap_err();
    assert!(e.to_string().contains("controller size"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, .. ProptestConfig::default() })]
    #[test]
    fn random_plants_certify(seed in 1u64..1_000_000, n in 2usize..9) {
        let p = random_plant(seed, n).unwrap();
        let r = hinfsyn(&p, &HinfOptions::default());
        match r {
            Ok(r) => {
                prop_assert!(r.certificate.norm <= r.gamma * (1.0 + 1e-6), "seed {seed} n {n}: {:?}", r.certificate);
                let bracket_top = r.gamma_lower.max(f64::MIN_POSITIVE) * (1.0 + 1e-4) + 1e-300;
                prop_assert!(r.gamma_opt <= bracket_top, "seed {seed}: bracket [{}, {}]", r.gamma_lower, r.gamma_opt);
                prop_assert!(r.certificate.norm >= r.gamma_lower * (1.0 - 1e-9), "seed {seed}: norm {} below the \
                    proven lower bound {}", r.certificate.norm, r.gamma_lower);
            }
            // A random plant can (rarely) hit an assumption; that must be a named error.
            Err(SynthesisError::AssumptionViolated { .. }) => {}
            Err(e) => prop_assert!(false, "seed {seed} n {n}: {e}"),
        }
    }
}

#[test]
fn random_plants_mostly_meet_the_assumptions() {
    // Guards the property test against passing vacuously on assumption errors.
    let ok = (1..=20u64)
        .filter(|&s| {
            hinfsyn(
                &random_plant(s * 7919, 2 + (s as usize % 7)).unwrap(),
                &HinfOptions::default(),
            )
            .is_ok()
        })
        .count();
    assert!(ok >= 18, "only {ok} of 20 random plants synthesised");
}

/// Detectability is judged on the unstable part at its own scale: a plant measured in metres
/// (sensor gain 1e-5) with a stiff stable mode (1e6 rad/s, as an FE rotor's high modes) is
/// detectable. With the tolerance scaled to the whole A (||A|| ~ 1e6) the PBH test rejected
/// it (smallest singular value ~1e-5 against a threshold ~1e-4).
#[test]
fn stiff_plant_with_small_sensor_gain_is_detectable() {
    let m = |r: &[&[f64]]| Mat::from_fn(r.len(), r[0].len(), |i, j| r[i][j]);
    let (w, zeta, k) = (1e6, 0.02, 1e-5);
    let b = Blocks {
        a: m(&[&[1.0, 0.0, 0.0], &[0.0, 0.0, 1.0], &[0.0, -w * w, -2.0 * zeta * w]]),
        b1: m(&[&[1.0, 0.0], &[0.0, 0.0], &[0.0, 0.0]]),
        b2: m(&[&[1.0], &[0.0], &[1.0]]),
        c1: m(&[&[1.0, 0.0, 0.0], &[0.0, 0.0, 0.0]]),
        c2: m(&[&[k, k, 0.0]]),
        d11: m(&[&[0.0, 0.0], &[0.0, 0.0]]),
        d12: m(&[&[0.0], &[1.0]]),
        d21: m(&[&[0.0, k]]),
        d22: m(&[&[0.0]]),
    };
    match hinfsyn(&plant(b), &HinfOptions::default()) {
        Err(SynthesisError::AssumptionViolated { assumption, detail }) => {
            panic!("ZDG 1996 Thm 3.2: the stiff plant is stabilisable and detectable, got {assumption:?}: {detail}")
        }
        Err(e) => panic!("stiff plant: synthesis failed: {e}"),
        Ok(r) => assert!(
            r.certificate.norm <= r.gamma * (1.0 + 1e-6),
            "stiff plant certificate {:?}",
            r.certificate
        ),
    }
}
