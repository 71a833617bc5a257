//! Confidence Interval Networks on synthetic data with a known conditional distribution
//! (issue 7): `y = sin(x) + (0.1 + 0.1 x) eps`, `x ~ U(0, 10)`, `eps ~ N(0, 1)`, so the true
//! conditional quantile is `sin(x) + (0.1 + 0.1 x) z_q` and the mean is `sin(x)` (Koenker &
//! Bassett 1978 for the bilinear cost; seed Appendices D-E). Errors are measured on 2e4
//! fresh points; each tolerance is the measured value with a margin, stated at the assert.

use uncertainty::cin::{conformal_quantile, Cin, CinSpec, Training};
use uncertainty::rbf::{Placement, RbfNetwork};
use uncertainty::train::{mean_cost, train_batch, train_online, Cost, Online};
use uncertainty::UncertaintyError;

/// Standard normal quantiles z_q.
const Z: [(f64, f64); 3] = [
    (0.5, 0.0),
    (0.95, 1.644_853_626_951_472_2),
    (0.999, 3.090_232_306_167_813),
];

fn data(n: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut r = lti::rng::Xorshift64::new(seed);
    let x: Vec<Vec<f64>> = (0..n).map(|_| vec![10.0 * r.uniform()]).collect();
    let y = x.iter().map(|v| v[0].sin() + (0.1 + 0.1 * v[0]) * r.normal()).collect();
    (x, y)
}

fn true_quantile(x: f64, z: f64) -> f64 {
    x.sin() + (0.1 + 0.1 * x) * z
}

fn mae(net: &RbfNetwork, xs: &[Vec<f64>], z: f64) -> f64 {
    xs.iter()
        .map(|v| (net.predict(v) - true_quantile(v[0], z)).abs())
        .sum::<f64>()
        / xs.len() as f64
}

fn coverage(net: &RbfNetwork, xs: &[Vec<f64>], ys: &[f64]) -> f64 {
    xs.iter().zip(ys).filter(|(v, y)| **y <= net.predict(v)).count() as f64 / xs.len() as f64
}

fn placement(neurons: usize) -> Placement {
    Placement {
        neurons,
        overlap: 1.0,
        seed: 1,
    }
}

#[test]
fn bilinear_cost_recovers_the_true_quantiles() {
    let (x, y) = data(5000, 1);
    let (xf, yf) = data(20_000, 2);
    // Measured (5000 points, 20 neurons, LP): MAE 0.038 / 0.074 / 0.23 and coverage
    // 0.501 / 0.944 / 0.996 for q = 0.5 / 0.95 / 0.999. Tolerances: twice the MAE; the
    // coverage within 0.02 of q (its binomial sd on 2e4 points is <= 0.0035, the rest is
    // estimation error), at q = 0.999 above 0.99 (only ~5 training points exceed it).
    for (q, z) in Z {
        let mut net = RbfNetwork::place(&x, &y, &placement(20)).unwrap();
        train_batch(&mut net, &x, &y, Cost::quantile(q).unwrap(), 0.0).unwrap();
        let (m, c) = (mae(&net, &xf, z), coverage(&net, &xf, &yf));
        let (mae_tol, cov_ok) = match q {
            0.5 => (0.08, (c - q).abs() < 0.02),
            0.95 => (0.15, (c - q).abs() < 0.02),
            _ => (0.46, c > 0.99),
        };
        assert!(
            m < mae_tol && cov_ok,
            "Koenker-Bassett, q = {q}: MAE {m:.4} (tol {mae_tol}), coverage {c:.4}"
        );
    }
}

#[test]
fn quadratic_cost_recovers_the_mean_and_more_data_help() {
    let (xf, _) = data(20_000, 2);
    let fit = |n: usize, cost: Cost, z: f64| {
        let (x, y) = data(n, 7);
        let mut net = RbfNetwork::place(&x, &y, &placement(20)).unwrap();
        train_batch(&mut net, &x, &y, cost, 1e-8).unwrap();
        mae(&net, &xf, z)
    };
    // Appendix D: the quadratic cost converges to the conditional mean sin(x); measured
    // MAE 0.02 at 5000 points.
    let m = fit(5000, Cost::Quadratic, 0.0);
    assert!(m < 0.05, "quadratic cost vs the true mean: MAE {m:.4}");
    // Convergence as the data grow: 20x the data, at least 1.5x smaller error (measured 4.8x).
    let (small, large) = (
        fit(1000, Cost::quantile(0.95).unwrap(), Z[1].1),
        fit(20_000, Cost::quantile(0.95).unwrap(), Z[1].1),
    );
    eprintln!("q = 0.95 MAE: 1000 points {small:.4}, 20000 points {large:.4}");
    assert!(
        large < small / 1.5,
        "q = 0.95: MAE with 1000 points {small:.4}, with 20000 {large:.4}"
    );
}

