//! Issue 15 item 4 on the rig: the seed's time-domain route (Fig. 4.4), a non-recurrent RBF
//! network from past inputs and model errors to the model-error signal, with calibrated CIN
//! bounds, beside the FRF route on the same runs.

use study::uncertainty::time_domain::{run_time_domain, TimeDomainOptions, FEEDS_WDELTA};
use study::{DesignModel, RigConfig, Study};

/// 7 runs train the networks, 2 calibrate (5800 scores per channel, enough for 0.999), 3
/// are held out (8700 samples per channel).
const RUNS: usize = 12;

#[test]
fn time_domain_bounds_cover_held_out_runs_and_are_tighter_than_a_constant_band() {
    let s = Study::new(RigConfig::load(None).unwrap());
    let opt = TimeDomainOptions::new(DesignModel::Analytic, RUNS);
    let r = run_time_domain(&s, &opt, &|| {}).unwrap();
    assert_eq!(r.runs, (7, 2, 3), "train / calibrate / held-out runs");
    assert_eq!(r.channels.len(), 4, "one bound per sensor channel");
    // Split conformal calibration on whole runs: coverage >= 0.999 marginally over a fresh
    // run. For independent samples 0.999 less two standard deviations of sampling error
    // over the 34800 pooled held-out samples would be 0.9987; samples within a run are
    // correlated (the effective sample is smaller) and the guarantee is marginal over
    // calibration draws, so the limit is 0.998 (measured 0.9996 at 12 runs, 0.9985-0.9989
    // at 40 on the three design models).
    assert!(r.coverage >= 0.998, "pooled held-out coverage {:.5}", r.coverage);
    for c in &r.channels {
        assert!(c.coverage >= 0.995, "channel {}: coverage {:.5}", c.channel, c.coverage);
        // The raw 0.05 / 0.95 networks cover about 0.9 of fresh samples; calibration widens.
        assert!(
            (0.8..0.97).contains(&c.raw_coverage),
            "channel {}: raw coverage {:.4}",
            c.channel,
            c.raw_coverage
        );
        // The network identifies the error: it explains most of its variance (measured
        // 0.85-0.86) and its interval is narrower than the best constant band that knows
        // the held-out data (measured 0.54-0.76 of it).
        assert!(
            c.explained_variance > 0.5,
            "channel {}: explained variance {:.3}",
            c.channel,
            c.explained_variance
        );
        assert!(
            c.mean_width_um < 0.9 * c.constant_band_um,
            "channel {}: mean width {:.3} um, constant band {:.3} um",
            c.channel,
            c.mean_width_um,
            c.constant_band_um
        );
        assert!(c.error_rms_um.is_finite() && c.error_rms_um > 0.0);
    }
    // The FRF route ran on the same runs and is the one that feeds W_delta.
    assert!((0.0..=1.0).contains(&r.frf.coverage) && r.frf.points > 0);
    assert!(r.frf.seconds > 0.0 && r.seconds > 0.0);
    assert!(r.feeds_wdelta.starts_with("FRF route") && FEEDS_WDELTA == r.feeds_wdelta);
    // The plotted window: the calibrated bounds hold the error on most of it.
    let t = &r.trace;
    assert!(!t.t_s.is_empty() && t.t_s.len() == t.error_um.len());
    let inside = (0..t.t_s.len())
        .filter(|&i| t.lower_um[i] <= t.error_um[i] && t.error_um[i] <= t.upper_um[i])
        .count();
    assert!(inside * 100 >= 95 * t.t_s.len(), "{inside} of {} inside", t.t_s.len());
}

#[test]
fn time_domain_options_are_checked_naming_the_option() {
    let base = TimeDomainOptions::new(DesignModel::Analytic, 12);
    for (opt, field) in [
        (TimeDomainOptions { lags: 0, ..base }, "lags"),
        (TimeDomainOptions { lag_step: 0, ..base }, "lag_step"),
        (TimeDomainOptions { decimation: 0, ..base }, "decimation"),
        (TimeDomainOptions { neurons: 0, ..base }, "neurons"),
        (TimeDomainOptions { coverage: 1.0, ..base }, "coverage"),
        (TimeDomainOptions { coverage: 0.4, ..base }, "coverage"),
        (TimeDomainOptions { runs: 3, ..base }, "runs"),
        (
            TimeDomainOptions {
                max_train_points: 10,
                ..base
            },
            "max_train_points",
        ),
    ] {
        let e = opt.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
    assert!(base.validate().is_ok());
}
