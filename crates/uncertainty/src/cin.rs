//! Confidence Interval Networks (seed Ch. 4): a pair of RBF networks trained with the
//! asymmetric bilinear cost for the lower and upper quantiles of a confidence interval, or
//! one network for a one-sided bound (e.g. the 99.9% bound of the model error, Fig. 4.5).
//!
//! Beyond the seed, the bound can be calibrated by split conformal prediction
//! (conformalized quantile regression, Romano, Patterson & Candes, NeurIPS 2019): a held-out
//! calibration set gives scores `E_i = y_i - hi(x_i)` (upper bound), `lo(x_i) - y_i` (lower)
//! or their maximum (interval); the bound moves by the `ceil((n + 1) q)`-th smallest score.
//! Under exchangeability the calibrated bound covers a fresh point with probability at least
//! `q`, whatever the network and however few neurons it has (Romano et al., Theorem 1).
//! Scores can be normalised by the network's own spread (`hi - median`), which keeps the
//! bound's shape where the noise is heteroscedastic (Lei, G'Sell, Rinaldo, Tibshirani &
//! Wasserman, JASA 113, 2018, Sec. 5.2).

pub use crate::conformal::{conformal_quantile, Calibration};
use crate::error::{Result, UncertaintyError};
use crate::rbf::{Placement, RbfNetwork};
use crate::train::{train_batch, train_online, Cost, Online};
use serde::{Deserialize, Serialize};

/// How the weights are trained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Training {
    /// Exact empirical minimiser (LP for quantiles).
    Batch,
    /// Online gradient descent (the seed's form).
    Online(Online),
}

/// What to build.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CinSpec {
    /// Lower quantile (None = no lower bound).
    pub lower_q: Option<f64>,
    /// Upper quantile (None = no upper bound).
    pub upper_q: Option<f64>,
    /// Basis functions.
    pub placement: Placement,
    /// Training.
    pub training: Training,
    /// Fraction of the data held out for conformal calibration (0 = none).
    pub calibrate: f64,
    /// Normalise conformal scores by the network spread (needs a one-sided bound).
    pub normalised: bool,
    /// Coverage the calibration targets (default: what the quantiles imply). A one-sided
    /// bound can be trained at a less extreme quantile (e.g. 0.99, estimated from many more
    /// exceedances) and calibrated to the target (e.g. 0.999) with normalised scores.
    pub target: Option<f64>,
    /// Largest number of Mondrian calibration bands over the first input (1 = pooled; the
    /// data decide how many of them hold enough scores, see [`Calibration::fit`]).
    pub bands: usize,
    /// Seed of the split.
    pub seed: u64,
}

impl CinSpec {
    /// A one-sided bound at `quantile` (above 0.5 an upper bound, below a lower bound) with
    /// `neurons` basis functions. The network is trained at `train_quantile` (default
    /// `quantile`); a different training quantile needs calibration data (`calibrate > 0`)
    /// and is then calibrated to `quantile` with normalised scores. Errors name the option.
    pub fn one_sided(
        quantile: f64,
        train_quantile: Option<f64>,
        neurons: usize,
        training: Training,
        calibrate: f64,
        seed: u64,
    ) -> Result<Self> {
        let invalid = |field: &str, value: f64, allowed: &str| UncertaintyError::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        };
        if !(quantile > 0.0 && quantile < 1.0) || quantile == 0.5 {
            return Err(invalid(
                "quantile",
                quantile,
                "0 < q < 1, q != 0.5 (above 0.5 an upper bound, below a lower)",
            ));
        }
        if !(0.0..1.0).contains(&calibrate) {
            return Err(invalid("calibrate", calibrate, "0 <= fraction < 1"));
        }
        let upper = quantile > 0.5;
        let tq = train_quantile.unwrap_or(quantile);
        if !(tq > 0.0 && tq < 1.0) || (tq > 0.5) != upper || tq == 0.5 {
            return Err(invalid(
                "train_quantile",
                tq,
                if upper {
                    "0.5 < q < 1 (the same side of 0.5 as --quantile)"
                } else {
                    "0 < q < 0.5 (the same side of 0.5 as --quantile)"
                },
            ));
        }
        if tq != quantile && calibrate == 0.0 {
            return Err(invalid(
                "train_quantile",
                tq,
                "the target quantile itself unless calibration data are held out (--calibrate > 0)",
            ));
        }
        Ok(CinSpec {
            lower_q: (!upper).then_some(tq),
            upper_q: upper.then_some(tq),
            placement: Placement {
                neurons,
                overlap: 1.0,
                seed,
            },
            training,
            calibrate,
            normalised: calibrate > 0.0 && tq != quantile,
            target: Some(if upper { quantile } else { 1.0 - quantile }),
            bands: 1,
            seed,
        })
    }
}

