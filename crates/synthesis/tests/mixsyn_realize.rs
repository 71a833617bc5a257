//! The Fig. 3.3 interconnection with the nominal weights against the p1 problem file (same
//! analytic plant and weights, python-control `augw`), and the realisation / loop checks.

use lti::matrix::from_rows;
use lti::{Mat, StateSpace, TimeDomain};
use synthesis::mixsyn::{NominalWeights, UncertaintyForm};
use synthesis::realize::{check_loop, realize, SensitivityZone};
use synthesis::{hinfsyn, HinfOptions};

fn p1_g() -> StateSpace {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-amb-mixsyn.json");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let m = |k: &str| {
        from_rows(
            k,
            &serde_json::from_value::<Vec<Vec<f64>>>(j["plant"][k].clone()).unwrap(),
        )
        .unwrap()
    };
    StateSpace::continuous(m("A"), m("B"), m("C"), m("D")).unwrap()
}

#[test]
fn nominal_weights_rebuild_p1() {
    // Same plant, same weights (multiplicative form) => the same optimal gamma as the file's
    // generalized plant (SB10AD 2.399819).
    let p = NominalWeights::p1().generalized_plant(&p1_g()).unwrap();
    assert_eq!(p.dims(), (20, 4, 4, 12, 4), "p1 dimensions");
    let r = hinfsyn(&p, &HinfOptions::default()).unwrap();
    assert!(
        (r.gamma_opt / 2.399819 - 1.0).abs() < 2e-4,
        "nominal weights on the p1 plant: gamma_opt {}",
        r.gamma_opt
    );
}

#[test]
fn nominal_weights_leave_robustness_on_the_p1_plant() {
    // synthesis::mixsyn: with the default weights (Win = 1e-5) the analytic bearing admits
    // gamma < 1, i.e. the weighted S, KS, T are all below one; p1's Win = 1e-4 cannot, since
    // ||K S|| >= 4 k_s / k_i (Glover 1986) puts ||Win K S|| above one on its own. Measured:
    // 0.783 with the defaults, 1.511 for p1's Win alone (Wp and W_delta set to 1e-6).
    let p = NominalWeights::default().generalized_plant(&p1_g()).unwrap();
    let r = hinfsyn(&p, &HinfOptions::default()).unwrap();
    assert!(
        r.gamma_opt < 1.0 && r.certificate.norm <= r.gamma * (1.0 + 1e-6),
        "default weights on the p1 plant: gamma_opt {}",
        r.gamma_opt
    );
    let win_only = NominalWeights {
        wp: synthesis::mixsyn::Weight {
            num: vec![1e-6],
            den: vec![1.0],
        },
        wdelta: synthesis::mixsyn::Weight {
            num: vec![1e-6],
            den: vec![1.0],
        },
        ..NominalWeights::p1()
    };
    let r = hinfsyn(&win_only.generalized_plant(&p1_g()).unwrap(), &HinfOptions::default()).unwrap();
    assert!(
        r.gamma_opt > 1.0,
        "p1's Win alone: gamma_opt {} should exceed 1 (Hankel bound)",
        r.gamma_opt
    );
}

#[test]
fn additive_form_weights_the_control() {
    let w = NominalWeights {
        form: UncertaintyForm::Additive,
        ..NominalWeights::p1()
    };
    let p = w.generalized_plant(&p1_g()).unwrap();
    // z = [Wp e (4); Win u (4); W_delta u (4)]; states: Wp 4, Win 4, W_delta 4, G 8.
    assert_eq!(p.dims(), (20, 4, 4, 12, 4));
    // z3 = W_delta u: D12 rows 8..12 equal W_delta's high-frequency gain (tau / (tau / 2) = 2).
    let d12 = p.blocks().d12;
    assert!((d12[(8, 0)] - 2.0).abs() < 1e-12 && d12[(4, 0)] > 0.0, "D12 = {d12:?}");
    let bad = NominalWeights {
        wp: synthesis::mixsyn::Weight {
            num: vec![1.0],
            den: vec![1.0, -1.0],
        },
        ..NominalWeights::p1()
    };
    let e = bad.generalized_plant(&p1_g()).unwrap_err().to_string();
    assert!(e.contains("weights.wp") && e.contains("stable weight"), "{e}");
}

