//! `amb synth plant`, `amb synth sf` and `amb synth lpv` end to end (issue 17).

mod common;
use common::{amb, json};

const P1: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-amb-mixsyn.json");
const P1_WEIGHTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-weights.toml");

#[test]
fn p1_rebuilt_at_627_rad_s_and_state_feedback_on_it() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p627.json");
    let (code, out, err) = amb(&[
        "synth",
        "plant",
        "--bare-model",
        "--weights",
        P1_WEIGHTS,
        "--speed-rad-s",
        "627",
        "--out",
        p.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(json(&out)["states"], 20);
    // The rebuilt plant is p1's: SB10AD's output-feedback optimum 2.399819 (2e-4: its own
    // bisection tolerance and ours).
    let (code, out, err) = amb(&["synth", "hinf", "--plant", p.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let g = json(&out)["gamma_opt"].as_f64().unwrap();
    assert!((g / 2.399819 - 1.0).abs() < 2e-4, "p1 rebuilt: gamma_opt {g}");
    // Issue 17: the state-feedback optimum 0.75188 within 1e-3, on the file and on the rebuild.
    for plant in [P1, p.to_str().unwrap()] {
        let (code, out, err) = amb(&["synth", "sf", "--plant", plant, "--json"]);
        assert_eq!(code, 0, "{err}");
        let v = json(&out);
        let g = v["gamma_opt"].as_f64().unwrap();
        assert!(
            (g / 0.75188 - 1.0).abs() < 1e-3,
            "issue 17 sf on {plant}: gamma_opt {g}"
        );
        let norms = v["certified_norms"].as_array().unwrap();
        assert_eq!(norms.len(), 1);
        assert!(norms[0].as_f64().unwrap() <= v["gamma"].as_f64().unwrap() * (1.0 + 1e-6));
        assert!(v["elapsed_s"].as_f64().unwrap() > 0.0);
        let route = v["gain_route"].as_str().unwrap();
        assert!(route == "minimiser" || route == "gain_solve", "{route}");
    }
}

#[test]
fn bad_plants_and_speeds_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("design.json");
    let (code, _, err) = amb(&["synth", "plant", "--out", design.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    // Vertices of different sizes (p1: 20 states, the design plant with electronics: 36).
    let (code, _, err) = amb(&["synth", "sf", "--plant", P1, "--plant", design.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("vertex 2"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    let out = dir.path().join("x.json");
    for (args, want) in [
        (vec!["--speed-rpm", "20000"], "--speed-rpm 20000"),
        (vec!["--speed-rad-s", "-1"], "--speed-rad-s -1"),
        (vec!["--model", "sysid"], "sysid"),
    ] {
        let mut a = vec!["synth", "plant", "--out", out.to_str().unwrap()];
        a.extend(args);
        let (code, _, err) = amb(&a);
        assert_eq!(code, 2, "{a:?}: {err}");
        assert!(err.contains(want), "{a:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    assert!(!out.exists(), "nothing written on error");
}

#[test]
fn an_lpv_controller_file_runs_on_the_rig() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p.json");
    let k = dir.path().join("k.json");
    let (code, _, err) = amb(&["synth", "plant", "--out", p.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = amb(&[
        "synth",
        "hinf",
        "--plant",
        p.to_str().unwrap(),
        "--out",
        k.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    // Both vertices the nominal analytic controller: a scheduled file the rig must run as it
    // runs that controller.
    let f: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&k).unwrap()).unwrap();
    let c = f["controller"].to_string();
    let lpv = dir.path().join("k_lpv.json");
    std::fs::write(
        &lpv,
        format!(
            "{{\"scheduling\":\"rotor speed (rad/s)\",\"range\":[0.0,1047.2],\"vertices\":[{c},{c}],\
             \"gamma\":{g},\"gamma_opt\":{g},\"rate_bound\":null}}",
            g = f["gamma"]
        ),
    )
    .unwrap();
    let (code, out, err) = amb(&[
        "rig",
        "run",
        "--controller",
        lpv.to_str().unwrap(),
        "--speed-rpm",
        "3000",
        "--ramp-to-rpm",
        "6000",
        "--duration",
        "0.3",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // Levitated through the ramp, as the LTI controller does (zone A, 7 um, measured).
    assert!(
        v["stopped"].is_null() && v["touchdowns"].as_array().unwrap().is_empty(),
        "{v}"
    );
    assert!(matches!(v["iso_14839_2_zone"].as_str(), Some("A" | "B")), "{v}");
    // No rate bound in the file: nothing exceeded. 3000 rpm in 0.3 s is 1047 rad/s^2.
    assert_eq!(v["rate_bound_exceeded"], false, "{v}");
    assert!(
        (v["profile_max_rate_rad_s2"].as_f64().unwrap() - 1047.2).abs() < 0.1,
        "{v}"
    );
    // The same file with a rate bound of 100 rad/s^2: the run is logged as beyond it.
    let bounded = dir.path().join("k_rate.json");
    std::fs::write(
        &bounded,
        std::fs::read_to_string(&lpv)
            .unwrap()
            .replace("\"rate_bound\":null", "\"rate_bound\":100.0,\"method\":\"pdl\""),
    )
    .unwrap();
    let run = |json: bool| {
        let mut a = vec![
            "rig",
            "run",
            "--controller",
            bounded.to_str().unwrap(),
            "--speed-rpm",
            "3000",
            "--ramp-to-rpm",
            "6000",
            "--duration",
            "0.3",
        ];
        if json {
            a.push("--json");
        }
        amb(&a)
    };
    let (code, out, err) = run(true);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert_eq!(v["rate_bound_exceeded"], true, "{v}");
    assert_eq!(v["rate_bound_rad_s2"], 100.0, "{v}");
    let (code, out, err) = run(false);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("RATE BOUND EXCEEDED"), "{out}");
}

#[test]
fn a_gain_scheduled_controller_is_designed_checked_run_and_exported() {
    let dir = tempfile::tempdir().unwrap();
    let k = dir.path().join("k_gs.json");
    let ks = k.to_str().unwrap();
    let (code, out, err) = amb(&[
        "synth",
        "lpv",
        "--method",
        "interpolated",
        "--points",
        "3",
        "--frozen",
        "4",
        "--out",
        ks,
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert_eq!(v["method"], "interpolated");
    assert_eq!(v["points"], 3);
    assert_eq!(v["grid_rad_s"].as_array().unwrap().len(), 3);
    assert_eq!(v["certified_norms"].as_array().unwrap().len(), 3);
    assert!(v["gamma_lower"].is_null(), "{v}");
    // Measured on the analytic model: stable on the rig at every 500 rpm, zone A-B.
    assert_eq!(v["rig_stable_everywhere"], true, "{v}");
    assert_eq!(v["rig"].as_array().unwrap().len(), 21);
    let f = json(&std::fs::read_to_string(&k).unwrap());
    assert_eq!(f["method"], "interpolated");
    assert_eq!(f["vertices"].as_array().unwrap().len(), 3);
    // The file runs on the rig on a run-up and exports as C with its three vertices.
    let (code, out, err) = amb(&[
        "rig",
        "run",
        "--controller",
        ks,
        "--speed-rpm",
        "0",
        "--ramp-to-rpm",
        "10000",
        "--duration",
        "0.5",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let r = json(&out);
    assert!(
        r["stopped"].is_null() && r["touchdowns"].as_array().unwrap().is_empty(),
        "{r}"
    );
    let exp = dir.path().join("exp");
    let (code, _, err) = amb(&[
        "export",
        "--controller",
        ks,
        "--format",
        "c",
        "--out",
        exp.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let h = std::fs::read_to_string(exp.join("amb_controller.h")).unwrap();
    assert!(h.contains("3 vertices"), "{h}");
    // Bad grids are one-line errors naming the flag.
    for (flag, val) in [("--points", "1"), ("--frozen", "1")] {
        let (code, _, err) = amb(&["synth", "lpv", "--method", "interpolated", flag, val]);
        assert_eq!(code, 2, "{flag} {val}: {err}");
        assert!(err.contains(&format!("{flag} {val}")), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

#[test]
fn rate_bounds_and_grids_are_checked_per_method() {
    for (args, want) in [
        (vec!["--method", "pdl", "--rate", "-1"], "--rate -1"),
        (vec!["--method", "pdl", "--rate", "NaN"], "--rate NaN"),
        (vec!["--method", "pdl", "--points", "1"], "--points 1"),
        (vec!["--method", "polytopic", "--rate", "500"], "--rate"),
        (vec!["--method", "interpolated", "--rate", "500"], "--rate"),
        (vec!["--method", "polytopic", "--points", "3"], "--points"),
    ] {
        let mut a = vec!["synth", "lpv"];
        a.extend(&args);
        let (code, _, err) = amb(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

#[test]
fn a_gain_scheduled_design_takes_a_w_delta_and_its_file_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    // A stable, minimum-phase additive weight: 1e-7 m/A at low frequency rising to 1e-5 m/A
    // (the order of the analytic model's error), as `amb uncertainty identify --out` writes.
    let w = dir.path().join("wdelta.json");
    std::fs::write(
        &w,
        r#"{"a":[[-6283.0]],"b":[[1.0]],"c":[[-6.22e-2]],"d":[[1e-5]],"dt":null}"#,
    )
    .unwrap();
    let k = dir.path().join("k.json");
    let (code, out, err) = amb(&[
        "synth",
        "lpv",
        "--method",
        "interpolated",
        "--points",
        "2",
        "--frozen",
        "2",
        "--wdelta",
        w.to_str().unwrap(),
        "--out",
        k.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    // The given W_delta replaced the nominal one: measured gamma 0.861 against the nominal
    // weights' 0.955 on the same grid (a first-order weight either way: the same order).
    let g = v["gamma"].as_f64().unwrap();
    assert!((g - 0.955).abs() > 0.02, "{v}");
    assert_eq!(v["rig_stable_everywhere"], true, "{v}");
    // What amb writes, amb reads (rounding residue below lti's range is written as zero).
    let (code, _, err) = amb(&[
        "rig",
        "run",
        "--controller",
        k.to_str().unwrap(),
        "--speed-rpm",
        "3000",
        "--duration",
        "0.05",
    ]);
    assert_eq!(code, 0, "{err}");
    // A W_delta that is not a SISO weight is refused naming the flag, in one line.
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, r#"{"a":[[1.0]],"b":[[1.0]],"c":[[1.0]],"d":[[0.0]],"dt":null}"#).unwrap();
    let (code, _, err) = amb(&[
        "synth",
        "lpv",
        "--method",
        "interpolated",
        "--wdelta",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--wdelta"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn a_speed_affine_w_delta_designs_a_schedule_and_bad_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    // The first-order weight of the test above at standstill (1e-7 m/A at low frequency),
    // four times that at 10 krpm: the same A, B and D, C affine in the speed.
    let file = |range: &str, form: &str, d_hi: &str| {
        format!(
            r#"{{"form":"{form}","range_rpm":{range},"weight":{{
                "at_lo":{{"a":[[-6283.0]],"b":[[1.0]],"c":[[-6.22e-2]],"d":[[1e-5]],"dt":null}},
                "at_hi":{{"a":[[-6283.0]],"b":[[1.0]],"c":[[-6.03e-2]],"d":[[{d_hi}]],"dt":null}}}}}}"#
        )
    };
    let w = dir.path().join("affine.json");
    std::fs::write(&w, file("[0.0, 10000.0]", "additive", "1e-5")).unwrap();
    let mut a: Vec<&str> = "synth lpv --method interpolated --points 2 --frozen 2 --json"
        .split(' ')
        .collect();
    a.extend(["--wdelta-affine", w.to_str().unwrap()]);
    let (code, out, err) = amb(&a);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert_eq!(v["frozen_all_hold"], true, "{v}");
    assert_eq!(v["rig_stable_everywhere"], true, "{v}");
    // Refused naming the flag, in one line: a range that is not the rig's, a multiplicative
    // weight, and ends whose D differ (the plant's D12 would vary with the speed).
    for (range, form, d_hi, want) in [
        ("[0.0, 5000.0]", "additive", "1e-5", "range"),
        ("[0.0, 10000.0]", "multiplicative", "1e-5", "additive"),
        ("[0.0, 10000.0]", "additive", "2e-5", "the same A, B and D"),
    ] {
        std::fs::write(&w, file(range, form, d_hi)).unwrap();
        let (code, _, err) = amb(&[
            "synth",
            "lpv",
            "--method",
            "interpolated",
            "--wdelta-affine",
            w.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{range} {form} {d_hi}: {err}");
        assert!(
            err.contains("--wdelta-affine") && err.contains(want),
            "{range} {form} {d_hi}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}
