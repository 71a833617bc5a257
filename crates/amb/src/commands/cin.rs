//! `amb cin train` and `amb cin predict`: Confidence Interval Networks on CSV columns.

use crate::output::{print_json, read_json, say, write_json, Bar, JsonOpt};
use anyhow::{Context, Result};
use clap::{Subcommand, ValueEnum};
use std::path::PathBuf;
use study::logs::read_samples;
use uncertainty::cin::{Cin, CinModelFile, CinSpec, Training};
use uncertainty::train::Online;

/// Training method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CinMethod {
    /// Exact minimiser (LP for the bilinear cost).
    Batch,
    /// Online gradient descent (the seed's form).
    Online,
}

/// `amb cin ...`.
#[derive(Subcommand)]
pub enum CinCommand {
    /// Train a CIN bound on CSV columns (RBF network, bilinear cost, optional conformal
    /// calibration).
    Train {
        /// CSV file with a header.
        #[arg(long)]
        data: PathBuf,
        /// Input columns, comma separated.
        #[arg(long, value_delimiter = ',', required = true)]
        x: Vec<String>,
        /// Target column.
        #[arg(long)]
        y: String,
        /// Quantile of the bound (above 0.5: upper bound; below: lower bound).
        #[arg(long)]
        quantile: f64,
        /// Train the network at this quantile and calibrate to --quantile (e.g. 0.95 for a
        /// 0.999 bound; needs --calibrate).
        #[arg(long)]
        train_quantile: Option<f64>,
        /// Number of RBF neurons.
        #[arg(long, default_value_t = 12)]
        neurons: usize,
        /// Training method.
        #[arg(long, value_enum, default_value = "batch")]
        method: CinMethod,
        /// Fraction of the data held out for split-conformal calibration (0 = none).
        #[arg(long, default_value_t = 0.0)]
        calibrate: f64,
        /// Seed (centres, split, sample order).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output model file (JSON).
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        json: JsonOpt,
    },
    /// Evaluate a CIN on the rows of a CSV file: one `lower,upper` line per row.
    Predict {
        /// CIN model file.
        #[arg(long)]
        model: PathBuf,
        /// CSV file with the model's input columns.
        #[arg(long)]
        data: PathBuf,
        #[command(flatten)]
        json: JsonOpt,
    },
}

/// Runs `amb cin ...`.
pub fn cin(cmd: &CinCommand) -> Result<()> {
    match cmd {
        CinCommand::Train {
            data,
            x,
            y,
            quantile,
            train_quantile,
            neurons,
            method,
            calibrate,
            seed,
            out,
            json,
        } => {
            let (xs, ys) = read_samples(data, x, Some(y))?;
            let training = match method {
                CinMethod::Batch => Training::Batch,
                CinMethod::Online => Training::Online(Online {
                    eta0: 0.05,
                    tau: 10.0 * xs.len() as f64,
                    epochs: 20,
                    seed: *seed,
                }),
            };
            let spec = CinSpec::one_sided(*quantile, *train_quantile, *neurons, training, *calibrate, *seed)?;
            let bar = Bar::spinner(&format!("training a CIN on {} samples", xs.len()));
            let cin = Cin::train(&xs, &ys, &spec);
            bar.done();
            let file = CinModelFile {
                x: x.clone(),
                y: y.clone(),
                cin: cin?,
            };
            write_json(out, &file)?;
            let cov = file.cin.coverage(&xs, &ys);
            let tq = train_quantile.unwrap_or(*quantile);
            if json.json {
                return print_json(&serde_json::json!({
                    "samples": xs.len(), "quantile": quantile, "trained_at": tq,
                    "calibration": file.cin.calibration, "coverage_on_data": cov, "model": out.display().to_string(),
                }));
            }
            say(&format!(
                "CIN for the {} bound at {quantile} ({neurons} neurons, trained at {tq}, {}) on {} samples; \
                    coverage on \
                 the data {cov:.4}; written to {}",
                if *quantile > 0.5 { "upper" } else { "lower" },
                file.cin.calibration.map_or("uncalibrated".to_string(), |c| format!(
                    "conformally calibrated on {} samples, correction {:.4}",
                    c.samples, c.correction
                )),
                xs.len(),
                out.display()
            ))
        }
        CinCommand::Predict { model, data, json } => {
            let file: CinModelFile = read_json(model, "CIN model")?;
            file.validate()
                .with_context(|| format!("CIN model {}", model.display()))?;
            let (xs, _) = read_samples(data, &file.x, None)?;
            let b: Vec<(f64, f64)> = xs.iter().map(|r| file.cin.bounds(r)).collect();
            if json.json {
                let finite = |v: f64| v.is_finite().then_some(v);
                return print_json(
                    &b.iter()
                        .map(|(l, u)| serde_json::json!({"lower": finite(*l), "upper": finite(*u)}))
                        .collect::<Vec<_>>(),
                );
            }
            // A bound the model does not have is an empty field, never -inf or inf.
            let field = |v: f64| if v.is_finite() { v.to_string() } else { String::new() };
            let mut t = report::csv_table::CsvTable::new("CIN bounds", vec!["lower".into(), "upper".into()]);
            for (l, u) in b {
                t.row(vec![field(l), field(u)]);
            }
            let text = String::from_utf8_lossy(&t.to_bytes()?).into_owned();
            say(text.trim_end())
        }
    }
}
