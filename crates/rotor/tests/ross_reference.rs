//! ROSS 2.3.0 (`reference/ross/`, copied from the project's `shared/reference/ross/`):
//! rotors saved by `Rotor.save` and ROSS's natural
//! frequencies from `Rotor.run_modal(speed, num_modes=24)` at 0 and 500 rad/s (12 modes per
//! speed, undamped `wn_hz` and damped `wd_hz`).
//!
//! ROSS's list holds the 12 eigenvalue pairs of smallest magnitude (shift-invert about 0),
//! sorted by damped frequency, including its axial and torsional modes (whirl "None"), which
//! amb does not model; amb's list is selected the same way ([`lowest_modes`]) from its lateral
//! modes and compared with ROSS's lateral ones in order.

use rotor::fe::{ross, FeRotor, TableRange};
use rotor::modal::{lowest_modes, supported_modes, Mode, Whirl};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/ross");

/// ROSS's modes of one rotor at one speed: `(wn, wd, whirl)`.
fn ross_modes(rotor: &str, speed: &str) -> Vec<(f64, f64, String)> {
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{DIR}/ross_frequencies.json")).unwrap()).unwrap();
    let m = &r["rotors"][rotor]["modal"][speed];
    let f = |k: &str| -> Vec<f64> { m[k].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect() };
    let w: Vec<String> = m["whirl"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    f("wn_hz")
        .into_iter()
        .zip(f("wd_hz"))
        .zip(w)
        .map(|((a, b), c)| (a, b, c))
        .collect()
}

fn import(name: &str, range: TableRange) -> FeRotor {
    let text = std::fs::read_to_string(format!("{DIR}/{name}.toml")).unwrap();
    ross::from_toml(&text, range).unwrap().0
}

/// amb's lateral modes against ROSS's lateral ones at `speed` (rad/s): the largest relative
/// differences of the natural and the damped frequencies, and the amb modes.
fn compare(rotor: &FeRotor, name: &str, speed: &str) -> (f64, f64, Vec<(Mode, String)>) {
    let ross: Vec<_> = ross_modes(name, speed).into_iter().filter(|m| m.2 != "None").collect();
    let amb = lowest_modes(supported_modes(rotor, speed.parse().unwrap()).unwrap(), ross.len());
    let (mut dn, mut dd) = (0.0_f64, 0.0_f64);
    let mut pairs = Vec::new();
    for (a, (wn, wd, whirl)) in amb.iter().zip(&ross) {
        dn = dn.max(((a.natural_frequency_hz - wn) / wn).abs());
        dd = dd.max(((a.frequency_hz - wd) / wd).abs());
        pairs.push((*a, whirl.clone()));
    }
    (dn, dd, pairs)
}

#[test]
fn constant_bearing_rotors_agree_with_ross_to_rounding() {
    for name in ["rotor_example", "rotor_example_with_damping"] {
        let rotor = import(name, TableRange::Refuse);
        for speed in ["0.0", "500.0"] {
            let (dn, dd, pairs) = compare(&rotor, name, speed);
            // Measured: at most 2.4e-9 (the damped rotor's 151.5 Hz mode at 500 rad/s), the
            // undamped one 1e-11. 1e-8 leaves the margin of two eigensolvers' rounding on a
            // 136-state problem; a modelling difference (shear, rotary inertia, proportional
            // damping, gyroscopics) shows at 1e-4 or more.
            assert!(
                dn <= 1e-8 && dd <= 1e-8,
                "ROSS 2.3.0 {name} at {speed} rad/s: natural frequencies differ by {dn:e}, damped by {dd:e}"
            );
            if speed == "500.0" {
                for (m, w) in &pairs {
                    let want = match w.as_str() {
                        "Forward" => Some(Whirl::Forward),
                        "Backward" => Some(Whirl::Backward),
                        _ => None,
                    };
                    if let Some(want) = want {
                        assert_eq!(
                            m.whirl, want,
                            "ROSS 2.3.0 {name} at 500 rad/s: whirl of the {:.3} Hz mode",
                            m.frequency_hz
                        );
                    }
                }
            }
        }
        // ROSS's modes amb does not have are speed-independent (axial and torsional
        // motion, decoupled from the gyroscopic lateral modes).
        let none = |s| -> Vec<f64> {
            ross_modes(name, s)
                .into_iter()
                .filter(|m| m.2 == "None")
                .map(|m| m.0)
                .collect()
        };
        let (a, b) = (none("0.0"), none("500.0"));
        assert!(!a.is_empty() && a.len() == b.len());
        for (x, y) in a.iter().zip(&b) {
            assert!(
                ((x - y) / x).abs() < 1e-9,
                "ROSS {name}: non-lateral mode {x} Hz at 0, {y} Hz at 500 rad/s"
            );
        }
    }
}

#[test]
fn compressor_with_tabulated_seals_agrees_with_ross() {
    let name = "compressor_example";
    // At 500 rad/s every table (bearings from 419 rad/s, seals from 209 or 419) covers the
    // speed. These frequencies are sensitive to how the two fluid bearings' tables are
    // interpolated: the not-a-knot interpolating spline instead of FITPACK's smoothing spline
    // (ROSS's UnivariateSpline, amb's rotor::fe::smoothing) misses by up to 2e-5 (1.3e-4 on
    // the damped frequency of the first, critically damped mode), linear interpolation by
    // 1e-3. Measured with the smoothing spline: natural 1.2e-9, damped 3.1e-8. Bound: the
    // issue's 1e-6.
    let rotor = import(name, TableRange::Refuse);
    let (dn, dd, _) = compare(&rotor, name, "500.0");
    assert!(
        dn <= 1e-6 && dd <= 1e-6,
        "ROSS 2.3.0 {name} at 500 rad/s: natural frequencies differ by {dn:e}, damped by {dd:e}"
    );
    // At standstill every table is 209-419 rad/s below its first point and ROSS
    // extrapolates the splines: with TableRange::Extrapolate amb does the same (measured
    // 1.6e-7 natural, 1.1e-7 damped; most likely the extrapolated end pieces amplifying a
    // smoothing parameter that FITPACK finds only to 0.1 % of s). Clamping (the default) gives
    // other bearings and so other modes; refusing names the bearing.
    let extrapolated = import(name, TableRange::Extrapolate);
    let (dn, dd, _) = compare(&extrapolated, name, "0.0");
    assert!(
        dn <= 1e-6 && dd <= 1e-6,
        "ROSS 2.3.0 {name} at 0 rad/s (extrapolated tables): natural {dn:e}, damped {dd:e}"
    );
    let e = supported_modes(&rotor, 0.0).unwrap_err().to_string();
    assert!(e.contains("Bearing") && e.contains("rad/s"), "{e}");
}

/// ROSS 2.3.0 `run_unbalance_response(node=3, 0.001 kg m, phase 0, 0..1000 rad/s, 51
/// points)` on rotor_example: amplitude and phase of x and y at nodes 2, 3, 4.
#[test]
fn unbalance_response_agrees_with_ross() {
    use rotor::response::{unbalance_response, Unbalance};
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{DIR}/rotor_example_unbalance.json")).unwrap()).unwrap();
    let v = |x: &serde_json::Value| -> Vec<f64> { x.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect() };
    let speeds = v(&r["frequency_rad_s"]);
    let rotor = import("rotor_example", TableRange::Refuse);
    let u = Unbalance {
        node: 3,
        magnitude_kg_m: 0.001,
        phase_rad: 0.0,
    };
    let resp = unbalance_response(&rotor, &[u], &speeds, &[2, 3, 4]).unwrap();
    let mut worst = (0.0_f64, String::new());
    for (k, node) in ["2", "3", "4"].iter().enumerate() {
        for (dir, amp) in [("x", &resp.x[k]), ("y", &resp.y[k])] {
            let abs = v(&r["nodes"][node][format!("{dir}_abs_m")]);
            let phase = v(&r["nodes"][node][format!("{dir}_phase_rad")]);
            let peak = abs.iter().copied().fold(0.0, f64::max);
            for (s, z) in amp.iter().enumerate() {
                let z = lti::Complex64::new(z[0], z[1]);
                let want = lti::Complex64::from_polar(abs[s], phase[s]);
                // Relative to the amplitude there, floored at 1e-6 of the curve's peak (at
                // standstill both are 0).
                let d = (z - want).norm() / abs[s].max(1e-6 * peak);
                if d > worst.0 {
                    worst = (
                        d,
                        format!("node {node} {dir} at {} rad/s: amb {z}, ROSS {want}", speeds[s]),
                    );
                }
            }
        }
    }
    // Measured: 1.7e-12 (the complex amplitude, so phase errors count too). 1e-6 is the
    // issue's bound; an error in the force convention or the gyroscopic sign is O(1).
    assert!(
        worst.0 <= 1e-6,
        "ROSS 2.3.0 rotor_example unbalance response: {:e} at {}",
        worst.0,
        worst.1
    );
}

/// The converter to amb's `[fe]` TOML (`amb model convert`), through the TOML text:
/// rotor_example, and the compressor with its sleeve elements as added masses modelled as
/// elements of their own, keep ROSS's frequencies; the damped rotor's proportional damping
/// is refused.
#[test]
fn converted_rotors_keep_ross_frequencies() {
    use rotor::fe::{ross_convert, FeRotorConfig};
    let load = |name: &str| {
        let text = std::fs::read_to_string(format!("{DIR}/{name}.toml")).unwrap();
        let (cfg, notes) = ross_convert::to_fe_config(&text).unwrap();
        // Through the TOML text, as a user would read it back.
        #[derive(serde::Serialize)]
        struct File<'a> {
            fe: &'a FeRotorConfig,
        }
        let text = toml::to_string(&File { fe: &cfg }).unwrap();
        let back = FeRotorConfig::from_rig_toml(&text).unwrap();
        (FeRotor::new(&back).unwrap(), notes)
    };
    let (r, notes) = load("rotor_example");
    assert!(notes.is_empty(), "{notes:?}");
    let (dn, dd, _) = compare(&r, "rotor_example", "500.0");
    assert!(dn <= 1e-8 && dd <= 1e-8, "converted rotor_example: {dn:e} / {dd:e}");
    let (r, notes) = load("compressor_example");
    assert!(!notes.is_empty() && notes[0].contains("added mass"), "{notes:?}");
    let (dn, dd, _) = compare(&r, "compressor_example", "500.0");
    eprintln!("converted compressor at 500 rad/s: natural {dn:e}, damped {dd:e}");
    assert!(
        dn <= 1e-6 && dd <= 1e-6,
        "converted compressor at 500 rad/s: {dn:e} / {dd:e}"
    );
    let text = std::fs::read_to_string(format!("{DIR}/rotor_example_with_damping.toml")).unwrap();
    let e = ross_convert::to_fe_config(&text).unwrap_err().to_string();
    assert!(e.contains("alpha") && e.contains("--ross"), "{e}");
}
