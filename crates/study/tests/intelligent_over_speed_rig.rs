//! Issue 16, items 1 and 5 on the rig: the Ch. 5 intelligent controllers designed at the
//! design speed with a W_delta that covers, at every identification speed, the error against
//! the design speed's model (`SpeedStudyResult::anchored_covering_weight`), on the FE model
//! and on the identified model (whose one model meets every speed). The same runs, estimator
//! and speeds as the report's stage 8b, made once for both models. The report's test
//! (`amb/tests/cli_report.rs`) asserts the report's claims on these designs (stable on the rig
//! everywhere, the W_delta's margin, the sweeps); this file adds the checks the report does
//! not print, and is ignored in the default suite (about 60 s in a debug build):
//! `cargo test --release -p study --test intelligent_over_speed_rig -- --ignored`.

use study::scheduling_intelligent::{ident_options, ident_speeds, OverSpeedDesign, OVER_SPEED_MODELS};
use study::uncertainty::speeds::run_speed_study_models;
use study::uncertainty::IdentificationLoop;
use study::{DesignModel, RigConfig, Study};

#[test]
fn the_identified_model_is_one_model_at_every_speed() {
    let study = Study::new(RigConfig::load(None).unwrap());
    // The identification at another speed is not redone.
    let at = study.at_speed("speeds", 0.0).unwrap();
    let sysid = DesignModel::SysId;
    let (here, design) = (
        sysid.electronics_model_at(&study, &at).unwrap(),
        sysid.electronics_model(&study).unwrap(),
    );
    assert_eq!(here.a(), design.a(), "the identified model changed with the speed");
}

#[test]
#[ignore = "an identification over speed and two designs; about 60 s in a debug build"]
fn the_w_delta_over_speed_covers_every_speed_and_its_lti_designs_are_stable_on_the_rig_at_every_speed() {
    let study = Study::new(RigConfig::load(None).unwrap());
    let opts: Vec<_> = OVER_SPEED_MODELS.iter().map(|&m| ident_options(m)).collect();
    let rs = run_speed_study_models(
        &study,
        &opts,
        &ident_speeds(&study),
        &IdentificationLoop::seed(),
        &|| {},
    )
    .unwrap();
    for ((model, r), opt) in OVER_SPEED_MODELS.into_iter().zip(&rs).zip(&opts) {
        let o = OverSpeedDesign::new(&study, model, r, opt).unwrap();
        // Above every speed's sum of bound and model drift (zero for SysId) at its measured
        // frequencies, to the resolution of the grid the fit is checked on (0.1 dB, as the
        // covering W_delta's in the report's test; measured +0.11 dB FE, +0.01 dB SysId).
        assert!(
            o.weight.margin_db >= -0.1,
            "{model:?}: W_delta over speed below a speed's sum by {} dB",
            -o.weight.margin_db
        );
        // The drift is a norm, so it only adds: the W_delta is above every speed's own bound
        // too (what a schedule's W_delta must cover).
        let mut ev = lti::freq::FrequencyEvaluator::new(o.weight.weight()).unwrap();
        for s in &r.slices {
            for (&f, &b) in s.freqs.iter().zip(&s.additive.bound) {
                let w = ev.sigma_max(2.0 * std::f64::consts::PI * f).unwrap();
                assert!(
                    w >= b * 10f64.powf(-0.1 / 20.0),
                    "{model:?}, {} rpm, {f:.1} Hz: |W_delta| {w:.3e} below the bound {b:.3e}",
                    s.rpm
                );
            }
        }
        // With the design speed's W_delta both designs are unstable on the rig at some
        // speeds (report sections 7 and 8b); with this one they are stable at every 500 rpm
        // (measured worst |z| 0.99925 FE, 0.99949 SysId), a margin far above the
        // rounding-level differences between machines (1e-5 in |z|).
        for c in &o.rig {
            assert!(
                c.check.spectral_radius < 1.0,
                "{model:?}, {} rpm: rig loop |z| {} (the report claims stability at every speed)",
                c.rpm,
                c.check.spectral_radius
            );
        }
    }
}
