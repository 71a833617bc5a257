//! The seed's qualitative findings of the nominal study (Sec. 3.3), evaluated on the sweeps
//! of the virtual rig: every finding becomes a number and a verdict, none is fixed text.
//!
//! The seed's SSE (Eq. 3.3) sums the squared radial error over the `N = 60 / (rpm T)` samples
//! of one rotor cycle, so a constant orbit gives an SSE falling as 1 / speed. Where a finding
//! is about "performance at a speed", it is evaluated on both the SSE and the mean square
//! radius per sample (SSE / N), and the report says which one holds.

use rig::sweep::SpeedPoint;

/// One controller's sweep, labelled.
pub struct Swept {
    /// Label in tables and plots.
    pub label: String,
    /// Sweep points, ascending speed.
    pub points: Vec<SpeedPoint>,
}

/// Speeds the seed calls out: the actuator natural frequency and the coupled rotor's first
/// bending mode (seed Sec. 3.3).
const ACTUATOR_RPM: f64 = 2500.0;
const BENDING_RPM: f64 = 8000.0;
/// Half-width of the neighbourhood a "worse near" speed is compared with (rpm).
const NEIGHBOURHOOD_RPM: f64 = 1000.0;
/// "Near the design speed" means within this many rpm.
const NEAR_DESIGN_RPM: f64 = 1000.0;

fn mean_square(p: &SpeedPoint, dt: f64) -> Option<f64> {
    let n = 60.0 / (p.rpm * dt);
    p.sse_sum.filter(|_| p.rpm > 0.0).map(|s| s / n)
}

fn levitated(s: &Swept) -> bool {
    s.points.iter().all(|p| p.stop.is_none() && p.touchdowns == 0)
}

fn status(s: &Swept) -> String {
    if levitated(s) {
        return format!("{}: levitated throughout", s.label);
    }
    let events: usize = s
        .points
        .iter()
        .map(|p| p.touchdowns + usize::from(p.stop.is_some()))
        .sum();
    format!("{}: {events} touchdown(s) or early stop(s)", s.label)
}

