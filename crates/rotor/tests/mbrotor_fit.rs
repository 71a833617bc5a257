//! `rigs/mbrotor.toml [fe]` meets the geometry targets of the FE issue: rigid-body
//! properties equal to the analytic model's parameters (seed Sec. 2.1, each within 3%) and
//! free-free bending frequencies equal to the seed's impact test (Table 2.1: 107.5 Hz within
//! 3%, 293.0 Hz within 8%, 527.5 Hz within 15%). Also: matrix properties of the assembly.

use rotor::fe::{FeRotor, FeRotorConfig};
use rotor::modal::free_free_hz;

fn mbrotor() -> FeRotorConfig {
    FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap()
}

#[test]
fn rigid_body_targets() {
    let cfg = mbrotor();
    let r = FeRotor::new(&cfg).unwrap();
    let rb = r.rigid_body();
    let (za, zb) = (cfg.actuators[0].position_m, cfg.actuators[1].position_m);
    let checks = [
        ("mass (seed 1.54-1.549 kg)", rb.mass, 1.545, 0.03),
        (
            "transverse inertia about the CoM (seed Ix = Iy = 2.39e-2)",
            rb.transverse_inertia,
            2.39e-2,
            0.03,
        ),
        ("polar inertia (seed Iz = 4.12e-4)", rb.polar_inertia, 4.12e-4, 0.03),
        ("la (seed 0.153 m)", rb.z_cm - za, 0.153, 0.03),
        ("lb (seed 0.170 m)", zb - rb.z_cm, 0.170, 0.03),
    ];
    for (what, got, want, tol) in checks {
        assert!(
            (got - want).abs() <= tol * want,
            "mbrotor.toml {what}: {got:.5e} vs {want:.5e}"
        );
    }
    assert!(rb.mass >= 1.54 * 0.97 && rb.mass <= 1.549 * 1.03);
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
