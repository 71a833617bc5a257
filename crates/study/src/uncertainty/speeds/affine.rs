//! A W_delta affine in the speed, for an LPV design plant that stays affine in it (issue 17
//! item 1, `crate::lpv`): `W(s, l) = (c0 + l c1) (sI - A)^-1 B + d`, `l` the speed's place
//! between the study's lowest and highest speed, on the covering W_delta's poles
//! ([`super::CoveringWeight`]) with its `d` common to every speed (so the plant's `D12` stays
//! constant, as the polytopic synthesis needs), fitted by `uncertainty::weight::fit_affine`.
//!
//! Between two identification speeds nothing was measured. The covering W_delta assumes the
//! error there is below the largest bound of all speeds; this weight assumes it is below the
//! larger bound of the two neighbours, and lies above that on each segment at every speed
//! (exactly in the speed, on the check grid; each bound read between its measured
//! frequencies as every bound is).

use super::covering::magnitudes;
use super::{CoveringWeight, SpeedStudyResult};
use crate::error::{Result, StudyError};
use crate::uncertainty::bound::log_log_interpolation;
use crate::uncertainty::StudyOptions;
use serde::{Deserialize, Serialize};
use synthesis::mixsyn::UncertaintyForm;
use uncertainty::weight::{excess_db, fit_affine, AffineFit, AffineWeight, SlicedBound};

/// One speed's tightness: each W_delta over that speed's own bound on the check grid.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SpeedTightness {
    /// Speed (rpm).
    pub rpm: f64,
    /// The affine W_delta at this speed: mean excess (dB).
    pub affine_mean_db: f64,
    /// Its largest excess (dB).
    pub affine_max_db: f64,
    /// The covering W_delta: mean excess (dB).
    pub covering_mean_db: f64,
    /// Its largest excess (dB).
    pub covering_max_db: f64,
}

/// The speed-affine W_delta of a study over speed.
#[derive(Debug, Clone)]
pub struct SpeedAffineWeight {
    /// The covering W_delta it starts from (its poles and `d`).
    pub covering: CoveringWeight,
    /// The fit.
    pub fit: AffineFit,
    /// Speeds (rpm) of `l = 0` and `l = 1`.
    pub range_rpm: (f64, f64),
    /// Per speed, against its own bound.
    pub tightness: Vec<SpeedTightness>,
}

/// The file of a speed-affine W_delta: `amb uncertainty identify --speeds --affine-out`
/// writes it, `amb synth lpv --wdelta-affine` reads it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AffineWeightFile {
    /// Where the weight acts.
    pub form: UncertaintyForm,
    /// Speeds (rpm) of `l = 0` and `l = 1`.
    pub range_rpm: (f64, f64),
    /// The weight.
    pub weight: AffineWeight,
}

impl AffineWeightFile {
    /// `self` checked as read: `0 <= lo < hi` finite, and the weight
    /// ([`AffineWeight::checked`]).
    pub fn checked(self) -> Result<Self> {
        let (lo, hi) = self.range_rpm;
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
            return Err(StudyError::Experiment {
                what: "W_delta affine in the speed".into(),
                reason: format!("range_rpm [{lo}, {hi}]: allowed 0 <= lo < hi, finite (rpm)"),
            });
        }
        Ok(AffineWeightFile {
            weight: self.weight.checked()?,
            ..self
        })
    }
}

impl SpeedAffineWeight {
    /// The file of the weight, in `form`.
    pub fn file(&self, form: UncertaintyForm) -> AffineWeightFile {
        AffineWeightFile {
            form,
            range_rpm: self.range_rpm,
            weight: self.fit.weight.clone(),
        }
    }
}

impl SpeedStudyResult {
    /// The speed-affine W_delta (module documentation) of the `multiplicative` or additive
    /// form, on the covering W_delta of `opt`'s order choice; at least two speeds.
    pub fn affine_weight(&self, multiplicative: bool, opt: &StudyOptions) -> Result<SpeedAffineWeight> {
        self.affine_weight_on(self.covering_weight(multiplicative, opt)?, multiplicative)
    }

    /// [`Self::affine_weight`] on a covering W_delta already fitted (of the same form).
    pub fn affine_weight_on(&self, covering: CoveringWeight, multiplicative: bool) -> Result<SpeedAffineWeight> {
        let n = self.slices.len();
        if n < 2 {
            return Err(StudyError::invalid("speeds of the affine W_delta", n, ">= 2"));
        }
        let (fit_hz, check_hz) = self.weight_grids();
        let own = |at: &[f64]| -> Vec<Vec<f64>> {
            self.slices
                .iter()
                .map(|s| log_log_interpolation(&s.freqs, &s.form(multiplicative).bound, at))
                .collect()
        };
        let (own_fit, own_check) = (own(&fit_hz), own(&check_hz));
        let (lo, hi) = (self.slices[0].rpm, self.slices[n - 1].rpm);
        let coords: Vec<f64> = self.slices.iter().map(|s| (s.rpm - lo) / (hi - lo)).collect();
        let fit = fit_affine(
            covering.weight(),
            &SlicedBound {
                freqs_hz: &fit_hz,
                coords: &coords,
                bounds: &own_fit,
            },
            &SlicedBound {
                freqs_hz: &check_hz,
                coords: &coords,
                bounds: &own_check,
            },
        )?;
        let cover_m = magnitudes(covering.weight(), &check_hz)?;
        let tightness = self
            .slices
            .iter()
            .zip(&fit.excess)
            .zip(&own_check)
            .map(|((s, e), b)| {
                let (covering_mean_db, covering_max_db) = excess_db(&cover_m, b);
                SpeedTightness {
                    rpm: s.rpm,
                    affine_mean_db: e.mean_excess_db,
                    affine_max_db: e.max_excess_db,
                    covering_mean_db,
                    covering_max_db,
                }
            })
            .collect();
        Ok(SpeedAffineWeight {
            covering,
            fit,
            range_rpm: (lo, hi),
            tightness,
        })
    }
}
