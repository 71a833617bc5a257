//! `amb uncertainty identify --speeds FROM:TO:STEP`: the uncertainty identification over
//! speed (a CIN over frequency and speed, a W_delta per speed; `study::uncertainty::speeds`).

use super::uncertainty::FormArg;
use crate::output::{print_json, say, write_json, Bar};
use anyhow::Result;
use study::uncertainty::speeds::SpeedWeights;
use study::uncertainty::StudyOptions;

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
    grid: &str,
    form: FormArg,
    out: Option<&std::path::Path>,
    plot: Option<&std::path::Path>,
    json: bool,
) -> Result<()> {
    let speeds = parse_speeds(grid)?;
    if speeds.len() < 2 {
        anyhow::bail!("--speeds {grid}: one speed; at least 2 are needed (leave --speeds out for one speed)");
    }
    for &rpm in &speeds {
        study.config().check_speed("--speeds", rpm)?;
    }
    let bar = Bar::new();
    report::Progress::begin(&bar, "identification runs over speed", opt.runs * speeds.len());
    let r = study::uncertainty::speeds::run_speed_study(study, opt, &speeds, &|| report::Progress::tick(&bar));
    bar.done();
    let r = r?;
    if let Some(p) = out {
        let file = SpeedWeights::new(&r, opt, matches!(form, FormArg::Multiplicative));
        write_json(p, &file)?;
    }
    if let Some(d) = plot {
        std::fs::create_dir_all(d)?;
        report::speed_figures::speed_plots(d, &r)?;
    }
    let summary = study::uncertainty::SpeedStudySummary::new(&r, opt);
    if json {
        return print_json(&summary);
    }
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
