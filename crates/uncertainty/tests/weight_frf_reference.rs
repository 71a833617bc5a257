//! Uncertainty-weight fitting and closed-loop frequency-response estimation (issue 7):
//! the fitted W_delta is stable, minimum phase and overbounds the bound on the whole grid;
//! the cross-spectral estimate recovers a known plant in closed loop (Pintelon & Schoukens
//! 2012, Sec. 2.6) where the direct ratio S_yu / S_uu would be biased by the feedback.

use lti::Complex64;
use uncertainty::frf::{closed_loop_frf, remove_harmonics, Record};
use uncertainty::weight::{finer_grid, fit_overbound, WeightFit, WeightSpec};

/// A high-pass model-error bound with a resonant bump near 90 Hz (the kind the rig gives).
fn bump_bound(freqs: &[f64]) -> Vec<f64> {
    freqs
        .iter()
        .map(|f| {
            let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
            let hp = 1e-6 * (s / 60.0 + 1.0) / (s / 6000.0 + 1.0);
            let bump = 1.0 + 2.0 * (-((f / 90.0f64).ln() / 0.15).powi(2)).exp();
            hp.norm() * bump
        })
        .collect()
}

fn check_weight(fit: &WeightFit, check: &[f64], bound: &[f64], what: &str) {
    let w = &fit.weight;
    assert!(
        lti::analysis::poles(w).unwrap().iter().all(|p| p.re < 0.0),
        "{what}: stable"
    );
    let z = lti::analysis::transmission_zeros(w).unwrap();
    assert!(z.iter().all(|z| z.re < 0.0), "{what}: minimum phase, zeros {z:?}");
    let omegas: Vec<f64> = check.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let h = lti::freq::freqresp(w, &omegas).unwrap();
    for (i, hi) in h.iter().enumerate() {
        assert!(
            hi.get(0, 0).norm() >= bound[i] * (1.0 - 1e-12),
            "{what}: underbound at {} Hz on the check grid",
            check[i]
        );
    }
}

#[test]
fn fitted_weight_is_stable_minimum_phase_and_overbounds_a_ten_times_finer_grid() {
    let freqs = lti::freq::logspace(0.0, 3.5, 70);
    let check = finer_grid(&freqs, 10);
    let (bound, check_bound) = (bump_bound(&freqs), bump_bound(&check));
    for order in [1usize, 2, 3, 4] {
        let spec = WeightSpec {
            order: Some(order),
            ..WeightSpec::default()
        };
        let fit = fit_overbound(&freqs, &bound, &check, &check_bound, &spec).unwrap();
        // A section the LP leaves unused is dropped, so the weight can come out below the
        // order asked for (never above it).
        assert!(
            fit.weight.order() <= order,
            "order {order}: W has {} states",
            fit.weight.order()
        );
        check_weight(&fit, &check, &check_bound, &format!("order {order}"));
        eprintln!(
            "order {order}: mean excess {:.2} dB, max {:.2} dB",
            fit.mean_excess_db, fit.max_excess_db
        );
    }
    // The lowest order meeting mean <= 2 dB and max <= 6 dB: the high-pass alone (order 1)
    // misses the 9.5 dB bump by more than 6 dB, so at least 2; returned with its own order.
    let auto = fit_overbound(&freqs, &bound, &check, &check_bound, &WeightSpec::default()).unwrap();
    check_weight(&auto, &check, &check_bound, "lowest order");
    assert!(
        auto.meets_target && auto.mean_excess_db <= 2.0 && auto.max_excess_db <= 6.0,
        "lowest order {}: mean {:.2} dB, max {:.2} dB",
        auto.weight.order(),
        auto.mean_excess_db,
        auto.max_excess_db
    );
    let lower = WeightSpec {
        order: Some(auto.weight.order() - 1),
        ..WeightSpec::default()
    };
    if auto.weight.order() > 1 {
        let f = fit_overbound(&freqs, &bound, &check, &check_bound, &lower).unwrap();
        assert!(
            !f.meets_target,
            "order {} already met the target",
            auto.weight.order() - 1
        );
    }
    let bad = WeightSpec {
        order: Some(0),
        ..WeightSpec::default()
    };
    assert!(fit_overbound(&freqs, &bound, &check, &check_bound, &bad).is_err());
    assert!(fit_overbound(&freqs[..3], &bound[..3], &check, &check_bound, &WeightSpec::default()).is_err());
    assert!(
        fit_overbound(
            &freqs,
            &bound,
            &check[..100],
            &check_bound[..100],
            &WeightSpec::default()
        )
        .is_err(),
        "a check grid that does not cover the band"
    );
}

