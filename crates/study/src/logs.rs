//! Identification and validation on a user's data log (`amb identify`, `amb validate`): the
//! log read by column names, the seed's identification (Sec. 2.3) with the user's choices,
//! and k-step-ahead validation of a model file (Figs. 3.1-3.2).

use crate::error::{Result, StudyError};
use ident::arx::{ArxOrders, Disturbances, Method};
use ident::data::{parse_csv, Columns, IoData};
use ident::realize::{continuous_poles, identify, lowpass, IdentOptions, Identified, ModelReduction};
use ident::validate::{predict, Prediction, PredictorNoise};
use lti::StateSpace;
use serde::Serialize;
use std::path::Path;

/// The estimator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Estimator {
    /// Batch least squares (QR).
    Batch,
    /// Recursive least squares (seed Eq. 2.21), no forgetting.
    Rls,
    /// Extended instrumental variables on the logged excitation, `2 (p + q)` instrument lags.
    InstrumentalVariables,
}

/// What to identify.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentRequest {
    /// Reduced order (the seed's: 8).
    pub order: usize,
    /// ARX output lags.
    pub ar: usize,
    /// ARX input lags.
    pub x: usize,
    /// Estimator.
    pub estimator: Estimator,
    /// Decimation factor.
    pub decimation: usize,
    /// Reduction of the ARX realisation.
    pub reduction: ModelReduction,
    /// Largest input delay tried (samples).
    pub max_delay: usize,
    /// Rotor speed of the log (rpm): once-per-revolution disturbance terms.
    pub speed_rpm: Option<f64>,
}

/// Once-per-revolution disturbance terms at `speed_rpm` (none when `None`), with an offset.
pub fn disturbances(speed_rpm: Option<f64>) -> Result<Disturbances> {
    if let Some(r) = speed_rpm {
        if !(r.is_finite() && r >= 0.0) {
            return Err(StudyError::invalid("speed_rpm", r, "a finite speed >= 0 rpm"));
        }
    }
    Ok(Disturbances {
        offset: true,
        sync_hz: speed_rpm.filter(|r| *r > 0.0).map(|r| r / 60.0),
    })
}

impl IdentRequest {
    /// The identification options.
    pub fn options(&self) -> Result<IdentOptions> {
        let method = match self.estimator {
            Estimator::Batch => Method::Batch,
            Estimator::Rls => Method::Rls { forgetting: 1.0 },
            Estimator::InstrumentalVariables => Method::InstrumentalVariables {
                instrument_lags: 2 * (self.ar + self.x),
            },
        };
        Ok(IdentOptions {
            orders: ArxOrders { p: self.ar, q: self.x },
            method,
            order: self.order,
            disturbances: disturbances(self.speed_rpm)?,
            decimation: self.decimation,
            reduction: self.reduction,
            max_delay: self.max_delay,
        })
    }
}

/// Reads a log: a CSV file by column names (defaults: every `u<k>` and `y<k>`), or a MAT
/// file (`.mat`) with variables `t`, `u`, `y` (and `r`), see [`ident::mat`].
pub fn read_log(path: &Path, inputs: &[String], outputs: &[String]) -> Result<IoData> {
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mat")) {
        if !inputs.is_empty() || !outputs.is_empty() {
            return Err(StudyError::file(
                "data log",
                path,
                "column names (--inputs, --outputs) apply to CSV logs; a MAT log has variables t, u, y",
            ));
        }
        return ident::mat::read_mat_log(path).map_err(|e| StudyError::file("data log", path, e));
    }
    let text = std::fs::read_to_string(path).map_err(|e| StudyError::file("data log", path, e))?;
    let cols = Columns {
        inputs: inputs.to_vec(),
        outputs: outputs.to_vec(),
        ..Columns::default()
    };
    parse_csv(&text, &cols).map_err(|e| StudyError::file("data log", path, e))
}

