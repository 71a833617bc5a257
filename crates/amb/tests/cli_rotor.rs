//! Issue 20 on the command line: `amb model fe` and `amb campbell` on a ROSS rotor and on a
//! rotor-only `[fe]` file.

mod common;
use common::amb;

const ROSS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/ross");

/// A rotor-only description: shaft, material, two bearings, one disk; no rig sections.
const ROTOR_ONLY: &str = r#"
[fe]
shear = "cowper"
elements = 12

[[fe.materials]]
name = "steel"
e_pa = 2.11e11
rho_kg_m3 = 7810.0
g_pa = 8.12e10

[[fe.shaft]]
length_m = 1.5
outer_diameter_m = 0.05
material = "steel"

[[fe.disks]]
name = "disk"
position_m = 0.5
lumped = { mass_kg = 32.59, id_kg_m2 = 0.178, ip_kg_m2 = 0.330 }

[[fe.bearings]]
name = "left"
position_m = 0.0
kxx = 1e6
kyy = 8e5

[[fe.bearings]]
name = "right"
position_m = 1.5
kxx = 1e6
kyy = 8e5
"#;

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = amb(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn model_fe_and_campbell_of_a_ross_rotor() {
    let file = format!("{ROSS}/rotor_example.toml");
    let v = json(&["model", "fe", "--ross", &file, "--speed-rad-s", "500", "--json"]);
    let m = &v["modes"][0];
    // ROSS 2.3.0 run_modal at 500 rad/s: 14.57228241165687 Hz (ross_frequencies.json).
    let wn = m["natural_frequency_hz"].as_f64().unwrap();
    assert!((wn - 14.57228241165687).abs() < 1e-6, "{m}");
    assert!(
        m["frequency_hz"].is_f64() && m["damping_ratio"].is_f64() && m["whirl"].is_string(),
        "{m}"
    );
    assert_eq!(v["ross"]["shaft_elements"], 6);
    assert!(v.get("a").is_none(), "no AMBs, no reduced plant: {v}");
    assert_eq!(v["rigid_body_modes"], 2);
    let c = json(&[
        "campbell",
        "--ross",
        &file,
        "--to-rad-s",
        "1000",
        "--steps",
        "5",
        "--modes",
        "4",
        "--json",
    ]);
    assert_eq!(c["speeds_rpm"].as_array().unwrap().len(), 5);
    assert!(c["modes"][4][0]["whirl"].is_string());
    let (code, out, err) = amb(&[
        "campbell",
        "--ross",
        &file,
        "--to-rad-s",
        "1000",
        "--steps",
        "3",
        "--modes",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("mode1_hz") && out.contains(" B") && out.contains("rad_s"),
        "{out}"
    );
}

/// A conical shaft on ROSS magnetic bearings (`scripts/ross_reference.py`): the AMBs are
/// listed with their electromagnet and PID, closed-loop modes beside ROSS's
/// equivalent-coefficient ones, and the open-loop AMB plant is reduced.
#[test]
fn model_fe_of_a_ross_rotor_on_magnetic_bearings() {
    let file = format!("{ROSS}/amb_example.toml");
    let v = json(&["model", "fe", "--ross", &file, "--speed-rad-s", "500", "--json"]);
    let ambs = v["ross"]["ambs"].as_array().unwrap();
    assert_eq!(ambs.len(), 2, "{v}");
    assert_eq!(ambs[0]["kp"], 16000.0);
    assert!(!v["closed_loop_modes"].as_array().unwrap().is_empty(), "{v}");
    assert!(v["a"].is_array(), "AMB actuators and sensors give a reduced plant: {v}");
    // ROSS 2.3.0 at 500 rad/s: first damped frequency 32.2333 Hz (ross_frequencies_more.json).
    let wd = v["modes"][0]["frequency_hz"].as_f64().unwrap();
    assert!((wd - 32.2333).abs() < 1e-3, "{wd}");
    let (code, out, err) = amb(&["model", "fe", "--ross", &file, "--speed-rad-s", "500"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("magnetic bearings") && out.contains("closed loop with the PIDs") && out.contains("ks -3.3436e5"),
        "{out}"
    );
    let conical = format!("{ROSS}/tapered_example.toml");
    let v = json(&["model", "fe", "--ross", &conical, "--json"]);
    assert_eq!(v["ross"]["shaft_elements"], 8);
}

#[test]
fn a_rotor_only_file_is_enough_for_model_fe_and_campbell() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("rotor.toml");
    std::fs::write(&p, ROTOR_ONLY).unwrap();
    let ps = p.to_str().unwrap();
    let v = json(&["model", "fe", "--config", ps, "--speed-rpm", "3000", "--json"]);
    assert!(v["modes"].as_array().unwrap().len() >= 4, "{v}");
    assert!(v.get("a").is_none());
    let c = json(&["campbell", "--config", ps, "--to-rpm", "9000", "--steps", "4", "--json"]);
    assert_eq!(c["speeds_rpm"].as_array().unwrap().len(), 4);
}

#[test]
fn bad_rotor_inputs_are_one_line_errors() {
    let ross = format!("{ROSS}/compressor_example.toml");
    for (args, want) in [
        (vec!["model", "fe", "--ross", "/nonexistent/r.toml"], "r.toml"),
        (vec!["model", "fe", "--ross", &ross, "--elements", "10"], "elements"),
        (
            vec!["model", "fe", "--ross", &ross, "--table-range", "refuse"],
            "Bearing 0",
        ),
        (
            vec!["model", "fe", "--ross", &ross, "--speed-rad-s", "1e9"],
            "--speed-rad-s",
        ),
        (vec!["model", "fe", "--speed-rpm", "1e6"], "--speed-rpm"),
    ] {
        let (code, _, err) = amb(&args);
        assert_ne!(code, 0, "{args:?}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    }
    let (code, _, err) = amb(&["model", "fe", "--ross", &ross, "--config", "x.toml"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn unbalance_and_frequency_response_of_a_ross_rotor() {
    let file = format!("{ROSS}/rotor_example.toml");
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("u.csv");
    let plots = dir.path().join("plots");
    let v = json(&[
        "unbalance",
        "--ross",
        &file,
        "--unbalance",
        "3:0.001:0",
        "--at",
        "2,3",
        "--to-rad-s",
        "1000",
        "--steps",
        "51",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        plots.to_str().unwrap(),
        "--json",
    ]);
    // ROSS 2.3.0 at node 3, x, 100 rad/s: 2.026251377501771e-4 m, phase pi.
    let z = &v["x"][1][5];
    let (re, im) = (z[0].as_f64().unwrap(), z[1].as_f64().unwrap());
    assert!((re + 2.026251377501771e-4).abs() < 1e-12 && im.abs() < 1e-12, "{z}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 52);
    assert!(text.starts_with("speed_rad_s,speed_rpm,node2_x_amplitude_m"));
    assert!(plots.join("bode.svg").exists() && plots.join("polar.svg").exists());
    let f = json(&[
        "freq-response",
        "--ross",
        &file,
        "--input",
        "3:x",
        "--output",
        "2:y",
        "--speed-rad-s",
        "300",
        "--points",
        "50",
        "--json",
    ]);
    assert_eq!(f["response"].as_array().unwrap().len(), 50);
    for (args, want) in [
        (
            vec!["unbalance", "--ross", &file, "--unbalance", "3", "--at", "2"],
            "NODE:KG_M",
        ),
        (
            vec!["unbalance", "--ross", &file, "--unbalance", "30:0.1", "--at", "2"],
            "0..=6",
        ),
        (
            vec![
                "unbalance",
                "--ross",
                &file,
                "--unbalance",
                "3:0.1",
                "--at",
                "2",
                "--steps",
                "1",
            ],
            "--steps",
        ),
        (
            vec!["freq-response", "--ross", &file, "--input", "3:z", "--output", "2:x"],
            "--input",
        ),
        (
            vec![
                "freq-response",
                "--ross",
                &file,
                "--input",
                "3:x",
                "--output",
                "2:x",
                "--from-hz",
                "0",
            ],
            "--from-hz",
        ),
    ] {
        let (code, _, err) = amb(&args);
        assert_ne!(code, 0, "{args:?}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    }
}

#[test]
fn campbell_csv_has_whirl_at_every_point_and_speeds_are_checked_against_the_rig() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("c.csv");
    let file = format!("{ROSS}/rotor_example.toml");
    let (code, _, err) = amb(&[
        "campbell",
        "--ross",
        &file,
        "--to-rad-s",
        "800",
        "--steps",
        "3",
        "--modes",
        "2",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(
        lines[0].contains("mode2_whirl") && lines[2].contains("Backward") && lines[2].contains("Forward"),
        "{text}"
    );
    let (code, _, err) = amb(&["campbell", "--to-rpm", "20000"]);
    assert_ne!(code, 0);
    assert!(err.contains("--to-rpm") && err.contains("max_speed_rpm"), "{err}");
}

#[test]
fn model_convert_writes_an_fe_file_that_model_fe_reads() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("compressor.toml");
    let os = out.to_str().unwrap();
    let file = format!("{ROSS}/compressor_example.toml");
    let v = json(&["model", "convert", "--ross", &file, "--out", os, "--json"]);
    assert_eq!(v["bearings"], 14, "{v}");
    // The converted file gives ROSS's first mode at 500 rad/s (ross_frequencies.json:
    // natural 313.778634990 Hz, the critically damped first mode).
    let m = json(&["model", "fe", "--config", os, "--speed-rad-s", "500", "--json"]);
    let wn = m["modes"][0]["natural_frequency_hz"].as_f64().unwrap();
    assert!((wn / 313.778634990 - 1.0).abs() < 1e-6, "{wn}");
    // Replaced when amb wrote it, refused otherwise; the damped rotor is refused by name.
    let (code, _, err) = amb(&["model", "convert", "--ross", &file, "--out", os]);
    assert_eq!(code, 0, "{err}");
    let mine = dir.path().join("mine.toml");
    std::fs::write(&mine, "my notes\n").unwrap();
    let (code, _, err) = amb(&["model", "convert", "--ross", &file, "--out", mine.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(err.contains("not replaced"), "{err}");
    assert_eq!(std::fs::read_to_string(&mine).unwrap(), "my notes\n");
    let damped = format!("{ROSS}/rotor_example_with_damping.toml");
    let (code, _, err) = amb(&["model", "convert", "--ross", &damped, "--out", os]);
    assert_ne!(code, 0);
    assert!(err.contains("alpha"), "{err}");
}

/// Issue 20 item 5: a speed in rad/s wherever a speed is taken, converted to the rpm the
/// rig's configuration uses; the two flags for one speed conflict.
#[test]
fn speeds_in_rad_s_beside_rpm() {
    let w = 6000.0 * std::f64::consts::PI / 30.0;
    let ws = format!("{w}");
    let v = json(&["model", "analytic", "--speed-rad-s", &ws, "--json"]);
    assert!(
        (v["speed_rpm"].as_f64().unwrap() - 6000.0).abs() < 1e-9,
        "{}",
        v["speed_rpm"]
    );
    let v = json(&[
        "rig",
        "run",
        "--speed-rad-s",
        &ws,
        "--ramp-to-rad-s",
        "0",
        "--duration",
        "0.02",
        "--json",
    ]);
    let (from, to) = (v["from_rpm"].as_f64().unwrap(), v["to_rpm"].as_f64().unwrap());
    assert!((from - 6000.0).abs() < 1e-9 && to == 0.0, "{v}");
    for args in [
        vec!["model", "analytic", "--speed-rad-s", "1", "--speed-rpm", "1"],
        vec!["rig", "run", "--speed-rad-s", "1", "--speed-rpm", "1"],
        vec!["rig", "sweep", "--from-rad-s", "1", "--from-rpm", "1"],
        vec!["identify", "--speed-rad-s", "1", "--speed-rpm", "1", "--data", "x.csv"],
    ] {
        let (code, _, err) = common::amb(&args);
        assert!(code != 0 && err.contains("cannot be used with"), "{args:?}: {err}");
    }
    let (code, _, err) = common::amb(&["rig", "run", "--speed-rad-s", "1e4"]);
    assert!(code != 0 && err.lines().count() == 1 && err.contains("rpm"), "{err}");
}