#[test]
fn online_training_converges_and_its_spread_shrinks_with_the_learning_rate() {
    let (x, y) = data(4000, 3);
    let cost = Cost::quantile(0.9).unwrap();
    let mut batch = RbfNetwork::place(&x, &y, &placement(10)).unwrap();
    train_batch(&mut batch, &x, &y, cost, 0.0).unwrap();
    let opt = mean_cost(&batch, &x, &y, cost);
    // Decaying rate (seed's form): within 3% of the LP optimum of the empirical cost.
    let mut online = batch.clone();
    online.weights.iter_mut().for_each(|w| *w = 0.0);
    train_online(
        &mut online,
        &x,
        &y,
        cost,
        &Online {
            eta0: 0.05,
            tau: 2000.0,
            epochs: 30,
            seed: 1,
        },
        |_, _| {},
    )
    .unwrap();
    let got = mean_cost(&online, &x, &y, cost);
    eprintln!("online {got:.6} vs LP {opt:.6}");
    assert!(got <= opt * 1.03, "online {got:.5} vs LP optimum {opt:.5}");
    // Fixed rate: the weights wander in a stationary distribution around the optimum
    // (Appendix E.2); its spread scales like sqrt(eta) for SGD, so eta / 4 should halve it.
    // Demand a factor 1.4 (measured ~2).
    let spread = |eta: f64| {
        let mut net = batch.clone();
        let mut samples = Vec::new();
        train_online(
            &mut net,
            &x,
            &y,
            cost,
            &Online {
                eta0: eta,
                tau: f64::INFINITY,
                epochs: 40,
                seed: 2,
            },
            |k, w| {
                if k > 40_000 && k % 50 == 0 {
                    samples.push(w[1]);
                }
            },
        )
        .unwrap();
        let m = samples.iter().sum::<f64>() / samples.len() as f64;
        (samples.iter().map(|v| (v - m).powi(2)).sum::<f64>() / samples.len() as f64).sqrt()
    };
    let (s1, s4) = (spread(0.02), spread(0.005));
    eprintln!("stationary spread {s1:e} vs {s4:e}");
    assert!(
        s1 > 1.4 * s4,
        "stationary spread: eta 0.02 -> {s1:e}, eta 0.005 -> {s4:e}"
    );
}

