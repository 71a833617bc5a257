//! `amb uncertainty identify` and `amb uncertainty update`: the intelligent uncertainty
//! identification study on the rig (seed Ch. 4) with its plots (Figs. 4.3, 4.5, 5.1) and
//! W_delta file, and its update with the intelligent controller in the loop (seed Sec. 5.4).

use crate::commands::ModelArg;
use crate::output::{print_json, say, write_json, Bar, ConfigOpt, JsonOpt};
use anyhow::Result;
use clap::{Args, Subcommand, ValueEnum};
use serde::Serialize;
use std::path::PathBuf;
use study::intelligent_update::{update, UpdatePlan, UpdateRow, UpdateStop};
use study::logs::read_log;
use study::uncertainty::{analyse, measure_logs, run_study, StudyOptions, StudySummary};

/// `--form`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormArg {
    /// `|G - G0|` (the seed's W_delta).
    Additive,
    /// `|(G - G0) G0^-1|`.
    Multiplicative,
}

impl FormArg {
    /// Whether the form is multiplicative.
    pub fn multiplicative(self) -> bool {
        self == FormArg::Multiplicative
    }

    /// The form's name in `--json` and messages.
    pub fn name(self) -> &'static str {
        match self {
            FormArg::Additive => "additive",
            FormArg::Multiplicative => "multiplicative",
        }
    }
}

impl From<FormArg> for synthesis::mixsyn::UncertaintyForm {
    fn from(f: FormArg) -> Self {
        match f {
            FormArg::Additive => synthesis::mixsyn::UncertaintyForm::Additive,
            FormArg::Multiplicative => synthesis::mixsyn::UncertaintyForm::Multiplicative,
        }
    }
}

/// `--estimator`.
#[derive(Clone, Copy, ValueEnum)]
pub enum EstimatorArg {
    /// The seed's CIN over log10 f, conformally calibrated.
    Cin,
    /// Location and scale per grid frequency, conformally calibrated on whole runs.
    LocationScale,
}

impl From<EstimatorArg> for study::uncertainty::BoundEstimator {
    fn from(e: EstimatorArg) -> Self {
        match e {
            EstimatorArg::Cin => study::uncertainty::BoundEstimator::Cin,
            EstimatorArg::LocationScale => study::uncertainty::BoundEstimator::LocationScale,
        }
    }
}

/// `amb uncertainty ...`.
#[derive(Subcommand)]
pub enum UncertaintyCommand {
    /// Repeat the identification experiment, estimate the model error over frequency against
    /// a design model, bound it with a CIN (99.9% by default) and fit W_delta.
    Identify(IdentifyArgs),
    /// The updated uncertainty identification (seed Sec. 5.4, Figs. 5.23-5.27): the first
    /// intelligent design from the PID's data, then the identification repeated with the
    /// latest intelligent controller in the loop, the bound and W_delta re-estimated from
    /// those runs alone, and the controller redesigned, until the bound moves less than 1 dB
    /// everywhere or the iteration limit; one table row per iteration.
    Update(UpdateArgs),
    /// The seed's time-domain route (Sec. 4.4, Fig. 4.4): a non-recurrent RBF network from
    /// the rig's past inputs and outputs to the model-error signal y_rig - y_model (the design
    /// model in closed loop with the seed PID on the same excitation), with conformally
    /// calibrated CIN bounds per sensor channel, checked on held-out runs and compared with
    /// the FRF route on the same runs. The FRF route is the one that feeds W_delta.
    TimeDomain(crate::commands::uncertainty_time::TimeDomainArgs),
}

