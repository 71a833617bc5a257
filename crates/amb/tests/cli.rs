//! End-to-end tests of the `amb` binary: outputs, JSON keys, exit codes, config errors.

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
fn rig_run_csv_json_and_bad_controller() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let svg = dir.path().join("orbit.svg");
    let (code, out, err) = amb(&[
        "rig",
        "run",
        "--speed-rpm",
        "6000",
        "--duration",
        "0.3",
        "--excitation-a",
        "0.02",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["touchdowns"].as_array().unwrap().len(), 0, "{v}");
    assert!(v["stopped"].is_null(), "{v}");
    assert!(v["sse_per_cycle_sum_m2"].as_f64().unwrap() > 0.0);
    assert_eq!(v["iso_14839_2_zone"], "A");
    let log = std::fs::read_to_string(&csv).unwrap();
    let mut lines = log.lines().skip_while(|l| l.starts_with('#'));
    assert!(log.lines().next().unwrap().contains("config hash"));
    assert_eq!(lines.next().unwrap(), "t,u1,u2,u3,u4,y1,y2,y3,y4,r1,r2,r3,r4");
    assert_eq!(lines.count(), 3000);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    // A 2x2 controller on a 4x4 rig: typed dimension error, exit 2.
    let k = dir.path().join("k.json");
    std::fs::write(
        &k,
        r#"{"a":[[0.5]],"b":[[1,0]],"c":[[1],[0]],"d":[[0,0],[0,0]],"dt":1e-4}"#,
    )
    .unwrap();
    let (code, _, err) = amb(&["rig", "run", "--speed-rpm", "6000", "--controller", k.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("controller inputs vs rig sensors: expected 4, found 2"),
        "{err}"
    );
    let (code, _, err) = amb(&["rig", "run", "--speed-rpm", "20000"]);
    assert_eq!(code, 2);
    assert!(err.contains("--speed-rpm"), "{err}");
    let (code, _, err) = amb(&["rig", "run", "--speed-rpm", "6000", "--excitation-a", "50"]);
    assert_eq!(code, 2);
    assert!(err.contains("--excitation-a"), "{err}");
}

#[test]
fn rig_sweep_json_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let plots = dir.path().join("plots");
    let (code, out, err) = amb(&[
        "rig",
        "sweep",
        "--from-rpm",
        "2000",
        "--to-rpm",
        "8000",
        "--step-rpm",
        "3000",
        "--settle-s",
        "0.2",
        "--cycles",
        "5",
        "--imbalance-g",
        "1",
        "--plot",
        plots.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let speeds: Vec<f64> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["rpm"].as_f64().unwrap())
        .collect();
    assert_eq!(speeds, vec![2000.0, 5000.0, 8000.0]);
    for p in v.as_array().unwrap() {
        assert_eq!(p["touchdowns"], 0, "{p}");
        assert_eq!(p["sse_per_bearing_m2"].as_array().unwrap().len(), 2);
    }
    for f in ["sse.svg", "orbits_pid.svg", "orbit3d_pid_A.svg", "orbit3d_pid_B.svg"] {
        assert!(plots.join(f).exists(), "{f}");
    }
    let (code, _, err) = amb(&["rig", "sweep", "--step-rpm", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("step"), "{err}");
}

#[test]
fn identify_and_validate_on_a_rig_log() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("id.csv");
    let model = dir.path().join("m.json");
    let (code, _, err) = amb(&[
        "rig",
        "run",
        "--speed-rpm",
        "6000",
        "--duration",
        "2",
        "--excitation-a",
        "0.05",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = amb(&[
        "identify",
        "--data",
        csv.to_str().unwrap(),
        "--speed-rpm",
        "6000",
        "--out",
        model.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // Order 12: four rigid-body modes and the first bending mode's two whirl pairs.
    assert_eq!(v["order"], 12);
    assert_eq!(v["unstable_poles_hz"].as_array().unwrap().len(), 4, "{v}");
    assert!(
        v["input_delay_samples"].as_u64().is_some_and(|d| d <= 5),
        "delay within --max-delay's default 5: {v}"
    );
    let (code, out, err) = amb(&[
        "identify",
        "--data",
        csv.to_str().unwrap(),
        "--speed-rpm",
        "6000",
        "--reduction",
        "balanced",
        "--max-delay",
        "0",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let b: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (b["order"].as_u64(), b["input_delay_samples"].as_u64()),
        (Some(12), Some(0)),
        "balanced, no delay: {b}"
    );
    let (code, out, err) = amb(&[
        "validate",
        "--model",
        model.to_str().unwrap(),
        "--data",
        csv.to_str().unwrap(),
        "--k",
        "10,20",
        "--lowpass-hz",
        "400",
        "--speed-rpm",
        "6000",
        "--plot",
        dir.path().to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 2);
    assert!(dir.path().join("prediction_orbits.svg").exists());
    // A broken CSV: the error names the line and the column.
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "t,u1,y1\n0,1,2\n0.0001,x,2\n").unwrap();
    let (code, _, err) = amb(&["identify", "--data", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("line 3") && err.contains("u1"), "{err}");
}

#[test]
fn cin_train_and_predict() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("d.csv");
    let mut rng = lti::rng::Xorshift64::new(4);
    let mut text = String::from("x,y\n");
    for _ in 0..3000 {
        let x = 10.0 * rng.uniform();
        text += &format!("{x},{}\n", x.sin() + (0.1 + 0.1 * x) * rng.normal());
    }
    std::fs::write(&csv, text).unwrap();
    let model = dir.path().join("cin.json");
    let (code, out, err) = amb(&[
        "cin",
        "train",
        "--data",
        csv.to_str().unwrap(),
        "--x",
        "x",
        "--y",
        "y",
        "--quantile",
        "0.99",
        "--train-quantile",
        "0.9",
        "--calibrate",
        "0.3",
        "--out",
        model.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["coverage_on_data"].as_f64().unwrap() > 0.97, "{v}");
    let (code, out, err) = amb(&[
        "cin",
        "predict",
        "--model",
        model.to_str().unwrap(),
        "--data",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 3001, "one line per row plus the header");
    let (code, _, err) = amb(&[
        "cin",
        "train",
        "--data",
        csv.to_str().unwrap(),
        "--x",
        "x",
        "--y",
        "y",
        "--quantile",
        "1.5",
        "--out",
        model.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("quantile"), "{err}");
    let (code, _, err) = amb(&[
        "cin",
        "train",
        "--data",
        csv.to_str().unwrap(),
        "--x",
        "nope",
        "--y",
        "y",
        "--quantile",
        "0.9",
        "--out",
        model.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("nope"), "{err}");
}

#[test]
fn uncertainty_identify_writes_a_weight_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("wd.json");
    let plots = dir.path().join("plots");
    // 8 runs: too few samples to calibrate 0.999, so the result must say it is uncalibrated.
    let (code, stdout, err) = amb(&[
        "uncertainty",
        "identify",
        "--runs",
        "8",
        "--order",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--plot",
        plots.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["calibrated"], false, "{v}");
    for form in ["additive", "multiplicative"] {
        let f = &v[form];
        assert!(f["mean_excess_db"].as_f64().unwrap() >= 0.0, "{form}: {f}");
        assert!(f["max_excess_db"].as_f64().unwrap() >= f["mean_excess_db"].as_f64().unwrap());
        assert!(f["bound_over_runs_db"]["median"].is_f64() && f["bound_over_runs_db"]["max"].is_f64());
        let tc = f["truth_coverage"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&tc), "{form}: truth coverage {tc}");
        let order = f["order"].as_u64().unwrap();
        assert!(
            (1..=2).contains(&order),
            "{form}: --order 2 is the largest order, got {order}"
        );
    }
    let w: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(
        w["a"].as_array().unwrap().len() as u64,
        v["additive"]["order"].as_u64().unwrap(),
        "the order reported is the order of the weight written"
    );
    for f in [
        "additive_samples.svg",
        "additive_wdelta.svg",
        "multiplicative_wdelta.svg",
    ] {
        assert!(plots.join(f).exists(), "{f}");
    }
    let (code, _, err) = amb(&["uncertainty", "identify", "--runs", "2"]);
    assert_eq!(code, 2);
    assert!(err.contains("--runs"), "{err}");
}

#[test]
fn synth_hinf_certify_and_infeasible_gamma() {
    let dir = tempfile::tempdir().unwrap();
    let plant = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-amb-mixsyn.json");
    let k = dir.path().join("k.json");
    let (code, out, err) = amb(&[
        "synth",
        "hinf",
        "--plant",
        plant,
        "--out",
        k.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let g = v["gamma_opt"].as_f64().unwrap();
    // python-control / SB10AD: 2.399819 on this plant.
    assert!((g / 2.399819 - 1.0).abs() < 2e-4, "gamma_opt {g}");
    for key in ["gamma", "certified_norm", "elapsed_s", "controller_order"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!(v["certified_norm"].as_f64().unwrap() <= v["gamma"].as_f64().unwrap() * (1.0 + 1e-6));
    let (code, out, err) = amb(&[
        "certify",
        "--controller",
        k.to_str().unwrap(),
        "--plant",
        plant,
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let c: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(c["spectral_abscissa"].as_f64().unwrap() < 0.0);
    // Below the achieved norm the certificate fails with exit code 2 and says why.
    let (code, _, err) = amb(&[
        "certify",
        "--controller",
        k.to_str().unwrap(),
        "--plant",
        plant,
        "--gamma",
        "2.0",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("exceeds gamma"), "{err}");
    let (code, _, err) = amb(&["synth", "hinf", "--plant", plant, "--gamma", "1.5"]);
    assert_eq!(code, 2);
    assert!(err.contains("not achievable") && err.contains("2.3997"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn synth_nominal_never_writes_a_controller_that_destabilises_the_rig() {
    let dir = tempfile::tempdir().unwrap();
    // The nominal weights (synthesis::mixsyn): the analytic-model controller is stable on the
    // rig's sampled linearisation at every test speed 0-10 krpm, and is written.
    let k = dir.path().join("k.json");
    let (code, out, err) = amb(&[
        "synth",
        "nominal",
        "--model",
        "analytic",
        "--out",
        k.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(
        v["gamma_opt"].as_f64().unwrap() < 1.0,
        "nominal weights give gamma < 1: {out}"
    );
    let speeds = v["rig_loop_over_speed"].as_array().unwrap();
    assert_eq!(speeds.len(), 11, "0, 1000, ..., 10000 rpm");
    for c in speeds {
        assert!(
            c["spectral_radius"].as_f64().unwrap() < 1.0,
            "unstable at {} rpm: {out}",
            c["rpm"]
        );
    }
    assert!(k.exists());
    // p1-amb-mixsyn.json's weights (Win = 1e-4 rising from 500 Hz, Wp corner 20 Hz): gamma
    // above 2 and a controller that destabilises the rig at the design speed: refused.
    let p1 = dir.path().join("p1.toml");
    let tp = 2.0 * std::f64::consts::PI;
    let (wb, tau) = (tp * 20.0, 1.0 / (tp * 300.0));
    std::fs::write(
        &p1,
        format!(
            "form = \"multiplicative\"\n[wp]\nnum = [0.5, {wb}]\nden = [1.0, {}]\n[win]\nnum = [{}, 1e-4]\nden = \
                [{}, 1.0]\n[wdelta]\nnum = [{tau}, 0.05]\nden = [{}, 1.0]\n",
            wb * 1e-2,
            1e-4 / (tp * 500.0),
            1.0 / (tp * 5e4),
            tau / 2.0
        ),
    )
    .unwrap();
    let k1 = dir.path().join("k1.json");
    let (code, _, err) = amb(&[
        "synth",
        "nominal",
        "--model",
        "analytic",
        "--weights",
        p1.to_str().unwrap(),
        "--out",
        k1.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("destabilises the rig's sampled linearisation") && err.contains("not written"),
        "{err}"
    );
    assert!(!k1.exists(), "an unstable controller was written");
    let bad = dir.path().join("w.toml");
    std::fs::write(&bad, "form = \"multiplicative\"\nextra = 1\n").unwrap();
    let (code, _, err) = amb(&["synth", "nominal", "--weights", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("weights file"), "{err}");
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

#[test]
fn a_destabilising_controller_stops_the_run_and_exits_non_zero() {
    let dir = tempfile::tempdir().unwrap();
    // x+ = 2 x + y, u = x: an unstable controller whose command grows without bound.
    let k = dir.path().join("k.json");
    let eye = |v: f64| {
        (0..4)
            .map(|i| (0..4).map(|j| if i == j { v } else { 0.0 }).collect())
            .collect::<Vec<Vec<f64>>>()
    };
    let file = serde_json::json!({"a": eye(2.0), "b": eye(1.0), "c": eye(1.0), "d": eye(0.0), "dt": 1e-4});
    std::fs::write(&k, file.to_string()).unwrap();
    let log = dir.path().join("run.csv");
    let args = [
        "rig",
        "run",
        "--controller",
        k.to_str().unwrap(),
        "--speed-rpm",
        "3000",
        "--duration",
        "0.2",
    ];
    let (code, out, err) = amb(&[&args[..], &["--out", log.to_str().unwrap()]].concat());
    assert_eq!(code, 2, "{out} {err}");
    assert!(err.contains("the run stopped") && err.contains("run.csv"), "{err}");
    assert!(
        !out.contains("inf") && !err.contains("inf A"),
        "no infinite result printed: {out} {err}"
    );
    // The log keeps every sample up to the stop: as many data rows as the message counts.
    let samples: usize = err
        .split("after ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no sample count in: {err}"));
    assert!(err.contains("diverged") && samples > 10, "{err}");
    let rows = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .count();
    assert_eq!(rows, 1 + samples, "the log up to the stop is kept (header + samples)");
}

#[test]
fn cin_predict_refuses_a_broken_model_file() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("d.csv");
    std::fs::write(&data, "x,y\n1,2\n2,3\n3,4\n").unwrap();
    let net = |mean: &str, widths: &str| {
        format!(r#"{{"mean": {mean}, "scale": [1.0], "centres": [[0.0]], "widths": {widths}, "weights": [0.0, 1.0]}}"#)
    };
    for (mean, widths, needle) in [
        ("[0.0, 1.0]", "[1.0]", "scale"),
        ("[]", "[1.0]", "mean"),
        ("[0.0]", "[0.0]", "widths"),
    ] {
        let model = dir.path().join("m.json");
        let upper = net(mean, widths);
        std::fs::write(
            &model,
            format!(
                r#"{{"x": ["x"], "y": "y", "cin": {{"lower": null, "upper": {upper}, "median": null,
                "quantiles": [null, 0.9], "calibration": null, "spread_floor": 0.0}}}}"#
            ),
        )
        .unwrap();
        let (code, _, err) = amb(&[
            "cin",
            "predict",
            "--model",
            model.to_str().unwrap(),
            "--data",
            data.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("m.json") && err.contains(needle) && !err.contains("panicked"),
            "{needle}: {err}"
        );
    }
}

#[test]
fn cin_train_refuses_a_bound_it_cannot_calibrate() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("d.csv");
    std::fs::write(&data, "x,y\n1,2\n2,3\n3,4\n4,5\n").unwrap();
    let out = dir.path().join("m.json");
    for (extra, flag) in [
        (vec!["--quantile", "1.5"], "--quantile"),
        (
            vec!["--quantile", "0.999", "--train-quantile", "0.3", "--calibrate", "0.3"],
            "--train-quantile",
        ),
        (
            vec!["--quantile", "0.999", "--train-quantile", "0.95"],
            "--train-quantile",
        ),
    ] {
        let mut args = vec!["cin", "train", "--data", data.to_str().unwrap(), "--x", "x", "--y", "y"];
        args.extend(["--out", out.to_str().unwrap()]);
        args.extend(&extra);
        let (code, _, err) = amb(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(
            err.contains(flag) && err.trim().lines().count() == 1,
            "{extra:?}: {err}"
        );
        assert!(!out.exists(), "no model written for {extra:?}");
    }
}

#[test]
fn uncertainty_identify_from_logs_of_rig_runs() {
    let dir = tempfile::tempdir().unwrap();
    let mut args: Vec<String> = vec!["uncertainty".into(), "identify".into()];
    for k in 0..4 {
        let p = dir.path().join(format!("id{k}.csv"));
        let (code, _, err) = amb(&[
            "rig",
            "run",
            "--speed-rpm",
            "6000",
            "--duration",
            "3",
            "--excitation-a",
            "0.05",
            "--stream",
            &(2000 + k).to_string(),
            "--out",
            p.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        args.extend(["--log".into(), p.to_str().unwrap().into()]);
    }
    // Different streams, different records.
    let a = std::fs::read_to_string(dir.path().join("id0.csv")).unwrap();
    let b = std::fs::read_to_string(dir.path().join("id1.csv")).unwrap();
    assert_ne!(a.lines().nth(10), b.lines().nth(10));
    args.extend(["--order".into(), "2".into(), "--json".into()]);
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, stdout, err) = amb(&argv);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["runs"], 4, "{v}");
    assert!(
        v["additive"]["truth_coverage"].is_null(),
        "no exact error for logs: {v}"
    );
    assert!(v["additive"]["mean_excess_db"].as_f64().unwrap() >= 0.0);
    // Too few logs, --runs with --log, and a log without the excitation: one-line errors.
    let (code, _, err) = amb(&argv[..6]);
    assert_ne!(code, 0);
    assert!(err.contains("--log given 2 times"), "{err}");
    let mut with_runs = argv.clone();
    with_runs.extend(["--runs", "8"]);
    let (code, _, err) = amb(&with_runs);
    assert_eq!(code, 2);
    assert!(err.contains("--runs") && err.contains("--log"), "{err}");
    let plain = dir.path().join("plain.csv");
    let (code, _, err) = amb(&[
        "rig",
        "run",
        "--speed-rpm",
        "6000",
        "--duration",
        "3",
        "--out",
        plain.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let mut bad = argv.clone();
    bad[3] = plain.to_str().unwrap();
    let (code, _, err) = amb(&bad);
    assert_ne!(code, 0);
    assert!(err.contains("plain.csv") && err.contains("excitation"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
