//! Stage 7: the intelligent H-infinity controllers (seed Ch. 5, Fig. 5.1, Tables 5.1-5.3,
//! Figs. 5.2-5.22): CIN-weighted designs, their robust-stability and exact-error checks, the
//! rig loop over speed, and the 0-10 krpm sweeps without and with the 1 g test mass.

use crate::error::Result;
use crate::stage::{Stage, StageContext};
use std::collections::BTreeMap;
use study::findings::Swept;
use study::intelligent::{IntelligentDesign, IntelligentSummary, ROBUST_FIRST_GAMMA, TRUTH_POINTS};
use study::intelligent_study::{run, IntelligentStudy};
use study::nominal::{check_speeds, worst_peak};
use study::uncertainty::all_models;
use synthesis::realize::{LoopCheck, SensitivityZone};

/// The stage.
pub struct Intelligent;

impl Stage for Intelligent {
    fn name(&self) -> &'static str {
        "intelligent"
    }

    fn title(&self) -> &'static str {
        "intelligent H-infinity control"
    }

    fn run(&self, cx: &mut StageContext<'_>) -> Result<serde_json::Value> {
        let study = cx.study;
        let progress = cx.progress;
        let uncertainty = match cx.shared.uncertainty.take() {
            Some(u) => u,
            None => {
                progress.begin("uncertainty identification runs", study::uncertainty::REPORT_RUNS);
                all_models(study, &|| progress.tick())?.0
            }
        };
        let speeds = (study.config().rig.max_speed_rpm / study::experiments::SWEEP_STEP_RPM) as usize + 1;
        let location_scale = std::mem::take(&mut cx.shared.location_scale);
        let s = run(
            study,
            &uncertainty,
            &location_scale,
            &|what| progress.begin(what, speeds),
            &|| progress.tick(),
        )?;
        cx.shared.location_scale = location_scale;
        cx.shared.uncertainty = Some(uncertainty);
        designs_section(cx, &s);
        speed_section(cx, &s);
        super::intelligent_sweep::sweep_section(cx, &s, false)?;
        super::intelligent_sweep::sweep_section(cx, &s, true)?;
        Ok(figures(&s))
    }
}

fn loop_cell(c: &LoopCheck) -> String {
    if c.spectral_radius < 1.0 {
        format!("{:.1} dB ({})", c.sensitivity_peak_db, c.zone)
    } else {
        format!("UNSTABLE (|z| {:.4})", c.spectral_radius)
    }
}

fn worst_cell(checks: &[study::nominal::SpeedCheck]) -> String {
    if checks.iter().any(|c| c.check.spectral_radius >= 1.0) {
        let bad: Vec<String> = checks
            .iter()
            .filter(|c| c.check.spectral_radius >= 1.0)
            .map(|c| format!("{:.0}", c.rpm))
            .collect();
        return format!("UNSTABLE at {} rpm", bad.join(", "));
    }
    worst_peak(checks).map_or("-".into(), |(rpm, db)| {
        format!(
            "{db:.1} dB at {rpm:.0} rpm ({})",
            SensitivityZone::of(10f64.powf(db / 20.0))
        )
    })
}

