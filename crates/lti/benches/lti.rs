//! Criterion benchmarks of the issue-2 hot spots: CARE (n = 50, 200, 400), H-infinity norm
//! (n = 20, 100, 400) and lsim (28 states, 4 inputs, 1e5 steps). Problems are seeded random
//! and well conditioned (stable A), the same kind the peers were timed on. And the dense LP
//! of the W_delta fit against clarabel.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use lti::{Mat, StateSpace};

#[path = "../tests/common.rs"]
mod common;
use common::Rng;

fn stable(rng: &mut Rng, n: usize, m: usize, p: usize) -> StateSpace {
    common::random_stable(rng, n, m, p, false)
}

fn care(c: &mut Criterion) {
    let mut g = c.benchmark_group("care");
    g.sample_size(10);
    for n in [50usize, 200, 400] {
        let mut rng = Rng::new(n as u64 * 7 + 1);
        let s = stable(&mut rng, n, 4, 4);
        let q = Mat::<f64>::identity(n, n);
        let r = Mat::<f64>::identity(4, 4);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| lti::riccati::care(s.a().as_ref(), s.b().as_ref(), q.as_ref(), r.as_ref()).unwrap())
        });
    }
    g.finish();
}

fn hinf(c: &mut Criterion) {
    let mut g = c.benchmark_group("hinf_norm");
    g.sample_size(10);
    for n in [20usize, 100, 400] {
        let mut rng = Rng::new(n as u64 * 13 + 5);
        let s = stable(&mut rng, n, 4, 4);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| lti::norms::hinf_norm(&s).unwrap())
        });
    }
    g.finish();
}

fn lsim(c: &mut Criterion) {
    let mut g = c.benchmark_group("lsim");
    g.sample_size(10);
    let mut rng = Rng::new(28);
    let s = stable(&mut rng, 28, 4, 4);
    let d = lti::discretize::c2d(&s, 1e-4, lti::discretize::Discretization::Zoh).unwrap();
    let steps = 100_000;
    let u: Vec<f64> = (0..steps * 4).map(|k| ((k as f64) * 1e-3).sin()).collect();
    g.throughput(criterion::Throughput::Elements(steps as u64));
    g.bench_function("28_states_1e5_steps", |b| {
        b.iter(|| lti::sim::lsim_discrete(&d, &u, None).unwrap())
    });
    g.finish();
}

/// A program of the W_delta fit's shape (14 variables, 950 inequalities), seeded random
/// and bounded by a box: the dense interior-point method against clarabel, its peer and
/// fallback, on the same data.
fn dense_lp(c: &mut Criterion) {
    use lti::conic::{Cone, ConicProgram, ConicSettings};
    let (n, m_extra) = (14usize, 922usize);
    let mut rng = lti::rng::Xorshift64::new(3);
    let cost: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
    let (mut gm, mut h) = (Vec::new(), Vec::new());
    for j in 0..n {
        for sign in [1.0, -1.0] {
            gm.extend((0..n).map(|k| if k == j { sign } else { 0.0 }));
            h.push(10.0);
        }
    }
    for _ in 0..m_extra {
        gm.extend((0..n).map(|_| rng.normal()));
        h.push(1.0 + rng.normal().abs());
    }
    let m = h.len();
    let mut g = c.benchmark_group("dense_lp_14x950");
    g.bench_function("dense_ipm", |b| {
        b.iter(|| lti::lp::solve_dense_lp("bench", &cost, &gm, &h).unwrap())
    });
    g.bench_function("clarabel", |b| {
        b.iter(|| {
            let mut lp = ConicProgram::new(n);
            for (j, cj) in cost.iter().enumerate() {
                lp.set_objective(j, *cj).unwrap();
            }
            let entries: Vec<(usize, usize, f64)> = (0..m * n).map(|k| (k / n, k % n, gm[k])).collect();
            lp.add_block(Cone::Nonnegative(m), &entries, &h).unwrap();
            lp.solve("bench", &ConicSettings::default()).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, care, hinf, lsim, dense_lp);
criterion_main!(benches);
