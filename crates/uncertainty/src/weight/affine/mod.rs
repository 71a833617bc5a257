//! A weight affine in a scheduling coordinate `l in [0, 1]` (for an LPV design plant that
//! stays affine in the rotor speed, seed Ch. 6):
//! `W(s, l) = (c0 + l c1) (sI - A)^-1 B + d`, with `A`, `B` (so the poles, stable) of a base
//! weight and `c0`, `c1`, `d` fitted to bounds `b_k` given at coordinates `l_k`. `d` is one
//! number for every `l`, so a plant whose control input feeds the weight keeps a constant
//! `D12`, which the polytopic LPV synthesis needs (Apkarian, Gahinet & Becker 1995, Sec. 3).
//!
//! Between two coordinates nothing is known of the bound; the fit assumes it is below the
//! larger of the two (each segment's target `max(b_k, b_k+1)`). `|W| >= target` is not
//! convex in the coefficients. It is replaced by the sufficient linear condition
//! `Re(conj(u) W(jw_i, l)) >= target` (since `|z| >= Re(conj(u) z)` for `|u| = 1`), with a
//! unit phasor `u` per sample point and frequency, at `program::SUB + 1` points of every
//! segment. `|Im(conj(u) W)| <= TAN Re(conj(u) W)` keeps `|W|` within `1 / cos` of the real
//! part the objective pushes down: the mean of `Re / target`, weighted by the last round's
//! `target / |W|`, plus a tenth of the largest (as the single weight's LP, `super::lp`). The
//! phasors start at the base weight's phase and move, round after round, to the fit's own
//! phase (a sequential convex restriction), for [`ROUNDS`] rounds; the round of the lowest
//! mean excess is kept. The gain is then set on the check grid so that `|W| >= target` on
//! every segment exactly: `|W(jw, l)|` is the distance from 0 of a point moving on a
//! straight line as `l` runs over the segment, whose smallest value is closed-form.

mod program;

use super::invalid;
use crate::error::{Result, UncertaintyError};
use lti::{Complex64, Mat, StateSpace};
use program::{phasor, ratios, response, round, samples, segment_margin, state_responses};

/// Bounds at several scheduling coordinates on one frequency grid.
#[derive(Debug, Clone, Copy)]
pub struct SlicedBound<'a> {
    /// Frequencies (Hz), ascending, > 0.
    pub freqs_hz: &'a [f64],
    /// Coordinates `l_k` in `[0, 1]`, ascending.
    pub coords: &'a [f64],
    /// `bounds[k][i]`: the bound at `coords[k]` and `freqs_hz[i]` (> 0).
    pub bounds: &'a [Vec<f64>],
}

/// `W(s, l)` by its two ends (the same `A`, `B`, `D`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AffineWeight {
    /// `W(s, 0)`.
    pub at_lo: StateSpace,
    /// `W(s, 1)`.
    pub at_hi: StateSpace,
}

impl AffineWeight {
    /// `self` checked (as read from a file): SISO, continuous, stable, the same order, and the
    /// same `A`, `B` and `D` at both ends within `1e-12` relative (a JSON round trip may move
    /// the last digit); `at_hi` then takes `at_lo`'s, so the interpolation is exact.
    pub fn checked(self) -> Result<Self> {
        let (lo, hi) = (&self.at_lo, &self.at_hi);
        let siso = |w: &StateSpace| {
            w.inputs() == 1 && w.outputs() == 1 && w.order() > 0 && w.domain() == lti::TimeDomain::Continuous
        };
        if !(siso(lo) && siso(hi) && lo.order() == hi.order()) {
            return Err(invalid(
                "affine weight",
                format!("orders {} and {}", lo.order(), hi.order()),
                "two continuous SISO weights of one order (at least 1)",
            ));
        }
        let close = |a: &Mat<f64>, b: &Mat<f64>| {
            let scale = a.norm_max().max(b.norm_max()).max(f64::MIN_POSITIVE);
            (a - b).norm_max() <= 1e-12 * scale
        };
        if !(close(lo.a(), hi.a()) && close(lo.b(), hi.b()) && close(lo.d(), hi.d())) {
            return Err(invalid(
                "affine weight",
                "A, B or D differ between the ends",
                "the same A, B and D",
            ));
        }
        if let Some(z) = lti::analysis::poles(lo)?.into_iter().find(|z| z.re >= 0.0) {
            return Err(invalid("affine weight", format!("pole at {z:.4e}"), "a stable weight"));
        }
        let at_hi = StateSpace::continuous(lo.a().clone(), lo.b().clone(), hi.c().clone(), lo.d().clone())?;
        Ok(AffineWeight {
            at_lo: self.at_lo,
            at_hi,
        })
    }

    /// `W(s, l)`; `l` outside `[0, 1]` is an error, never an extrapolation.
    pub fn at(&self, l: f64) -> Result<StateSpace> {
        if !(0.0..=1.0).contains(&l) {
            return Err(invalid("weight coordinate", l, "[0, 1]"));
        }
        let (c0, c1) = (self.at_lo.c(), self.at_hi.c());
        let c = Mat::from_fn(1, c0.ncols(), |_, m| (1.0 - l) * c0[(0, m)] + l * c1[(0, m)]);
        Ok(StateSpace::continuous(
            self.at_lo.a().clone(),
            self.at_lo.b().clone(),
            c,
            self.at_lo.d().clone(),
        )?)
    }
}

/// The excess of the weight over one coordinate's bound on the check grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliceExcess {
    /// The coordinate.
    pub coord: f64,
    /// Mean of `20 log10(|W| / b)` (dB).
    pub mean_excess_db: f64,
    /// Largest of it (dB).
    pub max_excess_db: f64,
}

