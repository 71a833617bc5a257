//! Regression tests of issue 19's messages and limits: usage errors on one line naming the
//! flag (negative numbers are values), options named by their flag, numbers echoed in short
//! form, data beyond the range amb computes in diagnosed as such, no `inf` or Rust debug text
//! in results, CSV outputs readable by a CSV reader.

mod common;
use common::amb;

/// Runs amb expecting a one-line error (exit 2) that contains every needle and none of the
/// forbidden texts.
fn one_line_error(args: &[&str], needles: &[&str]) -> String {
    let (code, out, err) = amb(args);
    assert_eq!(code, 2, "{args:?}: {out} {err}");
    assert_eq!(err.trim().lines().count(), 1, "{args:?}: one line: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: {n:?} not in {err}");
    }
    for bad in ["panicked", "Some(", "0000000000000000"] {
        assert!(!err.contains(bad), "{args:?}: {bad:?} in {err}");
    }
    err
}

#[test]
fn usage_errors_are_one_line_with_the_help_to_read_and_negative_numbers_are_values() {
    let err = one_line_error(
        &["rig", "run", "--duration", "1"],
        &["--speed-rpm", "amb rig run --help"],
    );
    assert!(err.starts_with("error: "), "{err}");
    one_line_error(
        &["rig", "run", "--speed-rpm", "100", "--stream", "-1"],
        &["'-1'", "--stream"],
    );
    one_line_error(
        &["rig", "run", "--speed-rpm", "100", "--bogus"],
        &["--bogus", "amb rig run --help"],
    );
    one_line_error(&["rig", "runx"], &["runx", "amb rig --help"]);
    // A negative number is a value out of range, not an unknown flag.
    one_line_error(
        &["model", "analytic", "--speed-rpm", "-0.5"],
        &["invalid --speed-rpm -0.5"],
    );
    let err = one_line_error(&["synth", "sf", "--plant", "x.json", "--suboptimality", "-0.5"], &[]);
    assert!(!err.contains("unexpected argument"), "{err}");
    // Options the library checks are named by the user's flag, not the library's field.
    let p1 = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-amb-mixsyn.json");
    for (flag, value) in [("--suboptimality", "-0.5"), ("--gamma-tol", "0"), ("--gamma", "-1")] {
        one_line_error(
            &["synth", "hinf", "--plant", p1, flag, value],
            &[&format!("invalid {flag} {value}")],
        );
    }
}

#[test]
fn run_options_are_named_by_their_flag_with_numbers_in_short_form() {
    let run = |extra: &[&str], needles: &[&str]| {
        one_line_error(&[&["rig", "run", "--speed-rpm", "100"][..], extra].concat(), needles)
    };
    run(&["--imbalance-g", "inf"], &["invalid --imbalance-g inf"]);
    run(
        &["--excitation-a", "-1"],
        &["invalid --excitation-a -1", "amplifier limit"],
    );
    // Shorter than one sample period: refused (it used to run 0 samples and print zeros).
    run(
        &["--duration", "1e-300"],
        &["invalid --duration 1e-300", "sample period"],
    );
    one_line_error(&["rig", "run", "--speed-rpm", "1e308"], &["invalid --speed-rpm 1e308"]);
    one_line_error(
        &["model", "fe", "--elements", "20000"],
        &["invalid --elements 20000", "GB"],
    );
}

#[test]
fn data_beyond_the_range_of_f64_computations_are_diagnosed_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("s.json");
    for (text, needle) in [
        (
            r#"{"a":[[-1e308]],"b":[[1]],"c":[[1]],"d":[[0]],"dt":null}"#,
            "a entry (1, 1) = -1e308",
        ),
        (
            r#"{"a":[[-1]],"b":[[1e308]],"c":[[1]],"d":[[0]],"dt":null}"#,
            "b entry (1, 1) = 1e308",
        ),
        (
            r#"{"a":[[0.5]],"b":[[1]],"c":[[1]],"d":[[0]],"dt":1e-300}"#,
            "dt = 1e-300",
        ),
    ] {
        std::fs::write(&s, text).unwrap();
        let err = one_line_error(
            &["lti", "hinfnorm", "--system", s.to_str().unwrap()],
            &[needle, "s.json"],
        );
        assert!(
            err.contains("out of the range") && !err.contains("imaginary axis"),
            "{err}"
        );
    }
    // A weight coefficient of 1e308 (it was reported as an unreachable mode).
    let w = dir.path().join("w.toml");
    std::fs::write(
        &w,
        "form = \"additive\"\nwp = {num = [1e308], den = [1, 1]}\nwin = {num = [1], den = [1]}\n\
         wdelta = {num = [1], den = [1, 1]}\n",
    )
    .unwrap();
    let err = one_line_error(
        &["synth", "nominal", "--weights", w.to_str().unwrap()],
        &["w.toml", "wp.num[0] = 1e308"],
    );
    assert!(!err.contains("reachable"), "{err}");
}

