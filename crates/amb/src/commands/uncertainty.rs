//! `amb uncertainty identify`: the intelligent uncertainty identification study on the rig
//! (seed Ch. 4) with its plots (Figs. 4.3, 4.5, 5.1) and W_delta file.

use crate::commands::ModelArg;
use crate::output::{print_json, say, write_json, Bar, ConfigOpt, JsonOpt};
use anyhow::Result;
use clap::{Subcommand, ValueEnum};
use std::path::PathBuf;
use study::uncertainty::{run_study, StudyOptions, StudySummary};

/// `--form`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormArg {
    /// `|G - G0|` (the seed's W_delta).
    Additive,
    /// `|(G - G0) G0^-1|`.
    Multiplicative,
}

/// `amb uncertainty ...`.
#[derive(Subcommand)]
pub enum UncertaintyCommand {
    /// Repeat the identification experiment, estimate the model error over frequency against
    /// a design model, bound it with a CIN (99.9% by default) and fit W_delta.
    Identify {
        /// Design model the error is measured against.
        #[arg(long, value_enum, default_value = "analytic")]
        model: ModelArg,
        /// Identification runs (a quarter is held out to check coverage).
        #[arg(long, default_value_t = 40)]
        runs: usize,
        /// Quantile of the bound.
        #[arg(long, default_value_t = 0.999)]
        quantile: f64,
        /// Largest order of the fitted W_delta (default: the lowest order with mean excess
        /// <= 2 dB and max <= 6 dB over the bound, up to 12; the order returned is reported).
        #[arg(long)]
        order: Option<usize>,
        /// CIN neurons (default: one per two grid frequencies).
        #[arg(long)]
        neurons: Option<usize>,
        /// Largest number of Mondrian calibration bands over frequency (each needs
        /// q / (1 - q) calibration samples; fewer are used when the runs do not provide them).
        #[arg(long, default_value_t = 8)]
        bands: usize,
        /// Error form written to --out.
        #[arg(long, value_enum, default_value = "additive")]
        form: FormArg,
        /// Write W_delta (SISO state space JSON).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Folder for the plots (seed Figs. 4.3, 4.5, 5.1).
        #[arg(long)]
        plot: Option<PathBuf>,
        #[command(flatten)]
        config: ConfigOpt,
        #[command(flatten)]
        json: JsonOpt,
    },
}

/// Runs `amb uncertainty ...`.
pub fn uncertainty(cmd: &UncertaintyCommand) -> Result<()> {
    let UncertaintyCommand::Identify {
        model,
        runs,
        quantile,
        order,
        neurons,
        bands,
        form,
        out,
        plot,
        config,
        json,
    } = cmd;
    let study = config.study()?;
    let opt = StudyOptions {
        model: (*model).into(),
        runs: *runs,
        quantile: *quantile,
        order: *order,
        neurons: *neurons,
        bands: *bands,
    };
    opt.validate()?;
    let bar = Bar::new();
    report::Progress::begin(&bar, "identification runs", *runs);
    let r = run_study(&study, &opt, &|| report::Progress::tick(&bar));
    bar.done();
    let r = r?;
    let chosen = match form {
        FormArg::Additive => &r.additive,
        FormArg::Multiplicative => &r.multiplicative,
    };
    if let Some(p) = out {
        write_json(p, &chosen.fit.weight)?;
    }
    if let Some(d) = plot {
        std::fs::create_dir_all(d)?;
        report::figures::uncertainty_plots(d, &r)?;
    }
    if json.json {
        return print_json(&StudySummary::new(&r, &opt));
    }
    let summary = study::uncertainty::FormSummary::from(chosen);
    say(&format!(
        "{runs} runs ({} for training) against the {} model, {} frequencies; {quantile} bound {}: held-out coverage \
         raw {:.4} / bound {:.4}; bound over the largest held-out run {:.2} dB median, {:.2} dB max; covers the exact \
         error at {:.1}% of the grid; W_delta order {} overbounds it with mean excess {:.2} dB (max {:.2} dB{}){}",
        r.train_runs,
        opt.model.label(),
        r.freqs.len(),
        if r.calibrated {
            "(conformally calibrated)"
        } else {
            "(uncalibrated: too few samples to calibrate this quantile)"
        },
        summary.raw_coverage_held_out,
        summary.coverage_held_out,
        summary.bound_over_runs_db.median,
        summary.bound_over_runs_db.max,
        100.0 * summary.truth_coverage,
        summary.order,
        summary.mean_excess_db,
        summary.max_excess_db,
        if summary.meets_excess_target {
            ""
        } else {
            "; misses the 2 / 6 dB target"
        },
        out.as_ref()
            .map_or(String::new(), |p| format!("; written to {}", p.display()))
    ))
}
