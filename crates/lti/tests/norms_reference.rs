//! H-infinity and H2 norms: closed forms and agreement with dense frequency sweeps.
//! Closed forms: first order 1/(s+a) has H-inf norm 1/a at w = 0 and H2 norm 1/sqrt(2a);
//! second order wn^2/(s^2 + 2 z wn s + wn^2) peaks at 1/(2 z sqrt(1 - z^2)) at
//! w = wn sqrt(1 - 2 z^2) for z < 1/sqrt(2) (Franklin, Powell & Emami-Naeini, Sec. 6.1).

mod common;
use common::{dense_peak, random_stable, Rng};
use lti::discretize::{c2d, Discretization};
use lti::norms::{h2_norm, hinf_norm, linf_norm};
use lti::weights::{second_order_lowpass, tf};
use lti::{LtiError, TimeDomain};

#[test]
fn first_order_closed_form() {
    let g = tf(&[1.0], &[1.0, 4.0], TimeDomain::Continuous).unwrap();
    let pk = hinf_norm(&g).unwrap();
    assert!((pk.norm - 0.25).abs() < 1e-12, "1/(s+4): H-inf {} vs 0.25", pk.norm);
    assert!(pk.peak_rad_s.abs() < 1e-9);
    let h2 = h2_norm(&g).unwrap();
    assert!((h2 - 1.0 / 8f64.sqrt()).abs() < 1e-13, "1/(s+4): H2 {h2} vs 1/sqrt(8)");
}

#[test]
fn second_order_resonance_closed_form() {
    for &(wn, z) in &[(10.0, 0.05), (350.0, 0.2), (1.0, 0.5), (2000.0, 0.01)] {
        let g = second_order_lowpass(1.0, wn, z).unwrap();
        let pk = hinf_norm(&g).unwrap();
        let want = 1.0 / (2.0 * z * (1.0 - z * z).sqrt());
        let wpk = wn * (1.0 - 2.0 * z * z).sqrt();
        // 2e-9: HINF_TOL = 1e-9 bounds the relative gap between the returned lower bound
        // and the true peak by 2e-9.
        assert!(
            (pk.norm - want).abs() <= 2e-9 * want,
            "second order wn={wn} z={z}: {} vs {want}",
            pk.norm
        );
        // The peak is flat: a relative norm error e allows a frequency error ~ sqrt(e).
        assert!(
            (pk.peak_rad_s - wpk).abs() <= 1e-3 * wpk,
            "peak frequency {} vs {wpk}",
            pk.peak_rad_s
        );
    }
}

#[test]
fn random_systems_agree_with_dense_sweep() {
    let mut rng = Rng::new(42);
    let mut checks = 0;
    for case in 0..30 {
        let n = 1 + case % 12;
        let (m, p) = (1 + case % 3, 1 + case % 4);
        let g = random_stable(&mut rng, n, m, p, case % 2 == 0);
        let pk = hinf_norm(&g).unwrap();
        let (sweep, wsweep) = dense_peak(&g, -3.0, 3.0, 3000);
        // The sweep is a lower bound; the algorithm's answer is within 2e-9 above the peak.
        // Issue 2 asks for agreement to 1e-6 relative.
        assert!(
            (pk.norm - sweep).abs() <= 1e-6 * pk.norm,
            "case {case} (n={n}): B&S {} vs sweep {} at {wsweep}",
            pk.norm,
            sweep
        );
        assert!(
            sweep <= pk.norm * (1.0 + 1e-8),
            "case {case}: sweep above the computed norm"
        );
        checks += pk.hamiltonian_checks;
    }
    // The refined start leaves about one Hamiltonian check per system (measured: 36 checks
    // for 30 systems); more than two on average would mean the start regressed.
    eprintln!("Hamiltonian checks for 30 systems: {checks}");
    assert!(checks <= 60, "{checks} Hamiltonian checks for 30 systems");
}

#[test]
fn discrete_norm_matches_sweep_and_continuous_limit() {
    let mut rng = Rng::new(7);
    for case in 0..10 {
        let g = random_stable(&mut rng, 2 + case % 5, 2, 2, true);
        let t = 0.05;
        let gd = c2d(&g, t, Discretization::Zoh).unwrap();
        let pk = hinf_norm(&gd).unwrap();
        let nyq = std::f64::consts::PI / t;
        let (sweep, _) = dense_peak(&gd, -4.0, nyq.log10() - 1e-9, 4000);
        assert!(
            (pk.norm - sweep).abs() <= 1e-6 * pk.norm,
            "discrete case {case}: {} vs sweep {sweep}",
            pk.norm
        );
        assert!(pk.peak_rad_s <= nyq * (1.0 + 1e-12));
    }
}

#[test]
fn h2_discrete_matches_impulse_response_energy() {
    let mut rng = Rng::new(9);
    let g = random_stable(&mut rng, 4, 2, 3, true);
    let gd = c2d(&g, 0.1, Discretization::Zoh).unwrap();
    let h2 = h2_norm(&gd).unwrap();
    // sum_k ||h[k]||_F^2 with h[0] = D, h[k] = C A^(k-1) B
    let mut e = gd.d().norm_l2().powi(2);
    let mut ak = gd.b().clone();
    for _ in 0..20000 {
        e += (gd.c() * &ak).norm_l2().powi(2);
        ak = gd.a() * &ak;
    }
    assert!(
        (h2 - e.sqrt()).abs() < 1e-10 * h2,
        "discrete H2 {h2} vs impulse energy {}",
        e.sqrt()
    );
}

#[test]
fn unstable_and_bad_inputs_are_typed_errors() {
    let g = tf(&[1.0], &[1.0, -1.0], TimeDomain::Continuous).unwrap();
    assert!(matches!(hinf_norm(&g), Err(LtiError::NotStable { .. })));
    assert!(matches!(h2_norm(&g), Err(LtiError::NotStable { .. })));
    // L-infinity of an unstable system without axis poles is fine: 1/|jw - 1| peaks at 1.
    assert!((linf_norm(&g).unwrap().norm - 1.0).abs() < 1e-9);
    let d = tf(&[1.0, 0.0], &[1.0, 1.0], TimeDomain::Continuous).unwrap();
    assert!(matches!(h2_norm(&d), Err(LtiError::InvalidArgument { .. })));
}
