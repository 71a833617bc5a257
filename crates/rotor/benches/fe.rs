//! FE rotor benchmarks (issue 3): assembly + free-free modal analysis for 12/24/48/96
//! elements of the MBRotor, one supported modal analysis at speed, and a 21-speed Campbell
//! diagram over 0-10 krpm of the 48-element rotor (reduced basis of 40 modes, rayon).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rotor::fe::{FeRotor, FeRotorConfig};
use rotor::modal::{campbell, free_free, supported_modes, CampbellOptions};

fn mbrotor() -> FeRotorConfig {
    FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap()
}

fn bench(c: &mut Criterion) {
    let cfg = mbrotor();
    let mut g = c.benchmark_group("fe_assembly_and_free_free_modes");
    g.sample_size(10);
    for ne in [12usize, 24, 48, 96] {
        g.bench_with_input(BenchmarkId::from_parameter(ne), &ne, |b, &ne| {
            b.iter(|| free_free(&FeRotor::with_elements(&cfg, ne).unwrap()).unwrap())
        });
    }
    g.finish();
    let r = FeRotor::with_elements(&cfg, 48).unwrap();
    let mut g = c.benchmark_group("fe_48_elements");
    g.sample_size(10);
    g.bench_function("supported_modes_6krpm_full", |b| {
        b.iter(|| supported_modes(&r, rotor::rpm_to_rad_s(6000.0)).unwrap())
    });
    let speeds: Vec<f64> = (0..21).map(|k| 500.0 * k as f64).collect();
    g.bench_function("campbell_21_speeds_reduced_basis", |b| {
        b.iter(|| {
            campbell(
                &r,
                &speeds,
                CampbellOptions {
                    modes: 8,
                    basis_modes: Some(40),
                },
            )
            .unwrap()
        })
    });
    g.bench_function("campbell_21_speeds_full", |b| {
        b.iter(|| {
            campbell(
                &r,
                &speeds,
                CampbellOptions {
                    modes: 8,
                    basis_modes: None,
                },
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