/// The closed loop of the FRF tests: plant G(z), a lightly damped second-order system at
/// 50 Hz sampled at 1 kHz, under u = -0.5 y + r + bias (r uniform, variance 1/12), with white
/// output noise of sd 0.01 and, at the sensor, `offset` plus a tone `tone.1 sin(2 pi tone.0 t)`
/// (a static offset and a synchronous response). Returns G(z) and (u, y, r).
fn closed_loop_record(bias: f64, offset: f64, tone: (f64, f64)) -> (lti::StateSpace, [Vec<f64>; 3]) {
    let dt = 1e-3;
    let g = lti::weights::second_order_lowpass(1.0, 2.0 * std::f64::consts::PI * 50.0, 0.2).unwrap();
    let gd = lti::discretize::c2d(&g, dt, lti::discretize::Discretization::Zoh).unwrap();
    let mut st = lti::sim::DiscreteStepper::new(&gd).unwrap();
    let mut rng = lti::rng::Xorshift64::new(5);
    let n = 40_000;
    let (mut u, mut y, mut r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut yk = [0.0];
    let mut x_out = 0.0;
    for k in 0..n {
        let t = k as f64 * dt;
        let meas = x_out + 0.01 * rng.normal() + offset + tone.1 * (2.0 * std::f64::consts::PI * tone.0 * t).sin();
        r[k] = rng.uniform() - 0.5;
        u[k] = -0.5 * meas + r[k] + bias;
        y[k] = meas;
        st.step(&[u[k]], &mut yk);
        let mut next = [0.0];
        st.peek(&mut next);
        x_out = next[0];
    }
    (gd, [u, y, r])
}

/// Relative error of the estimate at each of `freqs` against G(z), and the allowance of the
/// FRF tests (four standard errors plus 1 % for leakage).
fn frf_errors(gd: &lti::StateSpace, [u, y, r]: &[Vec<f64>; 3], freqs: &[f64]) -> Vec<(f64, f64, f64)> {
    let est = closed_loop_frf(
        &Record {
            dt: 1e-3,
            u,
            y,
            r,
            nu: 1,
            ny: 1,
        },
        freqs,
        1000,
    )
    .unwrap();
    freqs
        .iter()
        .zip(&est)
        .map(|(f, e)| {
            let want = lti::freq::freqresp(gd, &[2.0 * std::f64::consts::PI * f]).unwrap()[0][(0, 0)];
            let rel = (e[(0, 0)] - want).norm() / want.norm();
            let se = (0.01f64.powi(2) / (want.norm().powi(2) / 12.0)).sqrt() / 55f64.sqrt();
            (*f, rel, 4.0 * se + 0.01)
        })
        .collect()
}

#[test]
fn cross_spectral_estimate_recovers_the_plant_in_closed_loop() {
    // The Welch estimate's relative standard error at f is about
    // sqrt(S_nn / (|G|^2 S_rr)) / sqrt(K) with K ~ 55 independent Hann segments; the test
    // allows four of those plus 1% for leakage (at 20 Hz: 2%; at 200 Hz, where |G| = 0.06,
    // 33%). A biased estimator (the direct S_yu / S_uu, pulled toward -1/0.5 by the feedback
    // of the noise) fails this at the low frequencies.
    let (gd, rec) = closed_loop_record(0.0, 0.0, (60.0, 0.0));
    for (f, rel, allowed) in frf_errors(&gd, &rec, &[5.0, 20.0, 80.0, 200.0]) {
        assert!(
            rel < allowed,
            "G at {f} Hz: {rel:.3} relative error, allowed {allowed:.3}"
        );
    }
}

#[test]
fn offsets_and_a_removed_synchronous_tone_do_not_bias_the_estimate() {
    // A bias current of 1 and a sensor offset of 0.5 (100x the excitation's response) leak
    // through the Hann window's side lobes into the lowest bins unless each segment's trend
    // is removed; a tone of amplitude 1 at 60 Hz, removed by `remove_harmonics` over the
    // whole record, must leave 54 and 66 Hz (6 bins away) within the same allowance as the
    // clean loop.
    let (gd, [mut u, mut y, r]) = closed_loop_record(1.0, 0.5, (60.0, 1.0));
    remove_harmonics(&mut u, 1, 1e-3, &[60.0]);
    remove_harmonics(&mut y, 1, 1e-3, &[60.0]);
    for (f, rel, allowed) in frf_errors(&gd, &[u, y, r], &[3.0, 5.0, 54.0, 66.0]) {
        assert!(
            rel < allowed,
            "G at {f} Hz with offsets and a removed tone: {rel:.3} relative error, allowed {allowed:.3}"
        );
    }
}

/// A bound falling with frequency past a resonant peak (the rig's additive model error).
fn falling_bound(freqs: &[f64]) -> Vec<f64> {
    freqs
        .iter()
        .map(|f| {
            let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
            let lp = 1e-4 / ((s / (2.0 * std::f64::consts::PI * 100.0)) + 1.0).powi(2);
            let bump = 1.0 + 3.0 * (-((f / 100.0f64).ln() / 0.2).powi(2)).exp();
            lp.norm() * bump
        })
        .collect()
}

#[test]
fn every_order_fits_a_bound_that_falls_with_frequency_down_to_the_first() {
    // A first-order |W|^2 = c0 + c1 / (w^2 + p^2) must keep c0 >= 0 (|W(j inf)|^2) and be
    // nonnegative at w = 0: without both, the LP's best first-order fit of a falling bound
    // crossed zero outside the grid and had no spectral factor (`--order 1` failed on the rig).
    let freqs = lti::freq::logspace(0.7, 3.0, 80);
    let check = finer_grid(&freqs, 10);
    let (bound, check_bound) = (falling_bound(&freqs), falling_bound(&check));
    for order in [1usize, 2, 3] {
        let spec = WeightSpec {
            order: Some(order),
            ..WeightSpec::default()
        };
        let fit = fit_overbound(&freqs, &bound, &check, &check_bound, &spec)
            .unwrap_or_else(|e| panic!("order {order} on a falling bound: {e}"));
        check_weight(&fit, &check, &check_bound, &format!("falling bound, order {order}"));
    }
}
