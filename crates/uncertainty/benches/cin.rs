//! CIN training speed (issue 7 quality bar): the calibrated one-sided 0.999 bound on 5000
//! points of `y = sin(x) + (0.1 + 0.1 x) eps` (12 neurons, two LPs: the 0.95 and the median
//! network, split-conformal calibration). scikit-learn's gradient-boosting quantile
//! regressor needs about 0.4 s for the same data on this machine (benches/peers.py measures
//! it in the same window when scikit-learn is installed). Measured: 230.8 ms with clarabel's
//! primal LP, 31.9 ms with the Frisch-Newton dual (`lti::lp::solve_bounded_lp`), 29.4 ms with
//! its products blocked for registers.

use criterion::{criterion_group, criterion_main, Criterion};
use uncertainty::cin::{Cin, CinSpec, Training};
use uncertainty::rbf::Placement;

fn bench(c: &mut Criterion) {
    let mut r = lti::rng::Xorshift64::new(1);
    let x: Vec<Vec<f64>> = (0..5000).map(|_| vec![10.0 * r.uniform()]).collect();
    let y: Vec<f64> = x.iter().map(|v| v[0].sin() + (0.1 + 0.1 * v[0]) * r.normal()).collect();
    let spec = CinSpec {
        lower_q: None,
        upper_q: Some(0.95),
        placement: Placement {
            neurons: 12,
            overlap: 1.0,
            seed: 1,
        },
        training: Training::Batch,
        calibrate: 0.3,
        normalised: true,
        target: Some(0.999),
        bands: 1,
        seed: 3,
    };
    let mut g = c.benchmark_group("cin_5000_points");
    g.sample_size(10);
    g.bench_function("q999_calibrated_batch", |b| {
        b.iter(|| Cin::train(&x, &y, &spec).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