fn designs_section(cx: &mut StageContext<'_>, s: &IntelligentStudy) {
    let page = &mut *cx.page;
    page.heading("7. Intelligent H-infinity controllers (seed Ch. 5, Fig. 5.1, Tables 5.1-5.3)");
    page.para(
        "Each design model's nominal problem of Sec. 3.2 (same Wp and Win) with the CIN-derived W_delta of stage 5 \
         in place of the hand-set one: the additive form G = G0 + W_delta Delta (seed Eq. 3.1), because the seed's \
         Fig. 5.1 W_delta is additive, the additive bound is the tighter one (Table 4.1), and the multiplicative \
         error exceeds 100 % around the rig's bending modes, where |W_delta T| < 1 would ask for a loop bandwidth \
         below the rigid-body modes of an open-loop unstable rotor. Robust stability on the design model is the \
         small-gain condition ||W_delta K S||_inf < 1 (S = (I + G0 K)^-1, Zhou, Doyle & Glover 1996, Thm. 9.5); it \
         is worth as much as W_delta covers the true error, so the rig's exact additive model error (known in \
         simulation: its sampled linearisation with the delay against the design model with its electronics) is \
         checked against |W_delta| on a dense grid from 1 Hz to Nyquist.",
    );
    let rows: Vec<Vec<String>> = s
        .designs
        .iter()
        .map(|(m, d)| match d {
            Ok(d) => design_row(d, s),
            Err(e) => vec![m.label().to_string(), format!("design failed: {e}")],
        })
        .chain(s.robust.iter().map(|d| design_row(d, s)))
        .chain(s.location_scale.iter().map(|d| design_row(d, s)))
        .collect();
    page.table(
        "Intelligent designs (additive CIN W_delta): synthesis, robust stability on the design model, the exact \
         error against W_delta, and the sampled rig loop over 0-10 krpm next to the nominal controller's",
        &[
            "design model",
            "W_delta order, excess over bound mean / max (dB)",
            "gamma_opt / design gamma",
            "||W_delta K S||_inf (small gain); floor: smallest ||[W_delta K S; Win K S]|| of any controller",
            "exact error inside |W_delta|: 5 Hz-1 kHz / 1 Hz-Nyquist, worst margin",
            "controller order",
            "rig: worst sensitivity peak",
            "nominal controller: worst sensitivity peak",
        ],
        &rows,
    );
    page.para(&reading(s));
    for d in &s.location_scale {
        let x = IntelligentSummary::from(d);
        page.para(&format!(
            "With the W_delta fitted to the location-scale bound (stage 5, the tighter bound) the {} design is {}; \
             ||W_delta K S||_inf = {:.3} against the floor {:.3} ({}). Its sweeps are in the tables below.",
            d.model.label(),
            match (x.stable_on_rig, x.worst_sensitivity_db, x.worst_zone) {
                (true, Some(db), Some(z)) =>
                    format!("stable on the rig at every test speed, worst sensitivity peak {db:.1} dB (zone {z})"),
                _ => worst_cell(&d.checks),
            },
            x.robust_stability.norm,
            x.robust_stability.floor,
            if x.robust_stability.holds {
                "the small-gain condition holds"
            } else {
                "no small-gain guarantee"
            }
        ));
    }
}

