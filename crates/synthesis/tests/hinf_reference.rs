//! Reference problems for H-infinity synthesis, one source each:
//! - Skogestad & Postlethwaite, *Multivariable Feedback Control* (2nd ed., 2005), Example 2.11
//!   (mixed-sensitivity S/KS design; the book's optimal gamma 1.37; python-control 0.10.2 /
//!   slycot SB10AD on the same augw plant: 1.365925).
//! - `../shared/problems/p1-amb-mixsyn.json` (copy in `reference/`): the seed's analytic AMB
//!   plant (Eq. 2.1-2.2) with mixed-sensitivity weights (python-control `hinfsyn` / SB10AD:
//!   gamma 2.399819).

use synthesis::state_feedback::state_feedback;
use synthesis::{hinfsyn, GeneralizedPlant, HinfOptions, Method, PlantFile};

mod common;
use common::sp_example_2_11;

fn p1() -> GeneralizedPlant {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-amb-mixsyn.json");
    let f: PlantFile = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    f.to_plant().unwrap()
}

/// SB10AD's gammas carry its own bisection tolerance (~1e-4 relative), ours a 1e-4 bracket:
/// they agree to 2e-4 when both are right.
const SB10AD_TOL: f64 = 2e-4;

#[test]
fn sp_2_11_riccati_gamma_and_certificate() {
    let r = hinfsyn(&sp_example_2_11(), &HinfOptions::default()).unwrap();
    assert!(
        (r.gamma_opt / 1.365925 - 1.0).abs() < SB10AD_TOL,
        "S&P Ex. 2.11 Riccati: gamma_opt {} vs SB10AD 1.365925",
        r.gamma_opt
    );
    assert!(
        r.gamma_lower < r.gamma_opt && r.gamma_opt <= r.gamma_lower * (1.0 + 1e-4),
        "S&P Ex. 2.11: bracket [{}, {}] wider than 1e-4",
        r.gamma_lower,
        r.gamma_opt
    );
    // Designed 1 % above the optimum (default); the certificate must hold and be tight.
    assert!(
        r.certificate.norm <= r.gamma * (1.0 + 1e-6) && r.certificate.norm > r.gamma_lower,
        "S&P Ex. 2.11 certificate {:?}",
        r.certificate
    );
    assert!(r.certificate.spectral_abscissa < 0.0);
}

#[test]
fn sp_2_11_lmi_gamma_and_certificate() {
    let r = hinfsyn(
        &sp_example_2_11(),
        &HinfOptions {
            method: Method::Lmi,
            ..Default::default()
        },
    )
    .unwrap();
    // Interior-point accuracy near a singular optimum (X grows without bound as gamma -> 1.3659
    // here): 1e-3 relative.
    assert!(
        (r.gamma_opt / 1.365925 - 1.0).abs() < 1e-3,
        "S&P Ex. 2.11 LMI: gamma_opt {} vs 1.365925",
        r.gamma_opt
    );
    assert!(
        r.certificate.norm <= r.gamma * (1.0 + 1e-6),
        "S&P Ex. 2.11 LMI certificate {:?}",
        r.certificate
    );
}

#[test]
fn sp_2_11_state_feedback_is_no_worse_than_output_feedback() {
    let p = sp_example_2_11();
    let sf = state_feedback(std::slice::from_ref(&p), 0.01, 1e-6).unwrap();
    let of = hinfsyn(&p, &HinfOptions::default()).unwrap();
    // Measuring the whole state can only help: gamma_sf <= gamma_of (up to the SDP accuracy).
    assert!(
        sf.gamma_opt <= of.gamma_opt * (1.0 + 1e-3),
        "S&P Ex. 2.11: state feedback {} vs output feedback {}",
        sf.gamma_opt,
        of.gamma_opt
    );
    assert!(
        sf.certificates[0].norm <= sf.gamma * (1.0 + 1e-6),
        "S&P Ex. 2.11 state-feedback certificate {:?}",
        sf.certificates
    );
}

#[test]
fn p1_riccati_matches_sb10ad() {
    let r = hinfsyn(&p1(), &HinfOptions::default()).unwrap();
    assert!(
        (r.gamma_opt / 2.399819 - 1.0).abs() < SB10AD_TOL,
        "p1 Riccati: gamma_opt {} vs SB10AD 2.399819",
        r.gamma_opt
    );
    assert!(
        r.certificate.norm <= r.gamma * (1.0 + 1e-6) && r.certificate.spectral_abscissa < 0.0,
        "p1 certificate {:?}",
        r.certificate
    );
    assert_eq!(r.controller.order(), 20, "p1: full-order controller");
}

/// Issue 17's check: the LMI optimum on p1 within 1e-4 of the Riccati optimum. Measured
/// (2026-12-23, 2 cores) with the structured interior-point method (`lti::sdp`): LMI
/// 2.399821-2.399828 against Riccati 2.399819 (1e-6 to 4e-6; both OpenBLAS thread settings),
/// 3.2-3.8 s in release for the whole LMI synthesis; with the Schur complement's buffers kept
/// across iterations (session 25) `amb synth hinf --method lmi` on p1 takes 1.95-2.0 s with
/// `OPENBLAS_NUM_THREADS=1` and 2.3-3.0 s with the default threads (gamma_opt 2.399825). With
/// clarabel it was 2.400821 (4.2e-4) in 31-45 s.
#[test]
fn p1_riccati_and_lmi_agree() {
    let p = p1();
    let r = hinfsyn(&p, &HinfOptions::default()).unwrap();
    let l = hinfsyn(
        &p,
        &HinfOptions {
            method: Method::Lmi,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        l.gamma_opt >= r.gamma_lower * (1.0 - 1e-6),
        "p1: LMI {} below the Riccati lower bound {}",
        l.gamma_opt,
        r.gamma_lower
    );
    assert!(
        (r.gamma_opt / l.gamma_opt - 1.0).abs() < 1e-4,
        "p1: Riccati {} vs LMI {} (issue 17: 1e-4 relative)",
        r.gamma_opt,
        l.gamma_opt
    );
    assert!(l.certificate.norm <= l.gamma * (1.0 + 1e-6));
}
