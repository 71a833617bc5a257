//! Stage 8, second part: the intelligent gain-scheduled controller on the FE model (seed
//! Ch. 5's measured W_delta in Ch. 6's schedule) against the Ch. 5 LTI intelligent
//! controller and the seed's PID, with issue 16's targets checked in numbers.

use super::scheduling::{view_section, View};
use crate::error::Result;
use crate::stage::StageContext;
use study::design::DesignModel;
use study::nominal::SpeedCheck;
use study::nominal::{worst_peak, worst_radius};
use study::ramps::RampRun;
use study::ramps::RAMP_TEST_MASSES_G;
use study::scheduling_intelligent::{
    anchored_label, lti_label, scheduled_label, IntelligentSchedule, OverSpeedDesign, MODEL,
};
use study::scheduling_study::ScheduleSweep;

/// The ISO 14839-3 sensitivity limit of zones A and B (dB): issue 16's target.
const TARGET_PEAK_DB: f64 = 12.0;

fn sweep<'a>(s: &'a IntelligentSchedule, label: &str, mass: f64) -> Option<&'a ScheduleSweep> {
    study::scheduling_study::find_sweep(&s.sweeps, label, mass)
}

/// The sweep's mean SSE in um^2, or why there is none.
fn mean_cell(w: Option<&ScheduleSweep>) -> String {
    match w {
        None => "n/a".into(),
        Some(w) => match w.mean_sse() {
            Some(v) => format!("{:.0} um^2", v * 1e12),
            None => {
                let (ok, all) = w.held();
                format!("no mean (levitated at {ok} of {all} speeds)")
            }
        },
    }
}

/// `ok of all`, or `n/a`.
fn of(h: Option<(usize, usize)>) -> String {
    h.map_or("n/a".into(), |(ok, all)| format!("{ok} of {all}"))
}

/// The sweep of `label` with `mass`: speeds levitated of all.
fn held(s: &IntelligentSchedule, label: &str, mass: f64) -> Option<(usize, usize)> {
    sweep(s, label, mass).map(|w| w.held())
}

/// The mean SSE of `label`'s sweep with `mass` (m^2), when it levitated throughout.
fn mean(s: &IntelligentSchedule, label: &str, mass: f64) -> Option<f64> {
    sweep(s, label, mass).and_then(|w| w.mean_sse())
}

/// Issue 16's targets for one controller of the study: the rows of its table and the two
/// numbers the stage's JSON repeats.
struct Targets {
    rows: Vec<Vec<String>>,
    stable: bool,
    worst: Option<(f64, f64)>,
}

impl Targets {
    /// The targets of the controller `label` whose rig loop checks are `rig`; `short` names
    /// it in the cells.
    fn of(s: &IntelligentSchedule, label: &str, rig: &[SpeedCheck], short: &str) -> Targets {
        let (lt, pid) = (lti_label(), study::controller::ControllerSpec::SeedPid.label());
        let worst = worst_peak(rig);
        let touch: usize = RAMP_TEST_MASSES_G
            .iter()
            .filter_map(|&m| sweep(s, label, m))
            .flat_map(|w| w.points.iter())
            .map(|p| p.touchdowns)
            .sum();
        let below = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => Some(a < b),
            _ => None,
        };
        let (radius, stable) = worst_radius(rig);
        let peak_ok = stable && worst.is_some_and(|(_, db)| db <= TARGET_PEAK_DB);
        let yes_no = |b: bool| if b { "met" } else { "NOT met" };
        let rows = vec![
            vec![
                "stable on the rig's sampled loop at every 500 rpm".to_string(),
                yes_no(stable).into(),
                format!("worst |z| {radius:.5}"),
            ],
            vec![
                format!("worst sensitivity peak <= {TARGET_PEAK_DB} dB (ISO 14839-3 zone A or B)"),
                yes_no(peak_ok).into(),
                worst.map_or("no stable speed".into(), |(rpm, db)| {
                    format!("{db:.2} dB at {rpm:.0} rpm")
                }),
            ],
            vec![
                "no touchdown in the sweeps, 0 g and 1 g".to_string(),
                yes_no(
                    RAMP_TEST_MASSES_G
                        .iter()
                        .all(|&m| held(s, label, m).is_some_and(|(ok, all)| ok == all)),
                )
                .into(),
                format!(
                    "levitated at {} (0 g) and {} (1 g) speeds; {touch} touchdowns",
                    of(held(s, label, 0.0)),
                    of(held(s, label, 1.0)),
                ),
            ],
            vec![
                format!("mean SSE (0 g) below the {lt} controller's and the PID's"),
                match (
                    below(mean(s, label, 0.0), mean(s, &lt, 0.0)),
                    below(mean(s, label, 0.0), mean(s, &pid, 0.0)),
                ) {
                    (Some(true), Some(true)) => "met".into(),
                    (_, Some(false)) => "NOT met (PID lower)".into(),
                    (Some(false), _) => format!("NOT met ({lt} lower)"),
                    _ => "not comparable (a controller did not levitate at every speed)".into(),
                },
                format!(
                    "{short} {}; {lt} {}; PID {}",
                    mean_cell(sweep(s, label, 0.0)),
                    mean_cell(sweep(s, &lt, 0.0)),
                    mean_cell(sweep(s, &pid, 0.0))
                ),
            ],
            vec![
                "mean SSE (1 g)".to_string(),
                "-".into(),
                format!(
                    "{short} {}; {lt} {}; PID {}",
                    mean_cell(sweep(s, label, 1.0)),
                    mean_cell(sweep(s, &lt, 1.0)),
                    mean_cell(sweep(s, &pid, 1.0))
                ),
            ],
        ];
        Targets { rows, stable, worst }
    }
}