/// `amb uncertainty identify`.
#[derive(Args)]
pub struct IdentifyArgs {
    /// Design model the error is measured against.
    #[arg(long, value_enum, default_value = "analytic")]
    model: ModelArg,
    /// Identification runs on the virtual rig (a quarter is held out to check coverage).
    #[arg(long, default_value_t = 40, conflicts_with = "log")]
    runs: usize,
    /// A log of the identification experiment on a rig, one per run, repeated (4..=1000
    /// logs; the last quarter is held out): CSV (t,u1..,y1..,r1.. as `amb rig run
    /// --excitation-a` writes it) or MAT (t, u, y, r), with the excitation r, at the config's
    /// design speed and sample time. Replaces the virtual rig's runs; the exact model error
    /// is then unknown and not reported.
    #[arg(long, value_name = "FILE")]
    log: Vec<PathBuf>,
    /// Repeat the study at the speeds FROM:TO:STEP (rpm, e.g. 0:10000:1000): `--runs` runs
    /// at each speed against the design model at that speed, a CIN over (frequency, speed)
    /// (on the residual about each speed's mean; with --estimator location-scale, each
    /// speed's own location-scale bound; either way each speed calibrated on its own runs)
    /// and a W_delta per speed
    /// (--out writes them all, --plot the bound surface); the design speed's slice is
    /// compared with the single-speed study on the same runs.
    #[arg(long, value_name = "FROM:TO:STEP", conflicts_with = "log")]
    speeds: Option<String>,
    /// With --speeds: the controller in the loop of every identification run, `pid` (the
    /// seed's, default) or a controller file (discrete state space, or an LPV file such as
    /// `amb synth lpv --method interpolated --out`, scheduled on the speed): the updated
    /// identification over speed of seed Figs. 6.18-6.21.
    #[arg(long, requires = "speeds", default_value = "pid")]
    controller: String,
    /// With --speeds: excitation amplitude (A) in (0, 1] of the identification runs (default:
    /// 0.05 A with the PID, 0.15 A with another controller, as `amb uncertainty update`).
    #[arg(long, requires = "speeds", allow_negative_numbers = true)]
    excitation_a: Option<f64>,
    /// Quantile of the bound.
    #[arg(long, default_value_t = 0.999)]
    quantile: f64,
    /// Largest order of the fitted W_delta (default: the lowest order with mean excess
    /// <= 2 dB and max <= 6 dB over the bound, up to 16 additive and 24 multiplicative; the
    /// order returned is reported).
    #[arg(long)]
    order: Option<usize>,
    /// CIN neurons (default: one per three grid frequencies on the residual about the
    /// per-frequency mean; one per two when the runs are too few to calibrate on whole runs).
    #[arg(long)]
    neurons: Option<usize>,
    /// Largest number of Mondrian calibration bands over frequency (each needs
    /// q / (1 - q) calibration samples; fewer are used when the runs do not provide them).
    #[arg(long, default_value_t = study::uncertainty::DEFAULT_BANDS)]
    bands: usize,
    /// What the bound is computed from: the seed's CIN (RBF networks over log f, default),
    /// or location and scale per grid frequency (both need enough runs for whole
    /// calibration runs; with --speeds, per speed).
    #[arg(long, value_enum)]
    estimator: Option<EstimatorArg>,
    /// Error form written to --out.
    #[arg(long, value_enum, default_value = "additive")]
    form: FormArg,
    /// Write W_delta (SISO state space JSON).
    #[arg(long)]
    out: Option<PathBuf>,
    /// With --speeds: write one W_delta (of --form) for the whole speed range, fitted to the
    /// envelope of every speed's bound (SISO state-space JSON, as `amb synth lpv --wdelta`
    /// reads it); `--json` then reports its order, excess and margin.
    #[arg(long, requires = "speeds")]
    covering_out: Option<PathBuf>,
    /// With --speeds: write the additive W_delta an LTI controller designed at the design
    /// speed needs (each speed's bound plus the model's own change from the design speed,
    /// enveloped; as `amb synth intelligent --wdelta` reads it; report section 8b).
    #[arg(long, requires = "speeds")]
    over_speed_out: Option<PathBuf>,
    /// With --speeds: write the W_delta affine in the speed (on the covering W_delta's poles,
    /// over each speed's bound and its neighbours'; as `amb synth lpv --wdelta-affine` reads
    /// it); `--json` then reports each speed's excess with it and with the covering W_delta.
    #[arg(long, requires = "speeds")]
    affine_out: Option<PathBuf>,
    /// Folder for the plots (seed Figs. 4.3, 4.5, 5.1).
    #[arg(long)]
    plot: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigOpt,
    #[command(flatten)]
    json: JsonOpt,
}

/// `amb uncertainty update`.
#[derive(Args)]
pub struct UpdateArgs {
    /// Design model.
    #[arg(long, value_enum, default_value = "sysid")]
    model: ModelArg,
    /// Updates after the first design (0..=3).
    #[arg(long, default_value_t = 3)]
    iterations: usize,
    /// What every iteration's bound is computed from (as `amb uncertainty identify
    /// --estimator`).
    #[arg(long, value_enum, default_value = "cin")]
    estimator: EstimatorArg,
    /// Skip the 0-10 krpm sweep (mean SSE) of each stable design.
    #[arg(long)]
    no_sweep: bool,
    /// Excitation amplitude (A) of the identification runs with an intelligent controller in
    /// the loop, in (0, 1]; the first design's runs with the PID use the identification
    /// experiment's 0.05 A.
    #[arg(long, default_value_t = study::experiments::UPDATE_EXCITATION_A)]
    excitation_a: f64,
    /// Write the last rig-ready discrete controller (state-space JSON, u = K y).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigOpt,
    #[command(flatten)]
    json: JsonOpt,
}

/// Runs `amb uncertainty ...`.
pub fn uncertainty(cmd: &UncertaintyCommand) -> Result<()> {
    match cmd {
        UncertaintyCommand::Identify(a) => identify(a),
        UncertaintyCommand::Update(a) => update_cmd(a),
        UncertaintyCommand::TimeDomain(a) => crate::commands::uncertainty_time::time_domain(a),
    }
}

