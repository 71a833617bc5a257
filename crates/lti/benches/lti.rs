//! Criterion benchmarks of the issue-2 hot spots: CARE (n = 50, 200, 400), H-infinity norm
//! (n = 20, 100, 400) and lsim (28 states, 4 inputs, 1e5 steps). Problems are seeded random
//! and well conditioned (stable A), the same kind the peers were timed on.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use lti::{Mat, StateSpace};

struct Rng(u64);
impl Rng {
    fn normal(&mut self) -> f64 {
        let mut u = || {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
        };
        let (a, b) = (u().max(1e-300), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
    fn mat(&mut self, r: usize, c: usize) -> Mat<f64> {
        Mat::from_fn(r, c, |_, _| self.normal())
    }
}

fn stable(rng: &mut Rng, n: usize, m: usize, p: usize) -> StateSpace {
    let mut a = rng.mat(n, n) * faer::Scale(1.0 / (n as f64).sqrt());
    let alpha = lti::lapack::eigenvalues(a.as_ref()).unwrap().iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    for i in 0..n {
        a[(i, i)] -= alpha + 0.1;
    }
    StateSpace::continuous(a, rng.mat(n, m), rng.mat(p, n), Mat::zeros(p, m)).unwrap()
}

fn care(c: &mut Criterion) {
    let mut g = c.benchmark_group("care");
    g.sample_size(10);
    for n in [50usize, 200, 400] {
        let mut rng = Rng(n as u64 * 7 + 1);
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
        let mut rng = Rng(n as u64 * 13 + 5);
        let s = stable(&mut rng, n, 4, 4);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| b.iter(|| lti::norms::hinf_norm(&s).unwrap()));
    }
    g.finish();
}

fn lsim(c: &mut Criterion) {
    let mut g = c.benchmark_group("lsim");
    g.sample_size(10);
    let mut rng = Rng(28);
    let s = stable(&mut rng, 28, 4, 4);
    let d = lti::discretize::c2d(&s, 1e-4, lti::discretize::Discretization::Zoh).unwrap();
    let steps = 100_000;
    let u: Vec<f64> = (0..steps * 4).map(|k| ((k as f64) * 1e-3).sin()).collect();
    g.throughput(criterion::Throughput::Elements(steps as u64));
    g.bench_function("28_states_1e5_steps", |b| b.iter(|| lti::sim::lsim_discrete(&d, &u, None).unwrap()));
    g.finish();
}

criterion_group!(benches, care, hinf, lsim);
criterion_main!(benches);