/// The reading of the designs table, from the numbers.
fn reading(s: &IntelligentStudy) -> String {
    let ok: Vec<&IntelligentDesign> = s.designs.iter().filter_map(|(_, d)| d.as_ref().ok()).collect();
    let list = |pick: &dyn Fn(&IntelligentDesign) -> bool| {
        let v: Vec<&str> = ok.iter().filter(|d| pick(d)).map(|d| d.model.label()).collect();
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    let norms: Vec<String> = ok
        .iter()
        .map(|d| {
            format!(
                "{} {:.2} (floor {:.2}, at {})",
                d.model.label(),
                d.robust_stability.norm,
                d.robust_stability.floor,
                d.robust_stability.peak_hz.map_or("-".into(), |f| format!("{f:.0} Hz"))
            )
        })
        .collect();
    let nominal: Vec<&str> = s
        .nominal
        .iter()
        .filter(|n| n.stable_everywhere())
        .map(|n| n.model.label())
        .collect();
    format!(
        "Reading: the small-gain condition holds for: {}. ||W_delta K S||_inf per design model: {}. Where the floor \
         is above 1, no controller can be certified robustly stable against this W_delta with the seed's Win, \
         whatever the performance weight, so the weights were kept (the issue's rule: change them only with numbers \
         that show why); where it is below, the robust-first row scales Wp down by bisection until gamma_opt <= \
         {ROBUST_FIRST_GAMMA} (every channel, the small-gain one included, below 1): {}. Stable on the rig's sampled \
         linearisation at every test speed: intelligent {}; nominal {}. These designs use the design speed's W_delta; \
         section 8b repeats the FE and SysId designs with a W_delta that covers the error against the design \
         model at every speed, and checks issue 16's targets on them.",
        list(&|d| d.robust_stability.holds),
        norms.join("; "),
        if s.robust.is_empty() {
            "none exists".to_string()
        } else {
            s.robust
                .iter()
                .map(|d| {
                    format!(
                        "{} at Wp x {:.2e}, ||W_delta K S|| {:.3}, {}",
                        d.model.label(),
                        d.wp_scale,
                        d.robust_stability.norm,
                        if d.stable_everywhere() {
                            "stable on the rig everywhere"
                        } else {
                            "unstable on the rig somewhere"
                        }
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        },
        list(&|d| d.stable_everywhere()),
        if nominal.is_empty() {
            "none".to_string()
        } else {
            nominal.join(", ")
        }
    )
}

fn design_row(d: &IntelligentDesign, s: &IntelligentStudy) -> Vec<String> {
    let x = IntelligentSummary::from(d);
    let rs = &x.robust_stability;
    let t = &x.truth;
    let nominal = s
        .nominal
        .iter()
        .find(|n| n.model == d.model)
        .map_or("-".into(), |n| worst_cell(&n.checks));
    let label = if d.wp_scale < 1.0 {
        format!("{}, robust-first (Wp x {:.2e})", d.model.label(), d.wp_scale)
    } else if d.estimator == Some(study::uncertainty::BoundEstimator::LocationScale) {
        format!("{}, location-scale bound", d.model.label())
    } else {
        d.model.label().to_string()
    };
    vec![
        label,
        x.uncertainty.as_ref().map_or_else(
            || "given".to_string(),
            |u| format!("{}, {:.1} / {:.1}", u.order, u.mean_excess_db, u.max_excess_db),
        ),
        format!("{:.3} / {:.3}", x.gamma_opt, x.gamma),
        format!(
            "{:.3}{} ({}); floor {:.3}",
            rs.norm,
            rs.peak_hz.map_or(String::new(), |f| format!(" at {f:.1} Hz")),
            if rs.holds { "holds" } else { "fails" },
            rs.floor
        ),
        format!(
            "{:.1}% / {:.1}% of {TRUTH_POINTS} points, {:+.1} dB at {:.1} Hz",
            100.0 * t.covered_in_band,
            100.0 * t.covered,
            t.worst_margin_db,
            t.worst_hz
        ),
        x.controller_order.to_string(),
        worst_cell(&d.checks),
        nominal,
    ]
}

fn speed_section(cx: &mut StageContext<'_>, s: &IntelligentStudy) {
    let designs: Vec<&IntelligentDesign> = s.designs.iter().filter_map(|(_, d)| d.as_ref().ok()).collect();
    let mut header = vec!["speed (rpm)".to_string()];
    for d in &designs {
        header.push(format!("intelligent ({})", d.model.label()));
        header.push(format!("nominal ({})", d.model.label()));
    }
    let rows: Vec<Vec<String>> = check_speeds(cx.study)
        .iter()
        .enumerate()
        .map(|(j, rpm)| {
            let mut row = vec![format!("{rpm:.0}")];
            for d in &designs {
                row.push(d.checks.get(j).map_or("-".into(), |c| loop_cell(&c.check)));
                let n = s.nominal.iter().find(|n| n.model == d.model);
                row.push(
                    n.and_then(|n| n.checks.get(j))
                        .map_or("-".into(), |c| loop_cell(&c.check)),
                );
            }
            row
        })
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    cx.page.table(
        "The sampled rig loop (with its computation delay) per test speed: output-sensitivity peak and ISO 14839-3 \
         zone, intelligent against nominal",
        &header,
        &rows,
    );
}

/// Mean SSE per cycle over the speeds with a value (m^2).
fn mean_sse(w: &Swept) -> Option<f64> {
    let v: Vec<f64> = w.points.iter().filter_map(|p| p.sse_sum).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The headline numbers of one design.
fn design_json(d: &IntelligentDesign) -> serde_json::Value {
    let x = IntelligentSummary::from(d);
    serde_json::json!({
        "wp_scale": x.wp_scale,
        "estimator": x.estimator,
        "gamma": x.gamma,
        "small_gain_norm": x.robust_stability.norm,
        "small_gain_floor": x.robust_stability.floor,
        "robust_stability_holds": x.robust_stability.holds,
        "exact_error_covered_in_band": x.truth.covered_in_band,
        "exact_error_worst_margin_db": x.truth.worst_margin_db,
        "stable_on_rig": x.stable_on_rig,
        "worst_sensitivity_db": x.worst_sensitivity_db,
    })
}

fn figures(s: &IntelligentStudy) -> serde_json::Value {
    let designs: BTreeMap<String, serde_json::Value> = s
        .designs
        .iter()
        .map(|(m, d)| {
            let v = d
                .as_ref()
                .map_or_else(|e| serde_json::json!({ "error": e }), design_json);
            (m.label().to_string(), v)
        })
        .collect();
    let sse = |v: &[Swept]| -> BTreeMap<String, Option<f64>> {
        v.iter()
            .map(|w| (w.label.clone(), mean_sse(w).map(|x| x * 1e12)))
            .collect()
    };
    let touchdowns: BTreeMap<String, usize> = s
        .mass_sweeps
        .iter()
        .map(|w| (w.label.clone(), w.points.iter().map(|p| p.touchdowns).sum()))
        .collect();
    let by_model = |v: &[IntelligentDesign]| -> BTreeMap<String, serde_json::Value> {
        v.iter()
            .map(|d| (d.model.label().to_string(), design_json(d)))
            .collect()
    };
    serde_json::json!({
        "designs": designs,
        "robust_first": by_model(&s.robust),
        "location_scale": by_model(&s.location_scale),
        "mean_sse_um2": sse(&s.sweeps),
        "mean_sse_um2_with_test_mass": sse(&s.mass_sweeps),
        "touchdowns_with_test_mass": touchdowns,
    })
}
