//! Stage 8, second part: the intelligent gain-scheduled controller on the FE model (seed
//! Ch. 5's measured W_delta in Ch. 6's schedule) against the Ch. 5 LTI intelligent
//! controller and the seed's PID, with issue 16's targets checked in numbers.

use super::scheduling::{view_section, View};
use crate::error::Result;
use crate::stage::StageContext;
use study::nominal::{worst_peak, worst_radius};
use study::ramps::RampRun;
use study::ramps::RAMP_TEST_MASSES_G;
use study::scheduling_intelligent::{lti_label, scheduled_label, IntelligentSchedule, MODEL};
use study::scheduling_study::ScheduleSweep;

/// The ISO 14839-3 sensitivity limit of zones A and B (dB): issue 16's target.
const TARGET_PEAK_DB: f64 = 12.0;

fn sweep<'a>(s: &'a IntelligentSchedule, label: &str, mass: f64) -> Option<&'a ScheduleSweep> {
    s.sweeps.iter().find(|w| w.label == label && w.test_mass_g == mass)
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
        },
    )?;
    let (lt, gs, pid) = (
        lti_label(),
        scheduled_label(),
        study::controller::ControllerSpec::SeedPid.label(),
    );
    let worst = worst_peak(&s.schedule.rig);
    let held = |label: &str, mass: f64| sweep(s, label, mass).map(|w| w.held());
    let touch = |label: &str| -> usize {
        RAMP_TEST_MASSES_G
            .iter()
            .filter_map(|&m| sweep(s, label, m))
            .flat_map(|w| w.points.iter())
            .map(|p| p.touchdowns)
            .sum()
    };
    let mean = |label: &str, mass: f64| sweep(s, label, mass).and_then(|w| w.mean_sse());
    let below = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => Some(a < b),
        _ => None,
    };
    let (radius, stable) = worst_radius(&s.schedule.rig);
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
                    .all(|&m| held(&gs, m).is_some_and(|(ok, all)| ok == all)),
            )
            .into(),
            format!(
                "levitated at {} (0 g) and {} (1 g) speeds; {} touchdowns",
                of(held(&gs, 0.0)),
                of(held(&gs, 1.0)),
                touch(&gs)
            ),
        ],
        vec![
            "mean SSE (0 g) below the LTI intelligent controller's and the PID's".to_string(),
            match (
                below(mean(&gs, 0.0), mean(&lt, 0.0)),
                below(mean(&gs, 0.0), mean(&pid, 0.0)),
            ) {
                (Some(true), Some(true)) => "met".into(),
                (_, Some(false)) => "NOT met (PID lower)".into(),
                (Some(false), _) => "NOT met (LTI intelligent lower)".into(),
                _ => "not comparable (a controller did not levitate at every speed)".into(),
            },
            format!(
                "scheduled {}; LTI intelligent {}; PID {}",
                mean_cell(sweep(s, &gs, 0.0)),
                mean_cell(sweep(s, &lt, 0.0)),
                mean_cell(sweep(s, &pid, 0.0))
            ),
        ],
        vec![
            "mean SSE (1 g)".to_string(),
            "-".into(),
            format!(
                "scheduled {}; LTI intelligent {}; PID {}",
                mean_cell(sweep(s, &gs, 1.0)),
                mean_cell(sweep(s, &lt, 1.0)),
                mean_cell(sweep(s, &pid, 1.0))
            ),
        ],
    ];
    cx.page.table(
        &format!(
            "The intelligent schedule ({model}) against issue 16's targets for a controller that goes on a machine"
        ),
        &["target", "", "measured"],
        &rows,
    );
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
        "scheduled_rig_stable_everywhere": stable,
        "scheduled_worst_peak_db": worst.map(|w| w.1),
        "lti_rig_unstable_speeds": s.lti_rig.iter().filter(|c| c.check.spectral_radius >= 1.0).count(),
        "scheduled_sweep_held_0g": held(&gs, 0.0).map(|h| h.0),
        "scheduled_sweep_held_1g": held(&gs, 1.0).map(|h| h.0),
        "mean_sse_um2_0g": {
            "scheduled": mean(&gs, 0.0).map(|v| v * 1e12),
            "lti": mean(&lt, 0.0).map(|v| v * 1e12),
            "pid": mean(&pid, 0.0).map(|v| v * 1e12),
        },
        "ramps_held": count(&mine).0,
        "ramps": count(&mine).1,
    }))
}
