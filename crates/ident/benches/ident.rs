//! Identification speed (issue 5): batch ARX (QR) on 1e5 samples, 4 inputs, 4 outputs,
//! p = q = 4 (target: well under a second), and RLS throughput (target: over 1e5
//! samples/s; criterion's time for 1e5 samples gives it directly).

use criterion::{criterion_group, criterion_main, Criterion};
use ident::arx::{ArxModel, ArxOrders, Method};
use ident::data::IoData;

fn data(n: usize) -> IoData {
    // A stable 4x4 ARX(2, 2) system driven by seeded noise.
    let mut rng = lti::rng::Xorshift64::new(5);
    let (nu, ny) = (4, 4);
    let u: Vec<f64> = (0..n * nu).map(|_| rng.normal()).collect();
    let mut y = vec![0.0; n * ny];
    for t in 2..n {
        for i in 0..ny {
            let mut v = 0.5 * y[(t - 1) * ny + i] - 0.2 * y[(t - 2) * ny + i] + 0.05 * y[(t - 1) * ny + (i + 1) % ny];
            v += u[(t - 1) * nu + i] + 0.3 * u[(t - 2) * nu + (i + 2) % nu] + 0.01 * rng.normal();
            y[t * ny + i] = v;
        }
    }
    IoData::new(1e-4, nu, ny, u, y).unwrap()
}

fn bench(c: &mut Criterion) {
    let d = data(100_000);
    let o = ArxOrders { p: 4, q: 4 };
    let mut g = c.benchmark_group("arx_1e5_samples_4x4_p4_q4");
    g.sample_size(10);
    g.bench_function("batch_qr", |b| b.iter(|| ArxModel::fit(&d, o, Method::Batch).unwrap()));
    g.bench_function("rls", |b| {
        b.iter(|| ArxModel::fit(&d, o, Method::Rls { forgetting: 1.0 }).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
