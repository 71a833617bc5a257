//! Uncertainty weights: a stable, minimum-phase, proper rational `W(s)` whose magnitude
//! overbounds a given bound `b(w)` over a band (seed Sec. 3.1:
//! `|W_delta(jw)| >= |G(jw) - G0(jw)|`), at the lowest order that is tight enough.
//!
//! One fit (`lp`): denominator sections fixed in advance (real poles log-spaced over the
//! band, resonant pairs at the bound's peaks with the damping of each peak's half-power
//! width, `peaks`), the numerator of `|W|^2` from a linear program, `W` its spectral factor
//! (`factor`), so stable and minimum phase by construction. The gain is then set so that
//! `|W| >= b` on a *check grid* (ten times finer than the fit grid, from the same bound
//! function), and the excess reported is measured there. The search ([`fit_overbound`]) runs
//! the orders upwards, each with every split into real and resonant sections and nine
//! real-pole placements (`search`: one LP each, a majorise-minimise pass for the four best),
//! and returns the first order whose best fit meets the targets (mean
//! and largest excess in dB; when none does, the highest orders again with the peaks
//! interpolated between grid points, `PASSES`); `order` asks for one order instead. The order returned is the
//! weight's state dimension. Candidates are ranked by the magnitude their roots give on the
//! check grid (`O(order)` per point); each order's best is then scored by its realisation's
//! frequency response, which is what is reported and judged against the targets.

mod affine;
mod factor;
mod lp;
mod peaks;
mod search;

pub use affine::{excess_db, fit_affine, AffineFit, AffineWeight, SliceExcess, SlicedBound};

use crate::error::{Result, UncertaintyError};
use lti::StateSpace;
use peaks::{peaks, PeakShape};

/// What the fit must achieve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightSpec {
    /// One order only (`None`: the lowest order in `1..=max_order` that meets the targets).
    /// Sections the LP leaves unused are dropped, so a weight can come out below the order
    /// asked for, never above it.
    pub order: Option<usize>,
    /// Highest order the search tries.
    pub max_order: usize,
    /// Target mean excess over the bound on the check grid (dB).
    pub mean_excess_db: f64,
    /// Target largest excess (dB).
    pub max_excess_db: f64,
}

/// Highest order a fit may have.
pub const MAX_ORDER: usize = 24;

/// Highest order the default search tries (a design weight's order adds to the controller's).
pub const DEFAULT_MAX_ORDER: usize = 16;

impl Default for WeightSpec {
    /// The lowest order up to [`DEFAULT_MAX_ORDER`] with mean excess <= 2 dB and max <= 6 dB.
    fn default() -> Self {
        WeightSpec {
            order: None,
            max_order: DEFAULT_MAX_ORDER,
            mean_excess_db: 2.0,
            max_excess_db: 6.0,
        }
    }
}

/// A fitted weight.
#[derive(Debug, Clone)]
pub struct WeightFit {
    /// `W(s)` (SISO, continuous).
    pub weight: StateSpace,
    /// Mean of `20 log10(|W| / b)` over the check grid (dB, >= 0).
    pub mean_excess_db: f64,
    /// Largest excess on the check grid (dB).
    pub max_excess_db: f64,
    /// Smallest excess on the check grid (dB; 0 by the gain choice).
    pub min_excess_db: f64,
    /// Whether the excess targets of the spec are met.
    pub meets_target: bool,
    /// Points of the check grid.
    pub check_points: usize,
}

