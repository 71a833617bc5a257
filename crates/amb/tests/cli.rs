//! End-to-end tests of the `amb` binary: outputs, JSON keys, exit codes, config errors
//! (models, LTI tools, help, limits; the rig and synthesis in `cli_rig.rs`, uncertainty in
//! `cli_uncertainty.rs`).

mod common;
use common::amb;

#[test]
fn model_analytic_json_has_matrices_and_eigenvalues() {
    let (code, out, _) = amb(&["model", "analytic", "--speed-rpm", "6000", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["a", "b", "c", "d", "eigenvalues"] {
        assert!(v.get(k).is_some(), "missing key {k}");
    }
    let ev = v["eigenvalues"].as_array().unwrap();
    assert_eq!(ev.len(), 8);
    let max_re = ev
        .iter()
        .map(|z| z[0].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((max_re - 464.377).abs() < 0.01, "largest real part {max_re}");
    assert!(v["dt"].is_null());
}

#[test]
fn lti_care_and_hinfnorm_json() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("care.json");
    std::fs::write(&p, r#"{"a":[[0,1],[0,0]],"b":[[0],[1]],"q":[[1,0],[0,1]],"r":[[1]]}"#).unwrap();
    let (code, out, _) = amb(&["lti", "care", "--problem", p.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!((v["x"][0][0].as_f64().unwrap() - 3f64.sqrt()).abs() < 1e-12);
    assert!(v["residual"].as_f64().unwrap() < 1e-12);
    let s = dir.path().join("sys.json");
    // 10/(s^2 + 0.2 s + 1): peak 1/(2 zeta sqrt(1-zeta^2)) * 10 with zeta = 0.1
    std::fs::write(
        &s,
        r#"{"a":[[0,1],[-1,-0.2]],"b":[[0],[1]],"c":[[10,0]],"d":[[0]],"dt":null}"#,
    )
    .unwrap();
    let (code, out, _) = amb(&["lti", "hinfnorm", "--system", s.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let want = 10.0 / (2.0 * 0.1 * (1.0f64 - 0.01).sqrt());
    assert!((v["norm"].as_f64().unwrap() - want).abs() < 1e-7 * want, "{v}");
    assert!((v["peak_rad_s"].as_f64().unwrap() - (1.0f64 - 0.02).sqrt()).abs() < 1e-3);
}

#[test]
fn bad_input_is_one_line_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("bad.json");
    std::fs::write(&s, r#"{"a":[[1,2]],"b":[[1]],"c":[[1]],"d":[[0]],"dt":null}"#).unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "lti".into(),
                "hinfnorm".into(),
                "--system".into(),
                s.display().to_string(),
            ],
            "A must be square",
        ),
        (
            vec![
                "lti".into(),
                "hinfnorm".into(),
                "--system".into(),
                "/nonexistent.json".into(),
            ],
            "cannot read",
        ),
        (
            vec!["model".into(), "analytic".into(), "--speed-rpm".into(), "-5".into()],
            "--speed-rpm",
        ),
    ];
    for (args, needle) in cases {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = amb(&a);
        assert_eq!(code, 2, "{args:?}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        assert!(!err.contains("panicked"));
    }
    let (code, _, _) = amb(&["no-such-command"]);
    assert_eq!(code, 2);
    // Unstable system: typed error, not a number.
    std::fs::write(&s, r#"{"a":[[1]],"b":[[1]],"c":[[1]],"d":[[0]],"dt":null}"#).unwrap();
    let (code, _, err) = amb(&["lti", "hinfnorm", "--system", s.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("requires a stable system"), "{err}");
}

#[test]
fn config_errors_name_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../rigs/mbrotor.toml")).unwrap();
    let p = dir.path().join("rig.toml");
    std::fs::write(&p, base.replace("mass_kg = 1.54", "mass_kg = -2.0")).unwrap();
    let (code, _, err) = amb(&["model", "analytic", "--config", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("analytic.mass_kg") && err.contains("-2"), "{err}");
    std::fs::write(&p, base.replace("mass_kg = 1.54", "mass_kg = 1.54\nmass_lb = 3.4")).unwrap();
    let (code, _, err) = amb(&["model", "analytic", "--config", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown field") && err.contains("mass_lb"), "{err}");
    std::fs::write(
        &p,
        base.replace("design_speed_rpm = 6000.0", "design_speed_rpm = 60000.0"),
    )
    .unwrap();
    let (_, _, err) = amb(&["model", "analytic", "--config", p.to_str().unwrap()]);
    assert!(err.contains("rig.design_speed_rpm"), "{err}");
}

#[test]
fn every_subcommand_has_help() {
    for args in [
        vec!["--help"],
        vec!["rig", "run", "--help"],
        vec!["rig", "sweep", "--help"],
        vec!["rig", "--help"],
        vec!["campbell", "--help"],
        vec!["model", "fe", "--help"],
        vec!["model", "--help"],
        vec!["model", "analytic", "--help"],
        vec!["lti", "hinfnorm", "--help"],
        vec!["lti", "care", "--help"],
        vec!["reproduce", "--help"],
        vec!["identify", "--help"],
        vec!["validate", "--help"],
        vec!["cin", "train", "--help"],
        vec!["cin", "predict", "--help"],
        vec!["uncertainty", "identify", "--help"],
        vec!["synth", "intelligent", "--help"],
        vec!["uncertainty", "update", "--help"],
        vec!["synth", "plant", "--help"],
        vec!["synth", "sf", "--help"],
        vec!["synth", "lpv", "--help"],
        vec!["export", "--help"],
        vec!["unbalance", "--help"],
        vec!["model", "convert", "--help"],
        vec!["freq-response", "--help"],
    ] {
        let (code, out, _) = amb(&args);
        assert_eq!(code, 0, "{args:?}");
        assert!(out.contains("Usage"), "{args:?}");
    }
}

#[test]
fn model_fe_and_campbell_json() {
    let (code, out, err) = amb(&["model", "fe", "--json", "--modes", "4"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["free_free_hz", "modes", "a", "b", "c", "d"] {
        assert!(v.get(k).is_some(), "amb model fe --json: missing {k}");
    }
    assert_eq!(v["a"].as_array().unwrap().len(), 8, "4 modes -> 8 states");
    let f1 = v["free_free_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .find(|&x| x > 1.0)
        .unwrap();
    assert!((f1 - 107.5).abs() < 0.03 * 107.5, "first free-free bending {f1}");
    let m0 = &v["modes"][0];
    for k in ["frequency_hz", "damping_ratio", "whirl"] {
        assert!(m0.get(k).is_some(), "mode key {k}");
    }
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("c.svg");
    let (code, out, err) = amb(&[
        "campbell",
        "--from-rpm",
        "0",
        "--to-rpm",
        "10000",
        "--steps",
        "11",
        "--plot",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let c: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(c["speeds_rpm"].as_array().unwrap().len(), 11);
    assert!(c["critical_speeds"].as_array().is_some());
    assert!(std::fs::read_to_string(&svg).unwrap().contains("Campbell diagram"));
    let (code, _, err) = amb(&["campbell", "--from-rpm", "500", "--to-rpm", "100"]);
    assert_eq!(code, 2);
    assert!(err.contains("speed range"), "{err}");
}

#[test]
fn rig_calibrate_names_a_missed_target_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../rigs/mbrotor.toml")).unwrap();
    // Steel 20 % denser: the rotor's mass target (1.54 kg within 5 %) cannot be met by moving
    // the parameters the calibration moves within a few evaluations.
    let p = dir.path().join("heavy.toml");
    std::fs::write(&p, base.replace("rho_kg_m3 = 7783.0", "rho_kg_m3 = 9340.0")).unwrap();
    let out = dir.path().join("calibrated.toml");
    let (code, _, err) = amb(&[
        "rig",
        "calibrate",
        "--config",
        p.to_str().unwrap(),
        "--evaluations",
        "12",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("rotor mass") && err.contains("nothing written") && err.contains("% off"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!out.exists(), "a calibration that misses a target must not write");
}

#[test]
fn limits_and_refusals_are_one_line_errors_naming_the_flag_or_file() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["model", "fe", "--elements", "20000"], "elements"),
        (vec!["campbell", "--modes", "200"], "--modes"),
        (vec!["campbell", "--steps", "100000"], "--steps"),
        (vec!["uncertainty", "update", "--iterations", "4"], "iterations"),
    ];
    for (args, needle) in cases {
        let (code, _, err) = amb(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains(needle) && err.trim().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
    // reproduce never replaces what amb did not write: a user's folder, a regular file.
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("thesis.tex"), "keep").unwrap();
    let file = dir.path().join("notes.txt");
    std::fs::write(&file, "keep").unwrap();
    for out in [&mine, &file] {
        let (code, _, err) = amb(&["reproduce", "--out", out.to_str().unwrap()]);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("not replaced") && err.contains(out.file_name().unwrap().to_str().unwrap()),
            "{err}"
        );
    }
    assert_eq!(std::fs::read_to_string(mine.join("thesis.tex")).unwrap(), "keep");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
    assert!(std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .all(|e| !e.file_name().to_string_lossy().starts_with('.')));
}
