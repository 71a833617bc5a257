//! The analytic model against the seed (Choi 2005, Eq. (2.1)-(2.4)) and against an
//! independent exact evaluation of Eq. (2.1)-(2.2) (`reference/p1-amb-mixsyn.json`,
//! computed with numpy by the project's planning session).

use lti::analysis::poles;
use lti::matrix::from_rows;
use lti::Complex64;
use rotor::{AnalyticModel, AnalyticParams, CouplingSign, RotorError};

/// The seed's speed for "6.0 krpm" (Sec. 2.1: Omega = 627.0 rad/s).
const OMEGA_SEED: f64 = 627.0;

fn sorted_poles(omega: f64, p: &AnalyticParams) -> Vec<Complex64> {
    let m = AnalyticModel::new(p).unwrap();
    let mut v = poles(&m.state_space(omega).unwrap()).unwrap();
    v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    v
}

fn reference() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-amb-mixsyn.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn matrices_match_exact_evaluation() {
    let j = reference();
    let m = AnalyticModel::new(&AnalyticParams::default()).unwrap();
    let g = m.state_space(OMEGA_SEED).unwrap();
    for (name, ours) in [("A", g.a()), ("B", g.b()), ("C", g.c())] {
        let rows: Vec<Vec<f64>> = serde_json::from_value(j["plant"][name].clone()).unwrap();
        let want = from_rows(name, &rows).unwrap();
        let scale = want.norm_max();
        for r in 0..want.nrows() {
            for c in 0..want.ncols() {
                // 1e-12 relative to the largest entry: both are exact double evaluations.
                assert!(
                    (ours[(r, c)] - want[(r, c)]).abs() <= 1e-12 * scale,
                    "p1 plant {name}[{r}][{c}]: {} vs {}",
                    ours[(r, c)],
                    want[(r, c)]
                );
            }
        }
    }
}

#[test]
fn eigenvalues_at_6krpm_exact_and_seed() {
    let j = reference();
    let re: Vec<f64> = serde_json::from_value(j["plant"]["open_loop_poles"]["re"].clone()).unwrap();
    let im: Vec<f64> = serde_json::from_value(j["plant"]["open_loop_poles"]["im"].clone()).unwrap();
    let mut want: Vec<Complex64> = re.iter().zip(&im).map(|(&r, &i)| Complex64::new(r, i)).collect();
    want.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    let got = sorted_poles(OMEGA_SEED, &AnalyticParams::default());
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        // Issue 2: 1e-3 relative to an exact evaluation (we get ~1e-12).
        assert!(
            (g - w).norm() <= 1e-3 * w.norm(),
            "exact Eq. (2.1)-(2.2) eigenvalue {k}: {g} vs {w}"
        );
    }
    // The seed's rounded Eq. (2.4): -471 +- 3.6i, -351 +- 0.006i, 351 +- 0.006i, 471 +- 3.6i.
    // Real parts within 3% (the printed matrix was rounded or used other parameters; see
    // SEED-DIGEST). The printed imaginary parts (3.6, 0.006) do not follow from the printed
    // parameters: the exact ones are 5.32 and 0.080, so only their order of magnitude and
    // ordering (outer pair couples more) are checked.
    let seed_re = [-471.0, -471.0, -351.0, -351.0, 351.0, 351.0, 471.0, 471.0];
    for (k, (g, s)) in got.iter().zip(seed_re).enumerate() {
        assert!(
            (g.re - s).abs() <= 0.03 * s.abs(),
            "seed Eq. (2.4) row {k}: real part {} vs {s}",
            g.re
        );
    }
    assert!(
        got[0].im.abs() > 1.0 && got[0].im.abs() < 10.0,
        "outer pair imaginary part {}",
        got[0].im
    );
    assert!(
        got[2].im.abs() < 0.2 && got[2].im.abs() > 1e-3,
        "inner pair imaginary part {}",
        got[2].im
    );
}

#[test]
fn standstill_poles_are_real_and_speed_enters_only_gyroscopically() {
    let p = AnalyticParams::default();
    for z in sorted_poles(0.0, &p) {
        assert!(z.im.abs() <= 1e-9 * z.norm(), "0 rpm pole {z} must be real");
    }
    let m = AnalyticModel::new(&p).unwrap();
    // A(Omega) - A0 = Omega A1, with A1 zero outside the velocity block.
    let d = &m.a(1000.0) - &m.a0;
    for r in 0..8 {
        for c in 0..8 {
            assert!((d[(r, c)] - 1000.0 * m.a1[(r, c)]).abs() <= 1e-12 * m.a1.norm_max() * 1000.0);
            if r < 4 || c < 4 {
                assert_eq!(m.a1[(r, c)], 0.0, "A1 outside the gyroscopic block at ({r},{c})");
            }
        }
    }
    // Gyroscopic coupling is skew between planes: x-velocities couple to y-accelerations only.
    assert_eq!(m.a1[(4, 4)], 0.0);
    assert!(m.a1[(4, 6)] != 0.0);
}

#[test]
fn coupling_sign_variant() {
    // ks + kc: magnitudes about 351.0 / 456.6 rad/s (SEED-DIGEST).
    let p = AnalyticParams {
        coupling: CouplingSign::Add,
        ..AnalyticParams::default()
    };
    let v = sorted_poles(OMEGA_SEED, &p);
    assert!(
        (v[7].re - 456.6).abs() < 0.1 && (v[5].re - 351.0).abs() < 0.1,
        "ks + kc variant: {v:?}"
    );
}

#[test]
fn bad_parameters_name_the_field() {
    let p = AnalyticParams {
        mass_kg: -1.0,
        ..AnalyticParams::default()
    };
    let e = AnalyticModel::new(&p).unwrap_err();
    assert!(
        matches!(&e, RotorError::InvalidParameter { field, .. } if field == "analytic.mass_kg"),
        "{e}"
    );
    let p = AnalyticParams {
        la_m: f64::NAN,
        ..AnalyticParams::default()
    };
    assert!(AnalyticModel::new(&p)
        .unwrap_err()
        .to_string()
        .contains("analytic.la_m"));
}

#[test]
fn embedded_rig_file_holds_the_seed_values() {
    #[derive(serde::Deserialize)]
    struct File {
        analytic: AnalyticParams,
    }
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../rigs/mbrotor.toml")).unwrap();
    let t: toml::Value = toml::from_str(&text).unwrap();
    let f: File = t.try_into().unwrap();
    assert_eq!(
        f.analytic,
        AnalyticParams::default(),
        "rigs/mbrotor.toml [analytic] = seed Sec. 2.1 values"
    );
}
