//! One W_delta for the whole speed range. The design plant of a gain-scheduled controller is
//! affine in the speed only with one W_delta at every speed (`crate::lpv`), and the per-speed
//! fits have their own orders and state coordinates, so they cannot be interpolated. The
//! covering W_delta is fitted, as every W_delta is (`super::super::bound::check_and_fit`:
//! fit grid 4x, check grid 40x the measured grid, lowest order meeting the excess targets),
//! to the envelope of the calibrated bounds over the speeds: at each frequency the largest of
//! the speeds' bounds (each read between its measured frequencies as the single-speed fit
//! reads it, linear in dB over log frequency). It then lies above every speed's bound, so each
//! speed's guarantee carries over, at the price of conservatism at the speeds whose error is
//! smaller.
//!
//! Tried first: the per-speed fit that covers every slice with the least uniform lift. On the
//! FE model (6 speeds, location-scale) that picked the 4000 rpm fit (order 15, itself 6.8 dB
//! above its own bound on average) lifted by 2.22, and the schedule designed with it sat at
//! 18.9 dB (zone D) on the rig.

use super::SpeedStudyResult;
use crate::error::Result;
use crate::uncertainty::bound::{log_log_interpolation, CHECK_DENSITY, FIT_DENSITY};
use crate::uncertainty::{finer_measured_grid, StudyOptions};
use lti::freq::FrequencyEvaluator;
use lti::StateSpace;
use uncertainty::weight::{fit_overbound, WeightFit, WeightSpec};

/// A known part of slice `k`'s error at the given frequencies (Hz):
/// `extra(k, freqs)` in [`SpeedStudyResult::covering_weight_plus`].
pub(super) type KnownError<'a> = dyn Fn(usize, &[f64]) -> Result<Vec<f64>> + 'a;

/// The covering W_delta of a study over speed.
#[derive(Debug, Clone)]
pub struct CoveringWeight {
    /// The fit to the envelope (its weight, order and excess over the envelope).
    pub fit: WeightFit,
    /// Smallest `|W| / bound_s` over every speed `s` at its measured frequencies, in dB
    /// (>= 0 up to the fit's check-grid resolution).
    pub margin_db: f64,
    /// Speed (rpm) of that smallest margin.
    pub tightest_rpm: f64,
    /// Per speed (rpm), the fraction of the fit grid where its bound is the envelope.
    pub envelope_share: Vec<(f64, f64)>,
}

impl CoveringWeight {
    /// The weight.
    pub fn weight(&self) -> &StateSpace {
        &self.fit.weight
    }
}

/// `|w(j 2 pi f)|` over `freqs_hz`.
pub(super) fn magnitudes(w: &StateSpace, freqs_hz: &[f64]) -> Result<Vec<f64>> {
    let mut ev = FrequencyEvaluator::new(w)?;
    freqs_hz
        .iter()
        .map(|&f| Ok(ev.sigma_max(2.0 * std::f64::consts::PI * f)?))
        .collect()
}

impl SpeedStudyResult {
    /// The fit and check grids (Hz) of a W_delta over the study's speeds: every measured
    /// frequency of any speed (the same log grid less each speed's harmonics), made
    /// [`FIT_DENSITY`] and [`FIT_DENSITY`] x [`CHECK_DENSITY`] times finer.
    pub(super) fn weight_grids(&self) -> (Vec<f64>, Vec<f64>) {
        let mut all: Vec<f64> = self.slices.iter().flat_map(|s| s.freqs.iter().copied()).collect();
        all.sort_by(f64::total_cmp);
        all.dedup();
        (
            finer_measured_grid(&all, FIT_DENSITY),
            finer_measured_grid(&all, FIT_DENSITY * CHECK_DENSITY),
        )
    }

    /// The covering W_delta (module documentation) of the `multiplicative` or additive form,
    /// with `opt`'s order choice.
    pub fn covering_weight(&self, multiplicative: bool, opt: &StudyOptions) -> Result<CoveringWeight> {
        self.covering_weight_plus(multiplicative, opt, &|_, at| Ok(vec![0.0; at.len()]))
    }

    /// [`Self::covering_weight`] of the bounds plus `extra(k, freqs)`, a known part of slice
    /// `k`'s error evaluated wherever the envelope is (on the fit and check grids themselves
    /// and at the measured frequencies, not interpolated between them).
    pub(super) fn covering_weight_plus(
        &self,
        multiplicative: bool,
        opt: &StudyOptions,
        extra: &KnownError<'_>,
    ) -> Result<CoveringWeight> {
        let (fit_hz, check_hz) = self.weight_grids();
        let bounds: Vec<&[f64]> = self.slices.iter().map(|s| &s.form(multiplicative).bound[..]).collect();
        let envelope = |at: &[f64]| -> Result<(Vec<f64>, Vec<usize>)> {
            let per = self
                .slices
                .iter()
                .zip(&bounds)
                .enumerate()
                .map(|(k, (s, b))| {
                    let known = extra(k, at)?;
                    Ok(log_log_interpolation(&s.freqs, b, at)
                        .into_iter()
                        .zip(known)
                        .map(|(b, e)| b + e)
                        .collect::<Vec<f64>>())
                })
                .collect::<Result<Vec<_>>>()?;
            Ok((0..at.len())
                .map(|i| {
                    (0..per.len())
                        .map(|k| (per[k][i], k))
                        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
                })
                .unzip())
        };
        let (fit_b, top) = envelope(&fit_hz)?;
        let (check_b, _) = envelope(&check_hz)?;
        let spec = WeightSpec {
            order: opt.order,
            ..WeightSpec::default()
        };
        let fit = fit_overbound(&fit_hz, &fit_b, &check_hz, &check_b, &spec)?;
        let (mut margin, mut tightest_rpm) = (f64::INFINITY, f64::NAN);
        for (k, (s, b)) in self.slices.iter().zip(&bounds).enumerate() {
            let known = extra(k, &s.freqs)?;
            for ((m, b), e) in magnitudes(&fit.weight, &s.freqs)?.iter().zip(b.iter()).zip(known) {
                let b = b + e;
                if m / b < margin {
                    (margin, tightest_rpm) = (m / b, s.rpm);
                }
            }
        }
        let envelope_share = self
            .slices
            .iter()
            .enumerate()
            .map(|(k, s)| {
                (
                    s.rpm,
                    top.iter().filter(|&&t| t == k).count() as f64 / top.len().max(1) as f64,
                )
            })
            .collect();
        Ok(CoveringWeight {
            fit,
            margin_db: 20.0 * margin.log10(),
            tightest_rpm,
            envelope_share,
        })
    }
}
