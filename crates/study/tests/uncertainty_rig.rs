//! Issue 15 on the rig: the calibrated CIN bound of the model error against fresh runs and
//! against the exact model error (known in simulation), and the W_delta fitted to it.

use study::uncertainty::{analyse, frf_quality, measure, median_max, report_options, REPORT_RUNS};
use study::{ControllerSpec, DesignModel, RigConfig, Study};

mod common;
use common::{check_weight, two_sd};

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

/// The 400-run check (release: about 20 s on 2 cores). 300 training runs: 210 fit
/// the location and train the CIN, 90 calibrate (7 Mondrian bands at 0.999). Measured:
/// coverage 0.99894 / 0.99904, bound over the largest of 100 held-out runs median 0.29 /
/// 0.25 dB, max 3.56 / 2.34 dB (additive / multiplicative; the FE model 3.59 / 4.08 dB and
/// the SysId model 4.23 / 4.15 dB, not asserted here).
#[test]
#[ignore = "400 identification runs; run with --release -- --ignored"]
fn four_hundred_fresh_runs() {
    let s = study();
    let m = measure(&s, &ControllerSpec::SeedPid, 400, &|| {}).unwrap();
    let mut opt = report_options(DesignModel::Analytic);
    opt.runs = 400;
    let r = analyse(&s, &m, &opt).unwrap();
    let held = (400 - r.train_runs) * r.freqs.len();
    let mut misses = Vec::new();
    for (form, b) in [("additive", &r.additive), ("multiplicative", &r.multiplicative)] {
        let (median, max) = median_max(&b.bound_over_runs_db());
        let bands = b.model.calibration().map_or(0, |c| c.bands.len());
        eprintln!(
            "{form}: coverage {:.5}, bound over the largest of {} held-out runs median {median:.2} dB max {max:.2} \
             dB, {bands} bands, truth coverage {:?}, W_delta order {} excess {:.2} / {:.2} dB",
            b.coverage,
            400 - r.train_runs,
            b.truth_coverage(),
            b.fit.weight.order(),
            b.fit.mean_excess_db,
            b.fit.max_excess_db
        );
        if b.coverage < 0.999 - two_sd(0.999, held) {
            misses.push(format!("{form}: coverage {}", b.coverage));
        }
        if !(median <= 2.0 && max <= 4.0) {
            misses.push(format!("{form}: bound over runs {median:.2} / {max:.2} dB"));
        }
    }
    assert!(misses.is_empty(), "issue 15 targets missed: {}", misses.join("; "));
}
