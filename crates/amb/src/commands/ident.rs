//! `amb identify` and `amb validate`: system identification from a data log and k-step-ahead
//! validation of a model.

use crate::output::{print_json, say, write_json, Bar, JsonOpt};
use anyhow::Result;
use clap::{Args, ValueEnum};
use report::figures::orbit_panel;
use report::plot::line_panels_svg;
use serde::Serialize;
use std::path::PathBuf;
use study::logs::{identify_log, read_log, read_model, validate_log, Estimator, IdentRequest};

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Batch least squares (QR).
    Batch,
    /// Recursive least squares (seed Eq. 2.21), no forgetting.
    Rls,
    /// Extended instrumental variables on the logged excitation (r columns).
    Iv,
}

/// `--reduction`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ReductionArg {
    /// Unstable modes plus the lowest-frequency stable modes.
    Modal,
    /// Balanced truncation of the stable part.
    Balanced,
}

/// `amb identify`.
#[derive(Args)]
pub struct IdentifyArgs {
    /// Log: CSV in the rig's format (t,u1..,y1..[,r1..]) or with named columns, or a MAT
    /// file (.mat) with variables t (N), u (N x inputs), y (N x outputs) [, r].
    #[arg(long)]
    data: PathBuf,
    /// Input columns, comma separated (default: every `u<k>`).
    #[arg(long, value_delimiter = ',')]
    inputs: Vec<String>,
    /// Output columns, comma separated (default: every `y<k>`).
    #[arg(long, value_delimiter = ',')]
    outputs: Vec<String>,
    /// Order of the reduced model: 12 = four rigid-body modes and the first bending mode's
    /// forward and backward pairs; 8 = the rigid-body part only.
    #[arg(long, default_value_t = 12)]
    order: usize,
    /// ARX output lags p.
    #[arg(long, default_value_t = 12)]
    ar: usize,
    /// ARX input lags q.
    #[arg(long, default_value_t = 12)]
    x: usize,
    /// Estimator.
    #[arg(long, value_enum, default_value = "batch")]
    method: MethodArg,
    /// Decimation before estimation (anti-alias filtered; 1 = none).
    #[arg(long, default_value_t = 5)]
    decimation: usize,
    /// Reduction of the ARX realisation: the lowest-frequency modes (modal truncation) or
    /// balanced truncation; unstable poles are kept either way.
    #[arg(long, value_enum, default_value = "modal")]
    reduction: ReductionArg,
    /// Largest input delay tried (samples at the data's rate; 0 = none), chosen by the
    /// 10-step prediction error on the data.
    #[arg(long, default_value_t = 5)]
    max_delay: usize,
    /// Rotor speed (rpm) of the log: adds once-per-revolution disturbance terms.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "speed_rad_s")]
    speed_rpm: Option<f64>,
    /// Rotor speed (rad/s) of the log, instead of --speed-rpm.
    #[arg(long, allow_negative_numbers = true)]
    speed_rad_s: Option<f64>,
    /// Write the model (discrete, the data's sample time, with its input delay) as JSON.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    json: JsonOpt,
}

/// `amb validate`.
#[derive(Args)]
pub struct ValidateArgs {
    /// Model JSON {"a","b","c","d","dt"} (continuous models are sampled at the data's rate).
    #[arg(long)]
    model: PathBuf,
    /// Log: CSV (t,u1..,y1..) or MAT (.mat with t, u, y).
    #[arg(long)]
    data: PathBuf,
    /// Horizons, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "10,20")]
    k: Vec<usize>,
    /// Low-pass both signals at this frequency first (Hz), to validate in the model's band.
    #[arg(long)]
    lowpass_hz: Option<f64>,
    /// Rotor speed (rpm) of the log: the predictor estimates 1x disturbances.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "speed_rad_s")]
    speed_rpm: Option<f64>,
    /// Rotor speed (rad/s) of the log, instead of --speed-rpm.
    #[arg(long, allow_negative_numbers = true)]
    speed_rad_s: Option<f64>,
    /// Folder for the orbit plot (measured vs predicted).
    #[arg(long)]
    plot: Option<PathBuf>,
    #[command(flatten)]
    json: JsonOpt,
}

#[derive(Serialize)]
struct IdentifyOut {
    #[serde(flatten)]
    summary: study::logs::IdentifySummary,
    model_file: Option<String>,
}

/// Runs `amb identify`.
pub fn identify(a: &IdentifyArgs) -> Result<()> {
    let data = read_log(&a.data, &a.inputs, &a.outputs)?;
    let req = IdentRequest {
        order: a.order,
        ar: a.ar,
        x: a.x,
        estimator: match a.method {
            MethodArg::Batch => Estimator::Batch,
            MethodArg::Rls => Estimator::Rls,
            MethodArg::Iv => Estimator::InstrumentalVariables,
        },
        decimation: a.decimation,
        reduction: match a.reduction {
            ReductionArg::Modal => ident::realize::ModelReduction::LowFrequencyModes,
            ReductionArg::Balanced => ident::realize::ModelReduction::Balanced,
        },
        max_delay: a.max_delay,
        speed_rpm: super::rpm_of(a.speed_rpm, a.speed_rad_s),
    };
    let bar = Bar::spinner(&format!("identifying from {} samples", data.len()));
    let result = identify_log(&data, &req);
    bar.done();
    let (id, summary) = result?;
    if let Some(p) = &a.out {
        write_json(p, &id.reduced)?;
    }
    let out = IdentifyOut {
        summary,
        model_file: a.out.as_ref().map(|p| p.display().to_string()),
    };
    if a.json.json {
        return print_json(&out);
    }
    let s = &out.summary;
    let mut t = format!(
        "identified an order-{} model with an input delay of {} samples from {} samples at {} s (ARX p = {}, q = {}, \
         decimation {}); eigenvalues (s-plane, rad/s, like seed Eq. 2.22):",
        s.order, s.input_delay_samples, s.samples, s.sample_time_s, a.ar, a.x, a.decimation
    );
    for [re, im] in &s.poles_continuous {
        t += &format!("\n  {re:>10.2} {im:+10.2}i");
    }
    if let Some(p) = &a.out {
        t += &format!(
            "\nmodel (discrete, dt = {} s) written to {}",
            s.sample_time_s,
            p.display()
        );
    }
    say(&t)
}

#[derive(Serialize)]
struct ValidateOut {
    k: usize,
    nrmse: Vec<f64>,
}

/// Runs `amb validate`.
pub fn validate(a: &ValidateArgs) -> Result<()> {
    let data = read_log(&a.data, &[], &[])?;
    let model = read_model(&a.model, data.dt)?;
    let (data, preds) = validate_log(
        &model,
        &data,
        &a.k,
        a.lowpass_hz,
        super::rpm_of(a.speed_rpm, a.speed_rad_s),
    )?;
    if let Some(dir) = &a.plot {
        std::fs::create_dir_all(dir)?;
        if data.ny >= 4 {
            let refs: Vec<_> = preds.iter().collect();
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
    if a.json.json {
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
