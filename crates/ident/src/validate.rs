//! Model validation by k-step-ahead prediction (seed Figs. 3.1-3.2, k = 10 and 20).
//!
//! For a discrete model `x+ = A x + B u, y = C x + D u` the predictor is the steady-state
//! Kalman filter in predictor form (Anderson & Moore, *Optimal Filtering*, 1979, Ch. 4):
//! `x(t+1|t) = A x(t|t-1) + B u(t) + L (y(t) - C x(t|t-1) - D u(t))`, `L = A P C^T (C P C^T +
//! R)^-1` with `P` from the filter DARE. The k-step prediction `y(t|t-k)` starts from
//! `x(t-k+1|t-k)` and runs the model `k - 1` steps on the measured inputs without further
//! measurements. Every model gets the same noise assumptions: process noise entering like
//! the inputs (`Q = q B B^T`, `q` the input variance of the data) and white sensor noise
//! (`R = r I`), so the comparison is between models, not filter tunings.
//!
//! Deterministic output disturbances (a rig's offset and once-per-revolution components:
//! unbalance response, runout) are not caused by the inputs, so no input-output model
//! predicts them; the predictor therefore augments every model with the same disturbance
//! model, a constant and a 1x oscillator per output (internal-model principle; Anderson &
//! Moore Sec. 6.3), estimated by the same Kalman filter and propagated over the horizon.
//!
//! Fit metric: NRMSE per output `||y - y_hat|| / ||y - mean y||` (0 = perfect, 1 = no better
//! than the mean; MATLAB's `compare` reports `100 (1 - NRMSE)`).

use crate::data::IoData;
use crate::error::{IdentError, Result};
use lti::{Mat, StateSpace};

/// Noise and disturbance assumptions of the predictor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictorNoise {
    /// Variance of the input-like process noise (A^2).
    pub input_variance: f64,
    /// Variance of the sensor noise (m^2).
    pub sensor_variance: f64,
    /// Estimate a constant output offset per output.
    pub offset: bool,
    /// Estimate a sinusoidal output disturbance of this frequency (Hz) per output (1x).
    pub sync_hz: Option<f64>,
}

impl PredictorNoise {
    /// The assumptions used for a record: input variance the mean square of its inputs,
    /// sensor noise 0.1 um rms (the rig's displacement sensors, `1e-14` m^2), offset states,
    /// and 1x oscillators at `sync_hz` if given.
    pub fn for_data(data: &IoData, sync_hz: Option<f64>) -> Self {
        let var = data.u.iter().map(|v| v * v).sum::<f64>() / data.u.len().max(1) as f64;
        PredictorNoise {
            input_variance: var,
            sensor_variance: 1e-14,
            offset: true,
            sync_hz,
        }
    }

    /// White input-like noise and sensor noise only, no disturbance states.
    pub fn white(input_variance: f64, sensor_variance: f64) -> Self {
        PredictorNoise {
            input_variance,
            sensor_variance,
            offset: false,
            sync_hz: None,
        }
    }
}

