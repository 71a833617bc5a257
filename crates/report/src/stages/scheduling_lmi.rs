//! Stage 8, the LMI designs on the analytic model: the polytopic LPV controller (Apkarian,
//! Gahinet & Becker 1995) with the loop's electronics and the rate-bounded one (Wu, Yang,
//! Packard & Becker 1996) on the bare model, each against the model's LTI controller.

use super::scheduling::{view_section, worst_db, View};
use crate::error::Result;
use crate::stage::StageContext;
use study::scheduling_study::{
    find_sweep, lti_label, polytopic_label, rate_bounded_label, LmiSchedule, ModelSchedule, ScheduleSweep,
    SchedulingStudy, LMI_MODEL,
};

/// The design's summary in the stage's JSON (`label` its sweeps' label).
pub(super) fn json(p: &LmiSchedule, label: &str) -> serde_json::Value {
    let d = &p.design;
    let held = |mass: f64| find_sweep(&p.sweeps, label, mass).map(|w| w.held().0);
    serde_json::json!({
        "model": LMI_MODEL,
        "gamma_opt": d.controller.gamma_opt,
        "gamma": d.controller.gamma,
        "rate_bound_rad_s2": d.controller.rate_bound,
        "rate_bounded": d.rate_bounded,
        "certified_norms": d.certificates.iter().map(|c| c.norm).collect::<Vec<_>>(),
        "frozen_all_hold": d.frozen.iter().all(|f| f.holds),
        "rig_stable_everywhere": d.rig.iter().all(|c| c.check.spectral_radius < 1.0),
        "worst_peak_db": worst_db(&d.rig),
        "synthesis_s": d.synthesis_s,
        "sweep_held_0g": held(0.0),
        "sweep_held_1g": held(1.0),
    })
}

/// The polytopic and the rate-bounded sections (the LTI controller's rig loop from the
/// analytic model's section).
pub(super) fn section(cx: &mut StageContext<'_>, s: &SchedulingStudy) -> Result<()> {
    let Some(m) = s.models.iter().find(|m| m.model == LMI_MODEL) else {
        return Ok(());
    };
    let p = &s.polytopic;
    let norms = |p: &LmiSchedule| {
        p.design
            .certificates
            .iter()
            .map(|c| format!("{:.4}", c.norm))
            .collect::<Vec<_>>()
            .join(", ")
    };
    cx.page.para(&format!(
        "Polytopic self-scheduled LPV H-infinity (Apkarian, Gahinet & Becker 1995; amb synth lpv --method \
         polytopic) on the {} model with the loop's electronics and the nominal weights: one common Lyapunov pair \
         for the two vertices 0 and {:.0} rad/s, so the guarantee holds for any rate of speed change; gamma_opt \
         {:.4}, design gamma {:.4}, vertex norms {}; LMIs {:.1} s. The rig runs the Tustin vertices interpolated \
         at the measured speed.",
        LMI_MODEL.label(),
        p.design.controller.range[1],
        p.design.controller.gamma_opt,
        p.design.controller.gamma,
        norms(p),
        p.design.synthesis_s,
    ));
    view_section(
        cx,
        &view(
            m,
            p,
            &polytopic_label(),
            ["polytopic", "polytopic LPV", "vertex controllers"],
        ),
    )?;
    sse_para(cx, p, &polytopic_label(), "polytopic LPV");
    let r = &s.rate_bounded;
    let d = &r.design;
    let facts = match d.rate_bounded {
        Some(f) => format!(
            "gamma_opt {:.5} against the polytopic optimum {:.5} on the same plant ({:+.2} %: what the rate bound \
             buys); the rate-bounded bounded real lemma at the returned point {:.1e} (largest scaled eigenvalue, \
             on the scale of -1)",
            d.controller.gamma_opt,
            f.gamma_polytopic,
            100.0 * (d.controller.gamma_opt / f.gamma_polytopic - 1.0),
            f.lemma_residual,
        ),
        None => "no rate-bounded facts".into(),
    };
    let rate = d.controller.rate_bound.map_or("any".into(), |r| format!("{r:.0}"));
    cx.page.para(&format!(
        "Rate-bounded LPV H-infinity (Wu, Yang, Packard & Becker 1996; amb synth lpv --method pdl --bare-model) \
         on the {} model without the loop's electronics (20 states; with them the LMIs take about 30 s, \
         beyond this stage's time budget with the sweeps and run-ups): X(l) = X0 + l X1 affine in the speed, Y \
         constant, |dOmega/dt| <= {rate} rad/s^2 (the drive's 0 -> 10 krpm in 2 s), {} grid speeds; {facts}; \
         design gamma {:.4}, grid norms {}; LMIs {:.1} s. The rig check runs with the electronics. The 0.5 s \
         run-up below is four times the rate bound: outside the guarantee on purpose.",
        LMI_MODEL.label(),
        d.controller.vertices.len(),
        d.controller.gamma,
        norms(r),
        d.synthesis_s,
    ));
    view_section(
        cx,
        &view(
            m,
            r,
            &rate_bounded_label(),
            ["rate-bounded", "rate-bounded LPV", "grid controllers"],
        ),
    )?;
    sse_para(cx, r, &rate_bounded_label(), "rate-bounded LPV");
    Ok(())
}

/// The section's view of `p` (sweeps labelled `label`) against `m`'s LTI controller; `[tag,
/// heading, designs]`: the caption's tag, the column heading, what the designs are.
fn view<'a>(
    m: &'a ModelSchedule,
    p: &'a LmiSchedule,
    label: &str,
    [tag, heading, designs]: [&'static str; 3],
) -> View<'a> {
    View {
        label: format!("{} {tag}", LMI_MODEL.label()),
        schedule: &p.design,
        lti_rig: &m.lti_rig,
        sweeps: &p.sweeps,
        lti: lti_label(LMI_MODEL),
        scheduled: label.to_string(),
        lti_heading: "LTI (design speed)",
        scheduled_heading: heading,
        designs,
    }
}

/// The mean SSE per cycle of `label`'s sweeps against the LTI controller's.
fn sse_para(cx: &mut StageContext<'_>, p: &LmiSchedule, label: &str, name: &str) {
    let lti = lti_label(LMI_MODEL);
    let mean = |label: &str, mass: f64| find_sweep(&p.sweeps, label, mass).and_then(ScheduleSweep::mean_sse);
    let text: Vec<String> = [0.0, 1.0]
        .iter()
        .map(|&mass| match (mean(label, mass), mean(&lti, mass)) {
            (Some(a), Some(b)) => format!(
                "{mass} g: {:.0} against the LTI controller's {:.0} um^2 ({:+.1} %)",
                a * 1e12,
                b * 1e12,
                100.0 * (a / b - 1.0)
            ),
            _ => format!("{mass} g: n/a (a sweep touched down)"),
        })
        .collect();
    cx.page.para(&format!(
        "Mean SSE per cycle over the rotating speeds, {name}: {}.",
        text.join("; ")
    ));
}