/// `amb uncertainty identify`.
fn identify(a: &IdentifyArgs) -> Result<()> {
    let IdentifyArgs {
        model,
        runs,
        log,
        speeds,
        controller,
        excitation_a,
        quantile,
        order,
        neurons,
        bands,
        estimator,
        form,
        out,
        covering_out,
        over_speed_out,
        affine_out,
        plot,
        config,
        json,
    } = a;
    let range = study::uncertainty::RUNS_RANGE;
    if !log.is_empty() && !range.contains(&log.len()) {
        anyhow::bail!(
            "--log given {} times: {}..={} logs needed, one per identification run (a quarter is held out)",
            log.len(),
            range.start(),
            range.end()
        );
    }
    let study = config.study()?;
    let opt = StudyOptions {
        model: (*model).into(),
        runs: if log.is_empty() { *runs } else { log.len() },
        quantile: *quantile,
        order: *order,
        neurons: *neurons,
        bands: *bands,
        estimator: estimator.unwrap_or(EstimatorArg::Cin).into(),
    };
    opt.validate()?;
    if let Some(grid) = speeds {
        let lp = super::uncertainty_speeds::identification_loop(&study, controller, *excitation_a)?;
        return super::uncertainty_speeds::identify_over_speed(
            &study,
            &opt,
            &lp,
            grid,
            *form,
            &super::uncertainty_speeds::SpeedOutputs {
                out: out.as_deref(),
                covering_out: covering_out.as_deref(),
                over_speed_out: over_speed_out.as_deref(),
                affine_out: affine_out.as_deref(),
                plot: plot.as_deref(),
            },
            json.json,
        );
    }
    let r = if log.is_empty() {
        let bar = Bar::new();
        report::Progress::begin(&bar, "identification runs", *runs);
        let r = run_study(&study, &opt, &|| report::Progress::tick(&bar));
        bar.done();
        r?
    } else {
        let logs = log
            .iter()
            .map(|p| Ok((p.clone(), read_log(p, &[], &[])?)))
            .collect::<Result<Vec<_>>>()?;
        let bar = Bar::new();
        report::Progress::begin(&bar, "identification logs", logs.len());
        let m = measure_logs(&study, &logs, &|| report::Progress::tick(&bar));
        bar.done();
        analyse(&study, &m?, &opt)?
    };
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
        "{} {} ({} for training) against the {} model, {} frequencies; {quantile} bound {}: held-out coverage \
         raw {:.4} / bound {:.4}; bound over the largest held-out run {:.2} dB median, {:.2} dB max; {}; W_delta \
         order {} overbounds it with mean excess {:.2} dB (max {:.2} dB{}){}",
        opt.runs,
        if log.is_empty() { "runs" } else { "logs" },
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
        summary
            .truth_coverage
            .map_or("exact error unknown (logs)".into(), |c| format!(
                "covers the exact error at {:.1}% of the grid",
                100.0 * c
            )),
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

#[derive(Serialize)]
struct UpdateOutput<'a> {
    model: study::DesignModel,
    estimator: study::uncertainty::BoundEstimator,
    excitation_a: f64,
    stop: UpdateStop,
    iterations: &'a [UpdateRow],
    out: Option<&'a std::path::Path>,
}

/// `amb uncertainty update`.
fn update_cmd(a: &UpdateArgs) -> Result<()> {
    let (out, json) = (a.out.as_deref(), &a.json);
    let study = a.config.study()?;
    let model: study::DesignModel = a.model.into();
    let bar = Bar::new();
    let estimator = a.estimator.into();
    let plan = UpdatePlan {
        updates: a.iterations,
        sweep: !a.no_sweep,
        excitation_a: a.excitation_a,
        ..UpdatePlan::new(model, estimator)
    };
    let r = update(
        &study,
        &plan,
        &|what, n| report::Progress::begin(&bar, what, n),
        &|| report::Progress::tick(&bar),
    );
    bar.done();
    let r = r?;
    if let Some(p) = out {
        write_json(p, &r.last.design.realized.discrete)?;
    }
    if json.json {
        return print_json(&UpdateOutput {
            model,
            estimator,
            excitation_a: a.excitation_a,
            stop: r.stop,
            iterations: &r.rows,
            out,
        });
    }
    let opt = |v: Option<f64>, unit: &str| v.map_or("-".to_string(), |x| format!("{x:.2}{unit}"));
    let lines: Vec<String> = r
        .rows
        .iter()
        .map(|w| {
            format!(
                "{:>2}  {:<40} gamma {:>7.3}  ||W K S|| {:>7.3}  order {:>2}  bound change {:>9}  {}  worst peak {:>9}  \
                 mean SSE {}",
                w.iteration,
                w.identified_with,
                w.gamma,
                w.small_gain_norm,
                w.wdelta_order,
                opt(w.bound_change_db, " dB"),
                if w.stable_on_rig { "stable on the rig" } else { "UNSTABLE on the rig" },
                opt(w.worst_sensitivity_db, " dB"),
                opt(w.mean_sse_um2, " um^2"),
            )
        })
        .collect();
    say(&format!(
        "updated uncertainty identification on the {} model, {} bound (stopped: {})\n{}{}",
        model.label(),
        match a.estimator {
            EstimatorArg::Cin => "CIN",
            EstimatorArg::LocationScale => "location-scale",
        },
        r.stop,
        lines.join("\n"),
        out.map_or(String::new(), |p| format!(
            "\nlast controller written to {}",
            p.display()
        ))
    ))
}
