//! The bounds over speed (`amb uncertainty identify --speeds --plot`; the Ch. 6 analogue of
//! the seed's Fig. 6.2): the bound surface as one curve over frequency per speed, and the
//! W_delta fitted to each speed's slice.

use crate::error::Result;
use crate::plot::{line_panels_svg, Panel, Series};
use std::path::Path;
use study::uncertainty::speeds::SpeedStudyResult;
use study::uncertainty::ErrorBound;

fn db(v: f64) -> f64 {
    20.0 * v.log10()
}

/// Writes `{form}_bound_surface.svg` and `{form}_wdelta_over_speed.svg` for both error forms
/// into `dir`; returns the file names.
pub fn speed_plots(dir: &Path, r: &SpeedStudyResult) -> Result<Vec<String>> {
    let mut files = Vec::new();
    type Pick = fn(&study::uncertainty::speeds::SpeedSlice) -> &ErrorBound;
    let forms: [(&str, Pick); 2] = [("additive", |s| &s.additive), ("multiplicative", |s| &s.multiplicative)];
    for (name, pick) in forms {
        let mut bounds = Vec::new();
        let mut weights = Vec::new();
        for s in &r.slices {
            let b = pick(s);
            let label = format!("{:.0} rpm", s.rpm);
            bounds.push(Series {
                label: label.clone(),
                points: s.freqs.iter().zip(&b.bound).map(|(f, v)| (*f, db(*v))).collect(),
            });
            let w = crate::figures::magnitude(&b.fit.weight, &s.freqs)?;
            weights.push(Series {
                label: format!("{label}, order {}", b.fit.weight.order()),
                points: s.freqs.iter().zip(w).map(|(f, v)| (*f, db(v))).collect(),
            });
        }
        for (suffix, title, series) in [
            (
                "bound_surface",
                "calibrated bound over frequency and speed (Fig. 6.2 analogue)",
                bounds,
            ),
            ("wdelta_over_speed", "W_delta fitted to each speed's slice", weights),
        ] {
            let f = format!("{name}_{suffix}.svg");
            let panel = Panel {
                title: format!("{name}: {title}"),
                x_label: "frequency (Hz)".into(),
                log_x: true,
                y_label: "dB".into(),
                series,
            };
            line_panels_svg(&dir.join(&f), &[panel], 900, 520)?;
            files.push(f);
        }
    }
    Ok(files)
}
