//! Issue 18 item 3: `amb uncertainty identify` on logs of the identification experiment
//! (CSV and MAT) gives the frequency responses the virtual rig's own runs give, and bad logs
//! are refused naming the file.

use std::path::{Path, PathBuf};
use study::experiments::{identification_run, REPEATED_RUN_STREAM};
use study::logs::read_log;
use study::uncertainty::{analyse, measure, measure_logs, report_options};
use study::{ControllerSpec, DesignModel, RigConfig, Study};

const RUNS: usize = 4;

/// Writes `run` as a MAT log (t, u, y, r as N x channels).
fn write_mat(path: &Path, run: &rig::sim::RunResult) {
    let n = run.samples();
    let var = |v: &[f64], ch: usize| {
        // column-major N x ch from sample-major rows
        let cm: Vec<f64> = (0..ch).flat_map(|c| (0..n).map(move |k| v[k * ch + c])).collect();
        matrw::MatVariable::NumericArray(
            matrw::NumericArray::new(vec![n, ch], matrw::MatlabType::F64(cm), None).unwrap(),
        )
    };
    let t: Vec<f64> = (0..n).map(|k| k as f64 * run.dt).collect();
    let mut f = matrw::MatFile::new();
    f.insert("t", var(&t, 1));
    f.insert("u", var(&run.u, run.actuators));
    f.insert("y", var(&run.y, run.sensors));
    f.insert("r", var(&run.excitation, run.actuators));
    matrw::save_matfile_v7(path.to_str().unwrap(), f, false).unwrap();
}

#[test]
fn logs_of_the_identification_experiment_give_the_virtual_rigs_frequency_responses() {
    let s = Study::new(RigConfig::load(None).unwrap());
    let cfg = s.config();
    let dir = tempfile::tempdir().unwrap();
    let mut paths: Vec<PathBuf> = Vec::new();
    for k in 0..RUNS {
        let run = identification_run(
            cfg,
            s.plant().unwrap(),
            &ControllerSpec::SeedPid,
            REPEATED_RUN_STREAM + k as u64,
        )
        .unwrap();
        // Half the logs as CSV (the rig's log format, 10 significant digits), half as MAT.
        let p = if k % 2 == 0 {
            let p = dir.path().join(format!("run{k}.csv"));
            std::fs::write(&p, rig::log::to_csv(&run, "test", &[]).unwrap()).unwrap();
            p
        } else {
            let p = dir.path().join(format!("run{k}.mat"));
            write_mat(&p, &run);
            p
        };
        paths.push(p);
    }
    let logs: Vec<_> = paths
        .iter()
        .map(|p| (p.clone(), read_log(p, &[], &[]).unwrap()))
        .collect();
    let from_logs = measure_logs(&s, &logs, &|| {}).unwrap();
    let from_rig = measure(&s, &ControllerSpec::SeedPid, RUNS, &|| {}).unwrap();
    assert!(!from_logs.simulated && from_rig.simulated);
    assert_eq!(from_logs.freqs, from_rig.freqs);
    // The same runs: equal FRFs up to the CSV's printed precision (1e-10 relative per value;
    // the MAT logs are exact). 1e-6 of the largest entry leaves room for the ratio of spectra.
    for (k, (a, b)) in from_logs.frfs.iter().zip(&from_rig.frfs).enumerate() {
        for (i, (ga, gb)) in a.iter().zip(b).enumerate() {
            let scale = lti::matrix::complex_sigma_max(gb.as_ref()).unwrap();
            let diff = lti::matrix::complex_sigma_max((ga - gb).as_ref()).unwrap();
            let tol = if k % 2 == 0 { 1e-6 } else { 1e-12 };
            assert!(
                diff <= tol * scale,
                "log {k} at {:.1} Hz: FRF differs by {diff:e} of {scale:e}",
                from_rig.freqs[i]
            );
        }
    }
    // Analysed: a bound and a W_delta, and no claim about an exact error nobody knows.
    let mut opt = report_options(DesignModel::Analytic);
    opt.runs = RUNS;
    // One low W_delta order: the order search is the uncertainty study's test, not this one.
    opt.order = Some(2);
    let r = analyse(&s, &from_logs, &opt).unwrap();
    assert!(r.additive.truth.is_none() && r.additive.truth_coverage().is_none());
    assert!(r.additive.bound.iter().all(|b| b.is_finite() && *b > 0.0));

    // Bad logs: named in the error.
    let mut short = logs[0].1.clone();
    let keep = 1000;
    short.u.truncate(keep * short.nu);
    short.y.truncate(keep * short.ny);
    short.r.truncate(keep * short.nu);
    let mut no_r = logs[1].1.clone();
    no_r.r.clear();
    let mut slow = logs[2].1.clone();
    slow.dt *= 2.0;
    for (name, d, needle) in [
        ("short.csv", short, "samples"),
        ("no_r.mat", no_r, "excitation"),
        ("slow.csv", slow, "sample time"),
    ] {
        let mut bad = logs.clone();
        bad[3] = (PathBuf::from(name), d);
        let e = measure_logs(&s, &bad, &|| {}).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(needle), "{name}: {e}");
    }
    let e = measure_logs(&s, &logs[..3], &|| {}).unwrap_err().to_string();
    assert!(e.contains("log") && e.contains("4..=1000"), "{e}");
}
