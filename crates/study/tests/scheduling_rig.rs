//! Conventional gain scheduling over speed on the rig (issue 17 item 6): LTI H-infinity
//! controllers designed at 0, 1, ..., 10 krpm on the FE design plant and interpolated,
//! against the single FE controller designed at 6 krpm, on the rig's sampled loop and on a
//! fast run-up. The numbers asserted were measured (release build, this rig config) and are
//! asserted with margin.

use study::controller::ControllerSpec;
use study::lpv::LpvPlant;
use study::lpv_design::{LpvDesign, ScheduleDesign, GRID_POINTS};
use study::nominal::{loop_over_speed, nominal_design, worst_peak, worst_radius};
use study::ramps::ramp_runs;
use study::{DesignModel, RigConfig, Study};
use synthesis::mixsyn::NominalWeights;

#[test]
fn the_gain_scheduled_fe_controller_holds_over_speed_where_the_lti_one_does_not() {
    let study = Study::new(RigConfig::load(None).unwrap());
    let weights = NominalWeights::default();
    let plant = LpvPlant::over_rig_range(&study, DesignModel::Fe, &weights, true).unwrap();
    let opts = synthesis::HinfOptions::default();
    let d = LpvDesign::new(
        &study,
        plant,
        ScheduleDesign::Interpolated { points: GRID_POINTS },
        &opts,
        6,
    )
    .unwrap();
    // Stable on the rig's sampled loop at every 500 rpm, grid points and half-way between
    // (measured: worst |z| 0.99959, sensitivity peaks 12.6-15.6 dB, zone C-D).
    let (radius, stable) = worst_radius(&d.rig);
    assert!(
        stable && d.rig.len() == 21,
        "gain-scheduled FE on the rig: worst |z| {radius}"
    );
    let (rpm, peak) = worst_peak(&d.rig).unwrap();
    assert!(
        peak < 17.0,
        "gain-scheduled FE: worst sensitivity peak {peak:.1} dB at {rpm} rpm"
    );
    // What runs (interpolated Tustin vertices) against the discretised interpolation:
    // measured 3.2e-5 relative.
    assert!(
        d.discretisation_error < 1e-3,
        "discretisation error {}",
        d.discretisation_error
    );
    // Each grid controller holds on its own plant.
    assert!(d
        .certificates
        .iter()
        .all(|c| c.norm <= d.controller.gamma * (1.0 + 1e-6)));
    // The FE controller designed at 6 krpm alone is unstable on the rig at other speeds
    // (measured: 10 of 11 test speeds, |z| up to 1.0037).
    let lti = nominal_design(&study, DesignModel::Fe, &weights, None).unwrap();
    let (lti_radius, lti_stable) = worst_radius(&loop_over_speed(&study, &lti.realized.discrete).unwrap());
    assert!(
        !lti_stable && lti_radius > 1.0,
        "LTI FE controller: worst |z| {lti_radius}"
    );
    // The run-up 0 -> 10 krpm in 0.5 s without test mass: the schedule levitates throughout
    // (measured peak 65 um, zone A), the LTI controller touches down (measured 58 times).
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("k_gs.json");
    std::fs::write(&path, serde_json::to_string(&d.controller).unwrap()).unwrap();
    let dt = study.config().rig.sample_time_s;
    let controllers = vec![
        (
            "gain-scheduled".to_string(),
            ControllerSpec::from_file(&path, dt).unwrap(),
        ),
        (
            "LTI at 6 krpm".to_string(),
            ControllerSpec::StateSpace(Box::new(lti.realized.discrete.clone())),
        ),
    ];
    let runs = ramp_runs(&study, &controllers, &[0.5], &[0.0]).unwrap();
    assert!(
        runs[0].held() && runs[0].peak_radius_m < 150e-6,
        "gain-scheduled FE on a 0.5 s run-up: {:?}",
        runs[0]
    );
    assert!(!runs[1].held(), "LTI FE on a 0.5 s run-up: {:?}", runs[1]);
}
