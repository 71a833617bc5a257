//! The intelligent stage's rig sweeps (seed Tables 5.1-5.3): SSE, zones and touchdowns per
//! speed, with and without the 1 g test mass.

use crate::error::Result;
use crate::figures::sweep_plots;
use crate::stage::StageContext;
use study::findings::Controller;
use study::intelligent_study::{IntelligentStudy, TEST_MASS_G};

pub(super) fn sweep_section(cx: &mut StageContext<'_>, s: &IntelligentStudy, mass: bool) -> Result<()> {
    let sweeps = if mass { &s.mass_sweeps } else { &s.sweeps };
    let speeds: Vec<f64> = sweeps
        .first()
        .map_or(Vec::new(), |w| w.points.iter().map(|p| p.rpm).collect());
    let mut header: Vec<String> = vec!["speed (rpm)".into()];
    header.extend(sweeps.iter().map(|w| w.label.clone()));
    let change = |c: Controller| match c {
        Controller::Intelligent(m) => s.sweep(Controller::Nominal(m), mass),
        _ => None,
    };
    for w in sweeps.iter().filter(|w| change(w.controller).is_some()) {
        header.push(format!("{}: change vs nominal", w.label));
    }
    let rows: Vec<Vec<String>> = speeds
        .iter()
        .enumerate()
        .map(|(j, rpm)| {
            let mut row = vec![format!("{rpm}")];
            for w in sweeps {
                row.push(w.points.get(j).map_or("-".into(), |p| point_cell(p, mass)));
            }
            for w in sweeps {
                if let Some(n) = change(w.controller) {
                    let pct = w
                        .points
                        .get(j)
                        .and_then(|p| p.sse_sum)
                        .zip(n.points.get(j).and_then(|p| p.sse_sum));
                    row.push(pct.map_or("n/a".into(), |(i, n)| format!("{:+.1}%", 100.0 * (i - n) / n)));
                }
            }
            row
        })
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let (caption, folder) = if mass {
        (
            format!(
                "Seed Tables 5.2-5.3 on the rig: with the {TEST_MASS_G} g test mass on the balancing disk (20 mm \
                 radius): SSE per cycle (um^2) / peak radius (um) / ISO 14839-2 zone / touchdowns per speed"
            ),
            "intelligent/mass",
        )
    } else {
        (
            "Seed Table 5.1 on the rig: SSE per rotor cycle, both bearings (um^2, seed Eq. 3.3) / ISO 14839-2 zone / \
             RMS control current, and the intelligent controller's change in SSE against the nominal one on the same \
             model"
                .to_string(),
            "intelligent/sweep",
        )
    };
    cx.page.table(&caption, &header, &rows);
    let dir = cx.dir.folder(folder)?;
    let sensors: Vec<String> = cx.study.config().fe.sensors.iter().map(|x| x.name.clone()).collect();
    let curves: Vec<(&str, &[rig::sweep::SpeedPoint])> =
        sweeps.iter().map(|w| (w.label.as_str(), w.points.as_slice())).collect();
    for f in sweep_plots(&dir, &sensors, &curves)? {
        cx.dir.record(&format!("{folder}/{f}"));
        if f == "sse.svg" {
            cx.page.figure(
                &format!("{folder}/{f}"),
                if mass {
                    "SSE per cycle versus speed with the 1 g test mass (seed Figs. 5.10-5.22)."
                } else {
                    "SSE per cycle versus speed: PID, nominal and intelligent controllers (seed Fig. 5.2)."
                },
            );
        } else if f.starts_with("orbits_") && f.contains("intelligent") {
            cx.page.figure(
                &format!("{folder}/{f}"),
                "Orbits at the two sensors at four speeds (seed Figs. 5.3-5.8, 5.17-5.22); the controller is named in \
                 the panel titles.",
            );
        }
    }
    Ok(())
}

fn point_cell(p: &rig::sweep::SpeedPoint, mass: bool) -> String {
    let sse = p.sse_sum.map_or("n/a".into(), |v| format!("{:.4}", v * 1e12));
    let stop = p.stop.as_ref().map_or(String::new(), |s| format!(" (stopped: {s})"));
    if mass {
        format!(
            "{sse} / {:.1} / {:?} / {}{stop}",
            p.peak_radius_m * 1e6,
            p.zone,
            p.touchdowns
        )
    } else {
        format!("{sse} / {:?} / {:.3} A{stop}", p.zone, p.rms_current_a)
    }
}
