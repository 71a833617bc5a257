//! Stage 8: gain scheduling over speed (seed Ch. 6, first part): the LTI H-infinity
//! controller of the design speed against LTI controllers designed at 0, 1, ..., 10 krpm and
//! interpolated, on the rig's sampled loop at every 500 rpm, in sweeps without and with the
//! 1 g test mass (seed Tables 6.1 / 6.2 layout, Figs. 6.4-6.17 style) and on run-ups 0 -> 10
//! krpm in 10, 2 and 0.5 s; the polytopic and rate-bounded LPV controllers on the analytic
//! model (`super::scheduling_lmi`); then the intelligent schedule on the FE model
//! (`super::scheduling_intelligent`).

use crate::error::Result;
use crate::figures::{slug, sweep_plots};
use crate::stage::{Stage, StageContext};
use study::lpv_design::LpvDesign;
use study::nominal::SpeedCheck;
use study::scheduling_study::{find_sweep, run, ModelSchedule, ScheduleSweep, SchedulingStudy};

/// The stage.
pub struct Scheduling;

impl Stage for Scheduling {
    fn name(&self) -> &'static str {
        "scheduling"
    }

    fn title(&self) -> &'static str {
        "gain scheduling over speed"
    }

    fn run(&self, cx: &mut StageContext<'_>) -> Result<serde_json::Value> {
        let speeds = (cx.study.config().rig.max_speed_rpm / study::experiments::SWEEP_STEP_RPM) as usize + 1;
        let progress = cx.progress;
        let s = run(cx.study, &|what| progress.begin(what, speeds), &|| progress.tick())?;
        cx.page
            .heading("8. Gain scheduling over speed (seed Ch. 6, first part)");
        cx.page.para(
            "Seed Ch. 1 and 6: a controller designed at one speed meets the gyroscopic coupling of every other \
             speed; interpolated gain scheduling follows the speed but keeps no guarantee between its design points \
             or while the speed changes, which LPV synthesis adds. Here: the nominal weights' H-infinity controller \
             at the design speed (LTI) against the same Riccati synthesis at 0, 1, ..., 10 krpm interpolated between \
             neighbouring speeds (amb synth lpv --method interpolated). The grid controllers are observer based and \
             moved to one state scaling, so their matrices can be mixed; the rig runs the Tustin vertices \
             interpolated at the measured speed. Then the polytopic LPV controller on the analytic model, which \
             keeps its guarantee at any rate of speed change, and the rate-bounded one, which keeps it for speed \
             changes up to the drive's rate. The per-speed \
             W_delta fits have their own orders and poles, so they are neither affine in the speed nor \
             interpolable; section 8b uses one W_delta above every speed's bound, and one affine in the speed.",
        );
        for m in &s.models {
            model_section(cx, m)?;
        }
        super::scheduling_lmi::section(cx, &s)?;
        let intelligent = super::scheduling_intelligent::section(cx, &s.intelligent, &s.ramps)?;
        ramp_section(cx, &s);
        Ok(serde_json::json!({
            "intelligent": intelligent,
            "models": s.models.iter().map(|m| {
                let held = |label: &str, mass: f64| find_sweep(&m.sweeps, label, mass).map(|w| w.held().0);
                serde_json::json!({
                    "model": m.model,
                    "grid_points": m.schedule.controller.vertices.len(),
                    "scheduled_rig_stable_everywhere": m.schedule.rig.iter().all(|c| c.check.spectral_radius < 1.0),
                    "lti_rig_unstable_speeds": m.lti_rig.iter().filter(|c| c.check.spectral_radius >= 1.0).count(),
                    "scheduled_worst_peak_db": worst_db(&m.schedule.rig),
                    "discretisation_error": m.schedule.discretisation_error,
                    "scheduled_sweep_held_0g": held(&study::scheduling_study::scheduled_label(m.model), 0.0),
                    "scheduled_sweep_held_1g": held(&study::scheduling_study::scheduled_label(m.model), 1.0),
                })
            }).collect::<Vec<_>>(),
            "polytopic": super::scheduling_lmi::json(&s.polytopic, &study::scheduling_study::polytopic_label()),
            "rate_bounded": super::scheduling_lmi::json(&s.rate_bounded, &study::scheduling_study::rate_bounded_label()),
            "ramps_held": s.ramps.iter().filter(|r| r.held()).count(),
            "ramps": s.ramps.len(),
        }))
    }
}

/// The worst sensitivity peak over the stable speeds (dB; `None` if none is stable).
pub(super) fn worst_db(checks: &[SpeedCheck]) -> Option<f64> {
    study::nominal::worst_peak(checks).map(|(_, db)| db)
}