/// `(rpm, value)` of the smallest value over the running speeds.
fn argmin(s: &Swept, f: impl Fn(&SpeedPoint) -> Option<f64>) -> Option<(f64, f64)> {
    s.points
        .iter()
        .filter(|p| p.rpm > 0.0)
        .filter_map(|p| f(p).map(|v| (p.rpm, v)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Value at the sweep speed nearest `rpm` and the largest value in its neighbourhood
/// (excluding that speed).
fn local(s: &Swept, rpm: f64, f: &impl Fn(&SpeedPoint) -> Option<f64>) -> Option<(f64, f64, f64)> {
    let at = s
        .points
        .iter()
        .filter(|p| p.rpm > 0.0)
        .min_by(|a, b| (a.rpm - rpm).abs().total_cmp(&(b.rpm - rpm).abs()))?;
    let v = f(at)?;
    let around = s
        .points
        .iter()
        .filter(|p| p.rpm > 0.0 && p.rpm != at.rpm && (p.rpm - at.rpm).abs() <= NEIGHBOURHOOD_RPM)
        .filter_map(f)
        .fold(f64::NAN, f64::max);
    Some((at.rpm, v, around))
}

/// Mean SSE per cycle over the running speeds (m^2); `None` when no speed has one.
pub fn mean_sse(s: &Swept) -> Option<f64> {
    let v: Vec<f64> = s
        .points
        .iter()
        .filter(|p| p.rpm > 0.0)
        .filter_map(|p| p.sse_sum)
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Per-controller table (rows) and the findings paragraph. `swept[0]` is the seed PID;
/// `nominal` names the labels of the analytic, FE and SysId controllers (in that order)
/// among `swept`, `None` where a design was not swept.
pub fn findings(swept: &[Swept], nominal: [Option<usize>; 3], design_rpm: f64, dt: f64) -> (Vec<Vec<String>>, String) {
    let ms = |p: &SpeedPoint| mean_square(p, dt);
    let sse = |p: &SpeedPoint| p.sse_sum;
    let um2 = |v: f64| format!("{:.4}", v * 1e12);
    let rows = swept
        .iter()
        .map(|s| {
            let worse = |rpm| {
                local(s, rpm, &ms).map_or("n/a".to_string(), |(at, v, around)| {
                    format!(
                        "{} at {at:.0} vs <= {} within {NEIGHBOURHOOD_RPM:.0} rpm: {}",
                        um2(v),
                        um2(around),
                        if v > around { "worse" } else { "not worse" }
                    )
                })
            };
            vec![
                s.label.clone(),
                if levitated(s) { "yes".into() } else { "NO".into() },
                mean_sse(s).map_or("n/a".into(), um2),
                argmin(s, sse).map_or("n/a".into(), |(r, _)| format!("{r:.0}")),
                argmin(s, ms).map_or("n/a".into(), |(r, _)| format!("{r:.0}")),
                worse(ACTUATOR_RPM),
                worse(BENDING_RPM),
            ]
        })
        .collect();
    let mut text = Vec::new();
    let all = swept.iter().all(levitated);
    text.push(format!(
        "\"Stable at all speeds\": {} in the nonlinear sweeps 0-10 krpm ({}).",
        if all { "holds" } else { "does NOT hold" },
        swept.iter().map(status).collect::<Vec<_>>().join("; ")
    ));
    let hinf: Vec<&Swept> = nominal.iter().flatten().map(|&i| &swept[i]).collect();
    let near = |f: &dyn Fn(&SpeedPoint) -> Option<f64>| {
        hinf.iter()
            .filter(|s| argmin(s, f).is_some_and(|(r, _)| (r - design_rpm).abs() <= NEAR_DESIGN_RPM))
            .count()
    };
    text.push(format!(
        "\"Best near the design speed ({design_rpm:.0} rpm)\": the smallest SSE lies within {NEAR_DESIGN_RPM:.0} rpm of it for {} of the {} H-infinity controllers, the smallest mean square radius per sample (SSE / N) for {} (speeds in the table).",
        near(&sse),
        hinf.len(),
        near(&ms)
    ));
    let worse_at = |rpm| {
        hinf.iter()
            .filter(|s| local(s, rpm, &ms).is_some_and(|(_, v, around)| v > around))
            .count()
    };
    text.push(format!(
        "\"Worse near {ACTUATOR_RPM:.0} rpm (actuator frequency) and {BENDING_RPM:.0} rpm (first bending mode)\": the mean square radius there is a local maximum (above every other speed within {NEIGHBOURHOOD_RPM:.0} rpm) for {} and {} of the {} H-infinity controllers.",
        worse_at(ACTUATOR_RPM),
        worse_at(BENDING_RPM),
        hinf.len()
    ));
    let mean = |i: Option<usize>| i.and_then(|i| mean_sse(&swept[i]));
    text.push(match (mean(nominal[0]), mean(nominal[1]), mean(nominal[2])) {
        (Some(a), fe, id) => {
            let verdict = |v: Option<f64>, name: &str| v.map_or(format!("{name} not swept"), |v| format!("{name} {} ({} vs {} um^2, {:+.1} %)", if v < a { "better" } else { "NOT better" }, um2(v), um2(a), 100.0 * (v / a - 1.0)));
            format!("\"FE- and SysId-based controllers track better than the analytic one\" (mean SSE over the running speeds): {}; {}.", verdict(fe, "FE"), verdict(id, "SysId"))
        }
        _ => "\"FE/SysId better than analytic\": the analytic controller was not swept, so this cannot be evaluated.".to_string(),
    });
    (rows, text.join(" "))
}

/// Header of the findings table.
pub const FINDINGS_HEADER: [&str; 7] = [
    "controller",
    "levitated 0-10 krpm",
    "mean SSE (um^2)",
    "speed of min SSE (rpm)",
    "speed of min SSE/N (rpm)",
    "SSE/N near 2.5 krpm (um^2)",
    "SSE/N near 8 krpm (um^2)",
];

#[cfg(test)]
mod tests {
    use super::*;
    use rig::metrics::IsoZone;

    fn point(rpm: f64, sse: f64) -> SpeedPoint {
        SpeedPoint {
            rpm,
            sse_per_bearing: None,
            sse_sum: (rpm > 0.0).then_some(sse),
            peak_radius_m: 0.0,
            zone: IsoZone::A,
            rms_current_a: 0.0,
            touchdowns: 0,
            stop: None,
            orbit: Vec::new(),
        }
    }

    fn swept(label: &str, sse: impl Fn(f64) -> f64) -> Swept {
        Swept {
            label: label.into(),
            points: (0..=20).map(|k| 500.0 * k as f64).map(|r| point(r, sse(r))).collect(),
        }
    }

    #[test]
    fn findings_follow_the_numbers() {
        // PID flat; "analytic" has its minimum at 6 krpm and a peak at 8 krpm; "FE" is half
        // of it everywhere (better), "SysId" twice (worse).
        let base = |r: f64| 1e-9 * (1.0 + ((r - 6000.0) / 4000.0).powi(2) + if r == 8000.0 { 3.0 } else { 0.0 });
        let all = vec![
            swept("PID", |_| 1e-9),
            swept("analytic", base),
            swept("FE", move |r| 0.5 * base(r)),
            swept("SysId", move |r| 2.0 * base(r)),
        ];
        let (rows, text) = findings(&all, [Some(1), Some(2), Some(3)], 6000.0, 1e-4);
        assert_eq!(rows.len(), 4);
        assert_eq!(rows[1][3], "6000", "speed of min SSE: {:?}", rows[1]);
        assert!(rows[1][6].ends_with(": worse"), "8 krpm peak in SSE/N: {:?}", rows[1]);
        assert!(text.contains("\"Stable at all speeds\": holds"), "{text}");
        assert!(
            text.contains("smallest SSE lies within 1000 rpm of it for 3 of the 3"),
            "{text}"
        );
        assert!(
            text.contains("FE better") && text.contains("SysId NOT better"),
            "{text}"
        );
        assert!((mean_sse(&all[2]).unwrap() / mean_sse(&all[1]).unwrap() - 0.5).abs() < 1e-12);
        // A touchdown anywhere breaks "stable at all speeds".
        let mut bad = all;
        bad[3].points[4].touchdowns = 1;
        let (rows, text) = findings(&bad, [Some(1), Some(2), Some(3)], 6000.0, 1e-4);
        assert_eq!(rows[3][1], "NO");
        assert!(
            text.contains("does NOT hold") && text.contains("SysId: 1 touchdown(s)"),
            "{text}"
        );
    }
}
