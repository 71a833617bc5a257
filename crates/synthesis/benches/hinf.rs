//! H-infinity synthesis speed: p1-amb-mixsyn.json (20 states) and seeded random modal plants
//! (`synthesis::plant::random_plant`) of 50 and 100 states, Riccati method, default options
//! (gamma bracket 1e-4, certificate included), and the LMI method on S&P Example 2.11's size
//! class is left to the tests (seconds per SDP). python-control / slycot SB10AD on p1 is
//! timed by `benches/peers.py`. State-feedback H-infinity by LMI (`synthesis::state_feedback`)
//! on p1 and on the two-vertex polytope Omega = 0 / 1047 rad/s of issue 17 (the peer there,
//! cvxpy + Clarabel after hand rescaling, took 2.2 s and 2.6 s).

use criterion::{criterion_group, criterion_main, Criterion};
use synthesis::plant::random_plant;
use synthesis::{hinfsyn, HinfOptions, PlantFile};

fn bench(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-amb-mixsyn.json");
    let f: PlantFile = serde_json::from_str(&std::fs::read_to_string(path).expect("p1 file")).expect("p1 json");
    let p1 = f.to_plant().expect("p1 plant");
    let opts = HinfOptions::default();
    let mut g = c.benchmark_group("hinfsyn_riccati");
    g.sample_size(10);
    g.bench_function("p1_amb_mixsyn_20_states", |b| {
        b.iter(|| hinfsyn(&p1, &opts).expect("p1"))
    });
    for n in [50usize, 100] {
        let p = random_plant(17, n).expect("random plant");
        g.bench_function(format!("random_{n}_states"), |b| {
            b.iter(|| hinfsyn(&p, &opts).expect("random"))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("state_feedback_lmi");
    g.sample_size(10);
    g.bench_function("p1_one_vertex", |b| {
        b.iter(|| synthesis::state_feedback::state_feedback(std::slice::from_ref(&p1), 1e-3, 1e-6).expect("p1 sf"))
    });
    let at = |w: f64| {
        let g = rotor::AnalyticModel::new(&rotor::AnalyticParams::default())
            .expect("seed parameters")
            .state_space(w)
            .expect("analytic model");
        synthesis::mixsyn::NominalWeights::p1()
            .generalized_plant(&g)
            .expect("p1 weights")
    };
    let polytope = [at(0.0), at(1047.0)];
    g.bench_function("p1_polytope_0_1047_rad_s", |b| {
        b.iter(|| synthesis::state_feedback::state_feedback(&polytope, 1e-3, 1e-6).expect("polytope sf"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
