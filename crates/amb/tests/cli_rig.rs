//! End-to-end tests of `amb rig`, `amb identify` / `amb validate` on rig logs and
//! `amb synth hinf` / `amb synth nominal`: outputs, JSON keys, exit codes.

mod common;
use common::amb;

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
