//! Checks shared by the uncertainty tests on the rig (each test file includes this module).

use study::design::sampled_model;
use study::uncertainty::{
    bound_for, error_samples, exact_error, finer_measured_grid, log_log_interpolation, weight_max_order, ErrorBound,
    Measurements, StudyOptions, CHECK_DENSITY, FIT_DENSITY,
};
use study::Study;
use synthesis::mixsyn::UncertaintyForm;

/// Both forms' bounds (`opt.estimator`, against `opt.model` with its electronics) trained on
/// the first `train` runs of `m`, checked on the rest and against the exact error:
/// `[("additive", b), ("multiplicative", b)]`.
#[allow(dead_code)] // each test file compiles this module; not every one uses it
pub fn bounds_after(s: &Study, m: &Measurements, opt: &StudyOptions, train: usize) -> [(&'static str, ErrorBound); 2] {
    let g0d = sampled_model(s, &opt.model.electronics_model(s).unwrap()).unwrap();
    let e = error_samples(m, &g0d).unwrap();
    let t = exact_error(s, &m.freqs, &g0d).unwrap();
    let bound = |samples, truth: &[f64], form| {
        bound_for(samples, Some(truth), &m.freqs, train, opt, weight_max_order(form))
            .unwrap()
            .0
    };
    [
        (
            "additive",
            bound(&e.additive, &t.additive[0], UncertaintyForm::Additive),
        ),
        (
            "multiplicative",
            bound(&e.multiplicative, &t.multiplicative[0], UncertaintyForm::Multiplicative),
        ),
    ]
}

/// Two standard deviations of a coverage estimate from `n` points at level `q`.
#[allow(dead_code)] // each test file compiles this module; not every one uses it
pub fn two_sd(q: f64, n: usize) -> f64 {
    2.0 * (q * (1.0 - q) / n as f64).sqrt()
}

/// W_delta of `b` (its bound on `freqs`) is stable, minimum phase and above the bound on the
/// check grid (10x finer than the fit grid), not only at the fit points; `what` names it.
#[allow(dead_code)] // each test file compiles this module; not every one uses it
pub fn check_weight(b: &ErrorBound, freqs: &[f64], what: &str) {
    let w = &b.fit.weight;
    assert!(
        lti::analysis::poles(w).unwrap().iter().all(|p| p.re < 0.0),
        "{what}: W_delta stable"
    );
    assert!(
        lti::analysis::transmission_zeros(w).unwrap().iter().all(|z| z.re < 0.0),
        "{what}: W_delta minimum phase"
    );
    let check = finer_measured_grid(freqs, FIT_DENSITY * CHECK_DENSITY);
    let bound = log_log_interpolation(freqs, &b.bound, &check);
    let omegas: Vec<f64> = check.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let worst = lti::freq::freqresp(w, &omegas)
        .unwrap()
        .iter()
        .zip(&bound)
        .map(|(h, b)| h.get(0, 0).norm() / b)
        .fold(f64::INFINITY, f64::min);
    assert!(
        worst >= 1.0 - 1e-9,
        "{what}: W_delta under the bound by {worst} on the check grid"
    );
}
