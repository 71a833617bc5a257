//! Issue 16, items 1 and 5 on the rig: the FE model's Ch. 5 intelligent controller designed
//! at the design speed with a W_delta that covers, at every identification speed, the error
//! against the design speed's model (`SpeedStudyResult::anchored_covering_weight`). The same
//! runs, estimator and speeds as the report's stage 8b; and the same design on the identified
//! model, whose one model meets every speed.

use study::intelligent::{design, DesignWeight};
use study::lpv_design::rig_speeds;
use study::nominal::loop_at_speeds;
use study::scheduling_intelligent::{ident_options, ident_speeds, OverSpeedDesign, MODEL};
use study::uncertainty::speeds::run_speed_study;
use study::{DesignModel, RigConfig, Study};

#[test]
fn the_w_delta_over_speed_covers_every_speed_and_its_lti_design_is_stable_on_the_rig_at_every_speed() {
    let study = Study::new(RigConfig::load(None).unwrap());
    let (speeds, opt) = (ident_speeds(&study), ident_options(MODEL));
    let r = run_speed_study(&study, &opt, &speeds, &|| {}).unwrap();
    let anchored = r.anchored_covering_weight(&study, MODEL, &opt).unwrap();
    // Above every speed's sum of bound and model drift at its measured frequencies, to the
    // resolution of the grid the fit is checked on (0.1 dB, as the covering W_delta's in the
    // report's test; measured +0.11 dB).
    assert!(
        anchored.margin_db >= -0.1,
        "anchored W_delta below a speed's sum by {} dB",
        -anchored.margin_db
    );
    // The drift is a norm, so it only adds: the anchored W_delta is above every speed's own
    // bound too (what a schedule's W_delta must cover).
    let mut ev = lti::freq::FrequencyEvaluator::new(anchored.weight()).unwrap();
    for s in &r.slices {
        for (&f, &b) in s.freqs.iter().zip(&s.additive.bound) {
            let w = ev.sigma_max(2.0 * std::f64::consts::PI * f).unwrap();
            assert!(
                w >= b * 10f64.powf(-0.1 / 20.0),
                "{} rpm, {f:.1} Hz: anchored |W_delta| {w:.3e} below the bound {b:.3e}",
                s.rpm
            );
        }
    }
    let d = design(&study, MODEL, &DesignWeight::given(anchored.weight().clone()).unwrap()).unwrap();
    let rig = loop_at_speeds(&study, &d.design.realized.discrete, &rig_speeds(&study)).unwrap();
    for c in &rig {
        // Measured worst |z| 0.99925: stable with a margin far above the rounding-level
        // differences between machines (1e-5 in |z|).
        assert!(
            c.check.spectral_radius < 1.0,
            "{} rpm: rig loop |z| {} (the report claims stability at every speed)",
            c.rpm,
            c.check.spectral_radius
        );
    }
}

#[test]
fn the_identified_models_w_delta_over_speed_gives_an_lti_design_stable_on_the_rig_at_every_speed() {
    let study = Study::new(RigConfig::load(None).unwrap());
    let model = DesignModel::SysId;
    // One model at every speed: the identification at another speed is not redone.
    let at = study.at_speed("speeds", 0.0).unwrap();
    let (here, design) = (
        model.electronics_model_at(&study, &at).unwrap(),
        model.electronics_model(&study).unwrap(),
    );
    assert_eq!(here.a(), design.a(), "the identified model changed with the speed");
    let (speeds, opt) = (ident_speeds(&study), ident_options(model));
    let r = run_speed_study(&study, &opt, &speeds, &|| {}).unwrap();
    let o = OverSpeedDesign::new(&study, model, &r, &opt).unwrap();
    // Above every speed's bound to the check grid's resolution (0.1 dB, as above).
    assert!(
        o.weight.margin_db >= -0.1,
        "below a speed's bound by {} dB",
        -o.weight.margin_db
    );
    // With the design speed's W_delta the SysId design is unstable on the rig at 10 krpm
    // (report section 7); with this one it is stable at every 500 rpm (measured worst |z|
    // 0.99949, 13.97 dB at standstill), a margin far above rounding (1e-5 in |z|).
    for c in &o.rig {
        assert!(
            c.check.spectral_radius < 1.0,
            "SysId, {} rpm: rig loop |z| {} (the report claims stability at every speed)",
            c.rpm,
            c.check.spectral_radius
        );
    }
}