#[test]
fn sensitivity_zones_follow_iso_14839_3() {
    // A/B 3 (9.5 dB), B/C 4 (12 dB), C/D 5 (14 dB).
    assert_eq!(SensitivityZone::of(2.99), SensitivityZone::A);
    assert_eq!(SensitivityZone::of(3.0), SensitivityZone::B);
    assert_eq!(SensitivityZone::of(4.5), SensitivityZone::C);
    assert_eq!(SensitivityZone::of(5.0), SensitivityZone::D);
    assert_eq!(SensitivityZone::of(f64::INFINITY), SensitivityZone::D);
}

#[test]
fn realize_and_check_a_scalar_loop() {
    // G(s) = 1 / (s + 1) sampled (ZOH) at 1 ms: G(z) = b / (z - a), a = exp(-dt), b = 1 - a.
    // K = 2 in the design convention u = K e is K_rig = -2 in the rig's u = K_rig y, and
    // S = 1 / (1 + 2 G(z)) peaks at the Nyquist frequency z = -1, where G = -b / (1 + a).
    let dt = 1e-3;
    let g = lti::discretize::c2d(
        &StateSpace::continuous(
            Mat::from_fn(1, 1, |_, _| -1.0),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::zeros(1, 1),
        )
        .unwrap(),
        dt,
        lti::discretize::Discretization::Zoh,
    )
    .unwrap();
    let k = StateSpace::gain(Mat::from_fn(1, 1, |_, _| 2.0), TimeDomain::Continuous).unwrap();
    let r = realize(&k, dt, None, None).unwrap();
    assert_eq!(r.discrete.d()[(0, 0)], -2.0, "rig convention K_rig = -K");
    let c = check_loop(&g, &r.discrete).unwrap();
    assert!(c.spectral_radius < 1.0);
    let a = (-dt).exp();
    let ms = 1.0 / (1.0 - 2.0 * (1.0 - a) / (1.0 + a));
    assert!(
        (c.sensitivity_peak / ms - 1.0).abs() < 1e-8,
        "Ms = {} vs {ms}",
        c.sensitivity_peak
    );
    assert_eq!(c.zone, SensitivityZone::A);
    // Positive feedback of the same gain destabilises the loop: reported, with Ms infinite.
    let unstable = StateSpace::gain(Mat::from_fn(1, 1, |_, _| 3.0), TimeDomain::Discrete(dt)).unwrap();
    let c = check_loop(&g, &unstable).unwrap();
    assert!(c.spectral_radius > 1.0 && c.zone == SensitivityZone::D);
}

/// A stiff plant (the rig's 60-state linearisation, modes to 27 kHz, measured in metres):
/// near the optimum the central controller's `I - gamma^-2 Y X` is badly conditioned, and on
/// some machines the 1 % design misses its certificate and is redesigned at 2 %
/// (`hinf::CERTIFICATE_RETRIES`; the retry policy itself is unit-tested deterministically in
/// `riccati::gamma`). Which path runs depends on rounding, so only the outcome is asserted:
/// a certified controller within the retry limit's suboptimality (1 % doubled three times).
#[test]
fn stiff_rig_plant_certifies() {
    let fe = rotor::fe::FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap();
    let vr = rig::VirtualRigConfig {
        fe_elements: 48,
        ..rig::VirtualRigConfig::default()
    };
    let plant = rig::plant::RigPlant::new(&fe, &vr, &rig::AsBuilt::default()).unwrap();
    let truth = plant.linearisation(rotor::rpm_to_rad_s(6000.0)).unwrap();
    let tau = 1.5e-4;
    let pade = lti::weights::tf(&[-tau / 2.0, 1.0], &[tau / 2.0, 1.0], TimeDomain::Continuous).unwrap();
    let g0 = lti::connect::series(&lti::weights::diagonal_weight(&pade, 4).unwrap(), &truth).unwrap();
    let p = NominalWeights::p1().generalized_plant(&g0).unwrap();
    let r = hinfsyn(&p, &HinfOptions::default()).unwrap();
    assert!(
        r.certificate.norm <= r.gamma * (1.0 + 1e-6),
        "stiff rig plant: certificate {:?}",
        r.certificate
    );
    eprintln!(
        "stiff rig plant: gamma_opt {:.5}, design gamma {:.5} ({:.1} % above), certified norm {:.5}",
        r.gamma_opt,
        r.gamma,
        100.0 * (r.gamma / r.gamma_opt - 1.0),
        r.certificate.norm
    );
    assert!(
        r.gamma <= r.gamma_opt * (1.0 + 0.08) * (1.0 + 1e-9),
        "design gamma {} within 8 % of gamma_opt {} (the last retry)",
        r.gamma,
        r.gamma_opt
    );
}
