//! ARX estimation against known systems (issue 5; Ljung, *System Identification*, 2nd ed.,
//! Sec. 7.3 and 11.2): exact recovery from noise-free data (1e-8: the data are exactly
//! ARX, so only rounding in a well-conditioned QR remains), consistency with equation noise
//! (the error shrinks as the data grow, ~1/sqrt(N)), batch LS and RLS agree on the same
//! data, the realisation reproduces the ARX simulation, and bad input gives typed errors.

use ident::arx::{ArxModel, ArxOrders, Method};
use ident::data::IoData;
use ident::IdentError;

/// A 2-output, 2-input ARX(2, 2) system: y(t) = -A1 y(t-1) - A2 y(t-2) + B1 u(t-1) + B2 u(t-2) + s e(t).
fn simulate(n: usize, noise: f64, seed: u64) -> IoData {
    let a1 = [[-0.9, 0.1], [0.05, -0.7]];
    let a2 = [[0.3, 0.0], [-0.02, 0.2]];
    let b1 = [[1.0, 0.2], [0.0, 0.5]];
    let b2 = [[0.4, -0.1], [0.3, 0.2]];
    let mut rng = lti::rng::Xorshift64::new(seed);
    let u: Vec<f64> = (0..2 * n).map(|_| rng.normal()).collect();
    let mut y = vec![0.0; 2 * n];
    for t in 2..n {
        for i in 0..2 {
            let mut v = noise * rng.normal();
            for j in 0..2 {
                v += -a1[i][j] * y[(t - 1) * 2 + j] - a2[i][j] * y[(t - 2) * 2 + j]
                    + b1[i][j] * u[(t - 1) * 2 + j]
                    + b2[i][j] * u[(t - 2) * 2 + j];
            }
            y[t * 2 + i] = v;
        }
    }
    IoData::new(1e-3, 2, 2, u, y).unwrap()
}

fn err(m: &ArxModel) -> f64 {
    let want_a = [[[-0.9, 0.1], [0.05, -0.7]], [[0.3, 0.0], [-0.02, 0.2]]];
    let want_b = [[[1.0, 0.2], [0.0, 0.5]], [[0.4, -0.1], [0.3, 0.2]]];
    let mut e = 0.0f64;
    for k in 0..2 {
        for i in 0..2 {
            for j in 0..2 {
                e = e
                    .max((m.a[k][(i, j)] - want_a[k][i][j]).abs())
                    .max((m.b[k][(i, j)] - want_b[k][i][j]).abs());
            }
        }
    }
    e
}

#[test]
fn noise_free_data_give_the_exact_parameters() {
    let d = simulate(2000, 0.0, 1);
    let m = ArxModel::fit(&d, ArxOrders { p: 2, q: 2 }, Method::Batch).unwrap();
    assert!(
        err(&m) < 1e-8,
        "batch LS, noise-free: max parameter error {:e}",
        err(&m)
    );
    let r = ArxModel::fit(&d, ArxOrders { p: 2, q: 2 }, Method::Rls { forgetting: 1.0 }).unwrap();
    // RLS starts from P0 = 1e6 I, a ridge of 1e-6 on the normalised regression: the
    // estimate differs from LS by ~1e-6 / N relative.
    assert!(err(&r) < 1e-6, "RLS, noise-free: max parameter error {:e}", err(&r));
}

#[test]
fn noisy_estimates_are_consistent_and_batch_and_rls_agree() {
    let e_short = (0..4)
        .map(|s| err(&ArxModel::fit(&simulate(2000, 0.3, 10 + s), ArxOrders { p: 2, q: 2 }, Method::Batch).unwrap()))
        .sum::<f64>()
        / 4.0;
    let e_long = (0..4)
        .map(|s| err(&ArxModel::fit(&simulate(32000, 0.3, 20 + s), ArxOrders { p: 2, q: 2 }, Method::Batch).unwrap()))
        .sum::<f64>()
        / 4.0;
    // 16x the data: ~4x smaller error; demand 2x to keep the false-failure rate negligible.
    assert!(
        e_long < 0.5 * e_short,
        "error with 2000 samples {e_short:e}, with 32000 {e_long:e}"
    );
    let d = simulate(20000, 0.3, 5);
    let b = ArxModel::fit(&d, ArxOrders { p: 2, q: 2 }, Method::Batch).unwrap();
    let r = ArxModel::fit(&d, ArxOrders { p: 2, q: 2 }, Method::Rls { forgetting: 1.0 }).unwrap();
    let mut diff = 0.0f64;
    for k in 0..2 {
        diff = diff
            .max(lti::matrix::norm_max((&b.a[k] - &r.a[k]).as_ref()))
            .max(lti::matrix::norm_max((&b.b[k] - &r.b[k]).as_ref()));
    }
    assert!(diff < 1e-6, "batch and RLS on the same data: max difference {diff:e}");
}

#[test]
fn realisation_simulates_like_the_arx_model() {
    let d = simulate(500, 0.0, 3);
    let m = ArxModel::fit(&d, ArxOrders { p: 2, q: 2 }, Method::Batch).unwrap();
    let ss = m.to_state_space().unwrap();
    assert_eq!(ss.order(), 4);
    let r = lti::sim::lsim_discrete(&ss, &d.u, None).unwrap();
    // The data start with y(1) = 0 instead of B1 u(0): a free response of the stable model
    // (poles below 0.75 in modulus) that has decayed below 1e-15 after 150 samples.
    let e =
        r.y.iter()
            .zip(&d.y)
            .skip(2 * 150)
            .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    assert!(e < 1e-8, "observable canonical form vs the ARX recursion: {e:e}");
}

#[test]
fn bad_input_gives_typed_errors() {
    let d = simulate(30, 0.0, 1);
    assert!(matches!(
        ArxModel::fit(&d, ArxOrders { p: 8, q: 8 }, Method::Batch),
        Err(IdentError::NotEnoughData { .. })
    ));
    let flat = IoData::new(1e-3, 2, 2, vec![0.0; 400], vec![0.0; 400]).unwrap();
    assert!(
        matches!(
            ArxModel::fit(&flat, ArxOrders { p: 1, q: 1 }, Method::Batch),
            Err(IdentError::RankDeficient { .. })
        ),
        "no excitation"
    );
    assert!(matches!(
        ArxModel::fit(
            &simulate(500, 0.0, 1),
            ArxOrders { p: 1, q: 1 },
            Method::Rls { forgetting: 1.5 }
        ),
        Err(IdentError::InvalidParameter { .. })
    ));
    assert!(
        matches!(
            ArxModel::fit(
                &simulate(500, 0.0, 1),
                ArxOrders { p: 1, q: 1 },
                Method::InstrumentalVariables { instrument_lags: 4 }
            ),
            Err(IdentError::InvalidParameter { .. })
        ),
        "IV needs the excitation"
    );
}