fn loop_cell(c: &SpeedCheck) -> String {
    if c.check.spectral_radius < 1.0 {
        format!("{:.1} dB ({:?})", c.check.sensitivity_peak_db, c.check.zone)
    } else {
        format!("UNSTABLE (|z| {:.5})", c.check.spectral_radius)
    }
}

/// What a section shows: a schedule, the LTI controller it is compared with, their sweeps.
pub(super) struct View<'a> {
    /// Names the model (and design) in captions.
    pub label: String,
    /// The scheduled design.
    pub schedule: &'a LpvDesign,
    /// The LTI controller on the rig at the schedule's rig speeds.
    pub lti_rig: &'a [SpeedCheck],
    /// Every sweep of the section.
    pub sweeps: &'a [ScheduleSweep],
    /// Sweep label of the LTI controller.
    pub lti: String,
    /// Sweep label of the schedule.
    pub scheduled: String,
    /// Column heading of the LTI controller.
    pub lti_heading: &'static str,
    /// Column heading of the schedule.
    pub scheduled_heading: &'static str,
    /// What the schedule's designs are ("grid designs", "vertex controllers").
    pub designs: &'static str,
}

fn model_section(cx: &mut StageContext<'_>, m: &ModelSchedule) -> Result<()> {
    view_section(
        cx,
        &View {
            label: m.model.label().to_string(),
            schedule: &m.schedule,
            lti_rig: &m.lti_rig,
            sweeps: &m.sweeps,
            lti: study::scheduling_study::lti_label(m.model),
            scheduled: study::scheduling_study::scheduled_label(m.model),
            lti_heading: "LTI (design speed)",
            scheduled_heading: "gain-scheduled",
            designs: "grid designs",
        },
    )
}

/// The design paragraph, the rig-loop table, the sweep table and the sweep figures of `m`.
pub(super) fn view_section(cx: &mut StageContext<'_>, m: &View<'_>) -> Result<()> {
    let d = m.schedule;
    let label = m.label.as_str();
    let gmin = d.certificates.iter().map(|c| c.gamma).fold(f64::INFINITY, f64::min);
    // One gamma for a polytope's vertices; a range for grid designs.
    let gammas = if gmin < d.controller.gamma {
        format!("gamma {gmin:.4}-{:.4}", d.controller.gamma)
    } else {
        format!("gamma {:.4}", d.controller.gamma)
    };
    cx.page.para(&format!(
        "{label} model: {} {}, {gammas}, order {}; the scheduled loop at {} frozen speeds on the design plant: \
         worst norm {:.4} against the largest design gamma {:.4} ({}); what runs against the Tustin \
         discretisation of the interpolated controller: {:.1e} relative (L-infinity); synthesis {:.1} s.",
        d.controller.vertices.len(),
        m.designs,
        d.controller.vertices[0].order(),
        d.frozen.len(),
        d.frozen.iter().map(|f| f.certificate.norm).fold(0.0, f64::max),
        d.controller.gamma,
        if d.frozen.iter().all(|f| f.holds) {
            "every frozen loop within it"
        } else {
            "NOT every frozen loop within it"
        },
        d.discretisation_error,
        d.synthesis_s
    ));
    let rows: Vec<Vec<String>> = m
        .lti_rig
        .iter()
        .zip(&d.rig)
        .map(|(l, g)| vec![format!("{}", l.rpm), loop_cell(l), loop_cell(g)])
        .collect();
    cx.page.table(
        &format!(
            "{label} model: the rig's sampled loop (with its computation delay) at every 500 rpm, output-sensitivity \
             peak and ISO 14839-3 zone"
        ),
        &["speed (rpm)", m.lti_heading, m.scheduled_heading],
        &rows,
    );
    let cell = |w: Option<&ScheduleSweep>, j: usize| -> String {
        w.and_then(|w| w.points.get(j)).map_or("n/a".into(), |p| {
            let sse = p.sse_sum.map_or("n/a".to_string(), |v| format!("{:.0}", v * 1e12));
            if p.touchdowns > 0 || p.stop.is_some() {
                format!("{sse} ({} touchdowns)", p.touchdowns)
            } else {
                sse
            }
        })
    };
    let find = |l: &str, mass: f64| find_sweep(m.sweeps, l, mass);
    let (lt, gs) = (&m.lti, &m.scheduled);
    let n = m.sweeps.first().map_or(0, |w| w.points.len());
    let rows: Vec<Vec<String>> = (0..n)
        .map(|j| {
            let rpm = m.sweeps[0].points[j].rpm;
            vec![
                format!("{rpm}"),
                cell(find(lt, 0.0), j),
                cell(find(gs, 0.0), j),
                cell(find(lt, 1.0), j),
                cell(find(gs, 1.0), j),
            ]
        })
        .collect();
    cx.page.table(
        &format!(
            "Seed Tables 6.1 / 6.2 layout, {label} model: SSE per rotor cycle, both bearings (um^2, seed Eq. 3.3), \
             constant speeds, without and with the 1 g test mass"
        ),
        &[
            "speed (rpm)",
            "LTI, 0 g",
            &format!("{}, 0 g", m.scheduled_heading),
            "LTI, 1 g",
            &format!("{}, 1 g", m.scheduled_heading),
        ],
        &rows,
    );
    let tag = slug(label);
    let folder = cx.dir.folder(&format!("scheduling/{tag}"))?;
    let sensors: Vec<String> = cx.study.config().fe.sensors.iter().map(|x| x.name.clone()).collect();
    let names: Vec<String> = m
        .sweeps
        .iter()
        .map(|w| format!("{}, {} g", w.label, w.test_mass_g))
        .collect();
    let curves: Vec<(&str, &[rig::sweep::SpeedPoint])> = m
        .sweeps
        .iter()
        .zip(&names)
        .map(|(w, n)| (n.as_str(), w.points.as_slice()))
        .collect();
    for f in sweep_plots(&folder, &sensors, &curves)? {
        cx.dir.record(&format!("scheduling/{tag}/{f}"));
        let caption = if f == "sse.svg" {
            format!(
                "{label} model (seed Figs. 6.4 / 6.11 style): SSE per cycle versus speed, LTI and {}, without and \
                 with the 1 g test mass.",
                m.scheduled_heading
            )
        } else if f.starts_with("orbits_") {
            format!(
                "{label} model (seed Figs. 6.5-6.10 / 6.12-6.17 style): orbits at the two sensors at four speeds; the \
                 controller and test mass are named in the panel titles."
            )
        } else {
            continue;
        };
        cx.page.figure(&format!("scheduling/{tag}/{f}"), &caption);
    }
    Ok(())
}

