//! Issue 20's performance targets on the ROSS rotors (`reference/ross/`, copied from the
//! project's `shared/reference/ross/`): the
//! 21-speed Campbell diagram of the imported compressor (91 elements, 14 tabulated bearings
//! and seals; peer: ROSS's `run_campbell` on the same file, `benches/peers.py`), and the
//! unbalance response of `rotor_example` and of the compressor over 1000 speeds.

use criterion::{criterion_group, criterion_main, Criterion};
use rotor::fe::{ross, FeRotor, TableRange};
use rotor::modal::{campbell, CampbellOptions};
use rotor::response::{unbalance_response, Unbalance};

fn import(name: &str) -> FeRotor {
    let path = format!("{}/../../reference/ross/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    ross::from_toml(&std::fs::read_to_string(path).unwrap(), TableRange::Extrapolate)
        .unwrap()
        .0
}

fn bench(c: &mut Criterion) {
    let compressor = import("compressor_example");
    let example = import("rotor_example");
    let mut g = c.benchmark_group("ross_rotors");
    g.sample_size(10);
    // ROSS's run_campbell default grid: 21 speeds, here 0-1000 rad/s in rpm.
    let speeds: Vec<f64> = (0..21).map(|k| 50.0 * k as f64 * 30.0 / std::f64::consts::PI).collect();
    // amb campbell's path for a rotor with tabulated bearings: shift-invert Arnoldi per
    // speed (rotor::shift_invert; the dense eigenproblem it replaces takes about 0.3 s per
    // speed, and the accuracy is compared in rotor/tests/shift_invert.rs).
    g.bench_function("campbell_21_speeds_compressor_arnoldi", |b| {
        b.iter(|| {
            campbell(
                &compressor,
                &speeds,
                CampbellOptions {
                    modes: 12,
                    basis_modes: Some(40),
                },
            )
            .unwrap()
        })
    });
    let w: Vec<f64> = (0..1000).map(|k| k as f64).collect();
    let u = |node| Unbalance {
        node,
        magnitude_kg_m: 1e-3,
        phase_rad: 0.0,
    };
    g.bench_function("unbalance_1000_speeds_rotor_example", |b| {
        b.iter(|| unbalance_response(&example, &[u(3)], &w, &[2, 3, 4]).unwrap())
    });
    g.bench_function("unbalance_1000_speeds_compressor", |b| {
        b.iter(|| unbalance_response(&compressor, &[u(20)], &w, &[20]).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