/// Writes the section; returns its summary for the stage's JSON.
pub(super) fn section(
    cx: &mut StageContext<'_>,
    s: &IntelligentSchedule,
    ramps: &[RampRun],
) -> Result<serde_json::Value> {
    let model = MODEL.label();
    let cw = &s.covering;
    cx.page.subheading(&format!(
        "8b. Intelligent gain scheduling on the {model} model (seed Ch. 5 W_delta in the Ch. 6 schedule)"
    ));
    cx.page.para(&format!(
        "The uncertainty identification (seed Ch. 4, location-scale bounds, the seed's PID in the loop) repeated at \
         {} speeds ({}), against the {model} design model at each speed. One W_delta is needed for the whole range \
         (the design plant is affine in the speed only then, and the per-speed fits have their own orders and \
         coordinates): it is fitted to the envelope of the speeds' calibrated bounds (the largest at each \
         frequency; {}): order {}, {:.2} / {:.2} dB mean / max above the envelope, smallest margin over every \
         speed's measured frequencies {:.2} dB (at {:.0} rpm). The Ch. 5 interconnection with it (additive form, the nominal Wp and Win) is synthesised at {} \
         speeds and interpolated as in the first part. It is compared with the Ch. 5 LTI intelligent controller \
         designed at the design speed with the {:.0} rpm W_delta (order {}), and with the seed's PID.",
        s.ident_speeds_rpm.len(),
        s.ident_speeds_rpm
            .iter()
            .map(|r| format!("{r:.0}"))
            .collect::<Vec<_>>()
            .join(", "),
        cw.envelope_share
            .iter()
            .filter(|(_, share)| *share > 0.0)
            .map(|(rpm, share)| format!("{rpm:.0} rpm sets it over {:.0}% of the band", 100.0 * share))
            .collect::<Vec<_>>()
            .join(", "),
        cw.weight().order(),
        cw.fit.mean_excess_db,
        cw.fit.max_excess_db,
        cw.margin_db,
        cw.tightest_rpm,
        s.schedule.controller.vertices.len(),
        s.lti_wdelta_rpm,
        s.lti.wdelta.order(),
    ));
    view_section(
        cx,
        &View {
            label: format!("{model} intelligent"),
            schedule: &s.schedule,
            lti_rig: &s.lti_rig,
            sweeps: &s.sweeps,
            lti: lti_label(),
            scheduled: scheduled_label(),
            lti_heading: "LTI intelligent (design speed)",
            scheduled_heading: "gain-scheduled",
            designs: "grid designs",
        },
    )?;
    let (lt, gs, pid) = (
        lti_label(),
        scheduled_label(),
        study::controller::ControllerSpec::SeedPid.label(),
    );
    let scheduled = Targets::of(s, &gs, &s.schedule.rig, "scheduled");
    cx.page.table(
        &format!(
            "The intelligent schedule ({model}) against issue 16's targets for a controller that goes on a machine"
        ),
        &["target", "", "measured"],
        &scheduled.rows,
    );
    let affine = affine_section(cx, s);
    let over_speed: Vec<(String, serde_json::Value)> = s
        .over_speed
        .iter()
        .map(|o| (o.model.label().to_string(), over_speed_section(cx, s, o)))
        .collect();
    let mine: Vec<&RampRun> = ramps.iter().filter(|r| r.controller == gs).collect();
    let lti_ramps: Vec<&RampRun> = ramps.iter().filter(|r| r.controller == lt).collect();
    let count = |v: &[&RampRun]| (v.iter().filter(|r| r.held()).count(), v.len());
    cx.page.para(&format!(
        "Run-ups (table below): the intelligent schedule levitated throughout {} of {} run-ups, the LTI intelligent \
         controller {} of {}.",
        count(&mine).0,
        count(&mine).1,
        count(&lti_ramps).0,
        count(&lti_ramps).1
    ));
    Ok(serde_json::json!({
        "model": MODEL,
        "covering_wdelta": {
            "order": cw.weight().order(), "mean_excess_db": cw.fit.mean_excess_db,
            "max_excess_db": cw.fit.max_excess_db, "margin_db": cw.margin_db,
        },
        "scheduled_rig_stable_everywhere": scheduled.stable,
        "scheduled_worst_peak_db": scheduled.worst.map(|w| w.1),
        "lti_rig_unstable_speeds": s.lti_rig.iter().filter(|c| c.check.spectral_radius >= 1.0).count(),
        "scheduled_sweep_held_0g": held(s, &gs, 0.0).map(|h| h.0),
        "scheduled_sweep_held_1g": held(s, &gs, 1.0).map(|h| h.0),
        "mean_sse_um2_0g": {
            "scheduled": mean(s, &gs, 0.0).map(|v| v * 1e12),
            "lti": mean(s, &lt, 0.0).map(|v| v * 1e12),
            "lti_wdelta_over_speed": s.over_speed.iter()
                .map(|o| (o.model.label().to_string(), mean(s, &anchored_label(o.model), 0.0).map(|v| v * 1e12).into()))
                .collect::<serde_json::Map<_, _>>(),
            "pid": mean(s, &pid, 0.0).map(|v| v * 1e12),
        },
        "affine_wdelta": affine,
        "lti_wdelta_over_speed": over_speed.into_iter().collect::<serde_json::Map<_, _>>(),
        "ramps_held": count(&mine).0,
        "ramps": count(&mine).1,
    }))
}