fn ramp_section(cx: &mut StageContext<'_>, s: &SchedulingStudy) {
    let rows: Vec<Vec<String>> = s
        .ramps
        .iter()
        .map(|r| {
            vec![
                r.controller.clone(),
                format!("{}", r.test_mass_g),
                format!("{} s ({:.0} rad/s^2)", r.duration_s, r.rate_rad_s2),
                r.touchdowns.to_string(),
                format!("{:.1}", r.peak_radius_m * 1e6),
                format!("{:?}", r.zone),
                format!("{:.3}", r.rms_current_a),
                r.stopped.clone().unwrap_or_else(|| "-".into()),
            ]
        })
        .collect();
    cx.page.table(
        "Run-ups 0 -> 10 krpm on the rig (seed Ch. 1 / 6 question: does interpolation lose stability when the speed \
         changes fast?); peak, zone and current over the second half of each run (the upper half of the speed range)",
        &[
            "controller",
            "test mass (g)",
            "run-up",
            "touchdowns",
            "peak (um)",
            "ISO 14839-2 zone",
            "RMS current (A)",
            "stopped",
        ],
        &rows,
    );
    // The claim, checked: for each scheduled controller, is a faster run-up ever worse?
    let text: Vec<String> = s
        .models
        .iter()
        .map(|m| (study::scheduling_study::scheduled_label(m.model), &m.schedule))
        .chain([
            (study::scheduling_study::polytopic_label(), &s.polytopic.design),
            (study::scheduling_study::rate_bounded_label(), &s.rate_bounded.design),
            (
                study::scheduling_intelligent::scheduled_label(),
                &s.intelligent.schedule,
            ),
        ])
        .map(|(gs, schedule)| {
            let mine: Vec<_> = s.ramps.iter().filter(|r| r.controller == gs).collect();
            let lost = mine.iter().filter(|r| !r.held()).count();
            let fastest_held = mine
                .iter()
                .filter(|r| r.duration_s == study::ramps::RAMP_DURATIONS_S[2])
                .all(|r| r.held());
            let frozen_stable = schedule.rig.iter().all(|c| c.check.spectral_radius < 1.0);
            let why = if fastest_held && lost > 0 && frozen_stable {
                " The runs that touched down are the slower ones while every frozen loop is stable: the unbalance \
                 dwelling on a lightly damped loop resonance (a critical-speed crossing), not a loss of stability \
                 from the speed's rate of change."
            } else {
                ""
            };
            format!(
                "{gs}: {} of {} run-ups levitated throughout; on the fastest ({} s) {}.{why}",
                mine.len() - lost,
                mine.len(),
                study::ramps::RAMP_DURATIONS_S[2],
                if fastest_held {
                    "every run levitated, so the scheduled controller did not lose stability on the fast ramp here"
                } else {
                    "a run touched down"
                }
            )
        })
        .collect();
    cx.page.para(&text.join(" "));
}
