//! SVG plots with plotters and an embedded font (DejaVu Sans, see assets/), so no system
//! fonts are needed.

use crate::error::{ReportError, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTERED: OnceLock<bool> = OnceLock::new();

fn ensure_font() -> Result<()> {
    let ok = *REGISTERED.get_or_init(|| plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok());
    if !ok {
        return Err(ReportError::Plot {
            what: "font".into(),
            reason: "the embedded font assets/DejaVuSans.ttf could not be loaded".into(),
        });
    }
    Ok(())
}

/// One curve of a line plot.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
}

/// A panel of a figure.
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// Logarithmic x axis (frequencies; the points' x in the axis's units, > 0), ticks at
    /// the data's values.
    pub log_x: bool,
    /// y-axis label.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
}

fn plot_err<E: std::fmt::Display>(e: E) -> ReportError {
    ReportError::Plot {
        what: "SVG".into(),
        reason: e.to_string(),
    }
}

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let pts = panel.series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| {
        let d = if b > a { 0.05 * (b - a) } else { 0.5 * a.abs().max(1.0) };
        (a - d, b + d)
    };
    (pad(x0, x1), pad(y0, y1))
}

/// The corner of the panel with the fewest points in its outer third (each axis), so the
/// legend covers as little of the curves as it can.
fn legend_corner(panel: &Panel) -> SeriesLabelPosition {
    let ((x0, x1), (y0, y1)) = bounds(panel);
    let (lx0, lx1) = log_bounds(panel);
    let fx = |x: f64| {
        if panel.log_x {
            (x.max(lx0).ln() - lx0.ln()) / (lx1.ln() - lx0.ln())
        } else {
            (x - x0) / (x1 - x0)
        }
    };
    let mut counts = [0usize; 4]; // upper left, upper right, lower left, lower right
    for &(x, y) in panel.series.iter().flat_map(|s| s.points.iter()) {
        let (u, v) = (fx(x), (y - y0) / (y1 - y0));
        let (left, right, low, high) = (u < 0.35, u > 0.65, v < 0.35, v > 0.65);
        counts[0] += usize::from(left && high);
        counts[1] += usize::from(right && high);
        counts[2] += usize::from(left && low);
        counts[3] += usize::from(right && low);
    }
    let best = (0..4).min_by_key(|&i| counts[i]).unwrap_or(1);
    [
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::LowerLeft,
        SeriesLabelPosition::LowerRight,
    ][best]
        .clone()
}

/// The positive x range of a log-axis panel, padded by 5 % in ratio.
fn log_bounds(panel: &Panel) -> (f64, f64) {
    let xs = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .filter(|x| *x > 0.0 && x.is_finite());
    let (lo, hi) = xs.fold((f64::INFINITY, 0.0_f64), |(a, b), x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        return (1.0, 10.0);
    }
    if hi > lo {
        (lo / 1.05, hi * 1.05)
    } else {
        (lo / 2.0, lo * 2.0)
    }
}

/// Writes a figure of side-by-side line-plot panels to an SVG file (atomically).
pub fn line_panels_svg(path: &Path, panels: &[Panel], width: u32, height: u32) -> Result<()> {
    ensure_font()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let ((x0, x1), (y0, y1)) = bounds(panel);
            let mut builder = ChartBuilder::on(area);
            builder
                .caption(&panel.title, ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60);
            // The same drawing on a linear or a logarithmic x axis (different chart types).
            macro_rules! draw {
                ($chart:expr) => {{
                    let mut chart = $chart.map_err(plot_err)?;
                    chart
                        .configure_mesh()
                        .x_desc(&panel.x_label)
                        .y_desc(&panel.y_label)
                        .label_style(("sans-serif", 12))
                        .draw()
                        .map_err(plot_err)?;
                    for (k, s) in panel.series.iter().enumerate() {
                        let color = Palette99::pick(k).to_rgba();
                        let pts = s.points.iter().copied().filter(|(x, _)| !panel.log_x || *x > 0.0);
                        let drawn = chart
                            .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                            .map_err(plot_err)?;
                        // A series without a label (one of a family) has no legend row.
                        if !s.label.is_empty() {
                            drawn.label(s.label.clone()).legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                            });
                        }
                    }
                    if panel.series.len() > 1 {
                        chart
                            .configure_series_labels()
                            .position(legend_corner(panel))
                            .background_style(WHITE.mix(0.8))
                            .border_style(BLACK)
                            .label_font(("sans-serif", 12))
                            .draw()
                            .map_err(plot_err)?;
                    }
                }};
            }
            if panel.log_x {
                let (lo, hi) = log_bounds(panel);
                draw!(builder.build_cartesian_2d((lo..hi).log_scale(), y0..y1));
            } else {
                draw!(builder.build_cartesian_2d(x0..x1, y0..y1));
            }
        }
        root.present().map_err(plot_err)?;
    }
    crate::files::write_atomic(path, svg.as_bytes())
}

