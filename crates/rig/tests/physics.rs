//! Actuator, amplifier and PID checks (issue 4 tests that do not need the simulator):
//! linearisation reproduces the seed's ks = -96.5e3 N/m and ki = 29.9 N/A; force symmetry;
//! coil currents never negative; unbalance force m e Omega^2; ISO 21940 residual unbalance;
//! speed profiles; PID sign convention and state-space form; and the seed's PID stabilises
//! the (linear, discretised) analytic plant at 6 krpm.

use proptest::prelude::*;
use rig::actuator::Electromagnet;
use rig::controller::{DecentralizedPid, DiscreteController, PidGains};
use rig::profile::{residual_unbalance, SpeedProfile, Unbalance};

fn seed_magnet() -> Electromagnet {
    Electromagnet::from_linearisation(-96.5e3, 29.9, 5e-4, 1.5).unwrap()
}

#[test]
fn linearisation_reproduces_seed_constants() {
    let m = seed_magnet();
    let (ks, ki) = m.linearisation();
    assert!(
        (ks + 96.5e3).abs() < 1e-9 * 96.5e3 && (ki - 29.9).abs() < 1e-12 * 29.9,
        "closed form: ks {ks}, ki {ki}"
    );
    // Central differences of the nonlinear force law (step 1e-9 m / 1e-6 A: truncation
    // error ~ h^2 f''' / 6, below 1e-6 relative here).
    let (hx, hi) = (1e-9, 1e-6);
    let dfdx = (m.force(hx, 0.0) - m.force(-hx, 0.0)) / (2.0 * hx);
    let dfdi = (m.force(0.0, hi) - m.force(0.0, -hi)) / (2.0 * hi);
    assert!((-dfdx - (-96.5e3)).abs() < 1e-6 * 96.5e3, "df/dx = {dfdx}");
    assert!((dfdi - 29.9).abs() < 1e-6 * 29.9, "df/di = {dfdi}");
}

proptest! {
    #[test]
    fn force_is_odd_and_currents_nonnegative(x in -4e-4f64..4e-4, i in -10.0f64..10.0) {
        let m = seed_magnet();
        let f1 = m.force(x, i);
        let f2 = m.force(-x, -i);
        prop_assert!((f1 + f2).abs() <= 1e-9 * f1.abs().max(1.0), "f(-x,-i) = -f(x,i)");
        let (c1, c2) = m.coil_currents(i);
        prop_assert!(c1 >= 0.0 && c2 >= 0.0 && c1 <= m.max_coil_a && c2 <= m.max_coil_a);
    }
}

#[test]
fn pid_state_space_equals_its_stepping() {
    // The linear loop analysis uses DecentralizedPid::state_space; it must be the same
    // controller as the stepped one (same sequence to rounding).
    let mut pid = DecentralizedPid::new(PidGains::seed(), 4, 1e-4).unwrap();
    let k = pid.state_space().unwrap();
    let mut st = lti::sim::DiscreteStepper::new(&k).unwrap();
    let mut rng = lti::rng::Xorshift64::new(3);
    let (mut u1, mut u2) = ([0.0; 4], [0.0; 4]);
    for _ in 0..500 {
        let y: Vec<f64> = (0..4).map(|_| 1e-5 * rng.normal()).collect();
        pid.step(&y, 0.0, &mut u1);
        st.step(&y, &mut u2);
        for c in 0..4 {
            assert!(
                (u1[c] - u2[c]).abs() <= 1e-12 * u1[c].abs().max(1e-3),
                "PID channel {c}: {} vs {}",
                u1[c],
                u2[c]
            );
        }
    }
}

#[test]
fn unbalance_force_is_m_e_omega_squared() {
    // Constant speed: |f| = m e Omega^2 along the mass's angle; with angular acceleration the
    // tangential term m e alpha is added at right angles.
    let ub = Unbalance::test_mass(1, 1.0, 0.02, 0.3);
    let w = rotor::rpm_to_rad_s(6000.0);
    let (fx, fy) = ub.force(1.1, w, 0.0);
    let me = 1e-3 * 0.02;
    assert!(
        ((fx * fx + fy * fy).sqrt() - me * w * w).abs() < 1e-12 * me * w * w,
        "|f| = m e Omega^2"
    );
    assert!(
        (fy.atan2(fx) - 1.4).abs() < 1e-12,
        "direction = rotor angle + mass angle"
    );
    let (gx, gy) = ub.force(1.1, 0.0, 50.0);
    assert!(
        ((gx * gx + gy * gy).sqrt() - me * 50.0).abs() < 1e-15 && (gx * fx + gy * fy).abs() < 1e-12,
        "tangential term m e alpha, perpendicular"
    );
}

