//! Issue 16, item 1 on the rig: the intelligent (CIN-weighted) H-infinity controller on the
//! analytic model, its robust-stability check on the design model, the exact model error
//! against its W_delta, and the sampled rig loop over speed.

use study::intelligent::{design, robust_first, DesignWeight, IntelligentSummary, ROBUST_FIRST_GAMMA};
use study::uncertainty::{report_options, run_study};
use study::{DesignModel, RigConfig, Study};

#[test]
fn the_analytic_intelligent_controller_is_certified_and_checked_against_the_exact_error() {
    let study = Study::new(RigConfig::load(None).unwrap());
    let r = run_study(&study, &report_options(DesignModel::Analytic), &|| {}).unwrap();
    let d = design(&study, DesignModel::Analytic, &DesignWeight::from_bound(&r.additive)).unwrap();
    let s = IntelligentSummary::from(&d);
    // The certificate (independent of the synthesis) holds; the robust-stability channel is
    // one block of the certified closed loop, so its norm cannot exceed the whole one (1e-6:
    // the certificate's own tolerance).
    assert!(
        s.certified_norm <= s.gamma * (1.0 + 1e-6),
        "certificate: {} > gamma {}",
        s.certified_norm,
        s.gamma
    );
    assert!(
        s.robust_stability.norm <= s.certified_norm * (1.0 + 1e-6) && s.robust_stability.norm > 0.0,
        "||W_delta K S|| {} must be a sub-block of the certified norm {}",
        s.robust_stability.norm,
        s.certified_norm
    );
    assert_eq!(s.robust_stability.holds, s.robust_stability.norm < 1.0);
    // Asking (almost) no performance cannot make the problem harder: the floor is at most the
    // design's optimum (1e-3: the width of the bisection brackets, 1e-4 each, with room).
    assert!(
        s.robust_stability.floor > 0.0 && s.robust_stability.floor <= s.gamma_opt * (1.0 + 1e-3),
        "small-gain floor {} above the design's gamma_opt {}",
        s.robust_stability.floor,
        s.gamma_opt
    );
    // W_delta is fitted over the measured band to a bound that covers the exact error there
    // (uncertainty_rig.rs): measured 100 % of the dense grid inside |W_delta| in the band;
    // 95 % leaves room for a narrow peak between the measured frequencies.
    assert!(
        s.truth.covered_in_band >= 0.95,
        "exact error inside W_delta at only {:.1}% of 5 Hz-1 kHz (worst {:.1} dB at {:.1} Hz)",
        100.0 * s.truth.covered_in_band,
        s.truth.worst_margin_in_band_db,
        s.truth.worst_in_band_hz
    );
    assert!(s.truth.worst_margin_db.is_finite() && s.truth.points == study::intelligent::TRUTH_POINTS);
    // Measured: stable on the rig at all 11 test speeds, largest |z| 0.9993 (a margin of 7e-4,
    // far above rounding; worst sensitivity peak 12.7 dB on main at 62a8f4c, zone C; 10.8 dB
    // when this test was written).
    assert!(
        s.stable_on_rig,
        "the analytic intelligent controller destabilises the rig: {:?}",
        s.rig_loop_over_speed
            .iter()
            .map(|c| (c.rpm, c.check.spectral_radius))
            .collect::<Vec<_>>()
    );
    // The robust-first design exists exactly when the floor allows it, and then meets the
    // small-gain condition (measured on this model: floor 1.35, none exists).
    match robust_first(&study, DesignModel::Analytic, &DesignWeight::from_bound(&r.additive)).unwrap() {
        None => assert!(s.robust_stability.floor > ROBUST_FIRST_GAMMA),
        Some(rf) => {
            assert!(s.robust_stability.floor <= ROBUST_FIRST_GAMMA);
            assert!(
                rf.robust_stability.holds && rf.wp_scale <= 1.0,
                "{:?}",
                rf.robust_stability
            );
        }
    }
    let json = serde_json::to_value(&s).unwrap();
    for key in [
        "gamma",
        "robust_stability",
        "truth",
        "stable_on_rig",
        "worst_zone",
        "uncertainty",
    ] {
        assert!(json.get(key).is_some(), "summary JSON lacks {key}");
    }
}

/// Issue 16 item 5 with the location-scale bound (issue 15, `--estimator location-scale`):
/// W_delta fitted to a bound that follows the bending-mode peaks gives the analytic
/// intelligent controller zone B at every test speed. Measured: worst output-sensitivity
/// peak 10.0 dB, largest |z| 0.9994, gamma 1.68 (the CIN-bound design: 12.7 dB, zone C).
#[test]
fn with_the_location_scale_bound_the_analytic_intelligent_controller_meets_the_sensitivity_target() {
    let study = Study::new(RigConfig::load(None).unwrap());
    let opt = study::uncertainty::StudyOptions {
        estimator: study::uncertainty::BoundEstimator::LocationScale,
        ..report_options(DesignModel::Analytic)
    };
    let r = run_study(&study, &opt, &|| {}).unwrap();
    let s = IntelligentSummary::from(
        &design(&study, DesignModel::Analytic, &DesignWeight::from_bound(&r.additive)).unwrap(),
    );
    assert!(s.stable_on_rig, "unstable on the rig somewhere");
    let worst = s.worst_sensitivity_db.unwrap();
    assert!(
        worst <= 12.0,
        "worst sensitivity peak {worst:.2} dB at {:?} rpm (target 12 dB, ISO 14839-3 zone A/B)",
        s.worst_sensitivity_rpm
    );
}
