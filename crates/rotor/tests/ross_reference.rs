//! ROSS 2.3.0 (`reference/ross/`, copied from the project's `shared/reference/ross/`):
//! rotors saved by `Rotor.save` and ROSS's natural
//! frequencies from `Rotor.run_modal(speed, num_modes=24)` at 0 and 500 rad/s (12 modes per
//! speed, undamped `wn_hz` and damped `wd_hz`).
//!
//! ROSS's list holds the 12 eigenvalue pairs of smallest magnitude (shift-invert about 0),
//! sorted by damped frequency, including its axial and torsional modes (whirl "None"), which
//! amb does not model; amb's list is selected the same way ([`lowest_modes`]) from its lateral
//! modes and compared with ROSS's lateral ones in order.

use rotor::fe::table::Coefficient;
use rotor::fe::{ross, FeRotor, TableRange};
use rotor::modal::{lowest_modes, supported_modes, Mode, Whirl};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/ross");

/// ROSS's modes of one rotor at one speed: `(wn, wd, whirl)`, from the project's file or,
/// for the conical and the AMB rotor, from `ross_frequencies_more.json` (written by
/// `scripts/ross_reference.py` with ROSS 2.3.0).
fn ross_modes(rotor: &str, speed: &str) -> Vec<(f64, f64, String)> {
    let read = |f: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(format!("{DIR}/{f}")).unwrap()).unwrap()
    };
    let mut r = read("ross_frequencies.json");
    if r["rotors"][rotor].is_null() {
        r = read("ross_frequencies_more.json");
    }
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

/// A conical, partly hollow shaft (8 elements, outer diameter 50 -> 90 -> 50 mm, bore 0 ->
/// 10 -> 20 mm), a disk and two 1 MN/m bearings: ROSS 2.3.0's Genta-Gugliotta element against
/// amb's (rotor::fe::taper).
#[test]
fn conical_elements_agree_with_ross() {
    let rotor = import("tapered_example", TableRange::Refuse);
    for speed in ["0.0", "500.0"] {
        let (dn, dd, _) = compare(&rotor, "tapered_example", speed);
        // The same tolerance as the uniform rotors: the same formulas, so rounding only; a
        // wrong geometric coefficient or mid-section shear parameter shows at 1e-4 or more.
        assert!(
            dn <= 1e-8 && dd <= 1e-8,
            "ROSS 2.3.0 tapered_example at {speed} rad/s: natural {dn:e}, damped {dd:e}"
        );
    }
}

/// The conical shaft on two ROSS `MagneticBearingElement`s with PID gains
/// (`scripts/ross_reference.py`): amb's linearisation and PID give ROSS's saved equivalent
/// coefficients; the modes from those coefficients agree with ROSS at 500 rad/s; the closed
/// loop with the PID's own states is stable, and its modes are near the equivalent-coefficient
/// modes evaluated at each mode's own frequency.
#[test]
fn magnetic_bearings_agree_with_ross() {
    use rotor::fe::ross_amb::closed_loop_modes;
    let text = std::fs::read_to_string(format!("{DIR}/amb_example.toml")).unwrap();
    let (rotor, summary) = ross::from_toml(&text, TableRange::Refuse).unwrap();
    assert_eq!((summary.magnetic_bearings, summary.ambs.len()), (2, 2));
    let doc: toml::Table = text.parse().unwrap();
    let mut worst = 0.0_f64;
    for amb in &summary.ambs {
        let t = doc[&amb.name].as_table().unwrap();
        let v = |k: &str| -> Vec<f64> { t[k].as_array().unwrap().iter().map(|x| x.as_float().unwrap()).collect() };
        let (w, kxx, cxx) = (v("frequency"), v("kxx"), v("cxx"));
        for i in 0..w.len() {
            let (k, c) = amb.equivalent(w[i]);
            worst = worst
                .max(((k - kxx[i]) / kxx[i]).abs())
                .max(((c - cxx[i]) / cxx[i]).abs());
        }
    }
    // Measured: 4.1e-15. ROSS computes the same closed forms through python-control's
    // frequency response, so rounding only; a wrong cos(alpha) or mu0 shows at 1e-2 or more.
    assert!(
        worst <= 1e-9,
        "ROSS 2.3.0 amb_example: k, c from g0..n_f differ from the saved table by {worst:e}"
    );
    // At 500 rad/s (inside the 1..1e4 rad/s tables). Not at standstill: the integral term
    // makes c(w) ~ -ki ki_pid / w^2 unbounded as w -> 0, and ROSS evaluates its spline
    // extrapolated to 0 rad/s, a number of no physical meaning.
    let (dn, dd, _) = compare(&rotor, "amb_example", "500.0");
    assert!(
        dn <= 1e-6 && dd <= 1e-6,
        "ROSS 2.3.0 amb_example at 500 rad/s: natural {dn:e}, damped {dd:e}"
    );
    let cl = closed_loop_modes(&rotor, &summary.ambs, 500.0).unwrap();
    assert!(cl.iter().all(|m| m.eigenvalue[0] < 0.0), "closed loop unstable: {cl:?}");
    // Each lightly damped closed-loop mode against the rotor with ROSS's coefficients taken
    // at that mode's own frequency (constant): the equivalent-coefficient model is exact for
    // s = jw, so the two differ by the mode's damping times how fast C(jw) changes over the
    // mode's bandwidth. Measured: 8.6e-4 at 31 Hz (zeta 0.19), 5.5e-3 at 644 Hz (zeta 0.08,
    // near the 796 Hz derivative-filter corner), 9.2e-4 at 1161 Hz (zeta 0.026): at most
    // 0.07 zeta. Bound 0.1 zeta; a wrong sign or gain in the PID states is O(1).
    let mut checked = 0;
    for m in cl
        .iter()
        .filter(|m| m.damping_ratio < 0.3 && m.frequency_hz > 5.0 && m.frequency_hz < 1500.0)
    {
        let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
        let mut frozen = rotor.clone();
        for b in frozen.speed_bearings.iter_mut() {
            let amb = summary.ambs.iter().find(|a| a.name == b.name).unwrap();
            let (k, c) = amb.equivalent(w);
            b.k = [
                Coefficient::Constant(k),
                Coefficient::Constant(0.0),
                Coefficient::Constant(0.0),
                Coefficient::Constant(k),
            ];
            b.c = [
                Coefficient::Constant(c),
                Coefficient::Constant(0.0),
                Coefficient::Constant(0.0),
                Coefficient::Constant(c),
            ];
        }
        let eq = supported_modes(&frozen, 500.0).unwrap();
        let near = eq
            .iter()
            .map(|e| ((e.frequency_hz - m.frequency_hz) / m.frequency_hz).abs())
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "closed loop {:.3} Hz zeta {:.4}: equivalent-coefficient mode within {near:.2e}",
            m.frequency_hz, m.damping_ratio
        );
        assert!(
            near <= 0.1 * m.damping_ratio,
            "amb_example: closed-loop mode {:.3} Hz (zeta {:.3}) has no equivalent-coefficient mode within {near:e}",
            m.frequency_hz,
            m.damping_ratio
        );
        checked += 1;
    }
    assert!(
        checked >= 4,
        "amb_example: only {checked} lightly damped closed-loop modes"
    );
}

