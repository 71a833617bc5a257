//! The candidate search of one order (see [`super::fit_overbound`]): every split into real
//! and resonant denominator sections with nine real-pole placements, each fitted by the LP,
//! ranked by its roots' magnitude on the check grid, the best few refined by a
//! majorise-minimise pass; and the scoring of the order's best by its realisation.

use super::{factor, lp, sections, WeightFit, WeightSpec};
use crate::error::{Result, UncertaintyError};
use lti::StateSpace;
use rayon::prelude::*;

/// The normalised fit grid and the check grid a search works on.
pub(super) struct Grid<'a> {
    /// Fit frequencies normalised by `w0`.
    pub wn: &'a [f64],
    /// The bound at `wn`, normalised by its geometric mean.
    pub bn: &'a [f64],
    /// The frequency normalisation (rad/s).
    pub w0: f64,
    /// Check frequencies (rad/s).
    pub check_w: &'a [f64],
    /// The bound at `check_w`.
    pub check_b: &'a [f64],
    /// The targets.
    pub spec: &'a WeightSpec,
}

/// Real-pole placements: the first and last real pole at these multiples of the band's ends.
const PLACEMENTS: [f64; 3] = [0.3, 1.0, 3.0];

/// One candidate's first fit: its sections, the LP's `|W|^2` and its rank.
struct FirstFit {
    secs: Vec<Vec<f64>>,
    fit: lp::Rational,
    ranked: Ranked,
}

/// The LP fit of `secs` on the grid (`weights`: the majorise-minimise pass's, `None` for the
/// first fit), its spectral factor ranked on the check grid.
fn fit_and_rank(g: &Grid, secs: &[Vec<f64>], weights: Option<&[f64]>) -> Result<(lp::Rational, Ranked)> {
    let fit = lp::fit_sections(g.wn, g.bn, secs, weights, 0.1)?;
    let f = factor::spectral_factor(&fit.num, &fit.den, g.w0)?;
    let ranked = rank(f, g.check_w, g.check_b, g.spec)?;
    Ok((fit, ranked))
}

