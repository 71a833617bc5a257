//! `amb identify` and `amb validate`: system identification from a CSV log (the rig's, or
//! any with named columns) and k-step-ahead validation of a model (crates/ident).

use crate::output::{print_json, read_json, say, write_atomic};
use crate::plot::{line_panels_svg, Panel, Series};
use anyhow::{bail, Context, Result};
use ident::arx::{ArxOrders, Disturbances, Method};
use ident::data::{parse_csv, Columns, IoData};
use ident::realize::{continuous_poles, identify, lowpass, IdentOptions, ModelReduction};
use ident::validate::{predict, Prediction, PredictorNoise};
use lti::StateSpace;
use serde::Serialize;
use std::path::Path;

/// Estimator choice on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// Batch least squares (QR).
    Batch,
    /// Recursive least squares (seed Eq. 2.21), no forgetting.
    Rls,
    /// Extended instrumental variables on the logged excitation (r columns).
    Iv,
}

/// Reduction choice on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ReductionArg {
    /// Unstable modes plus the lowest-frequency stable modes.
    Modal,
    /// Balanced truncation of the stable part.
    Balanced,
}

/// Reads a CSV log.
pub fn read_data(path: &Path, inputs: &[String], outputs: &[String]) -> Result<IoData> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(parse_csv(
        &text,
        &Columns {
            inputs: inputs.to_vec(),
            outputs: outputs.to_vec(),
            ..Columns::default()
        },
    )
    .with_context(|| format!("data {}", path.display()))?)
}

/// Options of `amb identify`.
pub struct IdentifyArgs<'a> {
    /// CSV file.
    pub data: &'a Path,
    /// Input columns (default u1..).
    pub inputs: Vec<String>,
    /// Output columns (default y1..).
    pub outputs: Vec<String>,
    /// Reduced order.
    pub order: usize,
    /// ARX output lags.
    pub ar: usize,
    /// ARX input lags.
    pub x: usize,
    /// Estimator.
    pub method: MethodArg,
    /// Decimation factor.
    pub decimation: usize,
    /// Reduction of the ARX realisation.
    pub reduction: ReductionArg,
    /// Largest input delay tried (samples).
    pub max_delay: usize,
    /// 1x frequency (Hz) of the deterministic disturbance.
    pub sync_hz: Option<f64>,
    /// Output model file.
    pub out: Option<&'a Path>,
    /// JSON output.
    pub json: bool,
}

#[derive(Serialize)]
struct IdentifyOut {
    samples: usize,
    sample_time_s: f64,
    order: usize,
    input_delay_samples: usize,
    arx_orders: ArxOrders,
    poles_continuous: Vec<[f64; 2]>,
    unstable_poles_hz: Vec<f64>,
    hankel_singular_values: Vec<f64>,
    model_file: Option<String>,
}

/// Runs `amb identify`.
pub fn identify_cmd(a: &IdentifyArgs<'_>) -> Result<()> {
    let data = read_data(a.data, &a.inputs, &a.outputs)?;
    let method = match a.method {
        MethodArg::Batch => Method::Batch,
        MethodArg::Rls => Method::Rls { forgetting: 1.0 },
        MethodArg::Iv => Method::InstrumentalVariables {
            instrument_lags: 2 * (a.ar + a.x),
        },
    };
    let opt = IdentOptions {
        orders: ArxOrders { p: a.ar, q: a.x },
        method,
        order: a.order,
        disturbances: Disturbances {
            offset: true,
            sync_hz: a.sync_hz,
        },
        decimation: a.decimation,
        reduction: match a.reduction {
            ReductionArg::Modal => ModelReduction::LowFrequencyModes,
            ReductionArg::Balanced => ModelReduction::Balanced,
        },
        max_delay: a.max_delay,
    };
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message(format!("identifying from {} samples", data.len()));
    let id = identify(&data, &opt)?;
    bar.finish_and_clear();
    if let Some(p) = a.out {
        write_atomic(p, serde_json::to_string_pretty(&id.reduced)?.as_bytes())?;
    }
    let poles = continuous_poles(&id)?;
    let out = IdentifyOut {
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
        model_file: a.out.map(|p| p.display().to_string()),
    };
    if a.json {
        return print_json(&out);
    }
    let mut t = format!(
        "identified an order-{} model with an input delay of {} samples from {} samples at {} s (ARX p = {}, q = {}, decimation {}); eigenvalues (s-plane, rad/s, like seed Eq. 2.22):",
        out.order, out.input_delay_samples, out.samples, data.dt, a.ar, a.x, a.decimation
    );
    for z in &poles {
        t += &format!("\n  {:>10.2} {:+10.2}i", z.re, z.im);
    }
    if let Some(p) = a.out {
        t += &format!("\nmodel (discrete, dt = {} s) written to {}", data.dt, p.display());
    }
    say(&t)
}