/// `sys` augmented with the disturbance states of `noise` (offset random walks, 1x
/// oscillators) on its outputs, and the process-noise covariance of the augmented model.
fn augment(sys: &StateSpace, noise: &PredictorNoise) -> Result<(StateSpace, Mat<f64>)> {
    let (n, ny, nu) = (sys.order(), sys.outputs(), sys.inputs());
    let dt = sys.domain().sample_time().unwrap_or(1.0);
    let per = noise.offset as usize + 2 * noise.sync_hz.is_some() as usize;
    let na = n + per * ny;
    let mut a = Mat::<f64>::zeros(na, na);
    let mut b = Mat::<f64>::zeros(na, nu);
    let mut c = Mat::<f64>::zeros(ny, na);
    let mut q = Mat::<f64>::zeros(na, na);
    let qm = sys.b() * sys.b().transpose() * lti::matrix::scale(noise.input_variance);
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = sys.a()[(i, j)];
            q[(i, j)] = qm[(i, j)];
        }
        for j in 0..nu {
            b[(i, j)] = sys.b()[(i, j)];
        }
    }
    for i in 0..ny {
        for j in 0..n {
            c[(i, j)] = sys.c()[(i, j)];
        }
    }
    // Disturbance states drift slowly: process noise 1e-3 of the sensor variance per step.
    let qd = 1e-3 * noise.sensor_variance;
    let mut k = n;
    for i in 0..ny {
        if noise.offset {
            a[(k, k)] = 1.0;
            c[(i, k)] = 1.0;
            q[(k, k)] = qd;
            k += 1;
        }
        if let Some(f) = noise.sync_hz {
            let th = 2.0 * std::f64::consts::PI * f * dt;
            let (sn, cs) = th.sin_cos();
            a[(k, k)] = cs;
            a[(k, k + 1)] = -sn;
            a[(k + 1, k)] = sn;
            a[(k + 1, k + 1)] = cs;
            c[(i, k)] = 1.0;
            q[(k, k)] = qd;
            q[(k + 1, k + 1)] = qd;
            k += 2;
        }
    }
    Ok((StateSpace::new(a, b, c, sys.d().clone(), sys.domain())?, q))
}

/// A k-step prediction of a record.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Steps ahead.
    pub k: usize,
    /// First predicted sample index.
    pub from: usize,
    /// Predicted outputs for samples `from..N`, sample-major.
    pub y: Vec<f64>,
    /// NRMSE per output over the predicted samples.
    pub nrmse: Vec<f64>,
}

/// The Kalman predictor gain `L` of `sys` (discrete) for process-noise covariance `q` and
/// the sensor noise of `noise`.
fn predictor_gain(sys: &StateSpace, q: Mat<f64>, noise: &PredictorNoise) -> Result<Mat<f64>> {
    if !(noise.input_variance >= 0.0 && noise.sensor_variance > 0.0) {
        return Err(IdentError::InvalidParameter {
            field: "predictor noise".into(),
            value: format!("{noise:?}"),
            allowed: "input variance >= 0, sensor variance > 0".into(),
        });
    }
    let (a, c) = (sys.a(), sys.c());
    let n = sys.order();
    // A tiny floor on Q so that (A, Q^1/2) is stabilisable for any model.
    let mut q = q;
    let floor = 1e-12 * lti::matrix::norm_max(q.as_ref()).max(noise.sensor_variance);
    for i in 0..n {
        q[(i, i)] += floor;
    }
    let r = lti::matrix::eye(sys.outputs()) * lti::matrix::scale(noise.sensor_variance);
    let sol = lti::riccati::dare(a.transpose(), c.transpose(), q.as_ref(), r.as_ref())?;
    let p = &sol.x;
    let s = c * p * c.transpose() + &r;
    let l = lti::matrix::solve(
        "innovation covariance",
        s.transpose(),
        (a * p * c.transpose()).transpose(),
    )?
    .transpose()
    .to_owned();
    Ok(l)
}

/// NRMSE per output of `pred` against `data` samples `from..`.
pub fn nrmse(data: &IoData, from: usize, pred: &[f64]) -> Vec<f64> {
    let ny = data.ny;
    let meas = &data.y[from * ny..];
    (0..ny)
        .map(|i| {
            let m: Vec<f64> = meas.iter().skip(i).step_by(ny).copied().collect();
            let mean = m.iter().sum::<f64>() / m.len().max(1) as f64;
            let num: f64 = m
                .iter()
                .zip(pred.iter().skip(i).step_by(ny))
                .map(|(a, b)| (a - b) * (a - b))
                .sum();
            let den: f64 = m.iter().map(|a| (a - mean) * (a - mean)).sum();
            if den > 0.0 {
                (num / den).sqrt()
            } else {
                f64::INFINITY
            }
        })
        .collect()
}