/// The AMB rotor through the converter: its magnetic bearings become actuators with
/// collocated sensors (the AMB plant) beside their coefficient tables (the modes, as ROSS),
/// and the PID is named in a note.
#[test]
fn converted_amb_rotor_keeps_plant_and_modes() {
    use rotor::fe::ross_convert;
    let text = std::fs::read_to_string(format!("{DIR}/amb_example.toml")).unwrap();
    let e = ross_convert::to_fe_config(&text).unwrap_err().to_string();
    // The AMB rotor's shaft is conical, which [fe] cannot describe: refused by name.
    assert!(e.contains("conical") && e.contains("ShaftElement"), "{e}");
    // The same AMBs on a uniform shaft: convert and compare with the import.
    let uniform = std::fs::read_to_string(format!("{DIR}/rotor_example.toml")).unwrap();
    let doc: toml::Table = text.parse().unwrap();
    let mut extra = String::new();
    for (name, v) in &doc {
        if name.starts_with("BearingElement_amb") {
            let mut t = v.as_table().unwrap().clone();
            t.insert(
                "n".into(),
                toml::Value::Integer(if name.ends_with('0') { 0 } else { 6 }),
            );
            let mut one = toml::Table::new();
            one.insert(name.clone(), toml::Value::Table(t));
            extra += &toml::to_string(&one).unwrap();
        }
    }
    let mut base: toml::Table = uniform.parse().unwrap();
    base.retain(|k, _| !k.starts_with("BearingElement"));
    let file = format!("{}\n{extra}", toml::to_string(&base).unwrap());
    let (imported, summary) = ross::from_toml(&file, TableRange::Clamp).unwrap();
    let (cfg, notes) = ross_convert::to_fe_config(&file).unwrap();
    assert_eq!((cfg.actuators.len(), cfg.sensors.len(), summary.ambs.len()), (2, 2, 2));
    assert!(notes.iter().any(|n| n.contains("PID")), "{notes:?}");
    let converted = FeRotor::new(&cfg).unwrap();
    for (a, b) in [
        (&imported.k_actuators, &converted.k_actuators),
        (&imported.b_current, &converted.b_current),
        (&imported.c_sensors, &converted.c_sensors),
    ] {
        let d = (a - b).norm_max() / a.norm_max();
        assert!(
            d <= 1e-12,
            "converted AMB rotor: actuator/sensor matrices differ by {d:e}"
        );
    }
    let (ma, mb) = (
        supported_modes(&imported, 500.0).unwrap(),
        supported_modes(&converted, 500.0).unwrap(),
    );
    for (x, y) in ma.iter().zip(&mb).take(12) {
        let d = ((x.frequency_hz - y.frequency_hz) / x.frequency_hz).abs();
        assert!(
            d <= 1e-9,
            "converted AMB rotor at 500 rad/s: {} vs {} Hz",
            x.frequency_hz,
            y.frequency_hz
        );
    }
}