fn invalid(field: &str, value: impl ToString, allowed: &str) -> UncertaintyError {
    UncertaintyError::InvalidParameter {
        field: field.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

/// The search passes of [`fit_overbound`]: a pass runs only when no order of the previous
/// one met the targets, so a fit that meets them is the first pass's. Measured on the
/// report's location-scale surface over 0-10 krpm (24 runs per speed): the additive slices
/// at 7-10 krpm missed at order 16 with grid-point peaks alone (6.8-8.0 dB max) where the
/// first bending mode splits into its whirls 10 % apart; with the later passes only 8 krpm
/// misses (6.34 dB), the interpolated widths alone leaving 7 and 8 krpm (6.08, 6.82 dB).
const PASSES: [PeakShape; 3] = [
    PeakShape::GridPoints,
    PeakShape::Interpolated(1.0),
    PeakShape::Interpolated(0.5),
];

/// The later [`PASSES`] search only this many of the highest orders: the orders a split
/// resonance needs (measured on the same surface, the slices the later passes rescued met at
/// orders 13-16 and 21 of searches to 16 and 24), for a third of the work of whole passes on
/// the fits that meet at no order (the over-speed W_delta, whose excess is set by the
/// envelope, not the order).
const LATER_PASS_ORDERS: usize = 4;

/// The denominator sections of one candidate: `real` poles log-spaced from `plo` to `phi`
/// and resonant pairs at `resonances`.
fn sections(real: usize, plo: f64, phi: f64, resonances: &[(f64, f64)]) -> Vec<Vec<f64>> {
    let mut s: Vec<Vec<f64>> = (0..real)
        .map(|j| {
            if real == 1 {
                (plo * phi).sqrt()
            } else {
                plo * (phi / plo).powf(j as f64 / (real - 1) as f64)
            }
        })
        .map(|p| vec![p * p, 1.0])
        .collect();
    for &(w, z) in resonances {
        let w2 = w * w;
        s.push(vec![w2 * w2, 4.0 * z * z * w2 - 2.0 * w2, 1.0]);
    }
    s
}

fn check_grid(freqs: &[f64], bound: &[f64], name: &str, min_len: usize) -> Result<()> {
    if freqs.len() != bound.len() || freqs.len() < min_len {
        return Err(UncertaintyError::NotEnoughData {
            what: format!("{name} of a weight fit"),
            needed: min_len,
            have: freqs.len().min(bound.len()),
        });
    }
    if freqs.iter().chain(bound).any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(UncertaintyError::BadData {
            what: format!("{name}: frequencies and bounds must be finite and > 0"),
        });
    }
    if freqs.windows(2).any(|w| !(w[1] > w[0])) {
        return Err(UncertaintyError::BadData {
            what: format!("{name}: frequencies must be strictly ascending"),
        });
    }
    Ok(())
}

/// Fits an overbound of `bound` at `fit_hz` checked against `check_bound` at `check_hz`
/// (the same bound on a finer grid, e.g. ten times; it must cover the fit grid's band), as
/// `spec` asks: the lowest order whose best candidate meets the targets, the orders searched
/// once per `PASSES` estimate of the peaks (frequency and width) until one pass meets them
/// (the later passes the highest `LATER_PASS_ORDERS` orders only). Errors name the
/// argument; a search that meets no target returns its tightest fit (largest excess
/// smallest) with `meets_target = false`.
pub fn fit_overbound(
    fit_hz: &[f64],
    fit_bound: &[f64],
    check_hz: &[f64],
    check_bound: &[f64],
    spec: &WeightSpec,
) -> Result<WeightFit> {
    let orders: Vec<usize> = match spec.order {
        Some(o) if (1..=MAX_ORDER).contains(&o) => vec![o],
        Some(o) => return Err(invalid("weight order", o, &format!("1..={MAX_ORDER}"))),
        None if (1..=MAX_ORDER).contains(&spec.max_order) => (1..=spec.max_order).collect(),
        None => return Err(invalid("weight max order", spec.max_order, &format!("1..={MAX_ORDER}"))),
    };
    if !(spec.mean_excess_db > 0.0 && spec.max_excess_db >= spec.mean_excess_db) {
        return Err(invalid(
            "weight excess targets",
            format!("{} / {}", spec.mean_excess_db, spec.max_excess_db),
            "0 < mean <= max (dB)",
        ));
    }
    let top = *orders.last().unwrap_or(&1);
    check_grid(fit_hz, fit_bound, "fit grid", top + 2)?;
    check_grid(check_hz, check_bound, "check grid", fit_hz.len())?;
    if check_hz[0] > fit_hz[0] || check_hz[check_hz.len() - 1] < fit_hz[fit_hz.len() - 1] {
        return Err(UncertaintyError::BadData {
            what: "the check grid must cover the fit grid's band".into(),
        });
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let w: Vec<f64> = fit_hz.iter().map(|f| two_pi * f).collect();
    let geometric_mean = |v: &[f64]| (v.iter().map(|x| x.ln()).sum::<f64>() / v.len() as f64).exp();
    let (w0, b0) = (geometric_mean(&w), geometric_mean(fit_bound));
    let wn: Vec<f64> = w.iter().map(|v| v / w0).collect();
    let bn: Vec<f64> = fit_bound.iter().map(|v| v / b0).collect();
    let check_w: Vec<f64> = check_hz.iter().map(|f| two_pi * f).collect();
    let grid = search::Grid {
        wn: &wn,
        bn: &bn,
        w0,
        check_w: &check_w,
        check_b: check_bound,
        spec,
    };
    let mut best: Option<WeightFit> = None;
    let mut last_err = None;
    for (pass, shape) in PASSES.into_iter().enumerate() {
        let resonances = peaks(&wn, &bn, shape);
        let searched = if pass == 0 {
            &orders[..]
        } else {
            &orders[orders.len().saturating_sub(LATER_PASS_ORDERS)..]
        };
        for &o in searched {
            let (best_here, err) = search::best_of_order(o, &grid, &resonances);
            if let Some(e) = err {
                last_err = Some(e);
            }
            // The order's best candidate scored by its realisation: what is reported and judged.
            let best_here = match best_here.map(|r| search::score(r.factor.unit, &check_w, check_bound, spec)) {
                Some(Ok(f)) => Some(f),
                Some(Err(e)) => {
                    last_err = Some(e);
                    None
                }
                None => None,
            };
            if let Some(f) = best_here {
                if f.meets_target {
                    return Ok(f);
                }
                if best.as_ref().is_none_or(|x| f.max_excess_db < x.max_excess_db) {
                    best = Some(f);
                }
            }
        }
    }
    best.ok_or_else(|| UncertaintyError::Solver {
        what: format!(
            "W_delta fit of order {}",
            match spec.order {
                Some(o) => o.to_string(),
                None => format!("1..={}", spec.max_order),
            }
        ),
        status: format!(
            "no candidate overbounds the bound (the last: {}); another order, or a smoother bound \
             (more runs), may",
            last_err.map_or("none tried".into(), |e| e.to_string())
        ),
    })
}

/// The `factor`-times finer log grid over the band of `freqs_hz` (ascending, > 0).
pub fn finer_grid(freqs_hz: &[f64], factor: usize) -> Vec<f64> {
    match (freqs_hz.first(), freqs_hz.last()) {
        (Some(a), Some(b)) if freqs_hz.len() > 1 => {
            lti::freq::logspace(a.log10(), b.log10(), (freqs_hz.len() - 1) * factor.max(1) + 1)
        }
        _ => freqs_hz.to_vec(),
    }
}
