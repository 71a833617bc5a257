//! `amb uncertainty update` end to end (issue 16 item 4): one update with the location-scale
//! bound on the analytic model.

mod common;
use common::amb;

#[test]
fn one_location_scale_update_identifies_with_the_first_intelligent_controller() {
    let dir = tempfile::tempdir().unwrap();
    let k = dir.path().join("k.json");
    let (code, out, err) = amb(&[
        "uncertainty",
        "update",
        "--model",
        "analytic",
        "--estimator",
        "location-scale",
        "--iterations",
        "1",
        "--no-sweep",
        "--out",
        k.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("not JSON ({e}): {out}"));
    assert_eq!(v["estimator"], "location-scale", "{v}");
    let rows = v["iterations"].as_array().unwrap();
    assert_eq!(rows[0]["identified_with"], "seed PID", "{v}");
    assert!(rows[0]["bound_change_db"].is_null(), "{v}");
    // The analytic design on the location-scale W_delta is stable on the rig (asserted in
    // study's intelligent_rig), so the update runs with it in the loop.
    assert_eq!(rows[0]["stable_on_rig"], true, "{v}");
    assert_eq!(rows.len(), 2, "one update after the first design: {v}");
    assert_eq!(
        rows[1]["identified_with"], "intelligent controller of iteration 0",
        "{v}"
    );
    // The update runs at 0.15 A (three times the PID experiment's excitation): its redesign
    // is stable on the rig (with 0.05 A the bound moved 38.7 dB at 127-142 Hz, where the
    // first intelligent controller's loop left the FRF noise-dominated, and the redesign was
    // unstable).
    assert_eq!(v["excitation_a"], 0.15, "{v}");
    assert_eq!(rows[1]["stable_on_rig"], true, "{v}");
    let change = rows[1]["bound_change_db"].as_f64().unwrap();
    assert!(change.is_finite() && change >= 0.0, "{v}");
    // Stopped by its rule: settled exactly when the bound moved less than 1 dB.
    let expected = if change < 1.0 { "settled" } else { "iteration_limit" };
    assert_eq!(v["stop"], expected, "{v}");
    assert!(
        rows.iter()
            .all(|r| r["gamma"].as_f64().is_some_and(|g| g.is_finite() && g > 0.0)),
        "{v}"
    );
    let written: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&k).unwrap()).unwrap();
    assert!(
        written["a"].is_array() && written["dt"].as_f64().is_some_and(|dt| dt > 0.0),
        "{written}"
    );
}

#[test]
fn an_excitation_outside_its_range_is_a_one_line_error() {
    for bad in ["0", "1.5", "-0.1"] {
        let (code, _, err) = amb(&["uncertainty", "update", "--no-sweep", "--excitation-a", bad]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(
            err.contains("--excitation-a") && err.lines().count() == 1,
            "{bad}: {err}"
        );
    }
}
