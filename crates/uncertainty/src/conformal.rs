//! Split-conformal calibration of a CIN's bounds (Romano, Patterson & Candes, NeurIPS 2019;
//! Lei, G'Sell, Rinaldo, Tibshirani & Wasserman, JASA 113, 2018), pooled or Mondrian.
//!
//! Pooled: one correction, the `ceil((n + 1) q)`-th smallest of the `n` calibration scores;
//! under exchangeability a fresh point is covered with probability at least `q`, marginally
//! over the inputs. Mondrian (Vovk, Gammerman & Shafer, *Algorithmic Learning in a Random
//! World*, 2005, Sec. 4.5; Bostrom et al. 2021): the calibration points are split into bands
//! of the first input (e.g. frequency) and each band gets its own correction from its own
//! scores, so the guarantee `P(covered | band) >= q` holds *in every band*, not only on
//! average over the input range. A band needs at least `q / (1 - q)` scores (999 at 0.999),
//! so the number of bands is what the data allow, never more than asked for.

use crate::error::{Result, UncertaintyError};
use serde::{Deserialize, Serialize};

/// The `ceil((n + 1) level)`-th smallest score (split conformal; Romano et al. 2019, Eq. 7).
pub fn conformal_quantile(scores: &mut [f64], level: f64) -> Result<f64> {
    let n = scores.len();
    let k = ((n as f64 + 1.0) * level).ceil() as usize;
    if k > n || k == 0 {
        return Err(UncertaintyError::NotEnoughData {
            what: format!("conformal calibration at level {level}"),
            needed: needed_scores(level),
            have: n,
        });
    }
    scores.sort_by(f64::total_cmp);
    Ok(scores[k - 1])
}

/// Smallest number of scores that certifies `level` (`ceil((n + 1) level) <= n`).
pub fn needed_scores(level: f64) -> usize {
    (level / (1.0 - level)).ceil() as usize
}

/// One Mondrian band's correction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BandCorrection {
    /// Upper edge of the band in the first input (exclusive; the last band is open above).
    pub below: f64,
    /// Calibration scores in the band.
    pub samples: usize,
    /// The band's score quantile.
    pub correction: f64,
}

/// The conformal correction applied to the raw networks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Calibration samples.
    pub samples: usize,
    /// Target coverage.
    pub coverage: f64,
    /// The pooled score quantile added to the upper bound (subtracted from the lower); used
    /// where there are no bands.
    pub correction: f64,
    /// Whether the correction multiplies the spread network's width.
    pub normalised: bool,
    /// Mondrian bands of the first input, ascending (empty = pooled).
    #[serde(default)]
    pub bands: Vec<BandCorrection>,
}

impl Calibration {
    /// Calibrates `scores` at inputs `key` (the first input of each calibration point) to
    /// `coverage` in at most `max_bands` bands of nearly equal counts: the most bands (up to
    /// `max_bands`) for which every band holds at least [`needed_scores`]. Ties in `key` never
    /// straddle a band edge.
    pub fn fit(key: &[f64], scores: &[f64], coverage: f64, normalised: bool, max_bands: usize) -> Result<Self> {
        let mut pooled = scores.to_vec();
        let correction = conformal_quantile(&mut pooled, coverage)?;
        let need = needed_scores(coverage);
        let mut order: Vec<usize> = (0..key.len()).collect();
        order.sort_by(|&a, &b| key[a].total_cmp(&key[b]));
        let most = max_bands.min(scores.len() / need.max(1));
        // Tie boundaries: positions in `order` where the key changes (and the ends).
        let n = order.len();
        let mut ties = vec![0];
        ties.extend((1..n).filter(|&i| key[order[i]] != key[order[i - 1]]));
        ties.push(n);
        let edges = (2..=most)
            .rev()
            .map(|nb| band_edges(&ties, nb))
            .find(|e| e.len() > 2 && e.windows(2).all(|w| w[1] - w[0] >= need))
            .unwrap_or_default();
        let mut bands = Vec::with_capacity(edges.len().saturating_sub(1));
        for w in edges.windows(2) {
            let (start, end) = (w[0], w[1]);
            let mut s: Vec<f64> = order[start..end].iter().map(|&i| scores[i]).collect();
            let below = if end == order.len() {
                f64::INFINITY
            } else {
                0.5 * (key[order[end - 1]] + key[order[end]])
            };
            bands.push(BandCorrection {
                below,
                samples: s.len(),
                correction: conformal_quantile(&mut s, coverage)?,
            });
        }
        Ok(Calibration {
            samples: scores.len(),
            coverage,
            correction,
            normalised,
            bands,
        })
    }

