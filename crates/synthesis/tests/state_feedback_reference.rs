//! State-feedback H-infinity against issue 17's reference numbers for the seed plant with
//! the p1 weights (`reference/p1-amb-mixsyn.json`, Omega = 627 rad/s): the optimum 0.75188
//! (Riccati bisection, quoted by the issue), and the two-vertex polytope Omega = 0 and
//! 1047 rad/s, where a general-purpose front end (cvxpy + Clarabel) after hand rescaling
//! certified 0.7622 at the vertices.

use rotor::{AnalyticModel, AnalyticParams};
use synthesis::mixsyn::NominalWeights;
use synthesis::state_feedback::{state_feedback, state_feedback_by, GainRoute};
use synthesis::{certify, GeneralizedPlant, PlantFile};

/// Issue 17: the state-feedback optimum on p1 (Riccati bisection).
const P1_SF_OPTIMUM: f64 = 0.75188;
/// Issue 17: the certified vertex norms a general front end reached on the polytope.
const POLYTOPE_PEER_CERTIFIED: f64 = 0.7622;
/// 10 krpm in rad/s (issue 17's upper vertex).
const OMEGA_MAX: f64 = 1047.0;

fn p1() -> GeneralizedPlant {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-amb-mixsyn.json");
    let f: PlantFile = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    f.to_plant().unwrap()
}

/// The p1 generalized plant rebuilt at another speed: seed Eq. (2.1)-(2.2) with the p1
/// weights (`NominalWeights::p1` reproduces the file at 627 rad/s, `mixsyn_realize.rs`).
fn p1_at(omega: f64) -> GeneralizedPlant {
    let g = AnalyticModel::new(&AnalyticParams::default())
        .unwrap()
        .state_space(omega)
        .unwrap();
    NominalWeights::p1().generalized_plant(&g).unwrap()
}

#[test]
fn p1_single_vertex_reaches_the_riccati_optimum() {
    let sf = state_feedback(&[p1()], 1e-3, 1e-6).unwrap();
    // 1e-3 relative: issue 17's target (one LQR-centred round stops 5e-4 above the optimum,
    // measured; the quoted optimum has 5 digits).
    assert!(
        (sf.gamma_opt / P1_SF_OPTIMUM - 1.0).abs() < 1e-3,
        "issue 17, p1 state feedback: gamma_opt {} vs {P1_SF_OPTIMUM}",
        sf.gamma_opt
    );
    let c = &sf.certificates[0];
    assert!(
        c.norm <= sf.gamma * (1.0 + 1e-6) && c.spectral_abscissa < 0.0,
        "issue 17, p1 state feedback: certificate {c:?} at gamma {}",
        sf.gamma
    );
}

#[test]
fn p1_gain_solve_route_certifies_too() {
    // The fallback when the minimiser's own gain does not certify: a second SDP at
    // gamma_opt (1 + s / 2) with a well-conditioned Y. Forced here so that it stays tested
    // whichever route the default takes on a given machine.
    let sf = state_feedback_by(&[p1()], 1e-3, 1e-6, GainRoute::GainSolve).unwrap();
    assert_eq!(sf.route, GainRoute::GainSolve);
    let c = &sf.certificates[0];
    assert!(
        c.norm <= sf.gamma * (1.0 + 1e-6) && c.spectral_abscissa < 0.0,
        "issue 17, p1 state feedback by the gain solve: certificate {c:?} at gamma {}",
        sf.gamma
    );
}

#[test]
fn polytope_0_to_1047_rad_s_certifies_at_or_below_the_peer() {
    let vertices = [p1_at(0.0), p1_at(OMEGA_MAX)];
    let sf = state_feedback(&vertices, 1e-3, 1e-6).unwrap();
    // 627 rad/s lies inside the polytope, so the common gain cannot beat the frozen optimum
    // there (1e-3: the SDPs' accuracy).
    assert!(
        sf.gamma_opt >= P1_SF_OPTIMUM * (1.0 - 1e-3),
        "issue 17 polytope: gamma_opt {} below the frozen optimum at 627 rad/s",
        sf.gamma_opt
    );
    assert!(
        sf.worst_norm() <= POLYTOPE_PEER_CERTIFIED,
        "issue 17 polytope: certified vertex norms {:?} above the peer's {POLYTOPE_PEER_CERTIFIED}",
        sf.certificates.iter().map(|c| c.norm).collect::<Vec<_>>()
    );
    // One quadratic Lyapunov function for the whole hull: every frozen speed in between is
    // within gamma too (the plant is affine in Omega).
    let gain = lti::StateSpace::gain(sf.k.clone(), lti::TimeDomain::Continuous).unwrap();
    for i in 0..50 {
        let omega = OMEGA_MAX * i as f64 / 49.0;
        let p = p1_at(omega);
        let b = p.blocks();
        let (n, m1, m2, _, _) = b.dims();
        let full = GeneralizedPlant::from_blocks(
            synthesis::plant::Blocks {
                c2: lti::matrix::eye(n),
                d21: lti::Mat::zeros(n, m1),
                d22: lti::Mat::zeros(n, m2),
                ..b
            },
            lti::TimeDomain::Continuous,
        )
        .unwrap();
        let c = certify(&full, &gain, sf.gamma, 1e-6);
        assert!(
            c.is_ok(),
            "issue 17 polytope: frozen speed {omega:.1} rad/s not within gamma {}: {c:?}",
            sf.gamma
        );
    }
}
