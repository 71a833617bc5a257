//! FE rotor against Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines* (2010),
//! Examples 5.9.1, 5.9.2, 5.9.5 and 5.9.9 (values in `reference/friswell-examples.md`).
//! Tolerance: the published values carry 4-5 significant digits, so 1e-3 relative
//! (5.9.5 is printed in Hz with 4 digits: 2e-3).

use rotor::fe::{FeRotor, FeRotorConfig};
use rotor::modal::{supported_modes, Whirl};

fn config(elements: usize, disks: &str, bearings: &str) -> FeRotorConfig {
    let text = format!(
        r#"
shear = "cowper"
elements = {elements}
[[materials]]
name = "steel"
e_pa = 211e9
g_pa = 81.2e9
rho_kg_m3 = 7810
[[shaft]]
length_m = 1.5
outer_diameter_m = 0.05
material = "steel"
{disks}
{bearings}
"#
    );
    toml::from_str(&text).unwrap()
}

fn disk(name: &str, z: f64, od: f64) -> String {
    format!(
        "[[disks]]\nname = \"{name}\"\nposition_m = {z}\nannulus = \
        {{ material = \"steel\", outer_diameter_m = {od}, inner_diameter_m = 0.05, width_m = 0.07 }}\n"
    )
}

fn bearing(name: &str, z: f64, kxx: f64, kyy: f64, c: f64) -> String {
    format!("[[bearings]]\nname = \"{name}\"\nposition_m = {z}\nkxx = {kxx}\nkyy = {kyy}\ncxx = {c}\ncyy = {c}\n")
}

/// |eigenvalue| (rad/s) of the first six modes, sorted.
fn wn(cfg: &FeRotorConfig, rpm: f64) -> Vec<f64> {
    let r = FeRotor::new(cfg).unwrap();
    let mut v: Vec<f64> = supported_modes(&r, rotor::rpm_to_rad_s(rpm))
        .unwrap()
        .iter()
        .map(|m| m.natural_frequency_hz * 2.0 * std::f64::consts::PI)
        .collect();
    v.sort_by(f64::total_cmp);
    v.truncate(6);
    v
}

fn check(example: &str, got: &[f64], want: &[f64], tol: f64) {
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * w,
            "Friswell Ex. {example}, mode {}: {g:.3} vs published {w}",
            k + 1
        );
    }
}

fn ex591() -> FeRotorConfig {
    config(
        6,
        &(disk("d1", 0.5, 0.28) + &disk("d2", 1.0, 0.35)),
        &(bearing("b1", 0.0, 1e6, 1e6, 0.0) + &bearing("b2", 1.5, 1e6, 1e6, 0.0)),
    )
}

#[test]
fn example_5_9_1_isotropic_bearings() {
    let cfg = ex591();
    check(
        "5.9.1 (0 rpm)",
        &wn(&cfg, 0.0),
        &[86.66, 86.66, 274.31, 274.31, 716.78, 716.78],
        1e-3,
    );
    check(
        "5.9.1 (4000 rpm)",
        &wn(&cfg, 4000.0),
        &[85.39, 87.80, 251.78, 294.71, 600.18, 827.08],
        1e-3,
    );
}

#[test]
fn example_5_9_2_anisotropic_bearings_48_elements() {
    let cfg = config(
        48,
        &(disk("d1", 0.5, 0.28) + &disk("d2", 1.0, 0.35)),
        &(bearing("b1", 0.0, 1e6, 0.8e6, 0.0) + &bearing("b2", 1.5, 1e6, 0.8e6, 0.0)),
    );
    check(
        "5.9.2 (0 rpm)",
        &wn(&cfg, 0.0),
        &[82.65, 86.66, 254.52, 274.31, 679.49, 716.79],
        1e-3,
    );
    check(
        "5.9.2 (4000 rpm)",
        &wn(&cfg, 4000.0),
        &[82.33, 86.86, 239.64, 287.25, 583.49, 806.89],
        1e-3,
    );
}

#[test]
fn example_5_9_5_damped_bearings() {
    let cfg = config(
        6,
        &(disk("d1", 0.5, 0.28) + &disk("d2", 1.0, 0.35)),
        &(bearing("b1", 0.0, 1e6, 1e6, 3e3) + &bearing("b2", 1.5, 1e6, 1e6, 3e3)),
    );
    for (rpm, wn_hz, wd_hz) in [
        (
            0.0,
            [13.91, 13.91, 48.18, 48.18, 137.06, 137.06],
            [13.89, 13.89, 46.54, 46.54, 103.22, 103.22],
        ),
        (
            4000.0,
            [13.70, 14.09, 43.61, 52.18, 122.37, 149.81],
            [13.68, 14.07, 41.98, 50.65, 104.25, 105.66],
        ),
    ] {
        let r = FeRotor::new(&cfg).unwrap();
        let mut m = supported_modes(&r, rotor::rpm_to_rad_s(rpm)).unwrap();
        m.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
        let n: Vec<f64> = m.iter().take(6).map(|x| x.natural_frequency_hz).collect();
        let d: Vec<f64> = m.iter().take(6).map(|x| x.frequency_hz).collect();
        check(&format!("5.9.5 wn ({rpm} rpm)"), &n, &wn_hz, 2e-3);
        let mut d = d;
        d.sort_by(f64::total_cmp);
        let mut want = wd_hz;
        want.sort_by(f64::total_cmp);
        check(&format!("5.9.5 wd ({rpm} rpm)"), &d, &want, 2e-3);
    }
}

#[test]
fn example_5_9_9_overhung_disk() {
    let cfg = config(
        6,
        &disk("d", 1.5, 0.35),
        &(bearing("b1", 0.0, 1e7, 1e7, 0.0) + &bearing("b2", 1.0, 1e7, 1e7, 0.0)),
    );
    check(
        "5.9.9 (0 rpm)",
        &wn(&cfg, 0.0),
        &[90.14, 90.14, 630.73, 630.73, 830.43, 830.43],
        1e-3,
    );
    check(
        "5.9.9 (4000 rpm)",
        &wn(&cfg, 4000.0),
        &[76.19, 103.91, 565.99, 634.23, 647.75, 1174.2],
        1e-3,
    );
}

#[test]
fn forward_modes_stiffen_with_speed() {
    // Gyroscopic sign convention: the mode whose frequency rises with speed whirls forward.
    let r = FeRotor::new(&ex591()).unwrap();
    let m = supported_modes(&r, rotor::rpm_to_rad_s(4000.0)).unwrap();
    // modes 3/4 (the 251.78 / 294.71 pair): lower one backward, upper one forward.
    assert_eq!(m[2].whirl, Whirl::Backward, "{:?}", m[2]);
    assert_eq!(m[3].whirl, Whirl::Forward, "{:?}", m[3]);
}