    /// The correction at first input `x0` (its band's, or the pooled one).
    pub fn correction_at(&self, x0: f64) -> f64 {
        self.bands
            .iter()
            .find(|b| x0 < b.below)
            .or(self.bands.last())
            .map_or(self.correction, |b| b.correction)
    }

    /// Checks a calibration read from a file: finite corrections, a coverage in (0, 1),
    /// ascending band edges.
    pub fn validate(&self, field: &str) -> Result<()> {
        let bad = |what: String| UncertaintyError::InvalidParameter {
            field: field.into(),
            value: what,
            allowed: "finite corrections, 0 < coverage < 1, ascending band edges".into(),
        };
        if !(self.coverage > 0.0 && self.coverage < 1.0 && self.correction.is_finite()) {
            return Err(bad(format!(
                "coverage {}, correction {}",
                self.coverage, self.correction
            )));
        }
        for (i, b) in self.bands.iter().enumerate() {
            if !b.correction.is_finite() || b.below.is_nan() || (i > 0 && b.below <= self.bands[i - 1].below) {
                return Err(bad(format!("band {i}: below {}, correction {}", b.below, b.correction)));
            }
        }
        Ok(())
    }
}

/// Edges (positions in the sorted order, from 0 to its length `ties[last]`) of `nb` bands:
/// each inner edge at the tie boundary (`ties`, ascending, the ends included) nearest to an
/// equal-count split, so a band holds whole groups of equal keys and the counts differ by at
/// most about one group.
fn band_edges(ties: &[usize], nb: usize) -> Vec<usize> {
    let n = ties[ties.len() - 1];
    let mut edges = vec![0];
    for b in 1..nb {
        let ideal = b as f64 * n as f64 / nb as f64;
        let j = ties.partition_point(|&p| (p as f64) < ideal);
        let nearest = [j.saturating_sub(1), j.min(ties.len() - 1)]
            .into_iter()
            .map(|k| ties[k])
            .min_by(|&p, &q| (p as f64 - ideal).abs().total_cmp(&(q as f64 - ideal).abs()))
            .unwrap_or(n);
        if nearest > edges[edges.len() - 1] && nearest < n {
            edges.push(nearest);
        }
    }
    edges.push(n);
    edges
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_hold_what_the_level_needs_and_ties_stay_together() {
        // 10 inputs x 300 scores each: at 0.99 (99 needed) at most 30 bands; asked for 4.
        let key: Vec<f64> = (0..3000).map(|i| (i % 10) as f64).collect();
        let scores: Vec<f64> = (0..3000).map(|i| (i % 10) as f64 + (i / 10) as f64 / 300.0).collect();
        let c = Calibration::fit(&key, &scores, 0.99, false, 4).unwrap();
        assert!(c.bands.len() >= 3 && c.bands.len() <= 4, "{} bands", c.bands.len());
        assert!(
            c.bands.iter().all(|b| b.samples >= 99 && b.samples % 300 == 0),
            "{:?}",
            c.bands
        );
        // Each band's correction is its own top score region, rising with the input.
        assert!(c.bands.windows(2).all(|w| w[1].correction > w[0].correction));
        assert!((c.correction_at(9.0) - c.bands.last().unwrap().correction).abs() == 0.0);
        // The rig's case: 94 grid frequencies x 90 calibration runs at 0.999 (999 needed).
        // Eight bands would hold 11-12 frequencies (990 scores for 11): seven, of 13-14 each,
        // not six of 12 and a last one of 22 (which equal-count cuts pushed past ties give).
        let rig_key: Vec<f64> = (0..94 * 90).map(|i| (i % 94) as f64).collect();
        let rig_scores: Vec<f64> = rig_key.iter().map(|k| k.sin()).collect();
        let rig = Calibration::fit(&rig_key, &rig_scores, 0.999, true, 8).unwrap();
        assert_eq!(rig.bands.len(), 7, "{:?}", rig.bands);
        assert!(
            rig.bands.iter().all(|b| b.samples == 13 * 90 || b.samples == 14 * 90),
            "{:?}",
            rig.bands
        );
        // Too few for two bands at 0.999: pooled.
        let p = Calibration::fit(&key[..1500], &scores[..1500], 0.999, false, 4).unwrap();
        assert!(p.bands.is_empty());
    }
}