#[test]
fn conformal_calibration_covers_across_seeds() {
    // Romano et al. 2019, Theorem 1: E[coverage] >= q for any network. A deliberately poor
    // network (2 neurons, trained for q = 0.8) under-covers raw; calibrated to q = 0.9 on
    // 500 points, the coverage of one split has sd sqrt(q (1 - q) / 500) = 0.013, the mean of
    // 20 splits 0.003: asserting mean >= q - 0.009 fails by chance with probability ~0.1%.
    let (xf, yf) = data(20_000, 99);
    let mut covs = Vec::new();
    let mut raw = Vec::new();
    for seed in 0..20 {
        let (x, y) = data(2000, 100 + seed);
        let spec = CinSpec {
            lower_q: None,
            upper_q: Some(0.8),
            placement: placement(2),
            training: Training::Batch,
            calibrate: 0.25,
            normalised: false,
            target: Some(0.9),
            bands: 1,
            seed,
        };
        let cin = Cin::train(&x, &y, &spec).unwrap();
        covs.push(cin.coverage(&xf, &yf));
        raw.push(xf.iter().zip(&yf).filter(|(v, t)| **t <= cin.raw_bounds(v).1).count() as f64 / xf.len() as f64);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(mean(&raw) < 0.85, "the raw network under-covers ({})", mean(&raw));
    assert!(
        mean(&covs) >= 0.9 - 0.009,
        "calibrated coverage over 20 splits: {} (min {})",
        mean(&covs),
        covs.iter().cloned().fold(1.0, f64::min)
    );
}

#[test]
fn the_calibrated_999_bound_beats_the_gradient_boosting_reference() {
    // Issue 7 quality bar: scikit-learn's gradient-boosting quantile regressor reaches, on
    // this problem with 5000 points at q = 0.999, coverage 0.9976 and MAE 0.38 against the
    // true quantile. The CIN: upper network at q = 0.95 (estimated from ~250 exceedances,
    // not ~5), scores normalised by its spread over the median network, split-conformal
    // calibration to 0.999 on 30% of the data. Measured: coverage 0.9994-0.9997, MAE
    // 0.11-0.20 over three splits.
    let (x, y) = data(5000, 1);
    let (xf, yf) = data(20_000, 2);
    for split in [3u64, 4, 5] {
        let spec = CinSpec {
            lower_q: None,
            upper_q: Some(0.95),
            placement: placement(12),
            training: Training::Batch,
            calibrate: 0.3,
            normalised: true,
            target: Some(0.999),
            bands: 1,
            seed: split,
        };
        let cin = Cin::train(&x, &y, &spec).unwrap();
        let cov = cin.coverage(&xf, &yf);
        let m = xf
            .iter()
            .map(|v| (cin.bounds(v).1 - true_quantile(v[0], Z[2].1)).abs())
            .sum::<f64>()
            / xf.len() as f64;
        eprintln!("split {split}: coverage {cov:.4}, MAE {m:.4}");
        assert!(
            cov >= 0.999 && m < 0.38,
            "split {split}: coverage {cov:.4}, MAE {m:.4} (reference 0.9976 / 0.38)"
        );
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    let (x, y) = data(10, 1);
    assert!(
        matches!(
            RbfNetwork::place(&x, &y, &placement(20)),
            Err(UncertaintyError::NotEnoughData { .. })
        ),
        "fewer samples than neurons"
    );
    let flat: Vec<Vec<f64>> = vec![vec![1.0]; 50];
    assert!(
        matches!(
            RbfNetwork::place(&flat, &vec![0.0; 50], &placement(5)),
            Err(UncertaintyError::BadData { .. })
        ),
        "constant input"
    );
    let (mut x2, y2) = data(50, 1);
    x2[7][0] = f64::NAN;
    assert!(
        matches!(
            RbfNetwork::place(&x2, &y2, &placement(5)),
            Err(UncertaintyError::BadData { .. })
        ),
        "NaN input"
    );
    assert!(matches!(
        Cost::quantile(1.0),
        Err(UncertaintyError::InvalidParameter { .. })
    ));
    assert!(matches!(
        Cost::quantile(0.0),
        Err(UncertaintyError::InvalidParameter { .. })
    ));
    let (x3, y3) = data(200, 1);
    let spec = CinSpec {
        lower_q: None,
        upper_q: Some(0.999),
        placement: placement(5),
        training: Training::Batch,
        calibrate: 0.1,
        normalised: false,
        target: None,
        bands: 1,
        seed: 1,
    };
    assert!(
        matches!(Cin::train(&x3, &y3, &spec), Err(UncertaintyError::NotEnoughData { .. })),
        "20 calibration points cannot certify 0.999"
    );
    let mut s = vec![3.0, 1.0, 2.0];
    assert_eq!(
        conformal_quantile(&mut s, 0.5).unwrap(),
        2.0,
        "ceil(4 * 0.5) = 2nd smallest"
    );
}

#[test]
fn skewed_noise_quantiles_and_mean_are_recovered() {
    // y = sin x + (0.1 + 0.1 x) (E - 1), E ~ Exp(1): skewed, zero mean; the true q-quantile
    // is sin x + (0.1 + 0.1 x) (-ln(1 - q) - 1). Measured (5000 points, 20 neurons): MAE
    // 0.025 for the mean, 0.072 for q = 0.9; tolerances twice that. The quadratic cost finds
    // the mean (not the median, which differs by (ln 2 - 1) s(x)), the bilinear cost the
    // quantile, not mean + z_q sd as a Gaussian reading would (checked at q = 0.1, where
    // they differ by 0.39 s(x)).
    let gen = |n: usize, seed: u64| {
        let mut r = lti::rng::Xorshift64::new(seed);
        let x: Vec<Vec<f64>> = (0..n).map(|_| vec![10.0 * r.uniform()]).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|v| v[0].sin() + (0.1 + 0.1 * v[0]) * (-(r.uniform()).ln() - 1.0))
            .collect();
        (x, y)
    };
    let (x, y) = gen(5000, 11);
    let (xf, _) = gen(20_000, 12);
    let err = |net: &RbfNetwork, shift: f64| {
        xf.iter()
            .map(|v| (net.predict(v) - (v[0].sin() + (0.1 + 0.1 * v[0]) * shift)).abs())
            .sum::<f64>()
            / xf.len() as f64
    };
    let mut mean_net = RbfNetwork::place(&x, &y, &placement(20)).unwrap();
    train_batch(&mut mean_net, &x, &y, Cost::Quadratic, 1e-8).unwrap();
    let mut q_net = RbfNetwork::place(&x, &y, &placement(20)).unwrap();
    train_batch(&mut q_net, &x, &y, Cost::quantile(0.9).unwrap(), 0.0).unwrap();
    let (em, eq) = (err(&mean_net, 0.0), err(&q_net, -(0.1f64).ln() - 1.0));
    eprintln!("skewed noise: mean MAE {em:.4}, q = 0.9 MAE {eq:.4}");
    assert!(
        em < 0.05,
        "quadratic cost vs the true mean under skewed noise: MAE {em:.4}"
    );
    assert!(
        eq < 0.15,
        "bilinear cost vs the true 0.9 quantile under skewed noise: MAE {eq:.4}"
    );
    let mut lo_net = RbfNetwork::place(&x, &y, &placement(20)).unwrap();
    train_batch(&mut lo_net, &x, &y, Cost::quantile(0.1).unwrap(), 0.0).unwrap();
    let elo = err(&lo_net, -(0.9f64).ln() - 1.0);
    let gaussian_gap = xf
        .iter()
        .map(|v| ((0.1 + 0.1 * v[0]) * (-1.281_551_565_544_600_5 - (-(0.9f64).ln() - 1.0))).abs())
        .sum::<f64>()
        / xf.len() as f64;
    eprintln!("q = 0.1: MAE {elo:.4}, Gaussian reading off by {gaussian_gap:.4}");
    assert!(
        elo < 0.5 * gaussian_gap,
        "q = 0.1 network MAE {elo:.4} vs the Gaussian reading's error {gaussian_gap:.4}"
    );
}