/// The paragraph and targets table of one LTI design with a W_delta over speed; returns its
/// summary for the stage's JSON.
fn over_speed_section(cx: &mut StageContext<'_>, s: &IntelligentSchedule, o: &OverSpeedDesign) -> serde_json::Value {
    let (aw, ad, model) = (&o.weight, &o.design, o.model.label());
    let why = if o.model == DesignModel::SysId {
        "The identified model has no speed term, so its own identification over speed (the same speeds and \
         estimator) bounds the error against the one model at every speed; one W_delta is fitted to the envelope \
         of these bounds"
            .to_string()
    } else {
        format!(
            "An LTI controller designed at the design speed meets the rig at every speed, so its W_delta must cover \
             the error against the design speed's model at each speed, not against each speed's own model (what \
             the slices above bound, for a schedule): per speed the calibrated bound plus the {model} model's own \
             change from the design speed, sigma_max(G0(s) - G0(design)) (exact, the triangle inequality; taken on \
             the fit and check grids themselves; at the bending pair up to five times the bound at the measured \
             frequencies), and one W_delta fitted to the envelope of these sums over the speeds"
        )
    };
    cx.page.para(&format!(
        "{why}: order {}, {:.2} / {:.2} dB mean / max above it, smallest margin {:.2} dB (at {:.0} rpm). The Ch. 5 \
         design on the {model} model with it (the nominal Wp and Win): gamma {:.4}, ||W_delta K S||_inf {:.3} (small \
         gain {}; floor {:.3}), controller order {}.",
        aw.weight().order(),
        aw.fit.mean_excess_db,
        aw.fit.max_excess_db,
        aw.margin_db,
        aw.tightest_rpm,
        ad.design.hinf.gamma,
        ad.robust_stability.norm,
        if ad.robust_stability.holds { "holds" } else { "fails" },
        ad.robust_stability.floor,
        ad.design.hinf.controller.order(),
    ));
    let label = anchored_label(o.model);
    let t = Targets::of(s, &label, &o.rig, "LTI, W_delta over speed");
    cx.page.table(
        &format!("The LTI intelligent controller with the W_delta over speed ({model}) against issue 16's targets"),
        &["target", "", "measured"],
        &t.rows,
    );
    serde_json::json!({
        "order": aw.weight().order(), "mean_excess_db": aw.fit.mean_excess_db,
        "max_excess_db": aw.fit.max_excess_db, "margin_db": aw.margin_db,
        "small_gain_norm": ad.robust_stability.norm,
        "rig_stable_everywhere": t.stable,
        "worst_peak_db": t.worst.map(|w| w.1),
        "sweep_held_0g": held(s, &label, 0.0).map(|h| h.0),
        "sweep_held_1g": held(s, &label, 1.0).map(|h| h.0),
    })
}

