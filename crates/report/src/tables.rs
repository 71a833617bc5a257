//! Text formatting shared by the stages and the commands: matrices, transfer functions,
//! sweep tables.

use rig::sweep::SpeedPoint;

/// A matrix as aligned text rows.
pub fn matrix_text(m: &lti::Mat<f64>) -> String {
    let mut s = String::new();
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            s += &format!("{:>13.5e}", m[(i, j)]);
        }
        s.push('\n');
    }
    s
}

/// `(n1 s + n0) / (d1 s + d0)` with four significant digits.
pub fn tf_text(w: &synthesis::mixsyn::Weight) -> String {
    let poly = |c: &[f64]| {
        let n = c.len();
        c.iter()
            .enumerate()
            .map(|(i, v)| match n - 1 - i {
                0 => format!("{v:.4e}"),
                1 => format!("{v:.4e} s"),
                p => format!("{v:.4e} s^{p}"),
            })
            .collect::<Vec<_>>()
            .join(" + ")
    };
    format!("({}) / ({})", poly(&w.num), poly(&w.den))
}

/// Header of [`sweep_table`].
pub const SWEEP_HEADER: [&str; 8] = [
    "speed (rpm)",
    "SSE A (um^2)",
    "SSE B (um^2)",
    "SSE sum (um^2)",
    "peak (um)",
    "ISO zone",
    "RMS current (A)",
    "touchdowns",
];

/// A sweep as table rows (the seed's Table 3.1 layout, plus zone, current and touchdowns).
pub fn sweep_table(points: &[SpeedPoint]) -> Vec<Vec<String>> {
    let fmt = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{:.4}", x * 1e12));
    points
        .iter()
        .map(|p| {
            let per = p.sse_per_bearing.clone().unwrap_or_default();
            vec![
                format!("{}", p.rpm),
                fmt(per.first().copied()),
                fmt(per.get(1).copied()),
                fmt(p.sse_sum),
                format!("{:.2}", p.peak_radius_m * 1e6),
                format!("{:?}", p.zone),
                format!("{:.4}", p.rms_current_a),
                match &p.stop {
                    Some(s) => format!("{} (stopped: {s})", p.touchdowns),
                    None => p.touchdowns.to_string(),
                },
            ]
        })
        .collect()
}

/// Numbers joined by " / " with one decimal.
pub fn list_1(v: &[f64]) -> String {
    v.iter().map(|f| format!("{f:.1}")).collect::<Vec<_>>().join(" / ")
}