/// What an identification returns (`amb identify --json`).
#[derive(Debug, Clone, Serialize)]
pub struct IdentifySummary {
    /// Samples of the log.
    pub samples: usize,
    /// Sample time (s).
    pub sample_time_s: f64,
    /// Order of the reduced model.
    pub order: usize,
    /// Input delay (samples).
    pub input_delay_samples: usize,
    /// ARX orders.
    pub arx_orders: ArxOrders,
    /// Continuous-time eigenvalues as `[re, im]`.
    pub poles_continuous: Vec<[f64; 2]>,
    /// Unstable poles (Hz).
    pub unstable_poles_hz: Vec<f64>,
    /// Hankel singular values of the stable part of the realisation.
    pub hankel_singular_values: Vec<f64>,
}

/// Identifies a model from `data`.
pub fn identify_log(data: &IoData, req: &IdentRequest) -> Result<(Identified, IdentifySummary)> {
    let opt = req.options()?;
    let id = identify(data, &opt)?;
    let poles = continuous_poles(&id)?;
    let summary = IdentifySummary {
        samples: data.len(),
        sample_time_s: data.dt,
        order: id.continuous.order(),
        input_delay_samples: id.input_delay_samples,
        arx_orders: opt.orders,
        poles_continuous: poles.iter().map(|z| [z.re, z.im]).collect(),
        unstable_poles_hz: poles
            .iter()
            .filter(|z| z.re > 0.0)
            .map(|z| z.norm() / (2.0 * std::f64::consts::PI))
            .collect(),
        hankel_singular_values: id.hankel_singular_values.clone(),
    };
    Ok((id, summary))
}

/// A model file, discretised (ZOH) at `dt` when it is continuous.
pub fn read_model(path: &Path, dt: f64) -> Result<StateSpace> {
    let text = std::fs::read_to_string(path).map_err(|e| StudyError::file("model", path, e))?;
    let m: StateSpace = serde_json::from_str(&text).map_err(|e| StudyError::file("model", path, e))?;
    if m.domain().is_continuous() {
        return Ok(lti::discretize::c2d(&m, dt, lti::discretize::Discretization::Zoh)?);
    }
    Ok(m)
}

/// k-step-ahead predictions of `model` on `data` for each horizon in `k`, both signals
/// low-passed at `lowpass_hz` first when given; returns the (filtered) data and the
/// predictions.
pub fn validate_log(
    model: &StateSpace,
    data: &IoData,
    k: &[usize],
    lowpass_hz: Option<f64>,
    speed_rpm: Option<f64>,
) -> Result<(IoData, Vec<Prediction>)> {
    if k.is_empty() {
        return Err(StudyError::invalid("k", "none", "at least one horizon, e.g. 10,20"));
    }
    let data = match lowpass_hz {
        Some(f) => lowpass(data, f, 1)?,
        None => data.clone(),
    };
    let noise = PredictorNoise::for_data(&data, disturbances(speed_rpm)?.sync_hz);
    let preds = k
        .iter()
        .map(|&k| predict(model, &data, k, &noise))
        .collect::<std::result::Result<_, _>>()?;
    Ok((data, preds))
}

/// Samples of a CSV file with a header: the `x` columns as input rows and the `y` column as
/// targets (`y = None`: inputs only).
pub fn read_samples(path: &Path, x: &[String], y: Option<&str>) -> Result<(Vec<Vec<f64>>, Vec<f64>)> {
    if x.is_empty() {
        return Err(StudyError::invalid("x", "none", "at least one input column"));
    }
    let text = std::fs::read_to_string(path).map_err(|e| StudyError::file("data", path, e))?;
    let mut names = x.to_vec();
    names.extend(y.map(str::to_string));
    let cols = ident::data::read_columns(&text, &names).map_err(|e| StudyError::file("data", path, e))?;
    let n = cols.first().map_or(0, |c| c.len());
    let rows = (0..n).map(|i| cols[..x.len()].iter().map(|c| c[i]).collect()).collect();
    Ok((rows, if y.is_some() { cols[x.len()].clone() } else { Vec::new() }))
}