/// A model read from JSON, discretised (ZOH) at `dt` if it is continuous.
pub fn model_at(path: &Path, dt: f64) -> Result<StateSpace> {
    let m: StateSpace = read_json(path, "model")?;
    if m.domain().is_continuous() {
        return Ok(lti::discretize::c2d(&m, dt, lti::discretize::Discretization::Zoh)?);
    }
    Ok(m)
}

/// Options of `amb validate`.
pub struct ValidateArgs<'a> {
    /// Model file.
    pub model: &'a Path,
    /// CSV file.
    pub data: &'a Path,
    /// Horizons.
    pub k: Vec<usize>,
    /// Low-pass of both signals before validation (Hz).
    pub lowpass_hz: Option<f64>,
    /// 1x frequency (Hz) of the disturbance states.
    pub sync_hz: Option<f64>,
    /// Plot folder.
    pub plot: Option<&'a Path>,
    /// JSON output.
    pub json: bool,
}

#[derive(Serialize)]
struct ValidateOut {
    k: usize,
    nrmse: Vec<f64>,
}

/// Orbit panel of measured vs predicted outputs (channels `x`, `y`) over the last samples.
pub fn orbit_panel(title: &str, data: &IoData, preds: &[&Prediction], x: usize, y: usize, samples: usize) -> Panel {
    let ny = data.ny;
    let n = data.len();
    let from = n.saturating_sub(samples);
    let mut series = vec![Series {
        label: "measured".into(),
        points: (from..n)
            .map(|t| (data.y[t * ny + x] * 1e6, data.y[t * ny + y] * 1e6))
            .collect(),
    }];
    for p in preds {
        let pts = (from.max(p.from)..n)
            .map(|t| (p.y[(t - p.from) * ny + x] * 1e6, p.y[(t - p.from) * ny + y] * 1e6))
            .collect();
        series.push(Series {
            label: format!("{}-step prediction", p.k),
            points: pts,
        });
    }
    Panel {
        title: title.into(),
        x_label: "x (um)".into(),
        y_label: "y (um)".into(),
        series,
    }
}

/// Runs `amb validate`.
pub fn validate_cmd(a: &ValidateArgs<'_>) -> Result<()> {
    let data = read_data(a.data, &[], &[])?;
    let data = match a.lowpass_hz {
        Some(f) => lowpass(&data, f, 1)?,
        None => data,
    };
    let model = model_at(a.model, data.dt)?;
    if a.k.is_empty() {
        bail!("--k needs at least one horizon, e.g. --k 10,20");
    }
    let noise = PredictorNoise::for_data(&data, a.sync_hz);
    let preds: Vec<Prediction> =
        a.k.iter()
            .map(|&k| predict(&model, &data, k, &noise))
            .collect::<std::result::Result<_, _>>()?;
    if let Some(dir) = a.plot {
        std::fs::create_dir_all(dir)?;
        if data.ny >= 4 {
            let refs: Vec<&Prediction> = preds.iter().collect();
            let panels = vec![
                orbit_panel("sensor A: measured vs predicted", &data, &refs, 0, 2, 2000),
                orbit_panel("sensor B: measured vs predicted", &data, &refs, 1, 3, 2000),
            ];
            line_panels_svg(&dir.join("prediction_orbits.svg"), &panels, 1100, 520)?;
        }
    }
    let out: Vec<ValidateOut> = preds
        .iter()
        .map(|p| ValidateOut {
            k: p.k,
            nrmse: p.nrmse.clone(),
        })
        .collect();
    if a.json {
        return print_json(&out);
    }
    let mut t = String::from("k-step-ahead prediction, NRMSE per output (0 = perfect, 1 = no better than the mean):");
    for o in &out {
        t += &format!(
            "\n  k = {:>3}: {}",
            o.k,
            o.nrmse.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join("  ")
        );
    }
    say(&t)
}
