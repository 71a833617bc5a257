//! `amb synth intelligent`: the seed's intelligent H-infinity controller (Ch. 5, Fig. 5.1)
//! on one design model: the uncertainty identification on the rig (Ch. 4), the CIN-derived
//! additive W_delta in the nominal problem, and its checks.

use crate::commands::uncertainty::EstimatorArg;
use crate::commands::ModelArg;
use crate::output::{print_json, read_json, say, write_json, Bar, ConfigOpt, JsonOpt};
use anyhow::{bail, Context, Result};
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use study::intelligent::{design, robust_first, DesignWeight, IntelligentSummary, ROBUST_FIRST_GAMMA};
use study::uncertainty::{report_options, run_study, StudyOptions};
use study::DesignModel;

/// `amb synth intelligent`.
#[derive(Args)]
pub struct IntelligentArgs {
    /// Design model.
    #[arg(long, value_enum, default_value = "analytic")]
    model: ModelArg,
    /// Write the rig-ready discrete controller (state-space JSON, u = K y), also when it is
    /// not stable on the rig everywhere (the summary says where it is not).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the W_delta the design used (SISO state-space JSON).
    #[arg(long)]
    wdelta_out: Option<PathBuf>,
    /// Scale the performance weight Wp down (bisection) until the small-gain condition holds
    /// (gamma_opt <= 0.985); an error when no controller can meet it against this W_delta.
    #[arg(long)]
    robust_first: bool,
    /// What the bound W_delta is fitted to is computed from (as `amb uncertainty identify
    /// --estimator`): the seed's CIN or location and scale per grid frequency.
    #[arg(long, value_enum, default_value = "cin", conflicts_with = "wdelta")]
    estimator: EstimatorArg,
    /// Use this additive W_delta (SISO continuous state-space JSON, as `amb uncertainty
    /// identify --form additive --out` or `--wdelta-out` writes it; stable) instead of
    /// running the uncertainty identification.
    #[arg(long, value_name = "FILE")]
    wdelta: Option<PathBuf>,
    #[command(flatten)]
    config: ConfigOpt,
    #[command(flatten)]
    json: JsonOpt,
}

#[derive(Serialize)]
struct Output<'a> {
    #[serde(flatten)]
    summary: IntelligentSummary,
    out: Option<&'a Path>,
}

/// Runs `amb synth intelligent`.
pub fn intelligent(a: &IntelligentArgs) -> Result<()> {
    let study = a.config.study()?;
    let model: DesignModel = a.model.into();
    let weight = match &a.wdelta {
        Some(p) => {
            DesignWeight::given(read_json(p, "W_delta")?).with_context(|| format!("--wdelta {}", p.display()))?
        }
        None => {
            let opt = StudyOptions {
                estimator: a.estimator.into(),
                ..report_options(model)
            };
            let bar = Bar::new();
            report::Progress::begin(&bar, "identification runs", opt.runs);
            let r = run_study(&study, &opt, &|| report::Progress::tick(&bar));
            bar.done();
            DesignWeight::from_bound(&r?.additive)
        }
    };
    let bar = Bar::spinner(&format!(
        "H-infinity design on the {} model with its W_delta",
        model.label()
    ));
    let d = if a.robust_first {
        robust_first(&study, model, &weight).map(|d| d.ok_or(()))
    } else {
        design(&study, model, &weight).map(Ok)
    };
    bar.done();
    let Ok(d) = d? else {
        bail!(
            "--robust-first: no controller meets the small-gain condition against the {} model's W_delta ({}) \
             with the seed's Win (its floor is above {ROBUST_FIRST_GAMMA}); see `amb synth intelligent` without the flag",
            model.label(),
            match (&a.wdelta, a.estimator) {
                (Some(p), _) => format!("--wdelta {}", p.display()),
                (None, EstimatorArg::Cin) => "CIN bound".into(),
                (None, EstimatorArg::LocationScale) => "location-scale bound".into(),
            }
        );
    };
    if let Some(p) = &a.out {
        write_json(p, &d.design.realized.discrete)?;
    }
    if let Some(p) = &a.wdelta_out {
        write_json(p, &d.wdelta)?;
    }
    let s = IntelligentSummary::from(&d);
    if a.json.json {
        return print_json(&Output {
            summary: s,
            out: a.out.as_deref(),
        });
    }
    let rs = &s.robust_stability;
    let t = &s.truth;
    let rig = match (s.stable_on_rig, s.worst_sensitivity_db, s.worst_zone) {
        (true, Some(db), Some(z)) => format!(
            "stable on the rig at every test speed; worst sensitivity peak {db:.1} dB at {:.0} rpm (ISO 14839-3 zone {z})",
            s.worst_sensitivity_rpm.unwrap_or(0.0)
        ),
        _ => {
            let bad: Vec<String> = s
                .rig_loop_over_speed
                .iter()
                .filter(|c| c.check.spectral_radius >= 1.0)
                .map(|c| format!("{:.0}", c.rpm))
                .collect();
            format!("UNSTABLE on the rig at {} rpm", bad.join(", "))
        }
    };
    let source = match (&s.uncertainty, &a.wdelta) {
        (Some(u), _) => format!(
            "additive W_delta of order {}, mean / max excess {:.1} / {:.1} dB over the bound",
            u.order, u.mean_excess_db, u.max_excess_db
        ),
        (None, p) => format!(
            "additive W_delta of order {} from {}",
            d.wdelta.order(),
            p.as_deref().map_or(String::new(), |p| p.display().to_string())
        ),
    };
    say(&format!(
        "intelligent H-infinity controller on the {} model ({source}; Wp x {:.3e}): gamma_opt {:.4}, designed at \
         {:.4}, certified norm {:.4}, order {}\nrobust \
         stability on the design model: ||W_delta K S||_inf = {:.4}{} ({}; no controller gets \
         ||[W_delta K S; Win K S]||_inf below {:.4})\nexact model error inside |W_delta| at \
         {:.1}% of 5 Hz-1 kHz (worst {:+.1} dB at {:.1} Hz) and {:.1}% of 1 Hz-Nyquist (worst {:+.1} dB at {:.1} \
         Hz)\n{rig}{}",
        model.label(),
        s.wp_scale,
        s.gamma_opt,
        s.gamma,
        s.certified_norm,
        s.controller_order,
        rs.norm,
        rs.peak_hz.map_or(String::new(), |f| format!(" at {f:.1} Hz")),
        if rs.holds {
            "holds"
        } else {
            "fails: no robust-stability guarantee"
        },
        rs.floor,
        100.0 * t.covered_in_band,
        t.worst_margin_in_band_db,
        t.worst_in_band_hz,
        100.0 * t.covered,
        t.worst_margin_db,
        t.worst_hz,
        a.out
            .as_ref()
            .map_or(String::new(), |p| format!("\ncontroller written to {}", p.display()))
    ))
}
