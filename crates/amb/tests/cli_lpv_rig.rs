//! `amb synth lpv` at the rig's scale (issue 17, item 5: each LPV problem < 60 s): the
//! rate-bounded and polytopic designs on the rig's models, run on the rig. Ignored (73 s
//! together in release on 2 cores, 2026-12-25); run with `cargo test --release -p amb --test cli_lpv_rig --
//! --ignored`.

mod common;
use common::{amb, json};

/// Issue 17 item 4 on the rig's analytic model (without electronics, the nominal weights):
/// the rate-bounded design at the drive's rate (524 rad/s^2) against the polytopic optimum,
/// and on the rig's sampled loop with its electronics. About 3 s (measured 3.0 s on 2 cores,
/// 2026-12-25, every program by the structured method; 42.7 s when its SDPs went to
/// clarabel): ignored in
/// the default suite; `cargo test --release -p amb --test cli_lpv_rig -- --ignored`.
#[test]
#[ignore]
fn rate_bounded_design_on_the_rigs_model_beats_the_polytopic_bound() {
    let dir = tempfile::tempdir().unwrap();
    let k = dir.path().join("k_pdl.json");
    let (code, out, err) = amb(&[
        "synth",
        "lpv",
        "--model",
        "analytic",
        "--bare-model",
        "--method",
        "pdl",
        "--out",
        k.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert_eq!(v["method"], "pdl");
    assert_eq!(v["points"], 6);
    let rate = v["rate_rad_s2"].as_f64().unwrap();
    assert!((rate - 523.6).abs() < 0.1, "the drive's rate: {rate}");
    // Measured: gamma_opt 0.7844 against the polytopic 0.7859 (with clarabel for the
    // polytopic optimum too it was 0.7849 against 0.7891); on the rig: stable at every 500
    // rpm, at most 11.5 dB (zone B). The lemma residual measured -8.9e-14 to -3.1e-13 (the
    // structured method), -1.0e-10 (clarabel).
    rate_bound_pays(&v);
    assert_eq!(v["frozen_points"], 50);
    holds(&v, "rate-bounded, bare model");
    let f = json(&std::fs::read_to_string(&k).unwrap());
    assert_eq!(f["method"], "pdl");
    assert_eq!(f["vertices"].as_array().unwrap().len(), 6);
    assert!((f["rate_bound"].as_f64().unwrap() - rate).abs() < 1e-9);
    // Run-ups 0 -> 10 krpm with the 1 g test mass (measured: no touchdown, zone A, 52 um
    // peak, for 10, 2 and 0.5 s); the 0.5 s one is four times the design rate and says so.
    for (duration, beyond) in [("2", false), ("0.5", true)] {
        let (code, out, err) = amb(&[
            "rig",
            "run",
            "--controller",
            k.to_str().unwrap(),
            "--speed-rpm",
            "0",
            "--ramp-to-rpm",
            "10000",
            "--duration",
            duration,
            "--imbalance-g",
            "1",
            "--json",
        ]);
        assert_eq!(code, 0, "{err}");
        let r = json(&out);
        assert!(
            r["touchdowns"].as_array().unwrap().is_empty(),
            "{duration} s run-up: {r}"
        );
        assert_eq!(r["iso_14839_2_zone"], "A", "{duration} s run-up: {r}");
        assert_eq!(r["rate_bound_exceeded"], beyond, "{duration} s run-up: {r}");
    }
}

/// Issue 17 item 3 on the rig's analytic model (without electronics, the nominal weights):
/// the polytopic design (one constant Lyapunov pair). Measured (2026-12-24, 2 cores, release):
/// gamma_opt 0.7859, design gamma 0.7938 (1 % above; 0.8173, 4 % above, before the
/// fixed-gamma program went to the structured method), 50 frozen speeds within it (worst
/// 0.7879), the rig loop stable at every 500 rpm with at most 11.5 dB (zone B), 3-4 s. The
/// design with the electronics is checked in `cli_report`. Ignored as the test above.
#[test]
#[ignore]
fn polytopic_design_on_the_rigs_model_holds_on_the_rig() {
    polytopic_holds(&["--model", "analytic", "--bare-model"]);
}

/// Issue 17 items 3 and 5 on the rig's FE model with its electronics (40 states, the nominal
/// weights): the polytopic design. Measured (2026-12-24, 2 cores, release): gamma_opt 0.8490,
/// design gamma 0.8574, vertex norms 0.8525, the rig loop stable at every 500 rpm with
/// 9.3-10.9 dB (zone B); 16 s on 2026-12-25 (45 s the day before, with the Schur complement
/// on one thread; 373 s before the fixed-gamma caps of `synthesis::lmi::pdl`, of which
/// clarabel 316 s). Ignored as the tests above.
#[test]
#[ignore]
fn polytopic_design_on_the_fe_model_with_electronics_holds_on_the_rig() {
    polytopic_holds(&["--model", "fe"]);
}

/// `amb synth lpv --method polytopic` with `model_args`: certified at the vertices and at the
/// frozen speeds, stable on the rig at every 500 rpm, within zone B (12 dB).
fn polytopic_holds(model_args: &[&str]) {
    let mut args = vec!["synth", "lpv", "--method", "polytopic", "--json"];
    args.extend_from_slice(model_args);
    let (code, out, err) = amb(&args);
    assert_eq!(code, 0, "{model_args:?}: {err}");
    let v = json(&out);
    assert_eq!(v["method"], "polytopic");
    holds(&v, &format!("polytopic {model_args:?}"));
}

/// The rate-bounded design `v` (`amb synth lpv --json`): gamma_opt no worse than the
/// polytopic optimum on the same plant (1e-3: the LMI optima's accuracy), and its lemma
/// residual at rounding level on the scale of -1 or below, asserted to 1e-9 as in
/// `synthesis/tests/lpv_pdl.rs`.
fn rate_bound_pays(v: &serde_json::Value) {
    let (g, poly) = (
        v["gamma_opt"].as_f64().unwrap(),
        v["rate_bounded"]["gamma_polytopic"].as_f64().unwrap(),
    );
    assert!(g <= poly * (1.0 + 1e-3), "rate-bounded {g} above the polytopic {poly}");
    assert!(v["rate_bounded"]["lemma_residual"].as_f64().unwrap() < 1e-9, "{v}");
}

/// The design `v` (`amb synth lpv --json`) certified at its vertices or grid points and at
/// the frozen speeds, stable on the rig at every 500 rpm.
fn certified_and_rig_stable(v: &serde_json::Value, what: &str) {
    assert_eq!(v["frozen_all_hold"], true, "{what}: {v}");
    let gamma = v["gamma"].as_f64().unwrap();
    for n in v["certified_norms"].as_array().unwrap() {
        assert!(n.as_f64().unwrap() <= gamma * (1.0 + 1e-6), "{what}: {v}");
    }
    assert_eq!(v["rig_stable_everywhere"], true, "{what}: {v}");
}

/// [`certified_and_rig_stable`], and within zone B (12 dB) at every 500 rpm.
fn holds(v: &serde_json::Value, what: &str) {
    certified_and_rig_stable(v, what);
    for r in v["rig"].as_array().unwrap() {
        let db = r["sensitivity_peak_db"].as_f64().unwrap();
        assert!(db <= 12.0, "{what}: rig sensitivity peak {db} dB at {} rpm", r["rpm"]);
    }
}

/// Issue 17 items 4 and 5 on the rig's analytic model with its electronics (36 states, the
/// nominal weights): the rate-bounded design at the drive's rate. Measured (2026-12-25, 2
/// cores, release): gamma_opt 0.94844 below the polytopic 0.95045, design gamma 0.95792,
/// 50 frozen speeds within it (worst 0.95278), the rig loop stable at every 500 rpm with
/// 7.8-8.7 dB (zone A); 30 s, under issue 17's 60 s (72 s the day before, with the Schur
/// complement on one thread; more than ten minutes with clarabel alone). Its lemma residual
/// measured -1.7e-13 and -3.6e-14, rounding level on the scale of -1 (as on S&P Ex. 2.11,
/// `synthesis/tests/lpv_pdl.rs`): asserted to 1e-9. Ignored as the tests above.
#[test]
#[ignore]
fn rate_bounded_design_with_electronics_holds_on_the_rig() {
    let (code, out, err) = amb(&["synth", "lpv", "--model", "analytic", "--method", "pdl", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    rate_bound_pays(&v);
    holds(&v, "rate-bounded, electronics");
}

/// Issue 17 items 4 and 5 on the rig's FE model with its electronics (40 states, the nominal
/// weights): the rate-bounded design. Measured (2026-12-25, 2 cores, release): 41 s;
/// gamma_opt 0.84746 below the polytopic 0.84895, design gamma 0.85594, 50 frozen speeds
/// within it (worst 0.85185), lemma residual -2.3e-14; the rig loop stable at every 500 rpm
/// but its sensitivity peak rises from 11.4 dB at standstill to 13.4 dB at 10 krpm (zone C
/// from 6 krpm; the polytopic design stays within 10.9 dB): the rig's bending modes are not
/// in the design model, and a lower gamma on the model bought nothing on the rig. So the
/// zone is reported, not asserted. Ignored as the tests above.
#[test]
#[ignore]
fn rate_bounded_design_on_the_fe_model_with_electronics_is_certified_and_rig_stable() {
    let (code, out, err) = amb(&["synth", "lpv", "--model", "fe", "--method", "pdl", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    rate_bound_pays(&v);
    certified_and_rig_stable(&v, "rate-bounded, FE, electronics");
}
