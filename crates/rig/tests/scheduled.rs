//! The speed-scheduled controller in the rig's loop: with both vertices the same controller
//! it is that controller at every speed (the interpolation is exact up to rounding), and a
//! speed outside its range is clamped and counted, never extrapolated.

use lti::{Mat, StateSpace, TimeDomain};
use rig::controller::{DiscreteController, ScheduledController, StateSpaceController};

const DT: f64 = 1e-4;

fn k(seed: f64) -> StateSpace {
    let a = Mat::from_fn(3, 3, |i, j| if i == j { 0.5 } else { 0.05 * seed * (i + 2 * j) as f64 });
    let b = Mat::from_fn(3, 4, |i, j| 0.1 * (i + j) as f64);
    let c = Mat::from_fn(4, 3, |i, j| 0.2 * (i as f64 - j as f64));
    let d = Mat::from_fn(4, 4, |i, j| if i == j { -0.3 } else { 0.01 });
    StateSpace::new(a, b, c, d, TimeDomain::Discrete(DT)).unwrap()
}

#[test]
fn equal_vertices_give_the_lti_controller_and_out_of_range_is_counted() {
    let k0 = k(1.0);
    let mut s = ScheduledController::new(&[&k0, &k0], (0.0, 1047.0), DT).unwrap();
    let mut l = StateSpaceController::<f64>::new(&k0, DT).unwrap();
    let (mut u1, mut u2) = ([0.0; 4], [0.0; 4]);
    for i in 0..10_000 {
        let y = [(i as f64 * 0.01).sin(), 0.2, -0.1, (i as f64 * 0.003).cos()];
        let speed = -50.0 + 0.11 * i as f64; // -50 .. 1050 rad/s: leaves the range at both ends
        s.step(&y, speed, &mut u1);
        l.step(&y, speed, &mut u2);
        for j in 0..4 {
            assert!((u1[j] - u2[j]).abs() <= 1e-12 * (1.0 + u2[j].abs()), "{u1:?} vs {u2:?}");
        }
    }
    // -50..0 and 1047..1050 rad/s: 455 + 28 samples.
    assert!(
        s.clamped_samples() > 400 && s.clamped_samples() < 600,
        "{}",
        s.clamped_samples()
    );
    // Vertices of different sizes are refused.
    let small = StateSpace::new(
        Mat::zeros(1, 1),
        Mat::zeros(1, 4),
        Mat::zeros(4, 1),
        Mat::zeros(4, 4),
        TimeDomain::Discrete(DT),
    )
    .unwrap();
    assert!(ScheduledController::new(&[&k0, &small], (0.0, 1.0), DT).is_err());
    assert!(ScheduledController::new(&[&k0, &k(2.0)], (1.0, 1.0), DT).is_err());
}