/// The rig's sensitivity peak (dB) at the lowest and the highest checked speed (as text,
/// `n/a` without checks), and the worst: `(at 0, at max, worst)`.
fn peak_profile(rig: &[SpeedCheck]) -> (String, String, Option<(f64, f64)>) {
    let db = |c: Option<&SpeedCheck>| c.map_or("n/a".into(), |c| format!("{:.2}", c.check.sensitivity_peak_db));
    (db(rig.first()), db(rig.last()), worst_peak(rig))
}

/// The paragraph and table of the W_delta affine in the speed and the schedule designed with
/// it; returns its summary for the stage's JSON.
fn affine_section(cx: &mut StageContext<'_>, s: &IntelligentSchedule) -> serde_json::Value {
    let (a, d) = (&s.affine, &s.affine_schedule);
    let (c0, c1, cw) = peak_profile(&s.schedule.rig);
    let (a0, a1, aw) = peak_profile(&d.rig);
    let (_, stable) = worst_radius(&d.rig);
    let frozen = d.frozen.iter().all(|f| f.holds);
    let worst = |w: Option<(f64, f64)>| {
        w.map_or("no stable speed".into(), |(rpm, db)| {
            format!("{db:.2} dB at {rpm:.0} rpm")
        })
    };
    cx.page.para(&format!(
        "A W_delta affine in the speed keeps the design plant affine in it: W(s, l) = (c0 + l c1)(sI - A)^-1 B + d, \
         l = speed / {:.0} rpm, on the covering W_delta's poles with its d common to every speed (so D12 stays \
         constant), fitted by a phase-anchored linear program to every speed's bound; between two identification \
         speeds it lies above the larger of their bounds at every speed (exact on the check grid; the covering \
         W_delta assumes the largest bound of all speeds there). Order {}; its excess over each speed's own bound is \
         in the table. The schedule designed with it ({} speeds, interpolated, as above): gamma {:.4} (covering: \
         {:.4}); frozen certificates at {} speeds {}; rig loop {} at every 500 rpm, sensitivity peak {} dB at \
         standstill and {} dB at {:.0} rpm, worst {} ({} issue 16's {TARGET_PEAK_DB} dB; covering: {} / {} dB, \
         worst {}). It is designed and checked, not swept.",
        a.range_rpm.1,
        a.fit.weight.at_lo.order(),
        d.controller.vertices.len(),
        d.controller.gamma,
        s.schedule.controller.gamma,
        d.frozen.len(),
        if frozen { "hold" } else { "do NOT all hold" },
        if stable { "stable" } else { "NOT stable" },
        a0,
        a1,
        a.range_rpm.1,
        worst(aw),
        if stable && aw.is_some_and(|w| w.1 <= TARGET_PEAK_DB) {
            "within"
        } else {
            "NOT within"
        },
        c0,
        c1,
        worst(cw),
    ));
    let rows: Vec<Vec<String>> = a
        .tightness
        .iter()
        .map(|t| {
            vec![
                format!("{:.0}", t.rpm),
                format!("{:.2} / {:.2}", t.affine_mean_db, t.affine_max_db),
                format!("{:.2} / {:.2}", t.covering_mean_db, t.covering_max_db),
            ]
        })
        .collect();
    cx.page.table(
        "W_delta over each speed's own bound (check grid): affine in the speed against covering, mean / max (dB)",
        &["rpm", "affine", "covering"],
        &rows,
    );
    serde_json::json!({
        "order": a.fit.weight.at_lo.order(),
        "speeds": a.tightness,
        "schedule_gamma": d.controller.gamma,
        "schedule_frozen_all_hold": frozen,
        "schedule_rig_stable_everywhere": stable,
        "schedule_peak_db_at_0": d.rig.first().map(|c| c.check.sensitivity_peak_db),
        "schedule_peak_db_at_max": d.rig.last().map(|c| c.check.sensitivity_peak_db),
        "schedule_worst_peak_db": aw.map(|w| w.1),
    })
}
