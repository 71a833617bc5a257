//! Issue 15 on the rig: the calibrated CIN bound of the model error against fresh runs and
//! against the exact model error (known in simulation), and the W_delta fitted to it.

use study::uncertainty::{analyse, frf_quality, measure, median_max, report_options, StudyOptions, REPORT_RUNS};
use study::{ControllerSpec, DesignModel, RigConfig, Study};

mod common;
use common::{bounds_after, check_weight, two_sd};

fn study() -> Study {
    Study::new(RigConfig::load(None).unwrap())
}

/// The W_delta targets: mean <= 2 dB and max <= 6 dB over the bound; `what` names it.
fn assert_weight_meets_targets(b: &study::uncertainty::ErrorBound, what: &str) {
    assert!(
        b.fit.meets_target && b.fit.mean_excess_db <= 2.0 && b.fit.max_excess_db <= 6.0,
        "{what}: W_delta order {} excess {:.2} / {:.2} dB",
        b.fit.weight.order(),
        b.fit.mean_excess_db,
        b.fit.max_excess_db
    );
}

#[test]
fn the_calibrated_bound_covers_fresh_runs_and_the_exact_error_and_w_delta_overbounds_it() {
    let s = study();
    let m = measure(&s, &ControllerSpec::SeedPid, REPORT_RUNS, &|| {}).unwrap();
    let r = analyse(&s, &m, &report_options(DesignModel::Analytic)).unwrap();
    assert!(r.calibrated, "40 runs give enough calibration samples for 0.999");
    let held = (REPORT_RUNS - r.train_runs) * r.freqs.len();
    for (form, b) in [("additive", &r.additive), ("multiplicative", &r.multiplicative)] {
        // Held-out coverage at least 0.999 less two standard deviations of sampling error.
        assert!(
            b.coverage >= 0.999 - two_sd(0.999, held),
            "{form}: held-out coverage {}",
            b.coverage
        );
        // The exact model error (rig linearisation vs the sampled design model) is inside
        // the bound at every grid frequency (measured: smallest margin 0.3-0.7 dB).
        assert_eq!(
            b.truth_coverage(),
            Some(1.0),
            "{form}: margins {:?}",
            b.truth_margin_db()
        );
        // Tightness: the target is a median excess over the largest held-out run of
        // <= 2 dB (measured 0.6-1.0 dB with 10 held-out runs). Its max <= 4 dB is the 400-run
        // test's (below): the largest of 10 runs is about their 0.9 quantile, so a 0.999 bound
        // sits several dB above it somewhere (measured 8.5-11.5 dB; the point-split CIN
        // this replaced, 14.8-15.1 dB).
        let (median, max) = median_max(&b.bound_over_runs_db());
        assert!(
            median <= 2.0,
            "{form}: bound over runs median {median:.2} dB (max {max:.2})"
        );
        check_weight(b, &r.freqs, form);
        // W_delta: the target, mean <= 2 dB and max <= 6 dB at the lowest order that
        // meets it (the search goes up to order 16 additive, 24 multiplicative). Measured:
        // additive order 12, 1.58 / 5.30 dB; multiplicative order 16, 1.10 / 5.63 dB.
        eprintln!(
            "{form}: W_delta order {}, excess {:.2} / {:.2} dB",
            b.fit.weight.order(),
            b.fit.mean_excess_db,
            b.fit.max_excess_db
        );
        assert_weight_meets_targets(b, form);
    }
    // The FE and SysId models' W_delta on the same runs (Table 4.1's other rows), both forms.
    // Measured: FE additive order 11, 1.70 / 5.67 dB, multiplicative order 18, 1.47 / 5.48 dB;
    // SysId additive order 14, 1.90 / 5.95 dB, multiplicative order 24, 1.97 / 5.80 dB (up to
    // order 16 both multiplicative fits missed: 2.06 / 8.63 and 2.64 / 7.58 dB).
    for model in [DesignModel::Fe, DesignModel::SysId] {
        let r = analyse(&s, &m, &report_options(model)).unwrap();
        for (form, b) in [("additive", &r.additive), ("multiplicative", &r.multiplicative)] {
            assert_weight_meets_targets(b, &format!("{model:?} {form}"));
        }
    }
    // The FRF estimate the bound is trained on: small bias against the exact response where
    // the loop is not at the harmonics (measured median bias below 2 % of |G|).
    let q = frf_quality(&s, &m).unwrap();
    let (bias, _) = median_max(&q.iter().map(|p| p.bias).collect::<Vec<_>>());
    let (spread, _) = median_max(&q.iter().map(|p| p.spread).collect::<Vec<_>>());
    eprintln!("FRF estimate: median bias {bias:.4}, median spread {spread:.4} (relative to sigma_max G)");
    assert!(bias < 0.05 && spread < 0.2, "FRF bias {bias}, spread {spread}");
}

/// The 400-run check (release: about 40 s on 2 cores), every design model. 300
/// training runs (210 fit the location and train the CIN, 90 calibrate: 7 Mondrian bands at
/// 0.999), then the largest of 400 fresh runs per frequency. Measured: coverage 0.99904-0.99949;
/// bound over the largest fresh run median 0.08-0.60 dB, max analytic 1.88 / 1.77 dB, FE 2.12 /
/// 2.34 dB, SysId 3.57 / 2.60 dB (additive / multiplicative). With 400 runs in all (the
/// same 300 training, 100 fresh) the max was 3.21 / 2.34, 3.08 / 4.08 and 3.69 / 3.61 dB: the
/// largest of 100 runs is about their 0.99 quantile, so a 0.999 bound sits further above it.
/// With 100 training runs (2 bands) and 400 fresh, FE multiplicative reached 4.84 dB and
/// SysId 4.02 / 4.00 dB.
#[test]
#[ignore = "700 identification runs; run with --release -- --ignored"]
fn four_hundred_fresh_runs() {
    const TRAIN: usize = 300;
    const FRESH: usize = 400;
    let s = study();
    let m = measure(&s, &ControllerSpec::SeedPid, TRAIN + FRESH, &|| {}).unwrap();
    let mut misses = Vec::new();
    for model in [DesignModel::Analytic, DesignModel::Fe, DesignModel::SysId] {
        let opt = StudyOptions {
            runs: TRAIN + FRESH,
            ..report_options(model)
        };
        for (form, b) in bounds_after(&s, &m, &opt, TRAIN) {
            let (median, max) = median_max(&b.bound_over_runs_db());
            let bands = b.model.calibration().map_or(0, |c| c.bands.len());
            eprintln!(
                "{model:?} {form}: coverage {:.5}, bound over the largest of {FRESH} fresh runs median {median:.2} dB \
                 max {max:.2} dB, {bands} bands, truth coverage {:?}, W_delta order {} excess {:.2} / {:.2} dB",
                b.coverage,
                b.truth_coverage(),
                b.fit.weight.order(),
                b.fit.mean_excess_db,
                b.fit.max_excess_db
            );
            if b.coverage < 0.999 - two_sd(0.999, FRESH * m.freqs.len()) {
                misses.push(format!("{model:?} {form}: coverage {}", b.coverage));
            }
            if !(median <= 2.0 && max <= 4.0) {
                misses.push(format!("{model:?} {form}: bound over runs {median:.2} / {max:.2} dB"));
            }
            if b.truth_coverage() != Some(1.0) {
                misses.push(format!("{model:?} {form}: truth coverage {:?}", b.truth_coverage()));
            }
        }
    }
    assert!(misses.is_empty(), "issue 15 targets missed: {}", misses.join("; "));
}
