//! Actuator, amplifier and PID checks (issue 4 tests that do not need the simulator):
//! linearisation reproduces the seed's ks = -96.5e3 N/m and ki = 29.9 N/A; force symmetry;
//! coil currents never negative; amplifier step response; PID sign convention; and the seed's
//! PID stabilises the (linear, discretised) analytic plant at 6 krpm.

use proptest::prelude::*;
use rig::actuator::{Amplifier, Electromagnet};
use rig::controller::{DecentralizedPid, DiscreteController, PidGains};

fn seed_magnet() -> Electromagnet {
    Electromagnet::from_linearisation(-96.5e3, 29.9, 5e-4, 1.5).unwrap()
}

#[test]
fn linearisation_reproduces_seed_constants() {
    let m = seed_magnet();
    let (ks, ki) = m.linearisation();
    assert!((ks + 96.5e3).abs() < 1e-9 * 96.5e3 && (ki - 29.9).abs() < 1e-12 * 29.9, "closed form: ks {ks}, ki {ki}");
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
fn amplifier_first_order_step() {
    let dt = 1e-5;
    let mut a = Amplifier::new(1000.0, 5.0, dt).unwrap();
    let mut t = 0.0;
    for _ in 0..100 {
        a.step(1.0);
        t += dt;
    }
    let exact = 1.0 - (-2.0 * std::f64::consts::PI * 1000.0 * t).exp();
    assert!((a.current() - exact).abs() < 1e-12, "amplifier step: {} vs {exact}", a.current());
    let mut s = Amplifier::new(1000.0, 2.0, dt).unwrap();
    for _ in 0..100_000 {
        s.step(50.0);
    }
    assert!((s.current() - 2.0).abs() < 1e-9, "saturation at the limit");
}

#[test]
fn pid_sign_convention_and_gains() {
    let mut pid = DecentralizedPid::new(PidGains { derivative_filter_s: 0.0, ..PidGains::seed() }, 4, 1e-4).unwrap();
    let mut u = [0.0; 4];
    pid.step(&[1e-6, 0.0, 0.0, 0.0], 0.0, &mut u);
    // First sample of a 1 um step: P = 3e-5 * -145 * 1, I = 3e-5 * -120 * 1e-4, D = 3e-5 * -0.3 * 1e4.
    let want = 3e-5 * (-145.0 - 120.0 * 1e-4 - 0.3 * 1e4);
    assert!((u[0] - want).abs() < 1e-15, "PID first sample {} vs {want}", u[0]);
    assert!(u[0] < 0.0 && u[1] == 0.0, "positive displacement -> restoring (negative) current, channels independent");
}

#[test]
fn seed_pid_stabilises_the_analytic_plant_at_6krpm() {
    // Linear check of the loop the rig will close: the analytic plant discretised (ZOH,
    // 0.1 ms) in closed loop with the seed's PID; an initial offset of 10 um must decay.
    let g = rotor::AnalyticModel::new(&rotor::AnalyticParams::default()).unwrap().state_space(627.0).unwrap();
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
    assert!(peak_late < 1e-7, "seed PID on the analytic plant: displacement after 1.5 s {peak_late:e} m (from 1e-5)");
}
