//! f32 against f64 on the rig (issue 18, item 4): the nominal analytic H-infinity
//! controller run by the `runtime` crate in both precisions at 10 krpm for 1e6 samples
//! (100 s), with the rig's residual unbalance. Ignored (about 20 s of run time in the debug
//! profile): `cargo test -p study --test runtime_precision_rig -- --ignored --nocapture`.

use rig::controller::StateSpaceController;
use rig::sim::RunSpec;
use study::experiments::simulator;
use study::nominal::nominal_design;
use study::{DesignModel, RigConfig, Study};

#[test]
#[ignore]
fn f32_controller_tracks_f64_over_1e6_samples_at_10_krpm() {
    let study = Study::new(RigConfig::load(None).unwrap());
    let cfg = study.config();
    let d = nominal_design(&study, DesignModel::Analytic, &Default::default(), None).unwrap();
    let k = &d.realized.discrete;
    let plant = study.plant().unwrap();
    let sim = simulator(cfg, plant).unwrap();
    let mut spec = RunSpec::constant(10_000.0, 1e6 * cfg.rig.sample_time_s);
    spec.unbalance = rig::profile::rig_unbalance(&cfg.fe, &cfg.virtual_rig, plant.mass_kg, 0.0).unwrap();
    let mut k64 = StateSpaceController::<f64>::new(k, cfg.rig.sample_time_s).unwrap();
    let mut k32 = StateSpaceController::<f32>::new(k, cfg.rig.sample_time_s).unwrap();
    let r64 = sim.run(&mut k64, &spec).unwrap();
    let r32 = sim.run(&mut k32, &spec).unwrap();
    assert!(
        r64.stop.is_none() && r32.stop.is_none(),
        "{:?} / {:?}",
        r64.stop,
        r32.stop
    );
    assert_eq!(r64.samples(), 1_000_000);
    let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let diff = |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    let (dy, y) = (diff(&r64.y, &r32.y), max_abs(&r64.y));
    let (du, u) = (diff(&r64.u, &r32.u), max_abs(&r64.u));
    println!(
        "f32 vs f64 over 1e6 samples at 10 krpm: max |dy| {dy:.3e} m of max |y| {y:.3e} m ({:.2e}), \
         max |du| {du:.3e} A of max |u| {u:.3e} A ({:.2e})",
        dy / y,
        du / u
    );
    assert!(r32.y.iter().chain(&r32.u).all(|v| v.is_finite()));
    // No drift: the f32 loop stays within 1 % of the f64 orbit and command over 100 s.
    assert!(
        dy <= 1e-2 * y && du <= 1e-2 * u,
        "f32 drifted: {dy:e} / {y:e}, {du:e} / {u:e}"
    );
}
