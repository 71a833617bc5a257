//! The bound surface over speed for one error form: per speed the location-scale bound of
//! that speed's runs, or one residual CIN over (frequency, speed) with each speed calibrated
//! on its own runs (the parent module's documentation says why each is built as it is).

use super::AtSpeed;
use crate::error::Result;
use crate::uncertainty::bound::train_spread_cin;
use crate::uncertainty::location_scale::{split_and_locate, RunSplit};
use crate::uncertainty::residual_cin::{calibrate_on, residual_points, ResidualCin, RESIDUAL_POINTS_PER_NEURON};
use crate::uncertainty::{
    bound_for, check_and_fit, BoundEstimator, BoundModel, ErrorBound, ErrorSamples, StudyOptions,
};
use rayon::prelude::*;

/// The surface for one form and its slices by `opt.estimator` (`pick` chooses the form's
/// samples); each slice's W_delta searched up to order `max_order`
/// ([`crate::uncertainty::weight_max_order`] says which).
pub(super) fn form_surface(
    at: &[AtSpeed],
    train_runs: usize,
    opt: &StudyOptions,
    pick: &(dyn Fn(&ErrorSamples) -> &Vec<Vec<f64>> + Sync),
    max_order: usize,
) -> Result<Vec<ErrorBound>> {
    match opt.estimator {
        BoundEstimator::Cin => cin_surface(at, train_runs, opt, pick, max_order),
        BoundEstimator::LocationScale => location_scale_surface(at, train_runs, opt, pick, max_order),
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
    max_order: usize,
) -> Result<Vec<ErrorBound>> {
    at.par_iter()
        .map(|a| {
            let truth = Some(pick(&a.truth)[0].as_slice());
            Ok(bound_for(pick(&a.e), truth, &a.m.freqs, train_runs, opt, max_order)?.0)
        })
        .collect()
}

/// Neurons of the CIN over `(log10 f, speed)` by default: the single-speed residual CIN's
/// per grid frequency, times this many speed levels (fewer speeds, fewer levels): 96 on the
/// rig's grid. Measured on the rig (analytic model, 0-10 krpm in 11 speeds, 40 runs per
/// speed): held-out coverage 0.9968-1.0 per speed, bound over the largest of 10 held-out runs
/// 0.65-1.33 dB median, W_delta meeting the excess targets at 20 of the 22 (speed, form)
/// pairs, the design slice 0.47 / 0.17 dB (median, additive / multiplicative) from the
/// single-speed bound; 35.7 s for the study on 2 cores. With 64 neurons: coverage down to
/// 0.9958, 21 of 22, slice gap up to 9.3 dB; with 160: 0.9989, 17 of 22, 11.0 dB.
pub const SPEED_LEVELS: usize = 3;

/// The CIN surface for one form and its slices (`pick` chooses the form's samples): at each
/// speed the location `m(f)` of that speed's fitting runs; one residual CIN over
/// `(log10 f, speed / top speed)` trained on every speed's fitting-run residuals, pooled;
/// each speed's slice calibrated on its own calibration runs (whole runs, Mondrian bands over
/// frequency), checked on its held-out runs and W_delta fitted to it.
fn cin_surface(
    at: &[AtSpeed],
    train_runs: usize,
    opt: &StudyOptions,
    pick: &(dyn Fn(&ErrorSamples) -> &Vec<Vec<f64>> + Sync),
    max_order: usize,
) -> Result<Vec<ErrorBound>> {
    let top = at.iter().map(|a| a.rpm).fold(0.0, f64::max).max(1.0);
    let mut parts = Vec::with_capacity(at.len());
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for a in at {
        let samples = pick(&a.e);
        let RunSplit { fit, cal, location, .. } = split_and_locate(samples, a.m.freqs.len(), train_runs, opt)?;
        let c = [a.rpm / top];
        residual_points((samples, &a.m.freqs, &location), 0..fit, &c, (&mut x, &mut y));
        parts.push((location, fit, cal));
    }
    let per_speed = at.iter().map(|a| a.m.freqs.len()).max().unwrap_or(1);
    let neurons = opt
        .neurons
        .unwrap_or(per_speed.div_ceil(RESIDUAL_POINTS_PER_NEURON) * SPEED_LEVELS.min(at.len()));
    let cin = train_spread_cin(&x, &y, neurons, opt)?;
    at.par_iter()
        .zip(parts)
        .map(|(a, (location, fit, cal))| {
            let samples = pick(&a.e);
            let c = [a.rpm / top];
            let (mut xc, mut yc) = (Vec::new(), Vec::new());
            residual_points(
                (samples, &a.m.freqs, &location),
                fit..train_runs,
                &c,
                (&mut xc, &mut yc),
            );
            let mut slice_cin = cin.clone();
            calibrate_on(&mut slice_cin, &xc, &yc, opt)?;
            let slice = ResidualCin {
                location,
                cin: slice_cin,
                runs: (fit, cal),
                extra: c.to_vec(),
            };
            let truth = Some(pick(&a.truth)[0].as_slice());
            check_and_fit(
                samples,
                truth,
                &a.m.freqs,
                train_runs,
                BoundModel::ResidualCin(Box::new(slice)),
                &|f| vec![f.log10(), c[0]],
                opt,
                max_order,
            )
        })
        .collect()
}
