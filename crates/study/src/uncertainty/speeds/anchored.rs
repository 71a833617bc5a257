//! A W_delta for an LTI controller designed at one speed and run at every speed: it must
//! cover the rig's error against the *design-speed* model at each speed `s`, not against the
//! model at `s` (what the slices bound, for a schedule). By the triangle inequality
//!
//! `sigma_max(G_rig(s) - G0(d)) <= sigma_max(G_rig(s) - G0(s)) + sigma_max(G0(s) - G0(d))`,
//!
//! the slice's calibrated bound plus the design model's own change with speed (exact: both
//! models are known; sampled with the rig's delay as the slices' model is). The sum is taken
//! at each speed's measured frequencies and the covering W_delta ([`super::CoveringWeight`])
//! fitted to the envelope of the sums, so between measured frequencies it is read as every
//! bound is (linear in dB over log frequency). The guarantee of each speed's bound carries
//! over; the model term adds no probability, it is a known deterministic part of the error.
//!
//! Why: the FE model's Ch. 5 intelligent controller with the design speed's W_delta is
//! unstable on the rig at 0 and 8-10 krpm (the bending pair's gyroscopic split moves a
//! resonance the 6 krpm W_delta does not cover); the model term is 0.8-5.1 times the bound
//! at 0-4 and 8-10 krpm (measured, 6 speeds, location-scale bounds). With this W_delta
//! (order 16) the same design, nominal Wp and Win, is stable on the rig's sampled loop at every
//! 500 rpm (worst |z| 0.99947), its worst sensitivity peak 12.01 dB (at standstill; zone B),
//! and it levitates at 21 of 21 sweep speeds without the test mass, 19 of 21 with it. The
//! small-gain condition on the design model does not hold (||W_delta K S|| 1.50): the
//! robust-first design that makes it hold (Wp x 0.39) sits at 14.7 dB (zone D).

use super::{CoveringWeight, SpeedStudyResult};
use crate::context::Study;
use crate::design::{sampled_model, DesignModel};
use crate::error::Result;
use crate::uncertainty::StudyOptions;
use lti::freq::FrequencyEvaluator;
use lti::matrix::{complex_sigma_max, CMat};

impl SpeedStudyResult {
    /// The additive W_delta covering, at every speed of the study, the error against
    /// `model` at `study`'s design speed (module documentation). `model` must have a model
    /// at every speed (analytic or FE; the identified model exists at one speed only).
    pub fn anchored_covering_weight(
        &self,
        study: &Study,
        model: DesignModel,
        opt: &StudyOptions,
    ) -> Result<CoveringWeight> {
        let design = sampled_model(study, &model.electronics_model(study)?)?;
        let mut anchored = self.clone();
        for s in anchored.slices.iter_mut() {
            let at = study.at_speed("speeds", s.rpm)?;
            let here = sampled_model(&at, &model.electronics_model(&at)?)?;
            let drift = model_drift(&design, &here, &s.freqs)?;
            for (b, d) in s.additive.bound.iter_mut().zip(drift) {
                *b += d;
            }
        }
        anchored.covering_weight(false, opt)
    }
}

/// `sigma_max(G_b - G_a)` at each frequency (Hz) of two sampled models of the same shape.
fn model_drift(a: &lti::StateSpace, b: &lti::StateSpace, freqs_hz: &[f64]) -> Result<Vec<f64>> {
    let (mut ea, mut eb) = (FrequencyEvaluator::new(a)?, FrequencyEvaluator::new(b)?);
    let (mut ga, mut gb) = (
        CMat::zeros(a.outputs(), a.inputs()),
        CMat::zeros(b.outputs(), b.inputs()),
    );
    freqs_hz
        .iter()
        .map(|&f| {
            let w = 2.0 * std::f64::consts::PI * f;
            ea.eval(w, &mut ga)?;
            eb.eval(w, &mut gb)?;
            let d = CMat::from_fn(ga.nrows(), ga.ncols(), |i, j| gb[(i, j)] - ga[(i, j)]);
            Ok(complex_sigma_max(d.as_ref())?)
        })
        .collect()
}