impl CinModelFile {
    /// Checks a file read from disk: a network for at least one bound, every network valid
    /// ([`RbfNetwork::validate`]) and with as many inputs as `x` names columns.
    pub fn validate(&self) -> Result<()> {
        let nets = [
            ("lower", &self.cin.lower),
            ("upper", &self.cin.upper),
            ("median", &self.cin.median),
        ];
        if self.cin.lower.is_none() && self.cin.upper.is_none() {
            return Err(UncertaintyError::InvalidParameter {
                field: "cin.lower / cin.upper".into(),
                value: "none".into(),
                allowed: "a network for at least one bound".into(),
            });
        }
        if let Some(c) = &self.cin.calibration {
            c.validate("cin.calibration")?;
        }
        for (name, net) in nets {
            if let Some(n) = net {
                n.validate(&format!("cin.{name}"))?;
                if n.inputs() != self.x.len() {
                    return Err(UncertaintyError::InvalidParameter {
                        field: format!("cin.{name}.mean"),
                        value: format!("{} inputs", n.inputs()),
                        allowed: format!("{} (the columns in x)", self.x.len()),
                    });
                }
            }
        }
        Ok(())
    }
}

/// A CIN saved with the data columns it reads (`amb cin train --out`, `amb cin predict`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CinModelFile {
    /// Input columns.
    pub x: Vec<String>,
    /// Target column.
    pub y: String,
    /// The CIN.
    pub cin: Cin,
}

/// A trained CIN.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cin {
    /// Lower-quantile network.
    pub lower: Option<RbfNetwork>,
    /// Upper-quantile network.
    pub upper: Option<RbfNetwork>,
    /// Median network (scale for normalised scores).
    pub median: Option<RbfNetwork>,
    /// Quantiles the networks were trained for.
    pub quantiles: (Option<f64>, Option<f64>),
    /// The calibration, if any.
    pub calibration: Option<Calibration>,
    /// Smallest spread used to normalise scores: a quarter of the median spread over the
    /// training inputs, so a region where the networks cross cannot blow the bound up.
    pub spread_floor: f64,
}

fn fit(x: &[Vec<f64>], y: &[f64], q: f64, spec: &CinSpec) -> Result<RbfNetwork> {
    let mut net = RbfNetwork::place(x, y, &spec.placement)?;
    let cost = Cost::quantile(q)?;
    match spec.training {
        Training::Batch => train_batch(&mut net, x, y, cost, 0.0)?,
        Training::Online(s) => train_online(&mut net, x, y, cost, &s, |_, _| {})?,
    }
    Ok(net)
}

