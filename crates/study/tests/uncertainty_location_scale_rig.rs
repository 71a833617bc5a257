//! Issue 15 items 1 and 3 on the rig with the location-scale bound (`--estimator
//! location-scale`): coverage of fresh runs, tightness against the largest of them, the exact
//! error inside, and W_delta within the 2 / 6 dB excess target.

use study::uncertainty::{analyse, measure, median_max, report_options, BoundEstimator, StudyOptions, REPORT_RUNS};
use study::{ControllerSpec, DesignModel, RigConfig, Study};

mod common;
use common::{bounds_after, check_weight, two_sd};

fn options(runs: usize) -> StudyOptions {
    StudyOptions {
        runs,
        estimator: BoundEstimator::LocationScale,
        ..report_options(DesignModel::Analytic)
    }
}

#[test]
fn location_scale_bound_covers_fresh_runs_tightly_and_its_w_delta_meets_the_excess_target() {
    let s = Study::new(RigConfig::load(None).unwrap());
    let m = measure(&s, &ControllerSpec::SeedPid, REPORT_RUNS, &|| {}).unwrap();
    let r = analyse(&s, &m, &options(REPORT_RUNS)).unwrap();
    let held = (REPORT_RUNS - r.train_runs) * r.freqs.len();
    for (form, b) in [("additive", &r.additive), ("multiplicative", &r.multiplicative)] {
        assert!(
            b.coverage >= 0.999 - two_sd(0.999, held),
            "{form}: held-out coverage {}",
            b.coverage
        );
        assert_eq!(
            b.truth_coverage(),
            Some(1.0),
            "{form}: the exact error is inside everywhere"
        );
        // Against the largest of the 10 held-out runs (measured median 0.61-0.62 dB, max
        // 6.0-7.2 dB; the CIN on the same runs: max about 15 dB). The 4 dB is against
        // the largest of 400 fresh runs: the ignored test below.
        let (median, max) = median_max(&b.bound_over_runs_db());
        assert!(
            median <= 2.0 && max <= 10.0,
            "{form}: bound over runs {median:.2} / {max:.2} dB"
        );
        check_weight(b, &r.freqs, form);
    }
    // W_delta at the lowest order meeting 2 / 6 dB, both forms (the search goes up to order
    // 16). Measured: additive order 11, 1.25 / 4.45 dB; multiplicative order 14, 1.55 / 5.57
    // dB (up to order 12 the multiplicative fit missed at 2.03 / 7.96 dB).
    for (form, f) in [("additive", &r.additive.fit), ("multiplicative", &r.multiplicative.fit)] {
        eprintln!(
            "{form}: W_delta order {}, excess {:.2} / {:.2} dB",
            f.weight.order(),
            f.mean_excess_db,
            f.max_excess_db
        );
        assert!(
            f.meets_target && f.mean_excess_db <= 2.0 && f.max_excess_db <= 6.0,
            "{form} W_delta order {} excess {:.2} / {:.2} dB",
            f.weight.order(),
            f.mean_excess_db,
            f.max_excess_db
        );
    }
}

/// The check: trained on 30 runs (19 fit, 11 calibrate), against the largest of 400
/// fresh runs per frequency (release: about 90 s on 2 cores). Measured: additive median 0.18
/// / max 3.38 dB, coverage 0.9988; multiplicative 0.14 / 3.91 dB, 0.9986.
#[test]
#[ignore = "430 identification runs; run with --release -- --ignored"]
fn location_scale_bound_against_four_hundred_fresh_runs() {
    let s = Study::new(RigConfig::load(None).unwrap());
    let m = measure(&s, &ControllerSpec::SeedPid, 430, &|| {}).unwrap();
    let opt = options(430);
    let mut misses = Vec::new();
    for (form, b) in bounds_after(&s, &m, &opt, 30) {
        let (median, max) = median_max(&b.bound_over_runs_db());
        eprintln!(
            "{form}: coverage {:.5}, bound over the largest of 400 fresh runs median {median:.2} dB max {max:.2} dB, \
             truth coverage {:?}, W_delta order {} excess {:.2} / {:.2} dB",
            b.coverage,
            b.truth_coverage(),
            b.fit.weight.order(),
            b.fit.mean_excess_db,
            b.fit.max_excess_db
        );
        // The realised coverage of one calibration set (1034 scores) has a standard deviation
        // of about 0.001 around its >= 0.999 expectation; two of those below is the limit.
        if b.coverage < 0.997 {
            misses.push(format!("{form}: coverage {}", b.coverage));
        }
        if !(median <= 2.0 && max <= 4.0) {
            misses.push(format!("{form}: bound over runs {median:.2} / {max:.2} dB"));
        }
    }
    assert!(misses.is_empty(), "issue 15 targets missed: {}", misses.join("; "));
}
