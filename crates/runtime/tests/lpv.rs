//! The scheduled controller: at its grid points it is the vertex controller, in between the
//! interpolation of the two neighbours, and outside the range it is clamped and says so.

mod common;
use common::{inputs, random_controller};
use lti::sim::fused_matrix;
use runtime::lpv::LpvController;
use runtime::state_space::{Controller, Dims};

const DIMS: Dims = Dims {
    states: 10,
    inputs: 4,
    outputs: 4,
};

fn lpv(f0: Vec<f64>, f1: Vec<f64>) -> LpvController<f64, Vec<f64>, Vec<f64>> {
    LpvController::new(DIMS, [f0, f1].concat(), (100.0, 300.0), vec![0.0; 14], vec![0.0; 14]).unwrap()
}

fn fixed(f: Vec<f64>) -> Controller<f64, Vec<f64>, Vec<f64>> {
    Controller::new(DIMS, f, None, None, vec![0.0; 14], vec![0.0; 14], vec![0.0; 4]).unwrap()
}

#[test]
fn frozen_schedule_equals_the_interpolated_lti_controller() {
    let f0 = fused_matrix(&random_controller(21, 10, 4, 4, 1e-4));
    let f1 = fused_matrix(&random_controller(22, 10, 4, 4, 1e-4));
    for (p, l) in [(100.0, 0.0), (300.0, 1.0), (150.0, 0.25)] {
        let mix: Vec<f64> = f0.iter().zip(&f1).map(|(a, b)| (1.0 - l) * a + l * b).collect();
        let (mut k, mut r) = (lpv(f0.clone(), f1.clone()), fixed(mix));
        let (mut u1, mut u2) = ([0.0; 4], [0.0; 4]);
        for y in inputs(23, 2000, 4).chunks_exact(4) {
            let s = k.step(y, p, &mut u1);
            assert!(!s.schedule_clamped);
            r.step(y, &mut u2);
            for i in 0..4 {
                // Interpolating the products instead of the matrices: rounding only.
                assert!(
                    (u1[i] - u2[i]).abs() <= 1e-12 * (1.0 + u2[i].abs()),
                    "p {p}: {u1:?} vs {u2:?}"
                );
            }
        }
    }
}

#[test]
fn out_of_range_is_clamped_and_flagged() {
    let f0 = fused_matrix(&random_controller(31, 10, 4, 4, 1e-4));
    let f1 = fused_matrix(&random_controller(32, 10, 4, 4, 1e-4));
    let (mut hi, mut at_max) = (lpv(f0.clone(), f1.clone()), lpv(f0.clone(), f1.clone()));
    let (mut u1, mut u2) = ([0.0; 4], [0.0; 4]);
    for y in inputs(33, 100, 4).chunks_exact(4) {
        assert!(hi.step(y, 1e4, &mut u1).schedule_clamped);
        assert!(!at_max.step(y, 300.0, &mut u2).schedule_clamped);
        assert_eq!(u1, u2, "clamped to the upper vertex");
    }
    assert!(
        lpv(f0.clone(), f1.clone())
            .step(&[0.0; 4], f64::NAN, &mut u1)
            .schedule_clamped
    );
    let e = LpvController::new(
        DIMS,
        [f0.clone(), f1].concat(),
        (1.0, 1.0),
        vec![0.0; 14],
        vec![0.0; 14],
    )
    .unwrap_err();
    assert!(matches!(e, runtime::RuntimeError::Range { .. }), "{e}");
    let e = LpvController::new(
        DIMS,
        [f0.clone(), vec![0.0; 3]].concat(),
        (0.0, 1.0),
        vec![0.0; 14],
        vec![0.0; 14],
    )
    .unwrap_err();
    assert!(matches!(e, runtime::RuntimeError::Length { .. }), "{e}");
}

#[test]
fn a_speed_grid_interpolates_between_neighbours() {
    // Four vertices at 100, 200, 300, 400: p = 250 is halfway between the second and third,
    // p = 300 the third itself, p = 400 the last.
    let f: Vec<Vec<f64>> = (0..4)
        .map(|i| fused_matrix(&random_controller(41 + i, 10, 4, 4, 1e-4)))
        .collect();
    let mix =
        |a: &[f64], b: &[f64], t: f64| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| (1.0 - t) * x + t * y).collect() };
    for (p, want) in [
        (250.0, mix(&f[1], &f[2], 0.5)),
        (300.0, f[2].clone()),
        (400.0, f[3].clone()),
        (125.0, mix(&f[0], &f[1], 0.25)),
    ] {
        let mut k = LpvController::new(DIMS, f.concat(), (100.0, 400.0), vec![0.0; 14], vec![0.0; 14]).unwrap();
        assert_eq!(k.vertices(), 4);
        let mut r = fixed(want);
        let (mut u1, mut u2) = ([0.0; 4], [0.0; 4]);
        for y in inputs(43, 500, 4).chunks_exact(4) {
            assert!(!k.step(y, p, &mut u1).schedule_clamped);
            r.step(y, &mut u2);
            for i in 0..4 {
                // A grid point may land in either neighbouring segment: rounding only.
                assert!(
                    (u1[i] - u2[i]).abs() <= 1e-12 * (1.0 + u2[i].abs()),
                    "p {p}: {u1:?} vs {u2:?}"
                );
            }
        }
    }
    // One fused matrix is not a schedule.
    let e = LpvController::new(DIMS, f[0].clone(), (0.0, 1.0), vec![0.0; 14], vec![0.0; 14]).unwrap_err();
    assert!(matches!(e, runtime::RuntimeError::Length { .. }), "{e}");
}