impl Cin {
    /// Trains (and optionally calibrates) a CIN on inputs `x` (rows) and targets `y`.
    pub fn train(x: &[Vec<f64>], y: &[f64], spec: &CinSpec) -> Result<Self> {
        for q in [spec.lower_q, spec.upper_q].into_iter().flatten() {
            Cost::quantile(q)?;
        }
        if spec.lower_q.is_none() && spec.upper_q.is_none() {
            return Err(UncertaintyError::InvalidParameter {
                field: "quantiles".into(),
                value: "none".into(),
                allowed: "a lower and/or an upper quantile".into(),
            });
        }
        if let (Some(l), Some(u)) = (spec.lower_q, spec.upper_q) {
            if l >= u {
                return Err(UncertaintyError::InvalidParameter {
                    field: "quantiles".into(),
                    value: format!("{l} / {u}"),
                    allowed: "lower < upper".into(),
                });
            }
        }
        if !(0.0..0.9).contains(&spec.calibrate) {
            return Err(UncertaintyError::InvalidParameter {
                field: "calibrate".into(),
                value: spec.calibrate.to_string(),
                allowed: "0 <= fraction < 0.9".into(),
            });
        }
        crate::rbf::check_data(x, y, spec.placement.neurons)?;
        // Seeded split into training and calibration.
        let mut idx: Vec<usize> = (0..x.len()).collect();
        let mut rng = lti::rng::Xorshift64::new(spec.seed ^ 0xC0FFEE);
        for i in (1..idx.len()).rev() {
            idx.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
        }
        let n_cal = (spec.calibrate * x.len() as f64).round() as usize;
        let (cal, tr) = idx.split_at(n_cal);
        let xt: Vec<Vec<f64>> = tr.iter().map(|&i| x[i].clone()).collect();
        let yt: Vec<f64> = tr.iter().map(|&i| y[i]).collect();
        let lower = spec.lower_q.map(|q| fit(&xt, &yt, q, spec)).transpose()?;
        let upper = spec.upper_q.map(|q| fit(&xt, &yt, q, spec)).transpose()?;
        let one_sided = lower.is_none() || upper.is_none();
        if spec.normalised && !one_sided {
            return Err(UncertaintyError::InvalidParameter {
                field: "normalised".into(),
                value: "true".into(),
                allowed: "a one-sided bound (the interval width is its own scale)".into(),
            });
        }
        let median = if spec.normalised {
            Some(fit(&xt, &yt, 0.5, spec)?)
        } else {
            None
        };
        let mut cin = Cin {
            lower,
            upper,
            median,
            quantiles: (spec.lower_q, spec.upper_q),
            calibration: None,
            spread_floor: 1e-12,
        };
        if cin.median.is_some() {
            let mut sp: Vec<f64> = xt.iter().map(|r| cin.spread(r)).collect();
            sp.sort_by(f64::total_cmp);
            cin.spread_floor = (0.25 * sp[sp.len() / 2]).max(1e-12);
        }
        if n_cal > 0 {
            let implied = match (spec.lower_q, spec.upper_q) {
                (Some(l), Some(u)) => u - l,
                (None, Some(u)) => u,
                (Some(l), None) => 1.0 - l,
                (None, None) => unreachable!("checked above"),
            };
            let coverage = spec.target.unwrap_or(implied);
            if !(coverage > 0.0 && coverage < 1.0) {
                return Err(UncertaintyError::InvalidParameter {
                    field: "target coverage".into(),
                    value: coverage.to_string(),
                    allowed: "0 < coverage < 1".into(),
                });
            }
            let scores: Vec<f64> = cal.iter().map(|&i| cin.score(&x[i], y[i])).collect();
            let key: Vec<f64> = cal.iter().map(|&i| x[i][0]).collect();
            cin.calibration = Some(Calibration::fit(
                &key,
                &scores,
                coverage,
                spec.normalised,
                spec.bands.max(1),
            )?);
        }
        Ok(cin)
    }

    /// Spread of the one-sided bound at `x` (distance from the median network), floored.
    fn spread(&self, x: &[f64]) -> f64 {
        let m = self.median.as_ref().map_or(0.0, |n| n.predict(x));
        let b = match (&self.upper, &self.lower) {
            (Some(u), _) => u.predict(x) - m,
            (None, Some(l)) => m - l.predict(x),
            _ => 1.0,
        };
        b.max(self.spread_floor)
    }

    /// Conformity score of a sample (positive = outside the raw bound; divided by the local
    /// spread when the CIN has a median network): what [`Calibration::fit`] takes, e.g. to
    /// calibrate several CINs on their pooled scores.
    pub fn score(&self, x: &[f64], y: f64) -> f64 {
        let s = if self.median.is_some() { self.spread(x) } else { 1.0 };
        let up = self.upper.as_ref().map(|u| y - u.predict(x));
        let lo = self.lower.as_ref().map(|l| l.predict(x) - y);
        match (lo, up) {
            (Some(a), Some(b)) => a.max(b) / s,
            (Some(a), None) => a / s,
            (None, Some(b)) => b / s,
            (None, None) => 0.0,
        }
    }

    /// The (calibrated) bounds `(lower, upper)` at `x` (`-inf` / `+inf` where absent).
    pub fn bounds(&self, x: &[f64]) -> (f64, f64) {
        let c = self.calibration.as_ref().map_or(0.0, |c| c.correction_at(x[0]));
        let s = if self.median.is_some() { self.spread(x) } else { 1.0 };
        let lo = self.lower.as_ref().map_or(f64::NEG_INFINITY, |l| l.predict(x) - c * s);
        let hi = self.upper.as_ref().map_or(f64::INFINITY, |u| u.predict(x) + c * s);
        (lo, hi)
    }

    /// The raw network bounds (no calibration).
    pub fn raw_bounds(&self, x: &[f64]) -> (f64, f64) {
        (
            self.lower.as_ref().map_or(f64::NEG_INFINITY, |l| l.predict(x)),
            self.upper.as_ref().map_or(f64::INFINITY, |u| u.predict(x)),
        )
    }

    /// Fraction of `(x, y)` inside the calibrated bounds.
    pub fn coverage(&self, x: &[Vec<f64>], y: &[f64]) -> f64 {
        let inside = x.iter().zip(y).filter(|(r, t)| {
            let (lo, hi) = self.bounds(r);
            **t >= lo && **t <= hi
        });
        inside.count() as f64 / x.len().max(1) as f64
    }
}
