//! End-to-end tests of `amb cin` and `amb uncertainty identify`: outputs, JSON keys,
//! refusals of what cannot be calibrated or read.

mod common;
use common::amb;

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

#[test]
fn identification_over_speed_with_a_scheduled_controller_in_the_loop() {
    let dir = tempfile::tempdir().unwrap();
    let k = dir.path().join("k_gs.json");
    let ks = k.to_str().unwrap();
    let (code, _, err) = amb(&[
        "synth",
        "lpv",
        "--method",
        "interpolated",
        "--points",
        "2",
        "--frozen",
        "2",
        "--out",
        ks,
    ]);
    assert_eq!(code, 0, "{err}");
    let base = [
        "uncertainty",
        "identify",
        "--speeds",
        "2000:8000:6000",
        "--estimator",
        "location-scale",
        "--runs",
        "24",
        "--order",
        "6",
    ];
    let cover = dir.path().join("w_cover.json");
    let mut a = base.to_vec();
    a.extend(["--controller", ks, "--covering-out", cover.to_str().unwrap(), "--json"]);
    let (code, out, err) = amb(&a);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // One W_delta for the range, above both speeds' bounds (the 0.1 dB: the fit's check grid
    // resolution, tests/uncertainty_speeds_rig.rs), as a file `synth lpv --wdelta` reads.
    let c = &v["covering"];
    assert!(c["margin_db"].as_f64().unwrap() >= -0.1, "{c}");
    assert!(c["order"].as_u64().unwrap() <= 6, "--order 6: {c}");
    let w: lti::StateSpace = serde_json::from_str(&std::fs::read_to_string(&cover).unwrap()).unwrap();
    assert_eq!((w.inputs(), w.outputs()), (1, 1));
    assert!(
        v["loop_controller"]
            .as_str()
            .unwrap()
            .starts_with("scheduled on speed (2 vertices"),
        "{v}"
    );
    // The update loop's excitation by default with a controller other than the PID.
    assert_eq!(v["excitation_a"], study::experiments::UPDATE_EXCITATION_A);
    assert_eq!(v["speeds"].as_array().unwrap().len(), 2);
    // Bad loops are one-line errors naming the flag.
    for (extra, want) in [
        (vec!["--controller", ks, "--excitation-a", "2"], "--excitation-a 2"),
        (vec!["--controller", "missing.json"], "--controller missing.json"),
    ] {
        let mut a = base.to_vec();
        a.extend(extra);
        let (code, _, err) = amb(&a);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(want), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    let (code, _, err) = amb(&["uncertainty", "identify", "--controller", ks]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--speeds"), "{err}");
}

#[test]
fn the_w_deltas_over_speed_are_written_for_synth_intelligent_and_synth_lpv() {
    let dir = tempfile::tempdir().unwrap();
    let w = dir.path().join("w_over_speed.json");
    let ws = w.to_str().unwrap();
    let base = [
        "uncertainty",
        "identify",
        "--model",
        "fe",
        "--speeds",
        "0:10000:10000",
        "--estimator",
        "location-scale",
        "--runs",
        "24",
    ];
    let aff = dir.path().join("w_affine.json");
    let mut a = base.to_vec();
    a.extend(["--over-speed-out", ws, "--affine-out", aff.to_str().unwrap(), "--json"]);
    let (code, out, err) = amb(&a);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // The W_delta affine in the speed from the same runs: on the one segment it lies above
    // the larger of the two bounds at every speed, so above each speed's own (excess >= 0);
    // its file is what `amb synth lpv --wdelta-affine` reads.
    let speeds = v["affine"]["speeds"].as_array().unwrap();
    assert_eq!(speeds.len(), 2, "{v}");
    for t in speeds {
        assert!(t["affine_mean_db"].as_f64().unwrap() >= 0.0, "{t}");
    }
    let mut a: Vec<&str> = "synth lpv --model fe --method interpolated --points 2 --frozen 2 --json"
        .split(' ')
        .collect();
    a.extend(["--wdelta-affine", aff.to_str().unwrap()]);
    let (code, out, err) = amb(&a);
    assert_eq!(code, 0, "{err}");
    let k: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(k["frozen_all_hold"], true, "{k}");
    // Above every speed's bound plus the model's drift, to the check grid's resolution (0.1
    // dB, as the covering W_delta's above).
    let o = &v["over_speed"];
    assert_eq!(o["form"], "additive", "{o}");
    assert!(o["margin_db"].as_f64().unwrap() >= -0.1, "{o}");
    // The file is what `amb synth intelligent --wdelta` reads.
    let (code, out, err) = amb(&["synth", "intelligent", "--model", "fe", "--wdelta", ws, "--json"]);
    assert_eq!(code, 0, "{err}");
    let k: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(k["gamma"].as_f64().unwrap().is_finite(), "{k}");
    // Only the additive form exists for it: a one-line error naming the flag, before any run.
    let mut a = base.to_vec();
    a.extend(["--form", "multiplicative", "--over-speed-out", ws]);
    let (code, _, err) = amb(&a);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--over-speed-out"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
