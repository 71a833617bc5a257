//! Shift-invert Arnoldi (rotor::shift_invert) against the full eigenproblem: the Campbell
//! diagram of the ROSS rotors with tabulated bearings, every speed of ROSS's 21-speed grid.

use rotor::fe::{ross, FeRotor, TableRange};
use rotor::modal::{campbell, supported_modes, CampbellOptions, CRITICAL_DAMPING_LIMIT};

fn import(name: &str) -> FeRotor {
    let path = format!("{}/../../reference/ross/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    ross::from_toml(&std::fs::read_to_string(path).unwrap(), TableRange::Extrapolate)
        .unwrap()
        .0
}

#[test]
fn campbell_of_tabulated_rotors_matches_the_full_eigenproblem() {
    for name in ["compressor_example", "amb_example"] {
        let rotor = import(name);
        let speeds: Vec<f64> = (0..21).map(|k| 50.0 * k as f64 * 30.0 / std::f64::consts::PI).collect();
        let modes = 12;
        let c = campbell(
            &rotor,
            &speeds,
            CampbellOptions {
                modes,
                basis_modes: Some(40),
            },
        )
        .unwrap();
        let mut worst = 0.0_f64;
        for (s, got) in speeds.iter().zip(&c.modes) {
            // Arnoldi answered (no fallback to the full solve).
            let direct = rotor::shift_invert::first_resonant_modes(
                &rotor,
                rotor::rpm_to_rad_s(*s),
                modes,
                CRITICAL_DAMPING_LIMIT,
            )
            .unwrap();
            // (The AMB rotor has 72 states: small enough for the full solve, which it gets.)
            if name == "compressor_example" {
                assert!(direct.is_some(), "{name} at {s} rpm: Arnoldi did not converge");
            }
            let mut full = supported_modes(&rotor, rotor::rpm_to_rad_s(*s)).unwrap();
            full.retain(|m| m.damping_ratio <= CRITICAL_DAMPING_LIMIT);
            full.truncate(modes);
            assert_eq!(got.len(), full.len(), "{name} at {s} rpm: mode count");
            for (a, b) in got.iter().zip(&full) {
                let e = ((a.frequency_hz - b.frequency_hz) / b.frequency_hz)
                    .abs()
                    .max((a.damping_ratio - b.damping_ratio).abs());
                if e > worst {
                    eprintln!(
                        "{name} {s} rpm: {} Hz zeta {} vs full {} Hz zeta {}",
                        a.frequency_hz, a.damping_ratio, b.frequency_hz, b.damping_ratio
                    );
                }
                worst = worst.max(e);
                if *s > 0.0 {
                    assert_eq!(
                        a.whirl, b.whirl,
                        "{name} at {s} rpm: whirl of the {} Hz mode",
                        b.frequency_hz
                    );
                }
            }
        }
        eprintln!("{name}: Arnoldi Campbell vs full eigenproblem, worst {worst:e}");
        // Converged Ritz values (residual 1e-12 of |lambda|) of a non-normal pencil: 1e-8
        // leaves room for its eigenvalue condition numbers; the basis solve missed by 9e-2.
        assert!(
            worst <= 1e-8,
            "{name}: Arnoldi Campbell differs from the full eigenproblem by {worst:e}"
        );
    }
}
