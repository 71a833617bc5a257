//! `amb cin train` and `amb cin predict`: Confidence Interval Networks on CSV columns
//! (crates/uncertainty).

use crate::output::{print_json, read_json, say, write_atomic};
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;
use uncertainty::cin::{Cin, CinSpec, Training};
use uncertainty::rbf::Placement;
use uncertainty::train::Online;

/// Training method on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CinMethod {
    /// Exact minimiser (LP for the bilinear cost).
    Batch,
    /// Online gradient descent (the seed's form).
    Online,
}

/// A CIN file: the network pair and the columns it reads.
#[derive(Serialize, Deserialize)]
struct CinFile {
    x: Vec<String>,
    y: String,
    cin: Cin,
}

/// Options of `amb cin train`.
pub struct TrainArgs<'a> {
    /// CSV file.
    pub data: &'a Path,
    /// Input columns.
    pub x: Vec<String>,
    /// Target column.
    pub y: String,
    /// Quantile (one-sided bound; above 0.5 an upper, below a lower bound).
    pub quantile: f64,
    /// Quantile the network is trained at (default: `quantile`).
    pub train_quantile: Option<f64>,
    /// Neurons.
    pub neurons: usize,
    /// Method.
    pub method: CinMethod,
    /// Calibration fraction.
    pub calibrate: f64,
    /// Seed.
    pub seed: u64,
    /// Output file.
    pub out: &'a Path,
    /// JSON output.
    pub json: bool,
}

fn columns(path: &Path, names: &[String]) -> Result<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(ident::data::read_columns(&text, names).with_context(|| format!("data {}", path.display()))?)
}

fn rows(cols: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = cols.first().map_or(0, |c| c.len());
    (0..n).map(|i| cols.iter().map(|c| c[i]).collect()).collect()
}

/// Runs `amb cin train`.
pub fn train(a: &TrainArgs<'_>) -> Result<()> {
    if a.x.is_empty() {
        bail!("--x needs at least one input column");
    }
    let mut names = a.x.clone();
    names.push(a.y.clone());
    let cols = columns(a.data, &names)?;
    let y = cols[a.x.len()].clone();
    let x = rows(&cols[..a.x.len()]);
    let tq = a.train_quantile.unwrap_or(a.quantile);
    let upper = a.quantile > 0.5;
    let training = match a.method {
        CinMethod::Batch => Training::Batch,
        CinMethod::Online => Training::Online(Online {
            eta0: 0.05,
            tau: 10.0 * x.len() as f64,
            epochs: 20,
            seed: a.seed,
        }),
    };
    let spec = CinSpec {
        lower_q: (!upper).then_some(tq),
        upper_q: upper.then_some(tq),
        placement: Placement {
            neurons: a.neurons,
            overlap: 1.0,
            seed: a.seed,
        },
        training,
        calibrate: a.calibrate,
        normalised: a.calibrate > 0.0 && tq != a.quantile,
        target: Some(if upper { a.quantile } else { 1.0 - a.quantile }),
        seed: a.seed,
    };
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message(format!("training a CIN on {} samples", x.len()));
    let cin = Cin::train(&x, &y, &spec)?;
    bar.finish_and_clear();
    let file = CinFile {
        x: a.x.clone(),
        y: a.y.clone(),
        cin,
    };
    write_atomic(a.out, serde_json::to_string_pretty(&file)?.as_bytes())?;
    let cov = file.cin.coverage(&x, &y);
    if a.json {
        return print_json(
            &serde_json::json!({"samples": x.len(), "quantile": a.quantile, "trained_at": tq, "calibration": file.cin.calibration, "coverage_on_data": cov, "model": a.out.display().to_string()}),
        );
    }
    say(&format!(
        "CIN for the {} bound at {} ({} neurons, trained at {tq}, {}) on {} samples; coverage on the data {cov:.4}; written to {}",
        if upper { "upper" } else { "lower" },
        a.quantile,
        a.neurons,
        file.cin.calibration.map_or("uncalibrated".to_string(), |c| format!("conformally calibrated on {} samples, correction {:.4}", c.samples, c.correction)),
        x.len(),
        a.out.display()
    ))
}

/// Runs `amb cin predict`: one line `lower,upper` per data row (CSV on stdout), or JSON.
pub fn predict(model: &Path, data: &Path, json: bool) -> Result<()> {
    let file: CinFile = read_json(model, "CIN model")?;
    let x = rows(&columns(data, &file.x)?);
    let b: Vec<(f64, f64)> = x.iter().map(|r| file.cin.bounds(r)).collect();
    if json {
        return print_json(&b.iter().map(|(l, u)| serde_json::json!({"lower": if l.is_finite() { Some(*l) } else { None }, "upper": if u.is_finite() { Some(*u) } else { None }})).collect::<Vec<_>>());
    }
    let mut t = String::from("lower,upper");
    for (l, u) in b {
        t += &format!("\n{l},{u}");
    }
    say(&t)
}
