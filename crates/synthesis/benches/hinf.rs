//! H-infinity synthesis speed: p1-amb-mixsyn.json (20 states) and seeded random modal plants
//! (`synthesis::plant::random_plant`) of 50 and 100 states, Riccati method, default options
//! (gamma bracket 1e-4, certificate included), and the LMI method on S&P Example 2.11's size
//! class is left to the tests (seconds per SDP). python-control / slycot SB10AD on p1 is
//! timed by `benches/peers.py`.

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
}

criterion_group!(benches, bench);
criterion_main!(benches);
