//! Campbell diagram: the reduced-basis solve (40 non-rotating supported modes, as the CLI
//! and report use) against the full model, and critical speeds against a direct check.

use rotor::fe::{FeRotor, FeRotorConfig};
use rotor::modal::{campbell, CampbellOptions};

fn mbrotor() -> FeRotorConfig {
    FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap()
}

#[test]
fn reduced_basis_matches_full_model_first_eight_modes() {
    let r = FeRotor::new(&mbrotor()).unwrap();
    let speeds: Vec<f64> = (0..21).map(|k| 500.0 * k as f64).collect();
    let full = campbell(
        &r,
        &speeds,
        CampbellOptions {
            modes: 8,
            basis_modes: None,
        },
    )
    .unwrap();
    let red = campbell(
        &r,
        &speeds,
        CampbellOptions {
            modes: 8,
            basis_modes: Some(40),
        },
    )
    .unwrap();
    let mut worst = 0.0f64;
    for (s, (a, b)) in full.modes.iter().zip(&red.modes).enumerate() {
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            let e = (x.frequency_hz - y.frequency_hz).abs() / x.frequency_hz;
            worst = worst.max(e);
            // Issue 3: the first eight lateral frequencies within 0.1% of the full model.
            assert!(
                e < 1e-3,
                "Campbell speed {} rpm mode {}: reduced {} vs full {} Hz",
                speeds[s],
                k + 1,
                y.frequency_hz,
                x.frequency_hz
            );
            // At standstill the pairs are degenerate and any combination is an eigenvector.
            if speeds[s] > 0.0 {
                assert_eq!(x.whirl, y.whirl, "whirl label at {} rpm mode {}", speeds[s], k + 1);
            }
        }
    }
    eprintln!("reduced-basis Campbell: worst relative frequency error {worst:.2e}");
    assert_eq!(full.critical_speeds.len(), red.critical_speeds.len());
}

#[test]
fn critical_speeds_are_one_x_crossings() {
    let r = FeRotor::new(&mbrotor()).unwrap();
    let speeds: Vec<f64> = (0..41).map(|k| 250.0 * k as f64).collect();
    let c = campbell(
        &r,
        &speeds,
        CampbellOptions {
            modes: 8,
            basis_modes: Some(40),
        },
    )
    .unwrap();
    assert!(!c.critical_speeds.is_empty());
    for cs in &c.critical_speeds {
        // At the critical speed the mode's damped frequency equals the rotation frequency:
        // check with a direct full solve (linear interpolation of a 250 rpm grid: 0.5%).
        let m = rotor::modal::supported_modes(&r, rotor::rpm_to_rad_s(cs.speed_rpm)).unwrap();
        let f1x = cs.speed_rpm / 60.0;
        let hit = m
            .iter()
            .any(|x| x.whirl == cs.whirl && (x.frequency_hz - f1x).abs() < 5e-3 * f1x);
        assert!(
            hit,
            "critical speed {} rpm: no {:?} mode at {f1x} Hz",
            cs.speed_rpm, cs.whirl
        );
        assert!(m
            .iter()
            .filter(|x| (x.frequency_hz - f1x).abs() < 5e-3 * f1x)
            .all(|x| x.damping_ratio < rotor::modal::CRITICAL_DAMPING_LIMIT));
    }
}
