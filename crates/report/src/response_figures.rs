//! Plots of the forced responses (`amb unbalance --plot`, `amb freq-response --plot`): Bode
//! (amplitude and phase against speed or frequency) and polar (the complex amplitude).

use crate::error::Result;
use crate::plot::{line_panels_svg, Panel, Series};
use rotor::response::UnbalanceResponse;
use std::path::Path;

fn amp_phase(z: &[[f64; 2]]) -> (Vec<f64>, Vec<f64>) {
    z.iter()
        .map(|v| (v[0].hypot(v[1]), v[1].atan2(v[0]).to_degrees()))
        .unzip()
}

/// `bode.svg` (amplitude in um and phase in degrees against speed in rpm) and `polar.svg`
/// (the complex amplitude, um) of an unbalance response, in `dir`; returns the file names.
pub fn unbalance_svgs(dir: &Path, r: &UnbalanceResponse) -> Result<Vec<String>> {
    let rpm: Vec<f64> = r.speeds_rad_s.iter().map(|w| w * 30.0 / std::f64::consts::PI).collect();
    let (mut amp, mut phase, mut polar) = (Vec::new(), Vec::new(), Vec::new());
    for (k, node) in r.nodes.iter().enumerate() {
        for (d, z) in [("x", &r.x[k]), ("y", &r.y[k])] {
            let label = format!("node {node} {d}");
            let (a, p) = amp_phase(z);
            amp.push(Series {
                label: label.clone(),
                points: rpm.iter().zip(&a).map(|(s, v)| (*s, v * 1e6)).collect(),
            });
            phase.push(Series {
                label: label.clone(),
                points: rpm.iter().zip(&p).map(|(s, v)| (*s, *v)).collect(),
            });
            polar.push(Series {
                label,
                points: z.iter().map(|v| (v[0] * 1e6, v[1] * 1e6)).collect(),
            });
        }
    }
    let panel = |title: &str, x: &str, y: &str, series| Panel {
        title: title.into(),
        x_label: x.into(),
        log_x: false,
        y_label: y.into(),
        series,
    };
    line_panels_svg(
        &dir.join("bode.svg"),
        &[
            panel("unbalance response: amplitude", "speed (rpm)", "amplitude (um)", amp),
            panel("unbalance response: phase", "speed (rpm)", "phase (deg)", phase),
        ],
        1200,
        450,
    )?;
    line_panels_svg(
        &dir.join("polar.svg"),
        &[panel("unbalance response: polar plot", "Re (um)", "Im (um)", polar)],
        600,
        600,
    )?;
    Ok(vec!["bode.svg".into(), "polar.svg".into()])
}

/// A Bode plot (amplitude in m/N, phase in degrees against frequency in Hz) of a frequency
/// response.
pub fn frequency_response_svg(path: &Path, freqs_hz: &[f64], h: &[[f64; 2]], label: &str) -> Result<()> {
    let (a, p) = amp_phase(h);
    let s = |v: &[f64]| Series {
        label: label.into(),
        points: freqs_hz.iter().zip(v).map(|(f, v)| (*f, *v)).collect(),
    };
    line_panels_svg(
        path,
        &[
            Panel {
                title: "frequency response: amplitude".into(),
                x_label: "frequency (Hz)".into(),
                log_x: true,
                y_label: "log10 amplitude (m/N)".into(),
                series: vec![s(&a.iter().map(|v| v.max(1e-300).log10()).collect::<Vec<_>>())],
            },
            Panel {
                title: "frequency response: phase".into(),
                x_label: "frequency (Hz)".into(),
                log_x: true,
                y_label: "phase (deg)".into(),
                series: vec![s(&p)],
            },
        ],
        1200,
        450,
    )
}
