//! Modal reduction (seed Sec. 2.2): retained eigenvalues against the full FE model, the
//! A0 + Omega A1 structure, physical coordinates, and the Euler-Bernoulli beam limits
//! (Blevins, *Formulas for Natural Frequency and Mode Shape*, 1979, Table 8-1:
//! free-free beta L = 4.7300, 7.8532; pinned-pinned beta L = n pi).

use lti::Complex64;
use rotor::fe::{FeRotor, FeRotorConfig};
use rotor::modal::first_order;
use rotor::reduction::{ReducedPlant, DEFAULT_MODES, SEED_EIGHTH_ORDER_MODES};

fn mbrotor() -> FeRotorConfig {
    FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap()
}

fn full_open_loop(r: &FeRotor, omega: f64) -> Vec<Complex64> {
    let k = &r.k_shaft + &r.k_actuators + &r.k_coupling;
    let a = first_order(&r.m, &k, &(&r.g * lti::matrix::scale(omega))).unwrap();
    lti::eig::eigenvalues(a.as_ref()).unwrap()
}

/// Largest relative distance of each reduced eigenvalue to the nearest full-model one.
fn worst_match(reduced: &[Complex64], full: &[Complex64]) -> f64 {
    reduced
        .iter()
        .map(|z| {
            full.iter()
                .map(|w| (z - w).norm() / w.norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

#[test]
fn retained_modes_match_the_full_model() {
    let r = FeRotor::new(&mbrotor()).unwrap();
    for count in [SEED_EIGHTH_ORDER_MODES, DEFAULT_MODES] {
        let red = ReducedPlant::new(&r, count).unwrap();
        let z0 = lti::analysis::poles(&red.state_space(0.0).unwrap()).unwrap();
        let e0 = worst_match(&z0, &full_open_loop(&r, 0.0));
        // At standstill the basis is an invariant subspace: exact up to rounding.
        assert!(e0 < 1e-6, "{count} modes at 0 rpm: relative eigenvalue error {e0:e}");
        let w = rotor::rpm_to_rad_s(6000.0);
        let z6 = lti::analysis::poles(&red.state_space(w).unwrap()).unwrap();
        let e6 = worst_match(&z6, &full_open_loop(&r, w));
        // At speed the gyroscopic coupling to truncated modes is lost. Measured: about
        // 2.5e-4 (4 modes) and 7.5e-4 (6 modes); the bound leaves a factor of ~7.
        assert!(e6 < 5e-3, "{count} modes at 6 krpm: relative eigenvalue error {e6:e}");
        eprintln!("{count} modes: eigenvalue error at 0 rpm {e0:.2e}, at 6 krpm {e6:.2e}");
    }
}

#[test]
fn two_point_basis_is_exact_at_both_speeds() {
    // Issue 3: "the reduced model reproduces the retained modes of the full model at 0 and
    // 6 krpm to 1e-6 relative". A fixed basis of `count` modes cannot (see above); adding the
    // 6 krpm mode shapes to the basis makes both exact (Galerkin argument).
    let r = FeRotor::new(&mbrotor()).unwrap();
    let w = rotor::rpm_to_rad_s(6000.0);
    for count in [SEED_EIGHTH_ORDER_MODES, DEFAULT_MODES] {
        let red = ReducedPlant::two_point(&r, count, w).unwrap();
        let one = ReducedPlant::new(&r, count).unwrap();
        for (label, om) in [("0 rpm", 0.0), ("6 krpm", w)] {
            // The retained modes: the one-point model's eigenvalue set, matched in the two-point model.
            let retained = lti::analysis::poles(&one.state_space(om).unwrap()).unwrap();
            let full = full_open_loop(&r, om);
            let tp = lti::analysis::poles(&red.state_space(om).unwrap()).unwrap();
            for z in &retained {
                let f = full
                    .iter()
                    .min_by(|a, b| (*a - z).norm().total_cmp(&(*b - z).norm()))
                    .unwrap();
                let t = tp
                    .iter()
                    .map(|q| (q - f).norm() / f.norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    t < 1e-6,
                    "two-point basis ({count} modes) at {label}: retained eigenvalue {f} reproduced to {t:e}"
                );
            }
        }
        eprintln!("two-point basis for {count} modes: {} states", red.a0.nrows());
    }
}

#[test]
fn structure_and_physical_coordinates() {
    let r = FeRotor::new(&mbrotor()).unwrap();
    let red = ReducedPlant::new(&r, SEED_EIGHTH_ORDER_MODES).unwrap();
    assert_eq!(red.a0.nrows(), 8, "the seed's eighth-order model");
    assert!(
        red.modal_lambda.iter().all(|&l| l < 0.0),
        "all four rigid-body modes unstable with ks < 0"
    );
    let p = red.physical(628.0).unwrap();
    for i in 0..4 {
        for j in 0..8 {
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((p.c()[(i, j)] - want).abs() < 1e-9, "physical C = [I 0]");
        }
    }
    let z1 = lti::analysis::poles(&p).unwrap();
    let z2 = lti::analysis::poles(&red.state_space(628.0).unwrap()).unwrap();
    assert!(worst_match(&z1, &z2) < 1e-9);
    assert!(
        ReducedPlant::new(&r, DEFAULT_MODES).unwrap().physical(0.0).is_err(),
        "6 modes, 4 sensors: not square"
    );
}

fn beam(elements: usize, bearings: &str) -> FeRotorConfig {
    toml::from_str(&format!(
        "shear = \"euler_bernoulli\"\nelements = {elements}\n[[materials]]\nname = \"s\"\ne_pa = 2e11\nrho_kg_m3 = \
            7800\nnu = 0.3\n[[shaft]]\nlength_m = 2.0\nouter_diameter_m = 0.01\nmaterial = \"s\"\n{bearings}"
    ))
    .unwrap()
}

#[test]
fn euler_bernoulli_limits() {
    // Slender (L/d = 200) beam: rotary inertia is negligible (relative effect ~ (pi r/L)^2 ~ 1e-5).
    let (e, rho, d, l) = (2e11f64, 7800f64, 0.01f64, 2.0f64);
    let (a, i) = (
        std::f64::consts::PI * d * d / 4.0,
        std::f64::consts::PI * d.powi(4) / 64.0,
    );
    let f = |bl: f64| bl * bl / (2.0 * std::f64::consts::PI * l * l) * (e * i / (rho * a)).sqrt();
    let r = FeRotor::new(&beam(40, "")).unwrap();
    let ff: Vec<f64> = rotor::modal::free_free_hz(&r)
        .unwrap()
        .into_iter()
        .filter(|&x| x > 1e-3)
        .collect();
    for (k, bl) in [4.730040745, 7.853204624].into_iter().enumerate() {
        assert!(
            (ff[k] - f(bl)).abs() < 1e-4 * f(bl),
            "free-free Euler-Bernoulli mode {}: {} vs {}",
            k + 1,
            ff[k],
            f(bl)
        );
    }
    // Pinned-pinned via very stiff supports at the ends.
    let pins = "[[bearings]]\nname = \"p1\"\nposition_m = 0.0\nkxx = 1e13\nkyy = 1e13\n[[bearings]]\nname = \
        \"p2\"\nposition_m = 2.0\nkxx = 1e13\nkyy = 1e13\n";
    let r = FeRotor::new(&beam(40, pins)).unwrap();
    let m = rotor::modal::supported_modes(&r, 0.0).unwrap();
    for (k, n) in [1.0, 2.0, 3.0].into_iter().enumerate() {
        let want = f(n * std::f64::consts::PI);
        assert!(
            (m[2 * k].frequency_hz - want).abs() < 1e-4 * want,
            "pinned-pinned mode {n}: {} vs {want}",
            m[2 * k].frequency_hz
        );
    }
}

#[test]
fn bad_input_is_named() {
    let mut cfg = mbrotor();
    cfg.shaft[0].inner_diameter_m = 0.02;
    assert!(FeRotor::new(&cfg)
        .unwrap_err()
        .to_string()
        .contains("fe.shaft[0].inner_diameter_m"));
    let mut cfg = mbrotor();
    cfg.disks[0].position_m = 0.9;
    assert!(FeRotor::new(&cfg)
        .unwrap_err()
        .to_string()
        .contains("disks[0] (disk 1).position_m"));
    let mut cfg = mbrotor();
    cfg.shaft[0].material = "unobtainium".into();
    let e = FeRotor::new(&cfg).unwrap_err().to_string();
    assert!(e.contains("unknown name \"unobtainium\"") && e.contains("steel"), "{e}");
    let mut cfg = mbrotor();
    cfg.shaft[0].length_m = -1.0;
    assert!(FeRotor::new(&cfg)
        .unwrap_err()
        .to_string()
        .contains("fe.shaft[0].length_m"));
    let r = FeRotor::new(&beam(4, "")).unwrap();
    assert!(matches!(
        rotor::modal::supported_modes(&r, 0.0),
        Err(rotor::RotorError::Unsupported { .. })
    ));
}