/// The best candidate of order `o` by rank (targets met first, then the smallest mean
/// excess) and the last error met on the way. The candidates are fitted in parallel and
/// compared in a fixed order, so the choice does not depend on the thread count.
pub(super) fn best_of_order(
    o: usize,
    g: &Grid,
    resonances: &[(f64, f64)],
) -> (Option<Ranked>, Option<UncertaintyError>) {
    let (lo, hi) = (g.wn[0], g.wn[g.wn.len() - 1]);
    let candidates: Vec<(usize, f64, f64)> = (0..=resonances.len().min(o / 2))
        .flat_map(|k| {
            let places: Vec<(f64, f64)> = if o == 2 * k {
                vec![(1.0, 1.0)]
            } else {
                PLACEMENTS
                    .iter()
                    .flat_map(|&a| PLACEMENTS.iter().map(move |&b| (a, b)))
                    .collect()
            };
            places.into_iter().map(move |(a, b)| (k, a, b))
        })
        .collect();
    // Every candidate's first LP, ranked; the majorise-minimise pass only for the
    // [`REFINED`] best of them, for half the LP work. Measured against refining every
    // candidate on the 22 (speed, form) bounds of the location-scale study over 0-10 krpm:
    // the same pairs meet the targets, mean and max excess within 0.1 dB, two returned with
    // another order.
    let first: Vec<Result<FirstFit>> = candidates
        .par_iter()
        .map(|&(k, a, b)| {
            let secs = sections(o - 2 * k, lo * a, hi * b, &resonances[..k]);
            let (fit, ranked) = fit_and_rank(g, &secs, None)?;
            Ok(FirstFit { secs, fit, ranked })
        })
        .collect();
    let mut solved: Vec<&FirstFit> = first.iter().flatten().collect();
    // Stable sort, best first: ties keep the candidates' order.
    solved.sort_by(|x, y| {
        (y.ranked.key())
            .partial_cmp(&x.ranked.key())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let refined: Vec<Result<Ranked>> = solved[..solved.len().min(REFINED)]
        .par_iter()
        .map(|c| {
            let w: Vec<f64> = c.fit.ratios(g.wn, g.bn).iter().map(|v| 1.0 / v.max(1.0)).collect();
            Ok(fit_and_rank(g, &c.secs, Some(&w))?.1)
        })
        .collect();
    let mut best: Option<Ranked> = None;
    let mut last_err = None;
    // Refined fits first: a tie goes to the refined one.
    for result in refined
        .into_iter()
        .chain(first.into_iter().map(|r| r.map(|c| c.ranked)))
    {
        match result {
            Ok(f) => {
                if best.as_ref().is_none_or(|x| f.key() > x.key()) {
                    best = Some(f);
                }
            }
            Err(e) => last_err = Some(e),
        }
    }
    (best, last_err)
}

/// Candidates of one order that get the majorise-minimise pass after their first LP: a
/// reweighted LP towards the smallest mean excess in dB (see [`lp::fit_sections`]; the
/// largest ratio keeps a small weight so a pass cannot trade a few points for a large
/// overshoot). A pass that fails keeps the candidate's first fit.
const REFINED: usize = 4;

/// Mean, largest and smallest excess in dB of `mag` scaled by the smallest gain that
/// overbounds `check_b`, and that gain; `None` for a gain that is not finite and positive.
fn excess(mag: &[f64], check_b: &[f64]) -> Option<(f64, f64, f64, f64)> {
    let g = mag.iter().zip(check_b).map(|(m, b)| b / m).fold(0.0f64, f64::max);
    if !(g.is_finite() && g > 0.0) {
        return None;
    }
    let db: Vec<f64> = mag
        .iter()
        .zip(check_b)
        .map(|(m, b)| 20.0 * (g * m / b).log10())
        .collect();
    let mean = db.iter().sum::<f64>() / db.len() as f64;
    let max = db.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let min = db.iter().cloned().fold(f64::INFINITY, f64::min);
    Some((mean, max, min, g))
}

/// A candidate ranked by its roots' magnitude shape on the check grid
/// ([`factor::Factor::magnitude_shape`]): the same figures as [`score`] to rounding, at a
/// fraction of the cost of the realisation's frequency response.
pub(super) struct Ranked {
    /// The candidate's spectral factor.
    pub factor: factor::Factor,
    mean_excess_db: f64,
    meets_target: bool,
}

impl Ranked {
    /// The ranking: targets met first, then the smallest mean excess.
    fn key(&self) -> (bool, f64) {
        (self.meets_target, -self.mean_excess_db)
    }
}

fn rank(factor: factor::Factor, check_w: &[f64], check_b: &[f64], spec: &WeightSpec) -> Result<Ranked> {
    let (mean, max, _, _) = excess(&factor.magnitude_shape(check_w), check_b).ok_or_else(|| gain_error("shape"))?;
    Ok(Ranked {
        factor,
        mean_excess_db: mean,
        meets_target: mean <= spec.mean_excess_db && max <= spec.max_excess_db,
    })
}

fn gain_error(what: &str) -> UncertaintyError {
    UncertaintyError::Solver {
        what: "W_delta gain".into(),
        status: format!("no finite positive gain overbounds the check grid ({what})"),
    }
}

/// `unit` with the smallest gain that overbounds `check_b` at `check_w`, scored there by
/// its realisation's frequency response (what is reported).
pub(super) fn score(unit: StateSpace, check_w: &[f64], check_b: &[f64], spec: &WeightSpec) -> Result<WeightFit> {
    let mag: Vec<f64> = lti::freq::freqresp(&unit, check_w)?
        .iter()
        .map(|h| h.get(0, 0).norm())
        .collect();
    let (mean, max, min, g) = excess(&mag, check_b).ok_or_else(|| gain_error("response"))?;
    let (a, b, c, d) = unit.into_parts();
    let weight = StateSpace::continuous(a, b, c * lti::matrix::scale(g), d * lti::matrix::scale(g))?;
    Ok(WeightFit {
        weight,
        mean_excess_db: mean,
        max_excess_db: max,
        min_excess_db: min,
        meets_target: mean <= spec.mean_excess_db && max <= spec.max_excess_db,
        check_points: check_w.len(),
    })
}
