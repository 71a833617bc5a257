//! Issue 17 item 7 on the rig: the identification over speed repeated with a speed-scheduled
//! controller in the loop instead of the seed's PID (the updated identification of seed
//! Figs. 6.18-6.21). The plant's response is estimated from the excitation, so the bound
//! from the new loop must still hold (fresh runs, the exact model error), and it is
//! re-estimated from the new runs alone.

use study::controller::ControllerSpec;
use study::experiments::UPDATE_EXCITATION_A;
use study::lpv::LpvPlant;
use study::lpv_design::{LpvDesign, ScheduleDesign};
use study::uncertainty::speeds::{run_speed_study, run_speed_study_in_loop};
use study::uncertainty::{report_options, BoundEstimator, IdentificationLoop};
use study::{DesignModel, RigConfig, Study};
use synthesis::mixsyn::NominalWeights;

#[test]
fn the_bound_over_speed_from_a_scheduled_loop_still_covers_the_exact_error() {
    let s = Study::new(RigConfig::load(None).unwrap());
    let plant = LpvPlant::over_rig_range(&s, DesignModel::Analytic, &NominalWeights::default(), true).unwrap();
    let d = LpvDesign::new(
        &s,
        plant,
        ScheduleDesign::Interpolated { points: 3 },
        &synthesis::HinfOptions::default(),
        2,
    )
    .unwrap();
    let dt = s.config().rig.sample_time_s;
    let lp = IdentificationLoop {
        controller: ControllerSpec::scheduled(&d.controller, dt).unwrap(),
        excitation_a: UPDATE_EXCITATION_A,
    };
    let mut opt = report_options(DesignModel::Analytic);
    opt.estimator = BoundEstimator::LocationScale;
    opt.runs = 24;
    // One order keeps the fits within the suite's budget (the order search is tested on
    // the single-speed study).
    opt.order = Some(6);
    let speeds = [2000.0, 8000.0];
    let updated = run_speed_study_in_loop(&s, &opt, &speeds, &lp, &|| {}).unwrap();
    let first = run_speed_study(&s, &opt, &speeds, &|| {}).unwrap();
    for sl in &updated.slices {
        for (form, b) in [("additive", &sl.additive), ("multiplicative", &sl.multiplicative)] {
            // Measured 1.0 at both speeds, both forms (11 speeds, FE model, 24 runs: 1.0 too).
            let t = b.truth_coverage().unwrap();
            assert!(
                t >= 0.95,
                "{form} at {} rpm, scheduled loop: truth coverage {t}",
                sl.rpm
            );
            assert!(b.bound.iter().all(|v| v.is_finite() && *v > 0.0));
        }
    }
    // Re-estimated from the new runs: the bounds moved (a copy of the PID loop's would be
    // 0 dB apart everywhere).
    let change = updated.bound_change_db(&first).unwrap();
    assert_eq!(change.len(), 2);
    for (rpm, add, mul) in &change {
        assert!(
            add.max > 0.1 && mul.max > 0.1,
            "{rpm} rpm: bound change {add:?} / {mul:?}"
        );
    }
}

/// The full grid on the FE model (release: about 80 s; `cargo test --release -p study --test
/// uncertainty_speeds_loop_rig -- --ignored --nocapture` prints the bound change per speed).
#[test]
#[ignore = "11 speeds x 24 runs x 2 loops; about 80 s in release"]
fn fe_bound_over_0_to_10_krpm_with_the_fe_schedule_in_the_loop() {
    let s = Study::new(RigConfig::load(None).unwrap());
    let plant = LpvPlant::over_rig_range(&s, DesignModel::Fe, &NominalWeights::default(), true).unwrap();
    let d = LpvDesign::new(
        &s,
        plant,
        ScheduleDesign::Interpolated {
            points: study::lpv_design::GRID_POINTS,
        },
        &synthesis::HinfOptions::default(),
        2,
    )
    .unwrap();
    let lp = IdentificationLoop {
        controller: ControllerSpec::scheduled(&d.controller, s.config().rig.sample_time_s).unwrap(),
        excitation_a: UPDATE_EXCITATION_A,
    };
    let mut opt = report_options(DesignModel::Fe);
    opt.estimator = BoundEstimator::LocationScale;
    let speeds: Vec<f64> = (0..=10).map(|k| 1000.0 * k as f64).collect();
    let updated = run_speed_study_in_loop(&s, &opt, &speeds, &lp, &|| {}).unwrap();
    let first = run_speed_study(&s, &opt, &speeds, &|| {}).unwrap();
    for ((rpm, add, mul), (a, b)) in updated
        .bound_change_db(&first)
        .unwrap()
        .iter()
        .zip(updated.slices.iter().zip(&first.slices))
    {
        let over = |x: &study::uncertainty::ErrorBound| study::uncertainty::median_max(&x.bound_over_runs_db()).0;
        println!(
            "{rpm:>6.0} rpm: bound change additive {:.2} / {:.2} dB, multiplicative {:.2} / {:.2} dB (median / max); \
             additive bound over runs (median) {:.2} dB scheduled loop, {:.2} dB PID loop",
            add.median,
            add.max,
            mul.median,
            mul.max,
            over(&a.additive),
            over(&b.additive)
        );
        for (form, x) in [("additive", &a.additive), ("multiplicative", &a.multiplicative)] {
            let t = x.truth_coverage().unwrap();
            assert!(t >= 0.95, "{form} at {rpm} rpm, scheduled loop: truth coverage {t}");
        }
    }
}