/// A fitted affine weight.
#[derive(Debug, Clone)]
pub struct AffineFit {
    /// The weight.
    pub weight: AffineWeight,
    /// Its excess over each coordinate's own bound (check grid; the smallest over the
    /// segments' targets is 0 dB by the gain).
    pub excess: Vec<SliceExcess>,
    /// Linear programs attempted (phase rounds).
    pub rounds: usize,
}

/// Phase rounds.
const ROUNDS: usize = 6;

fn validate(b: &SlicedBound<'_>, what: &str) -> Result<()> {
    let ok_f = !b.freqs_hz.is_empty()
        && b.freqs_hz.iter().all(|f| f.is_finite() && *f > 0.0)
        && b.freqs_hz.windows(2).all(|p| p[1] > p[0]);
    let ok_l = !b.coords.is_empty()
        && b.coords.iter().all(|l| (0.0..=1.0).contains(l))
        && b.coords.windows(2).all(|p| p[1] > p[0]);
    let ok_b = b.bounds.len() == b.coords.len()
        && b.bounds
            .iter()
            .all(|r| r.len() == b.freqs_hz.len() && r.iter().all(|v| v.is_finite() && *v > 0.0));
    if ok_f && ok_l && ok_b {
        Ok(())
    } else {
        Err(UncertaintyError::BadData {
            what: format!(
                "{what}: ascending positive frequencies, ascending coordinates in [0, 1] and one \
                 row of positive finite bounds per coordinate"
            ),
        })
    }
}

/// Fits the affine weight on the poles of `base` (a stable SISO weight that overbounds every
/// coordinate's bound, e.g. a fit to their envelope) to `fit` (at least two coordinates), its
/// gain set on `check` (the same coordinates on a finer grid covering the fit grid's band).
/// The excess reported is over each coordinate's own bound on the check grid.
pub fn fit_affine(base: &StateSpace, fit: &SlicedBound<'_>, check: &SlicedBound<'_>) -> Result<AffineFit> {
    validate(fit, "affine weight fit grid")?;
    validate(check, "affine weight check grid")?;
    if base.inputs() != 1 || base.outputs() != 1 || base.order() == 0 {
        return Err(invalid(
            "base weight",
            format!("{}x{}, order {}", base.outputs(), base.inputs(), base.order()),
            "SISO with at least one state",
        ));
    }
    if check.coords != fit.coords {
        return Err(invalid(
            "check grid coordinates",
            format!("{:?}", check.coords),
            "the fit grid's",
        ));
    }
    if fit.coords.len() < 2 {
        return Err(invalid("weight coordinates", fit.coords.len(), ">= 2"));
    }
    let n = base.order();
    let g = state_responses(base, fit.freqs_hz)?;
    let pts = samples(fit);
    let mut x: Vec<f64> = (0..n).map(|m| base.c()[(0, m)]).collect();
    x.extend(std::iter::repeat_n(0.0, n));
    x.push(base.d()[(0, 0)]);
    let (mut best_mean, _) = ratios(&x, &g, &pts);
    let mut rounds = 0;
    let phasors = |x: &[f64]| -> Vec<Vec<Complex64>> {
        pts.iter()
            .map(|(l, _)| g.iter().map(|gi| phasor(response(x, gi, *l))).collect())
            .collect()
    };
    let (mut here, mut u) = (x.clone(), phasors(&x));
    for _ in 0..ROUNDS {
        rounds += 1;
        let Some(next) = round(&g, &u, &pts, &here) else { break };
        let (mean, min) = ratios(&next, &g, &pts);
        if !(min >= 1.0 - 1e-6) {
            break;
        }
        if mean < best_mean {
            (x, best_mean) = (next.clone(), mean);
        }
        (u, here) = (phasors(&next), next);
    }
    // The gain: |W| >= the segment's target on every segment, exactly in l, on the check grid.
    let gc = state_responses(base, check.freqs_hz)?;
    let margin = segment_margin(&x, &gc, check);
    if !(margin > 0.0 && margin.is_finite()) {
        return Err(UncertaintyError::Solver {
            what: "affine W_delta fit".into(),
            status: "the weight vanishes at a check frequency".into(),
        });
    }
    for v in &mut x {
        *v /= margin;
    }
    let vertex = |l: f64| -> Result<StateSpace> {
        let c = Mat::from_fn(1, n, |_, m| x[m] + l * x[n + m]);
        Ok(StateSpace::continuous(
            base.a().clone(),
            base.b().clone(),
            c,
            Mat::from_fn(1, 1, |_, _| x[2 * n]),
        )?)
    };
    let excess = check
        .coords
        .iter()
        .zip(check.bounds)
        .map(|(&l, row)| {
            let m: Vec<f64> = gc.iter().map(|gi| response(&x, gi, l).norm()).collect();
            let (mean_excess_db, max_excess_db) = excess_db(&m, row);
            SliceExcess {
                coord: l,
                mean_excess_db,
                max_excess_db,
            }
        })
        .collect();
    Ok(AffineFit {
        weight: AffineWeight {
            at_lo: vertex(0.0)?,
            at_hi: vertex(1.0)?,
        },
        excess,
        rounds,
    })
}

/// Mean and largest `20 log10(m / b)` of magnitudes `m` over a bound `b` (dB; the mean of an
/// empty grid is 0).
pub fn excess_db(m: &[f64], b: &[f64]) -> (f64, f64) {
    let db: Vec<f64> = m.iter().zip(b).map(|(m, b)| 20.0 * (m / b).log10()).collect();
    let mean = db.iter().sum::<f64>() / db.len().max(1) as f64;
    (mean, db.iter().cloned().fold(f64::NEG_INFINITY, f64::max))
}
