//! Output saturation and anti-windup on a saturated step response: a PI controller
//! `x+ = x + e dt`, `u = ki x + kp e` (one state) driven by a constant error far beyond what
//! the command limit allows, then by the opposite error.

use runtime::pid::{PidChannel, PidParams};
use runtime::state_space::{Controller, Dims};
use runtime::StepStatus;

const DT: f64 = 1e-4;
const KP: f64 = 0.5;
const KI: f64 = 50.0;
const LIMIT: f64 = 1.0;

/// `[[C, D], [A, B]]` of the PI, column-major.
fn pi_fused() -> Vec<f64> {
    vec![KI, 1.0, KP, DT]
}

fn pi(antiwindup: Option<Vec<f64>>) -> Controller<f64, Vec<f64>, Vec<f64>> {
    let dims = Dims {
        states: 1,
        inputs: 1,
        outputs: 1,
    };
    Controller::new(
        dims,
        pi_fused(),
        antiwindup,
        Some((vec![-LIMIT], vec![LIMIT])),
        vec![0.0; 2],
        vec![0.0; 2],
        vec![0.0; 1],
    )
    .unwrap()
}

/// 2000 steps at `e = 10` (saturates), then `e = -1`: the steps until the command leaves the
/// upper limit, and the largest state seen.
fn run(k: &mut Controller<f64, Vec<f64>, Vec<f64>>) -> (usize, f64, Vec<f64>) {
    let mut u = [0.0];
    let mut xmax = 0.0f64;
    let mut us = Vec::new();
    for _ in 0..2000 {
        let s: StepStatus = k.step(&[10.0], &mut u);
        assert!(s.saturated, "e = 10 must saturate");
        us.push(u[0]);
        xmax = xmax.max(k.state()[0]);
    }
    let mut recovery = usize::MAX;
    for i in 0..20_000 {
        k.step(&[-1.0], &mut u);
        us.push(u[0]);
        if u[0] < LIMIT && recovery == usize::MAX {
            recovery = i;
        }
    }
    (recovery, xmax, us)
}

#[test]
fn commands_stay_within_limits_and_anti_windup_stops_the_integrator() {
    let (slow, xmax_wound, us) = run(&mut pi(None));
    assert!(us.iter().all(|u| u.abs() <= LIMIT), "a command beyond the limit");
    // Without anti-windup the integrator winds up: 2000 steps of 10 * dt = 2.0.
    assert!((xmax_wound - 2.0).abs() < 1e-9, "wound-up state {xmax_wound}");
    // Observer-form anti-windup with L = 1 / ki: while saturated the state is pulled to
    // where ki x + kp e equals the limit, about (1 - 5) / 50 < 0.
    let (fast, xmax_aw, us) = run(&mut pi(Some(vec![1.0 / KI])));
    assert!(us.iter().all(|u| u.abs() <= LIMIT));
    assert!(xmax_aw < 0.05, "anti-windup state {xmax_aw}");
    // Recovery after the error reverses: with the wound-up state it takes until x drops from
    // 2.0 to (1 + 0.5) / 50 (about 1970 steps); with anti-windup at once.
    assert!(
        slow > 1500 && fast < 5,
        "recovery without / with anti-windup: {slow} / {fast} steps"
    );
}

#[test]
fn wide_limits_leave_the_linear_controller_unchanged() {
    let dims = Dims {
        states: 1,
        inputs: 1,
        outputs: 1,
    };
    let mut free = Controller::new(dims, pi_fused(), None, None, vec![0.0; 2], vec![0.0; 2], vec![0.0]).unwrap();
    let mut wide = Controller::new(
        dims,
        pi_fused(),
        Some(vec![1.0 / KI]),
        Some((vec![-1e9], vec![1e9])),
        vec![0.0; 2],
        vec![0.0; 2],
        vec![0.0],
    )
    .unwrap();
    let (mut a, mut b) = ([0.0], [0.0]);
    for i in 0..5000 {
        let e = (i as f64 * 0.01).sin();
        let s = wide.step(&[e], &mut b);
        free.step(&[e], &mut a);
        assert!(!s.saturated);
        assert_eq!(a, b, "unsaturated steps must be the linear controller's");
    }
}

#[test]
fn pid_holds_its_integral_while_saturated() {
    let p = PidParams {
        kp: -145.0,
        ki: -120.0,
        kd: -0.3,
        total_gain: 3e-5,
        derivative_filter_s: 1.0 / (2.0 * std::f64::consts::PI * 2000.0),
        dt: DT,
        error_scale: 1e6,
    };
    let mut free = PidChannel::<f64>::new(&p, None).unwrap();
    let mut held = PidChannel::<f64>::new(&p, Some((-2.0, 2.0))).unwrap();
    // 1 mm displacement: the proportional term alone asks for -4.35 A, beyond -2 A.
    for _ in 0..1000 {
        let (u, s) = held.step(1e-3);
        assert!(s.saturated && u == -2.0, "u {u}");
        free.step(1e-3);
    }
    // Back to zero error (50 steps, the derivative filter's 80 us transient gone): the free
    // PID still carries 1000 steps of integral (3e-5 * -120 * 100 um s = -0.36 A), the held
    // one none.
    let (mut uf, mut uh) = (0.0, 0.0);
    for _ in 0..50 {
        uf = free.step(0.0).0;
        uh = held.step(0.0).0;
    }
    assert!((uf + 0.36).abs() < 1e-6, "free PID integral term {uf}");
    assert!(uh.abs() < 0.02 * uf.abs(), "held {uh} vs free {uf}");
    // Bad limits are typed errors.
    assert!(PidChannel::<f64>::new(&p, Some((1.0, -1.0))).is_err());
}