/// k-step-ahead prediction of `data` by the discrete model `sys` (k >= 1).
pub fn predict(sys: &StateSpace, data: &IoData, k: usize, noise: &PredictorNoise) -> Result<Prediction> {
    if sys.domain().is_continuous() {
        return Err(IdentError::InvalidParameter {
            field: "model".into(),
            value: "continuous".into(),
            allowed: "a discrete model (discretise it at the data's sample time)".into(),
        });
    }
    if let Some(ts) = sys.domain().sample_time() {
        if (ts - data.dt).abs() > 1e-6 * data.dt {
            return Err(IdentError::InvalidParameter {
                field: "model sample time".into(),
                value: ts.to_string(),
                allowed: format!("the data's {} s", data.dt),
            });
        }
    }
    if sys.inputs() != data.nu || sys.outputs() != data.ny {
        return Err(IdentError::DimensionMismatch {
            what: "model inputs x outputs vs data".into(),
            expected: data.nu * 1000 + data.ny,
            found: sys.inputs() * 1000 + sys.outputs(),
        });
    }
    if k == 0 || k > 10_000 {
        return Err(IdentError::InvalidParameter {
            field: "k".into(),
            value: k.to_string(),
            allowed: "1..=10000".into(),
        });
    }
    let (nu, ny, len) = (data.nu, data.ny, data.len());
    if len <= k + 1 {
        return Err(IdentError::NotEnoughData {
            what: format!("{k}-step prediction"),
            needed: k + 2,
            have: len,
        });
    }
    if let Some(f) = noise.sync_hz {
        if !(f > 0.0 && f < 0.5 / data.dt) {
            return Err(IdentError::InvalidParameter {
                field: "sync_hz".into(),
                value: f.to_string(),
                allowed: format!("0 < f < {} Hz", 0.5 / data.dt),
            });
        }
    }
    let (aug, q) = augment(sys, noise)?;
    let l = predictor_gain(&aug, q, noise)?;
    let n = aug.order();
    let (a, b, c, d) = (aug.a(), aug.b(), aug.c(), aug.d());
    // One-step predictor states x(t|t-1), t = 0..len.
    let mut xs = vec![0.0; (len + 1) * n];
    let mut x = vec![0.0; n];
    let mut innov = vec![0.0; ny];
    for t in 0..len {
        let (u, y) = (&data.u[t * nu..(t + 1) * nu], &data.y[t * ny..(t + 1) * ny]);
        for i in 0..ny {
            innov[i] =
                y[i] - (0..n).map(|j| c[(i, j)] * x[j]).sum::<f64>() - (0..nu).map(|j| d[(i, j)] * u[j]).sum::<f64>();
        }
        let next: Vec<f64> = (0..n)
            .map(|i| {
                (0..n).map(|j| a[(i, j)] * x[j]).sum::<f64>()
                    + (0..nu).map(|j| b[(i, j)] * u[j]).sum::<f64>()
                    + (0..ny).map(|j| l[(i, j)] * innov[j]).sum::<f64>()
            })
            .collect();
        x = next;
        xs[(t + 1) * n..(t + 2) * n].copy_from_slice(&x);
    }
    let from = k;
    let mut out = Vec::with_capacity((len - from) * ny);
    let mut z = vec![0.0; n];
    let mut zn = vec![0.0; n];
    for t in from..len {
        // Start at x(t-k+1 | t-k), run k-1 steps on measured inputs.
        z.copy_from_slice(&xs[(t - k + 1) * n..(t - k + 2) * n]);
        for s in (t - k + 1)..t {
            let u = &data.u[s * nu..(s + 1) * nu];
            for i in 0..n {
                zn[i] = (0..n).map(|j| a[(i, j)] * z[j]).sum::<f64>() + (0..nu).map(|j| b[(i, j)] * u[j]).sum::<f64>();
            }
            std::mem::swap(&mut z, &mut zn);
        }
        let u = &data.u[t * nu..(t + 1) * nu];
        for i in 0..ny {
            out.push((0..n).map(|j| c[(i, j)] * z[j]).sum::<f64>() + (0..nu).map(|j| d[(i, j)] * u[j]).sum::<f64>());
        }
    }
    let fit = nrmse(data, from, &out);
    Ok(Prediction {
        k,
        from,
        y: out,
        nrmse: fit,
    })
}
