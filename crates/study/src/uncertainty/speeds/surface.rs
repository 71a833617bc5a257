//! The bound surface over speed for one error form: per speed the location-scale bound of
//! that speed's runs, or the CIN networks per speed with one pooled Mondrian calibration (the
//! parent module's documentation says why each is built as it is).

use super::AtSpeed;
use crate::error::{Result, StudyError};
use crate::uncertainty::{
    bound_for, check_and_fit, training_points, BoundEstimator, ErrorBound, ErrorSamples, StudyOptions,
};
use rayon::prelude::*;
use uncertainty::cin::{Cin, CinSpec, Training};
use uncertainty::conformal::Calibration;
use uncertainty::rbf::Placement;
use uncertainty::weight::DEFAULT_MAX_ORDER;

/// Runs of each speed's training runs that calibrate the surface (the last ones; the others
/// train that speed's networks): three tenths, at least one.
pub fn calibration_runs(train_runs: usize) -> usize {
    ((3 * train_runs) / 10).max(1)
}

/// The surface for one form and its slices by `opt.estimator` (`pick` chooses the form's
/// samples); W_delta searched up to the default order for both forms
/// ([`crate::uncertainty::weight_max_order`] says why).
pub(super) fn form_surface(
    at: &[AtSpeed],
    train_runs: usize,
    opt: &StudyOptions,
    pick: &(dyn Fn(&ErrorSamples) -> &Vec<Vec<f64>> + Sync),
) -> Result<Vec<ErrorBound>> {
    match opt.estimator {
        BoundEstimator::Cin => cin_surface(at, train_runs, opt, pick),
        BoundEstimator::LocationScale => location_scale_surface(at, train_runs, opt, pick),
    }
}

/// The location-scale surface: at each speed the single-speed estimator on that speed's
/// runs, its own calibration included. Not pooled over the speeds: run `k` has the same
/// noise streams at every speed, so pooled scores are not independent (measured, 40 runs,
/// 11 speeds, one pooled calibration: held-out coverage 0.991-0.997 at every speed).
fn location_scale_surface(
    at: &[AtSpeed],
    train_runs: usize,
    opt: &StudyOptions,
    pick: &(dyn Fn(&ErrorSamples) -> &Vec<Vec<f64>> + Sync),
) -> Result<Vec<ErrorBound>> {
    at.par_iter()
        .map(|a| {
            let truth = Some(pick(&a.truth)[0].as_slice());
            Ok(bound_for(pick(&a.e), truth, &a.m.freqs, train_runs, opt, DEFAULT_MAX_ORDER)?.0)
        })
        .collect()
}

/// The CIN surface for one form and its slices (`pick` chooses the form's samples): per speed,
/// the 0.95 and median networks over `log10 f` from that speed's network runs; one Mondrian
/// calibration over frequency bands from the normalised scores of every speed's calibration
/// runs, pooled; each speed's slice checked on its held-out runs and W_delta fitted to it.
fn cin_surface(
    at: &[AtSpeed],
    train_runs: usize,
    opt: &StudyOptions,
    pick: &(dyn Fn(&ErrorSamples) -> &Vec<Vec<f64>> + Sync),
) -> Result<Vec<ErrorBound>> {
    let net_runs = train_runs - calibration_runs(train_runs);
    let spec = CinSpec {
        lower_q: None,
        upper_q: Some(0.95_f64.min(opt.quantile)),
        placement: Placement {
            neurons: 1,
            overlap: 1.0,
            seed: 1,
        },
        training: Training::Batch,
        calibrate: 0.0,
        normalised: opt.quantile > 0.95,
        target: None,
        bands: 1,
        seed: 2,
    };
    let mut cins = at
        .par_iter()
        .map(|a| {
            let (x, y) = training_points(pick(&a.e), &a.m.freqs, 0..net_runs, &[]);
            let neurons = opt
                .neurons
                .unwrap_or(a.m.freqs.len().div_ceil(2))
                .min(x.len() / 4)
                .max(1);
            let mut sp = spec;
            sp.placement.neurons = neurons;
            Ok(Cin::train(&x, &y, &sp)?)
        })
        .collect::<Result<Vec<_>>>()?;
    let (mut keys, mut scores) = (Vec::new(), Vec::new());
    for (a, cin) in at.iter().zip(&cins) {
        let (x, y) = training_points(pick(&a.e), &a.m.freqs, net_runs..train_runs, &[]);
        for (xi, yi) in x.iter().zip(&y) {
            keys.push(xi[0]);
            scores.push(cin.score(xi, *yi));
        }
    }
    let cal = Calibration::fit(&keys, &scores, opt.quantile, spec.normalised, opt.bands)?;
    for c in &mut cins {
        c.calibration = Some(cal.clone());
    }
    at.par_iter()
        .zip(cins)
        .map(|(a, cin)| {
            let truth = Some(pick(&a.truth)[0].as_slice());
            check_and_fit(
                pick(&a.e),
                truth,
                &a.m.freqs,
                train_runs,
                crate::uncertainty::BoundModel::Cin(Box::new(cin)),
                &|f| vec![f.log10()],
                opt,
                DEFAULT_MAX_ORDER,
            )
        })
        .collect()
}

/// The CIN surface's pooled calibration runs must hold the scores the target coverage needs
/// (`ceil(q / (1 - q))`); refused naming `runs` otherwise.
pub(super) fn check_pooled_scores(opt: &StudyOptions, speeds_rpm: &[f64], train_runs: usize) -> Result<()> {
    let points: usize = speeds_rpm.iter().map(|&rpm| crate::uncertainty::grid(rpm).len()).sum();
    let needed = uncertainty::conformal::needed_scores(opt.quantile);
    if calibration_runs(train_runs) * points >= needed {
        return Ok(());
    }
    let mut runs = opt.runs;
    while calibration_runs(runs - runs / 4) * points < needed {
        runs += 1;
    }
    Err(StudyError::invalid(
        "runs",
        opt.runs,
        format!(
            "at least {runs} per speed: calibrating the {} bound over {} speeds needs {needed} calibration \
             scores ({} with {})",
            opt.quantile,
            speeds_rpm.len(),
            calibration_runs(train_runs) * points,
            opt.runs
        ),
    ))
}
