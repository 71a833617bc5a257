//! `rigs/mbrotor.toml [fe]` keeps the seed's mass (within 5 %) and its free-free bending
//! frequencies equal the seed's impact test (Table 2.1: 107.5 Hz within 3%, 293.0 Hz within
//! 8%, 527.5 Hz within 15%). Also: matrix properties of the assembly.

use rotor::fe::{FeRotor, FeRotorConfig};
use rotor::modal::free_free_hz;

fn mbrotor() -> FeRotorConfig {
    FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap()
}

/// The calibrated reconstruction (study::calibration) keeps the seed's mass within 5 %; its
/// la, lb and inertias no longer reproduce the analytic model's (the seed's FE model did not
/// either: Table 2.2, 50.6 Hz against 55.9 Hz).
#[test]
fn rigid_body_targets() {
    let cfg = mbrotor();
    let rb = FeRotor::new(&cfg).unwrap().rigid_body();
    assert!(
        (rb.mass - 1.54).abs() <= 0.05 * 1.54,
        "mbrotor.toml mass {:.4} kg vs the seed's 1.54 kg",
        rb.mass
    );
    let (za, zb) = (cfg.actuators[0].position_m, cfg.actuators[1].position_m);
    assert!(
        za < rb.z_cm && rb.z_cm < zb,
        "the centre of mass lies between the bearings"
    );
}

#[test]
fn impact_test_frequencies() {
    let r = FeRotor::new(&mbrotor()).unwrap();
    let f: Vec<f64> = free_free_hz(&r).unwrap().into_iter().filter(|&x| x > 1.0).collect();
    for (k, (want, tol)) in [(107.5, 0.03), (293.0, 0.08), (527.5, 0.15)].into_iter().enumerate() {
        assert!(
            (f[k] - want).abs() <= tol * want,
            "seed Table 2.1 impact test mode pair {}: {:.2} Hz vs {want}",
            k + 1,
            f[k]
        );
    }
}

#[test]
fn matrix_properties() {
    let r = FeRotor::new(&mbrotor()).unwrap();
    let sym = |m: &lti::Mat<f64>| (m - m.transpose()).norm_max() <= 1e-12 * m.norm_max();
    assert!(sym(&r.m) && sym(&r.k_shaft), "M and K symmetric");
    assert!(
        (&r.g + r.g.transpose()).norm_max() <= 1e-14 * r.g.norm_max(),
        "G skew-symmetric"
    );
    let (lam, phi) = rotor::modal::free_free(&r).unwrap();
    // Four rigid modes free-free (two per plane), then positive eigenvalues.
    let scale = lam.last().unwrap().abs();
    assert_eq!(lam.iter().filter(|l| l.abs() <= 1e-9 * scale).count(), 4, "rigid modes");
    assert!(lam.iter().all(|&l| l >= -1e-9 * scale), "K positive semi-definite");
    // Mass normalisation Phi^T M Phi = I on the lowest 20 modes (the shift-invert eigensolver
    // resolves the low end of the spectrum; the top modes of a fine mesh are not used).
    let low = phi.as_ref().subcols(0, 20);
    let ortho = low.transpose() * &r.m * low - lti::Mat::<f64>::identity(20, 20);
    assert!(ortho.norm_max() < 1e-9, "Phi^T M Phi = I: {:e}", ortho.norm_max());
}
