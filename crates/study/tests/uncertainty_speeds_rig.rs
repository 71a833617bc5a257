//! Issue 15 item 5 on the rig: the CIN over (frequency, speed), its slices and the W_delta
//! per speed, and the design speed's slice against the single-speed study on the same runs.

use study::uncertainty::report_options;
use study::uncertainty::speeds::{run_speed_study, SpeedStudyResult};
use study::{DesignModel, RigConfig, Study};

mod common;
use common::check_weight;

/// Runs per speed: 18 train (11 calibrate: 999 scores of one speed's 94-96 frequencies; 7
/// fit the location and train the networks), 6 are held out.
const RUNS: usize = 24;

fn speed_study() -> SpeedStudyResult {
    let s = Study::new(RigConfig::load(None).unwrap());
    let mut opt = report_options(DesignModel::Analytic);
    opt.runs = RUNS;
    // One order keeps the fits within the suite's budget; the order search is the
    // single-speed study's (tests/uncertainty_rig.rs).
    opt.order = Some(6);
    run_speed_study(&s, &opt, &[2000.0, 6000.0, 10_000.0], &|| {}).unwrap()
}

#[test]
fn the_surface_covers_fresh_runs_and_the_exact_error_at_every_speed_and_its_w_delta_overbounds_each_slice() {
    let r = speed_study();
    for (form, pick) in [
        (
            "additive",
            (|s| &s.additive) as fn(&study::uncertainty::speeds::SpeedSlice) -> &_,
        ),
        ("multiplicative", |s| &s.multiplicative),
    ] {
        for s in &r.slices {
            let b = pick(s);
            // Each speed its own calibration: as the location-scale surface's limit below.
            assert!(
                b.coverage >= 0.995,
                "{form} at {} rpm: held-out coverage {}",
                s.rpm,
                b.coverage
            );
            // The exact error at this speed (the rig's linearisation there against the design
            // model there) is inside the bound.
            let c = b.truth_coverage().unwrap();
            assert!(
                c >= 0.99,
                "{form} at {} rpm: covers the exact error at {c} of the grid",
                s.rpm
            );
            // W_delta: stable, minimum phase, above the slice on the check grid.
            check_weight(b, &s.freqs, &format!("{form} {} rpm", s.rpm));
        }
    }
    // The design speed's slice against the single-speed study on the same runs: the median
    // over the grid within 2 dB (measured 0.47 / 0.17 dB, additive / multiplicative, with 40
    // runs per speed over 11 speeds, the largest gap 6.2 / 2.8 dB, where the 2-D network's
    // spread differs from the single-speed one's: reported, not asserted).
    let a = r.agreement.expect("6000 rpm is on the grid");
    assert!(r.single.is_some());
    for (form, g) in [("additive", a.additive_db), ("multiplicative", a.multiplicative_db)] {
        assert!(
            g.median <= 2.0,
            "{form}: design slice {} dB (median) from the single-speed bound",
            g.median
        );
    }
}

/// Runs per speed for the location-scale surface: 18 train (11 calibrate: 999 scores of one
/// speed's 94-96 frequencies; 7 fit), 6 are held out.
const LS_RUNS: usize = 24;

#[test]
fn the_location_scale_surface_is_calibrated_per_speed_tight_and_its_design_slice_is_the_single_speed_bound() {
    let s = Study::new(RigConfig::load(None).unwrap());
    let mut opt = report_options(DesignModel::Analytic);
    opt.runs = LS_RUNS;
    opt.estimator = study::uncertainty::BoundEstimator::LocationScale;
    opt.order = Some(6);
    let r = run_speed_study(&s, &opt, &[2000.0, 6000.0, 10_000.0], &|| {}).unwrap();
    for sl in &r.slices {
        for (form, b) in [("additive", &sl.additive), ("multiplicative", &sl.multiplicative)] {
            let what = format!("location-scale {form} at {} rpm", sl.rpm);
            // Each speed its own calibration: conformal coverage >= 0.999 in expectation over
            // calibration draws; one calibration set of 999+ scores has a realised coverage
            // with an sd of ~0.001 (and the held-out 6 x 95 points add sqrt(0.001 / 570) =
            // 0.0013), so the limit is 0.999 less about two of the combined sd.
            assert!(b.coverage >= 0.995, "{what}: held-out coverage {}", b.coverage);
            let c = b.truth_coverage().unwrap();
            assert!(c >= 0.99, "{what}: covers the exact error at {c} of the grid");
            // Tight: the bound's median excess over the largest held-out run (measured
            // 0.4-0.6 dB with 40 runs; the CIN surface 0.55-2.2 dB).
            let (median, _) = study::uncertainty::median_max(&b.bound_over_runs_db());
            assert!(
                median <= 2.0,
                "{what}: bound {median} dB (median) over the largest held-out run"
            );
            check_weight(b, &sl.freqs, &what);
        }
    }
    // One W_delta for the whole range (the LPV plant's): above every speed's bound at its
    // measured frequencies, evaluated here independently of the fit's own check. 0.1 dB: the
    // fit is checked on a grid 40 times finer than the measured one, read between measured
    // points log-log, so at a measured point it can sit a hair under (measured: 0.05 dB above
    // on the FE model's six speeds).
    let cover = r.covering_weight(true, &opt).unwrap();
    let w = cover.weight();
    let poles = lti::analysis::poles(w).unwrap();
    assert!(poles.iter().all(|z| z.re < 0.0), "covering W_delta unstable: {poles:?}");
    let mut ev = lti::freq::FrequencyEvaluator::new(w).unwrap();
    for sl in &r.slices {
        for (f, b) in sl.freqs.iter().zip(&sl.multiplicative.bound) {
            let m = ev.sigma_max(2.0 * std::f64::consts::PI * f).unwrap();
            assert!(
                20.0 * (m / b).log10() >= -0.1,
                "covering W_delta {m} under the {} rpm bound {b} at {f} Hz",
                sl.rpm
            );
        }
    }
    assert!(cover.margin_db >= -0.1, "covering margin {} dB", cover.margin_db);
    let share: f64 = cover.envelope_share.iter().map(|s| s.1).sum();
    assert!((share - 1.0).abs() < 1e-9, "envelope shares sum to {share}");
    // The design speed's slice is the single-speed study on the same runs (the same
    // estimator, the same calibration runs): equal up to rounding.
    let a = r.agreement.expect("6000 rpm is on the grid");
    for (form, g) in [("additive", a.additive_db), ("multiplicative", a.multiplicative_db)] {
        assert!(
            g.max <= 1e-6,
            "{form}: design slice {} dB from the single-speed bound",
            g.max
        );
    }
}
