//! `amb uncertainty identify --speeds FROM:TO:STEP`: the uncertainty identification over
//! speed (a CIN over frequency and speed, a W_delta per speed; `study::uncertainty::speeds`).

use super::uncertainty::FormArg;
use crate::output::{print_json, say, write_json, Bar};
use anyhow::{Context, Result};
use serde::Serialize;
use study::experiments::{ID_EXCITATION_A, UPDATE_EXCITATION_A};
use study::intelligent_update::MAX_UPDATE_EXCITATION_A;
use study::uncertainty::speeds::SpeedWeights;
use study::uncertainty::{IdentificationLoop, SpeedStudySummary, StudyOptions};

/// The loop of `--controller` and `--excitation-a` (checked against the rig).
pub fn identification_loop(
    study: &study::Study,
    controller: &str,
    excitation_a: Option<f64>,
) -> Result<IdentificationLoop> {
    let spec = super::rig::controller_spec(controller, study.config())
        .with_context(|| format!("--controller {controller}"))?;
    let default = if controller == "pid" {
        ID_EXCITATION_A
    } else {
        UPDATE_EXCITATION_A
    };
    let a = excitation_a.unwrap_or(default);
    if !(a > 0.0 && a <= MAX_UPDATE_EXCITATION_A) {
        anyhow::bail!("invalid --excitation-a {a}: allowed (0, {MAX_UPDATE_EXCITATION_A}] A");
    }
    Ok(IdentificationLoop {
        controller: spec,
        excitation_a: a,
    })
}

/// `--json` of the study over speed: what was in the loop, then the summary.
#[derive(Serialize)]
struct LoopSummary<'a> {
    loop_controller: String,
    excitation_a: f64,
    /// The covering W_delta, when `--covering-out` asked for it.
    #[serde(skip_serializing_if = "Option::is_none")]
    covering: Option<CoveringSummary>,
    /// The W_delta over speed of an LTI design, when `--over-speed-out` asked for it.
    #[serde(skip_serializing_if = "Option::is_none")]
    over_speed: Option<CoveringSummary>,
    /// The speed-affine W_delta, when `--affine-out` asked for it.
    #[serde(skip_serializing_if = "Option::is_none")]
    affine: Option<AffineSummary>,
    #[serde(flatten)]
    summary: &'a SpeedStudySummary,
}

/// The covering W_delta in `--json`.
#[derive(Serialize)]
struct CoveringSummary {
    form: &'static str,
    order: usize,
    mean_excess_db: f64,
    max_excess_db: f64,
    margin_db: f64,
    tightest_rpm: f64,
}

impl CoveringSummary {
    fn of(c: &study::uncertainty::speeds::CoveringWeight, form: &'static str) -> Self {
        CoveringSummary {
            form,
            order: c.weight().order(),
            mean_excess_db: c.fit.mean_excess_db,
            max_excess_db: c.fit.max_excess_db,
            margin_db: c.margin_db,
            tightest_rpm: c.tightest_rpm,
        }
    }
}

/// The speed-affine W_delta in `--json`.
#[derive(Serialize)]
struct AffineSummary {
    form: &'static str,
    order: usize,
    range_rpm: (f64, f64),
    /// Per speed: mean and largest excess over that speed's own bound, with the affine and
    /// with the covering W_delta (dB).
    speeds: Vec<study::uncertainty::speeds::SpeedTightness>,
}

/// Where the study over speed writes.
pub struct SpeedOutputs<'a> {
    /// The W_delta per speed.
    pub out: Option<&'a std::path::Path>,
    /// The covering W_delta.
    pub covering_out: Option<&'a std::path::Path>,
    /// The W_delta over speed of an LTI design at the design speed.
    pub over_speed_out: Option<&'a std::path::Path>,
    /// The speed-affine W_delta.
    pub affine_out: Option<&'a std::path::Path>,
    /// The plots' folder.
    pub plot: Option<&'a std::path::Path>,
}

/// `--speeds FROM:TO:STEP` parsed (rpm).
fn parse_speeds(text: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let nums: Option<Vec<f64>> = parts.iter().map(|p| p.trim().parse::<f64>().ok()).collect();
    match nums.as_deref() {
        Some(&[from, to, step]) => Ok(study::uncertainty::speeds::speed_grid("--speeds", from, to, step)?),
        _ => anyhow::bail!("--speeds {text}: expected FROM:TO:STEP in rpm, e.g. 0:10000:1000"),
    }
}

