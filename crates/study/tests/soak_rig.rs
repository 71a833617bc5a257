//! Soak run (issue 19 item 5): the rig as configured (embedded `rigs/mbrotor.toml`, residual
//! unbalance) at 10 krpm for 600 s simulated (6e6 control samples) under the seed's PID.
//! No drift (mean and RMS of every sensor in the second 10 s against the last 10 s), no
//! non-finite value, no touchdown, and memory flat: the log is allocated once for the whole
//! run (its capacity is its length) and the process's peak memory stays within the log plus a
//! fixed allowance. Ignored (15 s in release once built; measured 2026-12-20: means within
//! 1.4 nm, RMS within 0.04 %, peak memory 3.5 MB above the 412 MB log):
//! `cargo test --release -p study --test soak_rig -- --ignored --nocapture`.

use rig::profile::SpeedProfile;
use study::controller::ControllerSpec;
use study::experiments::{run_once, RunRequest};
use study::{RigConfig, Study};

/// Peak resident memory of this process (kB, Linux `VmHWM`).
fn peak_rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

#[test]
#[ignore]
fn rig_at_10_krpm_for_600_s_does_not_drift_and_stays_finite_in_flat_memory() {
    let study = Study::new(RigConfig::load(None).unwrap());
    let cfg = study.config();
    let before_kb = peak_rss_kb();
    let req = RunRequest {
        profile: SpeedProfile::Constant(10_000.0),
        duration_s: 600.0,
        test_mass_g: 0.0,
        excitation_a: 0.0,
        stream: 0,
    };
    let (run, _, summary) = run_once(cfg, study.plant().unwrap(), &ControllerSpec::SeedPid, &req).unwrap();
    let n = run.samples();
    assert!(run.stop.is_none(), "stopped: {:?}", summary.stopped);
    assert_eq!(n, 6_000_000);
    assert!(run.touchdowns.is_empty(), "touchdowns: {:?}", summary.touchdowns);
    assert!(run.y.iter().chain(&run.u).chain(&run.rpm).all(|v| v.is_finite()));
    // Drift: windows of 10 s (whole revolutions at 10 krpm) after the start transient and
    // at the end. The orbit's RMS is ~3 um (unbalance, runout, noise); a drift of 0.1 um in the
    // mean or 2 % in the RMS over 590 s would be a leak in the integrators or the plant.
    let ns = run.sensors;
    let window = 100_000;
    let stats = |from: usize, s: usize| {
        let v: Vec<f64> = (from..from + window).map(|k| run.y[k * ns + s]).collect();
        let mean = v.iter().sum::<f64>() / window as f64;
        let rms = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / window as f64).sqrt();
        (mean, rms)
    };
    for s in 0..ns {
        let (m0, r0) = stats(window, s);
        let (m1, r1) = stats(n - window, s);
        println!("sensor {s}: mean {m0:.4e} -> {m1:.4e} m, RMS {r0:.4e} -> {r1:.4e} m");
        assert!((m1 - m0).abs() < 1e-7, "sensor {s}: mean drifted {m0:e} -> {m1:e} m");
        assert!(
            (r1 / r0 - 1.0).abs() < 0.02,
            "sensor {s}: RMS drifted {r0:e} -> {r1:e} m"
        );
    }
    // Memory: the log vectors were sized once for the run and never grew.
    assert_eq!(run.y.capacity(), run.y.len());
    assert_eq!(run.u.capacity(), run.u.len());
    let log_kb = ((run.y.len() + run.u.len() + run.rpm.len()) * 8 / 1024) as u64;
    if let (Some(b), Some(a)) = (before_kb, peak_rss_kb()) {
        println!("peak memory {b} kB before, {a} kB after; the log holds {log_kb} kB");
        // The log plus 64 MB for the plant's discretisations, the controller and the summary
        // (3.5 MB measured): a per-sample allocation kept alive would take far more.
        assert!(
            a <= b + log_kb + 64 * 1024,
            "peak memory grew beyond the log: {b} -> {a} kB"
        );
    }
}
