//! A W_delta for an LTI controller designed at one speed and run at every speed: it must
//! cover the rig's error against the *design-speed* model at each speed `s`, not against the
//! model at `s` (what the slices bound, for a schedule). By the triangle inequality
//!
//! `sigma_max(G_rig(s) - G0(d)) <= sigma_max(G_rig(s) - G0(s)) + sigma_max(G0(s) - G0(d))`,
//!
//! the slice's calibrated bound plus the design model's own change with speed (exact: both
//! models are known; sampled with the rig's delay as the slices' model is). The covering
//! W_delta ([`super::CoveringWeight`]) is fitted to the envelope of the sums: the bound read
//! between its measured frequencies as every bound is (linear in dB over log frequency), the
//! model term evaluated at every frequency of the fit and check grids (it is exact there, and
//! a resonance that moves with speed is narrower than the measured grid's spacing). The
//! guarantee of each speed's bound carries over; the model term adds no probability, it is a
//! known deterministic part of the error.
//!
//! Why: the FE model's Ch. 5 intelligent controller with the design speed's W_delta is
//! unstable on the rig at 0 and 8-10 krpm (the bending pair's gyroscopic split moves a
//! resonance the 6 krpm W_delta does not cover); the model term is 0.8-5.1 times the bound
//! at 0-4 and 8-10 krpm (measured at the measured frequencies, 6 speeds, location-scale
//! bounds). With this W_delta (order 16, 3.09 / 10.87 dB over the envelope: it misses the
//! excess targets, so the fit's later passes ran; order 14, 3.13 / 11.10 dB, with the first
//! pass alone) the same design, nominal Wp and Win, is stable on the rig's sampled loop at
//! every 500 rpm (worst |z| 0.99948), its worst sensitivity peak 12.00 dB (at standstill, at
//! the zone B / C edge; 12.55 dB with the order-14 fit), and it levitates at 21 of 21 sweep
//! speeds without the test mass, 17 of 21 with it (18 of 21). The small-gain condition on the
//! design model does not hold (||W_delta K S|| 1.52). With the model term taken at the measured
//! frequencies only (and interpolated like the bounds) the fit was order 16 and the design
//! 12.01 dB, 19 of 21 with the mass: the dense term is the one that covers the error, and it
//! costs 0.5 dB (measured before the later width passes).

use super::{CoveringWeight, SpeedStudyResult};
use crate::context::Study;
use crate::design::{sampled_model, DesignModel};
use crate::error::Result;
use crate::uncertainty::StudyOptions;
use lti::freq::freqresp;
use lti::matrix::complex_sigma_max;

impl SpeedStudyResult {
    /// The additive W_delta covering, at every speed of the study, the error against
    /// `model` at `study`'s design speed (module documentation). The identified model is the
    /// same at every speed ([`DesignModel::electronics_model_at`]), so its drift term is zero
    /// and the W_delta covers the slices' bounds themselves.
    pub fn anchored_covering_weight(
        &self,
        study: &Study,
        model: DesignModel,
        opt: &StudyOptions,
    ) -> Result<CoveringWeight> {
        let design = sampled_model(study, &model.electronics_model(study)?)?;
        let here = self
            .slices
            .iter()
            .map(|s| {
                let at = study.at_speed("speeds", s.rpm)?;
                sampled_model(&at, &model.electronics_model_at(study, &at)?)
            })
            .collect::<Result<Vec<_>>>()?;
        self.covering_weight_plus(false, opt, &|k, freqs| model_drift(&design, &here[k], freqs))
    }
}

/// `sigma_max(G_b - G_a)` at each frequency (Hz) of two sampled models of the same shape.
fn model_drift(a: &lti::StateSpace, b: &lti::StateSpace, freqs_hz: &[f64]) -> Result<Vec<f64>> {
    let omegas: Vec<f64> = freqs_hz.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let (ha, hb) = (freqresp(a, &omegas)?, freqresp(b, &omegas)?);
    ha.iter()
        .zip(&hb)
        .map(|(x, y)| Ok(complex_sigma_max((y - x).as_ref())?))
        .collect()
}
