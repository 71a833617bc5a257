//! Conventional gain scheduling (`synthesis::schedule`) on Skogestad & Postlethwaite's
//! Example 2.11 (*Multivariable Feedback Control*, 2nd ed., 2005) with `A` depending on the
//! parameter: each grid vertex is the LTI Riccati controller of its own plant (the move to
//! common state coordinates is a similarity, so the transfer function is unchanged), the
//! scheduled loop is checked at frozen points in between, and what the method cannot take is
//! a typed error.

use lti::freq::freqresp;
use lti::{Mat, TimeDomain};
use synthesis::lpv::{certify_frozen, ScheduleMethod};
use synthesis::plant::Blocks;
use synthesis::schedule::interpolated_hinf;
use synthesis::{hinfsyn, GeneralizedPlant, HinfOptions, Method, SynthesisError};

mod common;
use common::sp_example_2_11;

/// `A(p) = A0 - 0.3 p I` with the couplings into state 0 scaled by `1 + 63 p`: enough that
/// the state balancing of `hinfsyn` differs between the ends of the range.
fn at(p0: &GeneralizedPlant, p: f64) -> GeneralizedPlant {
    let b = p0.blocks();
    let n = b.a.nrows();
    let a = Mat::from_fn(n, n, |i, j| match (i, j) {
        _ if i == j => b.a[(i, j)] - 0.3 * p,
        (0, _) => b.a[(i, j)] * (1.0 + 63.0 * p),
        _ => b.a[(i, j)],
    });
    GeneralizedPlant::from_blocks(Blocks { a, ..b }, TimeDomain::Continuous).unwrap()
}

#[test]
fn grid_vertices_are_the_lti_controllers_and_the_schedule_is_checked_in_between() {
    let p0 = sp_example_2_11();
    let grid: Vec<GeneralizedPlant> = (0..5).map(|i| at(&p0, i as f64 / 4.0)).collect();
    let r = interpolated_hinf(&grid, "p", [0.0, 1.0], &HinfOptions::default()).unwrap();
    assert_eq!(r.controller.method, ScheduleMethod::Interpolated);
    assert_eq!(r.controller.vertices.len(), 5);
    let w = lti::freq::logspace(-3.0, 3.0, 40);
    for (i, (plant, k)) in grid.iter().zip(&r.controller.vertices).enumerate() {
        let lti_k = hinfsyn(plant, &HinfOptions::default()).unwrap().controller;
        let (a, b) = (freqresp(k, &w).unwrap(), freqresp(&lti_k, &w).unwrap());
        for (fa, fb) in a.iter().zip(&b) {
            // A power-of-two similarity: the same transfer function to rounding (1e-9
            // relative leaves room for the conditioning of (jw I - A)).
            let (x, y) = (fa[(0, 0)], fb[(0, 0)]);
            assert!(
                (x - y).norm() <= 1e-9 * y.norm().max(1e-300),
                "S&P Ex. 2.11 grid vertex {i}: {x} vs the LTI controller's {y}"
            );
        }
        assert!(r.certificates[i].norm <= r.controller.gamma * (1.0 + 1e-6));
    }
    // In between, nothing is guaranteed. Measured on this family: every frozen loop is stable
    // and at most 6.5 % above the largest grid gamma (at p = 0.025, where row 0 of A grows
    // fastest relative to itself); with the grid controllers left in their own balanced
    // coordinates the same check gives 673 times gamma, so this bound tests the coordinates.
    let frozen = certify_frozen(&[grid[0].clone(), grid[4].clone()], &r.controller, 41).unwrap();
    for f in &frozen {
        assert!(
            f.certificate.spectral_abscissa < 0.0 && f.certificate.norm <= 1.10 * r.controller.gamma,
            "S&P Ex. 2.11 schedule at p = {}: {:?} (gamma {})",
            f.p,
            f.certificate,
            r.controller.gamma
        );
    }
}

#[test]
fn what_the_grid_cannot_take_is_a_typed_error() {
    let p0 = sp_example_2_11();
    let e = interpolated_hinf(std::slice::from_ref(&p0), "p", [0.0, 1.0], &HinfOptions::default()).unwrap_err();
    assert!(matches!(e, SynthesisError::InvalidArgument { .. }), "{e}");
    let lmi = HinfOptions {
        method: Method::Lmi,
        ..Default::default()
    };
    let e = interpolated_hinf(&[p0.clone(), p0.clone()], "p", [0.0, 1.0], &lmi).unwrap_err();
    assert!(e.to_string().contains("Riccati"), "{e}");
}
