//! `amb uncertainty time-domain`: the seed's time-domain route to the model error (Sec. 4.4,
//! Fig. 4.4; a non-recurrent RBF network from past inputs and outputs to the model-error
//! signal with calibrated CIN bounds), compared with the FRF route on the same runs
//! (`study::uncertainty::time_domain`).

use crate::commands::ModelArg;
use crate::output::{print_json, say, Bar, ConfigOpt, JsonOpt};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use study::uncertainty::time_domain::{run_time_domain, TimeDomainOptions};

/// `amb uncertainty time-domain`.
#[derive(Args)]
pub struct TimeDomainArgs {
    /// Design model the error signal is measured against (run in closed loop with the seed
    /// PID on the run's excitation).
    #[arg(long, value_enum, default_value = "analytic")]
    model: ModelArg,
    /// Identification runs on the virtual rig (the FRF route's runs; a quarter is held out,
    /// three tenths of the rest calibrate).
    #[arg(long, default_value_t = 40)]
    runs: usize,
    /// Past samples of the error signal and of the input (every channel) in the network's
    /// input.
    #[arg(long, default_value_t = 1)]
    lags: usize,
    /// Samples between two lags (the input holds t-1, t-1-d, ..).
    #[arg(long, default_value_t = 1)]
    lag_step: usize,
    /// Every N-th sample is a data point.
    #[arg(long, default_value_t = 10)]
    decimation: usize,
    /// Basis functions of each network.
    #[arg(long, default_value_t = 40)]
    neurons: usize,
    /// Coverage of the calibrated two-sided interval.
    #[arg(long, default_value_t = 0.999)]
    coverage: f64,
    /// Largest number of points training each channel's networks.
    #[arg(long, default_value_t = 5000)]
    max_train_points: usize,
    /// Folder for the plot (seed Fig. 4.4 analogue: a held-out window of the error signal
    /// with its bounds).
    #[arg(long)]
    plot: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigOpt,
    #[command(flatten)]
    json: JsonOpt,
}

/// Runs `amb uncertainty time-domain`.
pub fn time_domain(a: &TimeDomainArgs) -> Result<()> {
    let study = a.config.study()?;
    let opt = TimeDomainOptions {
        lags: a.lags,
        lag_step: a.lag_step,
        decimation: a.decimation,
        neurons: a.neurons,
        coverage: a.coverage,
        max_train_points: a.max_train_points,
        ..TimeDomainOptions::new(a.model.into(), a.runs)
    };
    opt.validate()?;
    let bar = Bar::new();
    report::Progress::begin(&bar, "identification runs", opt.runs);
    let r = run_time_domain(&study, &opt, &|| report::Progress::tick(&bar));
    bar.done();
    let r = r?;
    if let Some(d) = &a.plot {
        std::fs::create_dir_all(d)?;
        report::figures::time_domain_plot(d, &r)?;
    }
    if a.json.json {
        return print_json(&r);
    }
    let (train, cal, held) = r.runs;
    let mut text = format!(
        "time-domain route against the {} model ({train} runs train, {cal} calibrate, {held} held out; {} inputs, \
         {} neurons): held-out coverage of the {} interval {:.4} (pooled over channels), {:.2} s",
        opt.model.label(),
        r.inputs,
        opt.neurons,
        opt.coverage,
        r.coverage,
        r.seconds
    );
    for c in &r.channels {
        text.push_str(&format!(
            "\n  channel {}: coverage {:.4} (raw {:.4}), mean width {:.3} um against the best constant band {:.3} um, \
             error RMS {:.3} um, explained variance {:.3}",
            c.channel,
            c.coverage,
            c.raw_coverage,
            c.mean_width_um,
            c.constant_band_um,
            c.error_rms_um,
            c.explained_variance
        ));
    }
    text.push_str(&format!(
        "\nFRF route on the same runs: held-out coverage {:.4} ({}), {} points, {:.2} s\nfeeds W_delta: {}",
        r.frf.coverage,
        if r.frf.calibrated { "calibrated" } else { "uncalibrated" },
        r.frf.points,
        r.frf.seconds,
        r.feeds_wdelta
    ));
    say(&text)
}