#[test]
fn residual_unbalance_follows_iso_21940_grade() {
    // ISO 21940-11: U = m G / Omega; G2.5 for 1.5455 kg at 10 krpm is 3.69 g mm in total.
    let ub = residual_unbalance(1.5455, 2.5, 10000.0, 2, 1);
    let total: f64 = ub.iter().map(|u| u.me_kg_m).sum();
    let want = 1.5455 * 2.5e-3 / rotor::rpm_to_rad_s(10000.0);
    assert!(
        (total - want).abs() < 1e-15 && (want * 1e6 - 3.69).abs() < 0.01,
        "U = {total:e} kg m"
    );
    assert_eq!(
        ub,
        residual_unbalance(1.5455, 2.5, 10000.0, 2, 1),
        "same seed, same phases"
    );
}

#[test]
fn speed_profile_interpolates_and_validates() {
    let p = SpeedProfile::Table(vec![(0.0, 0.0), (1.0, 6000.0), (2.0, 6000.0), (3.0, 3000.0)]);
    assert!(p.validate(10000.0).is_ok());
    for (t, want) in [(-1.0, 0.0), (0.5, 3000.0), (1.5, 6000.0), (2.5, 4500.0), (9.0, 3000.0)] {
        assert!((p.rpm(t) - want).abs() < 1e-9, "rpm({t}) = {} vs {want}", p.rpm(t));
    }
    assert_eq!(p.range(), (0.0, 6000.0));
    assert!(
        matches!(p.validate(5000.0), Err(rig::RigError::InvalidParameter { .. })),
        "speed above the range is a typed error"
    );
    assert!(
        SpeedProfile::Table(vec![(0.0, 1.0), (0.0, 2.0)]).validate(1e4).is_err(),
        "times must increase"
    );
}

#[test]
fn pid_sign_convention_and_gains() {
    let mut pid = DecentralizedPid::new(
        PidGains {
            derivative_filter_s: 0.0,
            ..PidGains::seed()
        },
        4,
        1e-4,
    )
    .unwrap();
    let mut u = [0.0; 4];
    pid.step(&[1e-6, 0.0, 0.0, 0.0], 0.0, &mut u);
    // First sample of a 1 um step: P = 3e-5 * -145 * 1, I = 3e-5 * -120 * 1e-4, D = 3e-5 * -0.3 * 1e4.
    let want = 3e-5 * (-145.0 - 120.0 * 1e-4 - 0.3 * 1e4);
    assert!((u[0] - want).abs() < 1e-15, "PID first sample {} vs {want}", u[0]);
    assert!(
        u[0] < 0.0 && u[1] == 0.0,
        "positive displacement -> restoring (negative) current, channels independent"
    );
}

#[test]
fn seed_pid_stabilises_the_analytic_plant_at_6krpm() {
    // Linear check of the loop the rig will close: the analytic plant discretised (ZOH,
    // 0.1 ms) in closed loop with the seed's PID; an initial offset of 10 um must decay.
    let g = rotor::AnalyticModel::new(&rotor::AnalyticParams::default())
        .unwrap()
        .state_space(627.0)
        .unwrap();
    let gd = lti::discretize::c2d(&g, 1e-4, lti::discretize::Discretization::Zoh).unwrap();
    let mut plant = lti::sim::DiscreteStepper::new(&gd).unwrap();
    plant.set_state(&[1e-5, -1e-5, 5e-6, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    let mut pid = DecentralizedPid::new(PidGains::seed(), 4, 1e-4).unwrap();
    let (mut y, mut u) = ([0.0; 4], [0.0; 4]);
    let mut peak_late = 0.0f64;
    for k in 0..20_000 {
        plant.step(&u, &mut y);
        pid.step(&y, 627.0, &mut u);
        if k > 15_000 {
            peak_late = y.iter().fold(peak_late, |m, v| m.max(v.abs()));
        }
    }
    assert!(
        peak_late < 1e-7,
        "seed PID on the analytic plant: displacement after 1.5 s {peak_late:e} m (from 1e-5)"
    );
}