/// One orbit of a 3-D "orbit versus speed" plot: speed (rpm) and `(x, y)` points (um).
pub struct SpeedOrbit {
    /// Rotor speed (rpm).
    pub rpm: f64,
    /// Orbit points (um).
    pub points: Vec<(f64, f64)>,
}

/// Writes the seed's Figs. 3.6-3.11 kind of plot: orbits stacked along a speed axis, in 3-D
/// (speed in krpm, x and y in um), to an SVG file (atomically).
pub fn orbit_3d_svg(path: &Path, title: &str, orbits: &[SpeedOrbit], width: u32, height: u32) -> Result<()> {
    ensure_font()?;
    let lim = orbits
        .iter()
        .flat_map(|o| o.points.iter())
        .fold(1e-3f64, |m, &(x, y)| m.max(x.abs()).max(y.abs()))
        * 1.1;
    let (s0, s1) = orbits.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), o| {
        (a.min(o.rpm / 1e3), b.max(o.rpm / 1e3))
    });
    let (s0, s1) = if s0.is_finite() && s1 > s0 {
        (s0, s1)
    } else {
        (0.0, 1.0)
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(20)
            .build_cartesian_3d(s0..s1, -lim..lim, -lim..lim)
            .map_err(plot_err)?;
        chart.with_projection(|mut p| {
            p.pitch = 0.35;
            p.yaw = 0.6;
            p.scale = 0.85;
            p.into_matrix()
        });
        chart
            .configure_axes()
            .label_style(("sans-serif", 11))
            .draw()
            .map_err(plot_err)?;
        for (k, o) in orbits.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            chart
                .draw_series(LineSeries::new(
                    o.points.iter().map(|&(x, y)| (o.rpm / 1e3, x, y)),
                    color.stroke_width(1),
                ))
                .map_err(plot_err)?;
        }
        root.draw(&Text::new(
            "axes: speed (krpm), x (um), y (um)",
            (20, (height - 24) as i32),
            ("sans-serif", 12),
        ))
        .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    crate::files::write_atomic(path, svg.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A curve falling from the upper left to the lower right leaves the other two corners
    /// free; a legend goes to one of them, on linear and log axes.
    #[test]
    fn the_legend_avoids_the_curves() {
        for log_x in [false, true] {
            let pts: Vec<(f64, f64)> = (1..=100).map(|i| (10f64.powf(i as f64 / 25.0), -(i as f64))).collect();
            let pts = if log_x {
                pts
            } else {
                pts.iter().map(|&(x, y)| (x.log10(), y)).collect()
            };
            let panel = Panel {
                title: String::new(),
                x_label: String::new(),
                log_x,
                y_label: String::new(),
                series: vec![Series {
                    label: "a".into(),
                    points: pts,
                }],
            };
            let c = legend_corner(&panel);
            assert!(
                matches!(c, SeriesLabelPosition::UpperRight | SeriesLabelPosition::LowerLeft),
                "log_x {log_x}: legend in a corner the curve passes through"
            );
        }
    }
}