/// `amb uncertainty identify --speeds`.
pub fn identify_over_speed(
    study: &study::Study,
    opt: &StudyOptions,
    lp: &IdentificationLoop,
    grid: &str,
    form: FormArg,
    to: &SpeedOutputs<'_>,
    json: bool,
) -> Result<()> {
    let SpeedOutputs {
        out,
        covering_out,
        over_speed_out,
        affine_out,
        plot,
    } = *to;
    let multiplicative = form.multiplicative();
    if over_speed_out.is_some() && multiplicative {
        anyhow::bail!(
            "--over-speed-out writes an additive W_delta (the Ch. 5 designs' form): leave out --form multiplicative"
        );
    }
    let speeds = parse_speeds(grid)?;
    if speeds.len() < 2 {
        anyhow::bail!("--speeds {grid}: one speed; at least 2 are needed (leave --speeds out for one speed)");
    }
    for &rpm in &speeds {
        study.config().check_speed("--speeds", rpm)?;
    }
    let bar = Bar::new();
    report::Progress::begin(&bar, "identification runs over speed", opt.runs * speeds.len());
    let r =
        study::uncertainty::speeds::run_speed_study_in_loop(study, opt, &speeds, lp, &|| report::Progress::tick(&bar));
    bar.done();
    let r = r?;
    if let Some(p) = out {
        let file = SpeedWeights::new(&r, opt, multiplicative);
        write_json(p, &file)?;
    }
    if let Some(d) = plot {
        std::fs::create_dir_all(d)?;
        report::speed_figures::speed_plots(d, &r)?;
    }
    // One covering W_delta for --covering-out and for --affine-out (which is built on it).
    let fitted = if covering_out.is_some() || affine_out.is_some() {
        let flag = if covering_out.is_some() {
            "--covering-out"
        } else {
            "--affine-out"
        };
        Some(
            r.covering_weight(multiplicative, opt)
                .with_context(|| format!("W_delta over the speed range ({flag})"))?,
        )
    } else {
        None
    };
    let covering = match (covering_out, &fitted) {
        (Some(p), Some(c)) => {
            write_json(p, c.weight())?;
            Some(CoveringSummary::of(c, form.name()))
        }
        _ => None,
    };
    let over_speed = match over_speed_out {
        None => None,
        Some(p) => {
            let c = r
                .anchored_covering_weight(study, opt.model, opt)
                .context("W_delta over speed for an LTI design at the design speed (--over-speed-out)")?;
            write_json(p, c.weight())?;
            Some(CoveringSummary::of(&c, "additive"))
        }
    };
    let affine = match (affine_out, fitted) {
        (Some(p), Some(c)) => {
            let w = r
                .affine_weight_on(c, multiplicative)
                .context("W_delta affine in the speed (--affine-out)")?;
            write_json(p, &w.file(form.into()))?;
            Some(AffineSummary {
                form: form.name(),
                order: w.fit.weight.at_lo.order(),
                range_rpm: w.range_rpm,
                speeds: w.tightness.clone(),
            })
        }
        _ => None,
    };
    let summary = SpeedStudySummary::new(&r, opt);
    if json {
        return print_json(&LoopSummary {
            loop_controller: lp.controller.label(),
            excitation_a: lp.excitation_a,
            covering,
            over_speed,
            affine,
            summary: &summary,
        });
    }
    say(&format!(
        "identification runs with {} in the loop, {} A excitation",
        lp.controller.label(),
        lp.excitation_a
    ))?;
    for s in &summary.speeds {
        let f = match form {
            FormArg::Additive => &s.additive,
            FormArg::Multiplicative => &s.multiplicative,
        };
        say(&format!(
            "{:>6.0} rpm: held-out coverage {:.4}, bound over the largest held-out run {:.2} dB median / {:.2} dB max, \
             covers the exact error at {:.1}% of the grid, W_delta order {} with mean / max excess {:.2} / {:.2} dB",
            s.rpm,
            f.coverage_held_out,
            f.bound_over_runs_db.median,
            f.bound_over_runs_db.max,
            100.0 * f.truth_coverage.unwrap_or(0.0),
            f.order,
            f.mean_excess_db,
            f.max_excess_db
        ))?;
    }
    if let Some(c) = &covering {
        say(&format!(
            "one {} W_delta for the range (envelope of the speeds' bounds): order {}, {:.2} / {:.2} dB mean / max \
             above the envelope, smallest margin {:.2} dB (at {:.0} rpm)",
            c.form, c.order, c.mean_excess_db, c.max_excess_db, c.margin_db, c.tightest_rpm
        ))?;
    }
    if let Some(c) = &over_speed {
        say(&format!(
            "W_delta over speed for an LTI design at the design speed (each speed's bound plus the model's change \
             from the design speed): order {}, {:.2} / {:.2} dB mean / max above it, smallest margin {:.2} dB (at \
             {:.0} rpm)",
            c.order, c.mean_excess_db, c.max_excess_db, c.margin_db, c.tightest_rpm
        ))?;
    }
    if let Some(a) = &affine {
        say(&format!(
            "{} W_delta affine in the speed over {:.0}-{:.0} rpm (order {}), mean / max excess over each speed's \
             own bound, affine against covering:",
            a.form, a.range_rpm.0, a.range_rpm.1, a.order
        ))?;
        for t in &a.speeds {
            say(&format!(
                "{:>6.0} rpm: {:.2} / {:.2} dB against {:.2} / {:.2} dB",
                t.rpm, t.affine_mean_db, t.affine_max_db, t.covering_mean_db, t.covering_max_db
            ))?;
        }
    }
    if let Some(a) = &r.agreement {
        let g = match form {
            FormArg::Additive => a.additive_db,
            FormArg::Multiplicative => a.multiplicative_db,
        };
        say(&format!(
            "{:.0} rpm slice against the single-speed bound on the same runs: {:.2} dB median, {:.2} dB max apart",
            a.rpm, g.median, g.max
        ))?;
    }
    Ok(())
}