#[test]
fn results_print_no_infinity_and_no_debug_text() {
    let dir = tempfile::tempdir().unwrap();
    // certify: a finite gamma however large is printed in short form; inf and NaN are refused.
    let plant = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-amb-mixsyn.json");
    let k = dir.path().join("k.json");
    let (code, _, err) = amb(&["synth", "hinf", "--plant", plant, "--out", k.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = amb(&[
        "certify",
        "--controller",
        k.to_str().unwrap(),
        "--plant",
        plant,
        "--gamma",
        "1e308",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("gamma = 1e308") && out.len() < 200, "{out}");
    for g in ["inf", "nan", "-1"] {
        one_line_error(
            &[
                "certify",
                "--controller",
                k.to_str().unwrap(),
                "--plant",
                plant,
                "--gamma",
                g,
            ],
            &["--gamma"],
        );
    }
    // A controller at another sample time: the message says the time, not `Some(0.001)`.
    let kd = dir.path().join("kd.json");
    let zero = vec![vec![0.0; 4]; 4];
    std::fs::write(
        &kd,
        serde_json::json!({"a": [], "b": [], "c": [], "d": zero, "dt": 1e-3}).to_string(),
    )
    .unwrap();
    one_line_error(
        &["rig", "run", "--controller", kd.to_str().unwrap(), "--speed-rpm", "0"],
        &["--controller", "0.001 s", "0.0001 s"],
    );
    // A CIN with only an upper bound prints an empty lower field, never -inf.
    let data = dir.path().join("d.csv");
    let rows: String = (0..200)
        .map(|i| format!("{},{}\n", i as f64 / 200.0, (i % 7) as f64 / 7.0))
        .collect();
    std::fs::write(&data, format!("x,y\n{rows}")).unwrap();
    let model = dir.path().join("m.json");
    let (code, _, err) = amb(&[
        "cin",
        "train",
        "--data",
        data.to_str().unwrap(),
        "--x",
        "x",
        "--y",
        "y",
        "--quantile",
        "0.9",
        "--neurons",
        "3",
        "--out",
        model.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = amb(&[
        "cin",
        "predict",
        "--model",
        model.to_str().unwrap(),
        "--data",
        data.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("inf"), "{out}");
    let mut rd = csv::Reader::from_reader(out.as_bytes());
    let rec: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(rec.len(), 200);
    assert!(rec
        .iter()
        .all(|r| r[0].is_empty() && r[1].parse::<f64>().unwrap().is_finite()));
}

#[test]
fn csv_outputs_read_back_with_a_csv_reader() {
    let dir = tempfile::tempdir().unwrap();
    let camp = dir.path().join("c.csv");
    let (code, _, err) = amb(&[
        "campbell",
        "--steps",
        "3",
        "--modes",
        "4",
        "--out",
        camp.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let mut rd = csv::Reader::from_path(&camp).unwrap();
    assert_eq!(rd.headers().unwrap().len(), 2 + 4 * 4);
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert!(rows.len() >= 3 && rows.iter().all(|r| r[2].parse::<f64>().is_ok()));
    let log = dir.path().join("r.csv");
    let (code, _, err) = amb(&[
        "rig",
        "run",
        "--speed-rpm",
        "0",
        "--duration",
        "0.01",
        "--out",
        log.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let mut rd = csv::ReaderBuilder::new().comment(Some(b'#')).from_path(&log).unwrap();
    assert_eq!(
        rd.headers().unwrap().iter().collect::<Vec<_>>(),
        ["t", "u1", "u2", "u3", "u4", "y1", "y2", "y3", "y4"]
    );
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 100);
    assert!(rows
        .iter()
        .flat_map(|r| r.iter().map(|f| f.parse::<f64>().unwrap()))
        .all(f64::is_finite));
}

#[test]
fn a_speed_grid_that_is_not_one_or_leaves_the_rig_is_refused_naming_speeds() {
    for (grid, needle) in [
        ("5000:1000:1000", "FROM <= TO"),
        ("0:10000:0", "STEP > 0"),
        ("0:10000", "FROM:TO:STEP"),
        ("a:b:c", "FROM:TO:STEP"),
        ("0:10000:100", "at most"),
        ("0:20000:5000", "max_speed_rpm"),
        ("6000:6000:1000", "at least 2"),
    ] {
        let (code, out, err) = amb(&["uncertainty", "identify", "--speeds", grid, "--runs", "4"]);
        assert_ne!(code, 0, "--speeds {grid}: {out}");
        assert_eq!(err.trim().lines().count(), 1, "--speeds {grid}: one line: {err}");
        assert!(
            err.contains("--speeds") && err.contains(needle),
            "--speeds {grid}: {err}"
        );
    }
    // Too few runs to calibrate the surface: refused before any run, with the runs it needs.
    let (code, _, err) = amb(&["uncertainty", "identify", "--speeds", "0:10000:5000", "--runs", "8"]);
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("--runs") && err.contains("at least 22"), "{err}");
    // Logs are measured at the config's design speed: not with a speed grid.
    let (code, _, err) = amb(&["uncertainty", "identify", "--speeds", "0:10000:1000", "--log", "x.csv"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--speeds") || err.contains("--log"), "{err}");
}

#[test]
fn time_domain_route_options_out_of_range_are_one_line_errors_naming_the_flag() {
    for (flag, value) in [
        ("--lags", "0"),
        ("--lag-step", "0"),
        ("--coverage", "1"),
        ("--runs", "2"),
        ("--max-train-points", "5"),
    ] {
        let (code, out, err) = amb(&["uncertainty", "time-domain", flag, value]);
        assert_ne!(code, 0, "{flag} {value}: {out}");
        assert_eq!(err.trim().lines().count(), 1, "{flag} {value}: one line: {err}");
        assert!(err.contains(flag), "{flag} {value}: {err}");
    }
    // Too few calibration points for the coverage: refused before any run.
    let (code, _, err) = amb(&["uncertainty", "time-domain", "--runs", "4", "--decimation", "1000"]);
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("--runs") && err.contains("--decimation"), "{err}");
}

#[test]
fn location_scale_bound_with_too_few_runs_is_refused_naming_the_flag() {
    // Whole calibration runs: 999 scores at 0.999 need 11 runs of the 94-point grid.
    let (code, _, err) = amb(&[
        "uncertainty",
        "identify",
        "--estimator",
        "location-scale",
        "--runs",
        "16",
    ]);
    assert_ne!(code, 0, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(err.contains("--runs") && err.contains("at least 22"), "{err}");
    let (code, _, err) = amb(&[
        "uncertainty",
        "identify",
        "--estimator",
        "location-scale",
        "--speeds",
        "0:10000:5000",
        "--runs",
        "16",
    ]);
    // Over speed each speed is calibrated on its own runs: refused before any run.
    assert_ne!(code, 0, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(err.contains("--runs") && err.contains("at least 22"), "{err}");
}

#[test]
fn a_wdelta_file_that_is_not_a_stable_continuous_siso_weight_is_refused_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (name, json, needle) in [
        (
            "unstable",
            r#"{"a":[[1.0]],"b":[[1.0]],"c":[[1.0]],"d":[[0.0]],"dt":null}"#,
            "stable",
        ),
        (
            "mimo",
            r#"{"a":[[-1.0]],"b":[[1.0, 1.0]],"c":[[1.0]],"d":[[0.0, 0.0]],"dt":null}"#,
            "SISO",
        ),
        (
            "discrete",
            r#"{"a":[[0.5]],"b":[[1.0]],"c":[[1.0]],"d":[[0.0]],"dt":0.001}"#,
            "continuous",
        ),
    ] {
        let p = dir.path().join(format!("{name}.json"));
        std::fs::write(&p, json).unwrap();
        let err = one_line_error(
            &["synth", "intelligent", "--wdelta", p.to_str().unwrap()],
            &["--wdelta", needle],
        );
        assert!(!err.contains("identification"), "{name}: refused before any run: {err}");
    }
    let missing = dir.path().join("missing.json");
    one_line_error(
        &["synth", "intelligent", "--wdelta", missing.to_str().unwrap()],
        &["missing.json"],
    );
}
