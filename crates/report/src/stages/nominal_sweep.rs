//! The nominal stage's rig sweeps (seed Table 3.1 layout): the sweep table per controller,
//! SSE per rotor cycle (seed Eq. 3.3) per speed and controller, and the orbit plots.

use super::nominal::um2;
use crate::error::Result;
use crate::figures::sweep_plots;
use crate::stage::StageContext;
use crate::tables::{sweep_table, SWEEP_HEADER};
use study::experiments::sweep_rows;
use study::findings::Controller;
use study::nominal_study::NominalStudy;

pub(super) fn sweep_section(cx: &mut StageContext<'_>, s: &NominalStudy) -> Result<()> {
    for sw in s.sweeps.iter().filter(|w| w.controller != Controller::SeedPid) {
        cx.page.table(
            &format!("{} swept 0-10 krpm (Table 3.1 layout)", sw.label),
            &SWEEP_HEADER,
            &sweep_table(&sw.points),
        );
        let slug = match sw.controller {
            Controller::Nominal(m) => m.label().to_ascii_lowercase(),
            _ => "rig_model__diagnostic_".into(),
        };
        cx.dir.write(
            &format!("nominal/sweep_{slug}.json"),
            serde_json::to_string_pretty(&sweep_rows(&sw.points))?.as_bytes(),
        )?;
    }
    let header: Vec<&str> = std::iter::once("speed (rpm)")
        .chain(s.sweeps.iter().map(|w| w.label.as_str()))
        .collect();
    let speeds: Vec<f64> = s
        .sweeps
        .first()
        .map(|w| w.points.iter().map(|p| p.rpm).collect())
        .unwrap_or_default();
    let table: Vec<Vec<String>> = speeds
        .iter()
        .enumerate()
        .map(|(j, rpm)| {
            std::iter::once(format!("{rpm}"))
                .chain(s.sweeps.iter().map(|w| um2(w.points.get(j).and_then(|p| p.sse_sum))))
                .collect()
        })
        .collect();
    cx.page.table(
        "Table 3.1: SSE per rotor cycle, both bearings (um^2, seed Eq. 3.3), per speed and controller, on the \
            virtual rig",
        &header,
        &table,
    );
    let folder = cx.dir.folder("nominal")?;
    let sensors: Vec<String> = cx.study.config().fe.sensors.iter().map(|x| x.name.clone()).collect();
    let curves: Vec<(&str, &[rig::sweep::SpeedPoint])> = s
        .sweeps
        .iter()
        .map(|w| (w.label.as_str(), w.points.as_slice()))
        .collect();
    let plots = sweep_plots(&folder, &sensors, &curves)?;
    cx.page.figure(
        "nominal/sse.svg",
        "Seed Fig. 3.5: SSE per cycle versus speed, the seed PID and the H-infinity controllers that are stable on the \
         rig at every test speed.",
    );
    for f in &plots {
        cx.dir.record(&format!("nominal/{f}"));
        if f.starts_with("orbits_") {
            cx.page.figure(
                &format!("nominal/{f}"),
                "Orbits at the two sensors at four speeds (seed Figs. 3.6-3.11); the controller is named in the panel \
                 titles.",
            );
        }
    }
    let at = &s.speeds;
    let rows: Vec<Vec<String>> = s
        .findings
        .controllers
        .iter()
        .map(|c| {
            let ext = |e: Option<study::findings::Extremum>| {
                e.map_or("none".to_string(), |e| {
                    format!("{:.0} rpm ({} um^2)", e.rpm, um2(Some(e.value)))
                })
            };
            vec![
                c.label.clone(),
                if c.levitated { "yes" } else { "NO" }.to_string(),
                um2(c.mean_sse_m2),
                c.min_sse_rpm.map_or("n/a".into(), |r| format!("{r:.0}")),
                ext(c.best_near_design),
                ext(c.worse_near_actuator),
                ext(c.worse_near_bending),
            ]
        })
        .collect();
    let h_design = format!("local min of SSE/N within 1 krpm of {:.0} rpm", at.design_rpm);
    let h_act = format!(
        "local max of SSE/N within 0.5 krpm of {:.0} rpm (actuator frequency)",
        at.actuator_rpm
    );
    let h_bend = format!(
        "local max of SSE/N within 0.5 krpm of {:.0} rpm (first bending)",
        at.bending_rpm
    );
    cx.page.table(
        "The seed's findings (Sec. 3.3) evaluated on the sweeps; SSE/N is the mean square radius per sample; the \
         speeds are the rig's own (actuator frequency = its lowest unstable pole, first bending = the lowest \
         critical speed of its first bending mode on the PID-equivalent bearings)",
        &[
            "controller",
            "levitated 0-10 krpm",
            "mean SSE (um^2)",
            "speed of min SSE (rpm)",
            &h_design,
            &h_act,
            &h_bend,
        ],
        &rows,
    );
    cx.page.para(&format!(
        "The rig's first-bending critical speed lies at {:.0} rpm against the seed's 8.0 krpm: the calibrated rotor's \
         first bending pair sits at the seed's 106.7 Hz (6.4 krpm as a frequency) at the design speed, and its \
         forward and backward whirl cross 1x where their frequency equals the speed; the seed's 8 krpm would need \
         a bending frequency of 133 Hz or a much stronger gyroscopic stiffening than a 9.4 mm shaft with two small \
         disks has. Its actuator frequency ({:.1} Hz) is {:.0} rpm as a speed (the seed: about 53 Hz, 3.0 krpm).",
        at.bending_rpm,
        at.actuator_rpm / 60.0,
        at.actuator_rpm
    ));
    let text: Vec<String> = s
        .findings
        .findings
        .iter()
        .map(|f| format!("\"{}\": {} ({}).", f.claim, f.verdict, f.measured))
        .collect();
    cx.page.para(&format!("Findings against the seed: {}", text.join(" ")));
    Ok(())
}
