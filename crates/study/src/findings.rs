//! The seed's qualitative findings of the nominal study (Sec. 3.3), evaluated on the sweeps
//! of the virtual rig: each finding is a claim, a measured value and a verdict, none is
//! fixed text.
//!
//! The seed's SSE (Eq. 3.3) sums the squared radial error over the `N = 60 / (rpm T)` samples
//! of one rotor cycle, so a constant orbit gives an SSE falling as 1 / speed. Where a finding
//! is about "performance at a speed", it is evaluated on both the SSE and the mean square
//! radius per sample (SSE / N).

use crate::design::DesignModel;
use rig::sweep::SpeedPoint;
use serde::Serialize;

/// What was swept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Controller {
    /// The seed's PID.
    SeedPid,
    /// A nominal H-infinity controller on a design model.
    Nominal(DesignModel),
    /// The diagnostic design on the rig's own model.
    Diagnostic,
}

/// One controller's sweep.
#[derive(Debug, Clone)]
pub struct Swept {
    /// Which controller.
    pub controller: Controller,
    /// Label in tables and plots.
    pub label: String,
    /// Sweep points, ascending speed.
    pub points: Vec<SpeedPoint>,
}

/// Speeds the seed calls out: the actuator natural frequency and the coupled rotor's first
/// bending mode (seed Sec. 3.3).
pub const ACTUATOR_RPM: f64 = 2500.0;
/// The first bending mode of the coupled rotor (seed Sec. 3.3), rpm.
pub const BENDING_RPM: f64 = 8000.0;
/// Half-width of the neighbourhood a "worse near" speed is compared with (rpm).
pub const NEIGHBOURHOOD_RPM: f64 = 1000.0;
/// "Near the design speed" means within this many rpm.
pub const NEAR_DESIGN_RPM: f64 = 1000.0;

/// A verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Verdict {
    /// The claim holds for every controller it is about.
    Holds,
    /// It holds for some: `holds` of `of`.
    Partly {
        /// For how many it holds.
        holds: usize,
        /// Of how many.
        of: usize,
    },
    /// It holds for none.
    DoesNotHold,
    /// What it needs was not measured.
    NotEvaluated,
}

impl Verdict {
    /// The verdict of a claim that holds for `holds` of `of` controllers.
    pub fn count(holds: usize, of: usize) -> Self {
        match (holds, of) {
            (_, 0) => Verdict::NotEvaluated,
            (h, o) if h == o => Verdict::Holds,
            (0, _) => Verdict::DoesNotHold,
            (h, o) => Verdict::Partly { holds: h, of: o },
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Verdict::Holds => write!(f, "holds"),
            Verdict::Partly { holds, of } => write!(f, "holds for {holds} of {of}"),
            Verdict::DoesNotHold => write!(f, "does NOT hold"),
            Verdict::NotEvaluated => write!(f, "not evaluated"),
        }
    }
}

/// A claim of the seed, what was measured, and the verdict.
#[derive(Debug, Clone, Serialize)]
pub struct Finding {
    /// The seed's claim.
    pub claim: String,
    /// What was measured, in words and numbers.
    pub measured: String,
    /// The verdict.
    pub verdict: Verdict,
}

/// The value at a speed the seed calls out against its neighbourhood.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Local {
    /// The sweep speed nearest the called-out speed (rpm).
    pub at_rpm: f64,
    /// SSE / N there (m^2).
    pub value: f64,
    /// Largest SSE / N at the other speeds within [`NEIGHBOURHOOD_RPM`] (m^2).
    pub around: f64,
}

impl Local {
    /// A local maximum: above every other speed of its neighbourhood.
    pub fn is_worse(&self) -> bool {
        self.value > self.around
    }
}

/// Per-controller values of the findings.
#[derive(Debug, Clone, Serialize)]
pub struct ControllerFindings {
    /// Which controller.
    pub controller: Controller,
    /// Its label.
    pub label: String,
    /// No touchdown and no early stop at any speed.
    pub levitated: bool,
    /// Mean SSE per cycle over the running speeds (m^2).
    pub mean_sse_m2: Option<f64>,
    /// Speed of the smallest SSE (rpm).
    pub min_sse_rpm: Option<f64>,
    /// Speed of the smallest SSE / N (rpm).
    pub min_mean_square_rpm: Option<f64>,
    /// SSE / N near the actuator frequency.
    pub near_actuator: Option<Local>,
    /// SSE / N near the first bending mode.
    pub near_bending: Option<Local>,
}

/// Everything the findings evaluation produces.
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    /// One row per swept controller.
    pub controllers: Vec<ControllerFindings>,
    /// The seed's claims.
    pub findings: Vec<Finding>,
}

fn mean_square(p: &SpeedPoint, dt: f64) -> Option<f64> {
    let n = 60.0 / (p.rpm * dt);
    p.sse_sum.filter(|_| p.rpm > 0.0).map(|s| s / n)
}

fn levitated(s: &Swept) -> bool {
    s.points.iter().all(|p| p.stop.is_none() && p.touchdowns == 0)
}

/// `(rpm, value)` of the smallest value over the running speeds.
fn argmin(s: &Swept, f: impl Fn(&SpeedPoint) -> Option<f64>) -> Option<(f64, f64)> {
    s.points
        .iter()
        .filter(|p| p.rpm > 0.0)
        .filter_map(|p| f(p).map(|v| (p.rpm, v)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

fn local(s: &Swept, rpm: f64, dt: f64) -> Option<Local> {
    let at = s
        .points
        .iter()
        .filter(|p| p.rpm > 0.0)
        .min_by(|a, b| (a.rpm - rpm).abs().total_cmp(&(b.rpm - rpm).abs()))?;
    let value = mean_square(at, dt)?;
    let around = s
        .points
        .iter()
        .filter(|p| p.rpm > 0.0 && p.rpm != at.rpm && (p.rpm - at.rpm).abs() <= NEIGHBOURHOOD_RPM)
        .filter_map(|p| mean_square(p, dt))
        .fold(f64::NAN, f64::max);
    Some(Local {
        at_rpm: at.rpm,
        value,
        around,
    })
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

fn um2(v: f64) -> String {
    format!("{:.4}", v * 1e12)
}

/// Evaluates the seed's Sec. 3.3 findings on the sweeps (`dt`: the sample time).
pub fn evaluate(swept: &[Swept], design_rpm: f64, dt: f64) -> Findings {
    let controllers: Vec<ControllerFindings> = swept
        .iter()
        .map(|s| ControllerFindings {
            controller: s.controller,
            label: s.label.clone(),
            levitated: levitated(s),
            mean_sse_m2: mean_sse(s),
            min_sse_rpm: argmin(s, |p| p.sse_sum).map(|m| m.0),
            min_mean_square_rpm: argmin(s, |p| mean_square(p, dt)).map(|m| m.0),
            near_actuator: local(s, ACTUATOR_RPM, dt),
            near_bending: local(s, BENDING_RPM, dt),
        })
        .collect();
    let nominal: Vec<&ControllerFindings> = controllers
        .iter()
        .filter(|c| matches!(c.controller, Controller::Nominal(_)))
        .collect();
    let mut findings = Vec::new();
    let stable = controllers.iter().filter(|c| c.levitated).count();
    let status: Vec<String> = swept
        .iter()
        .map(|s| {
            let events: usize = s
                .points
                .iter()
                .map(|p| p.touchdowns + usize::from(p.stop.is_some()))
                .sum();
            if events == 0 {
                format!("{}: levitated throughout", s.label)
            } else {
                format!("{}: {events} touchdown(s) or early stop(s)", s.label)
            }
        })
        .collect();
    findings.push(Finding {
        claim: "Stable at all speeds".into(),
        measured: format!("in the nonlinear sweeps 0-10 krpm: {}", status.join("; ")),
        verdict: if stable == controllers.len() {
            Verdict::Holds
        } else {
            Verdict::DoesNotHold
        },
    });
    let near = |speed: &dyn Fn(&ControllerFindings) -> Option<f64>| {
        nominal
            .iter()
            .filter(|c| speed(c).is_some_and(|r| (r - design_rpm).abs() <= NEAR_DESIGN_RPM))
            .count()
    };
    let (near_sse, near_ms) = (near(&|c| c.min_sse_rpm), near(&|c| c.min_mean_square_rpm));
    findings.push(Finding {
        claim: format!("Best near the design speed ({design_rpm:.0} rpm)"),
        measured: format!(
            "the smallest SSE lies within {NEAR_DESIGN_RPM:.0} rpm of it for {near_sse} of the {} H-infinity \
             controllers, the smallest mean square radius per sample (SSE / N) for {near_ms}",
            nominal.len()
        ),
        verdict: Verdict::count(near_sse.max(near_ms), nominal.len()),
    });
    for (claim, rpm, pick) in [
        (
            "Worse near the actuator frequency",
            ACTUATOR_RPM,
            (|c: &ControllerFindings| c.near_actuator) as fn(&ControllerFindings) -> Option<Local>,
        ),
        (
            "Worse near the first bending mode",
            BENDING_RPM,
            |c: &ControllerFindings| c.near_bending,
        ),
    ] {
        let worse = nominal.iter().filter(|c| pick(c).is_some_and(|l| l.is_worse())).count();
        findings.push(Finding {
            claim: format!("{claim} ({rpm:.0} rpm)"),
            measured: format!(
                "the mean square radius there is a local maximum (above every other speed within \
                 {NEIGHBOURHOOD_RPM:.0} rpm) for {worse} of the {} H-infinity controllers",
                nominal.len()
            ),
            verdict: Verdict::count(worse, nominal.len()),
        });
    }
    let mean_of = |m: DesignModel| {
        controllers
            .iter()
            .find(|c| c.controller == Controller::Nominal(m))
            .and_then(|c| c.mean_sse_m2)
    };
    findings.push(match mean_of(DesignModel::Analytic) {
        Some(a) => {
            let mut better = 0;
            let mut parts = Vec::new();
            for m in [DesignModel::Fe, DesignModel::SysId] {
                match mean_of(m) {
                    Some(v) => {
                        better += usize::from(v < a);
                        parts.push(format!(
                            "{} {} ({} vs {} um^2, {:+.1} %)",
                            m.label(),
                            if v < a { "better" } else { "NOT better" },
                            um2(v),
                            um2(a),
                            100.0 * (v / a - 1.0)
                        ));
                    }
                    None => parts.push(format!("{} not swept", m.label())),
                }
            }
            Finding {
                claim: "FE- and SysId-based controllers track better than the analytic one".into(),
                measured: format!("mean SSE over the running speeds: {}", parts.join("; ")),
                verdict: Verdict::count(better, 2),
            }
        }
        None => Finding {
            claim: "FE- and SysId-based controllers track better than the analytic one".into(),
            measured: "the analytic controller was not swept".into(),
            verdict: Verdict::NotEvaluated,
        },
    });
    Findings { controllers, findings }
}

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

    fn swept(controller: Controller, sse: impl Fn(f64) -> f64) -> Swept {
        Swept {
            controller,
            label: format!("{controller:?}"),
            points: (0..=20).map(|k| 500.0 * k as f64).map(|r| point(r, sse(r))).collect(),
        }
    }

    #[test]
    fn findings_follow_the_numbers() {
        // PID flat; "analytic" has its minimum at 6 krpm and a peak at 8 krpm; "FE" is half
        // of it everywhere (better), "SysId" twice (worse).
        let base = |r: f64| 1e-9 * (1.0 + ((r - 6000.0) / 4000.0).powi(2) + if r == 8000.0 { 3.0 } else { 0.0 });
        let all = vec![
            swept(Controller::SeedPid, |_| 1e-9),
            swept(Controller::Nominal(DesignModel::Analytic), base),
            swept(Controller::Nominal(DesignModel::Fe), move |r| 0.5 * base(r)),
            swept(Controller::Nominal(DesignModel::SysId), move |r| 2.0 * base(r)),
        ];
        let f = evaluate(&all, 6000.0, 1e-4);
        assert_eq!(f.controllers.len(), 4);
        assert_eq!(f.controllers[1].min_sse_rpm, Some(6000.0));
        assert!(
            f.controllers[1].near_bending.unwrap().is_worse(),
            "8 krpm peak in SSE/N"
        );
        assert_eq!(f.findings[0].verdict, Verdict::Holds, "{:?}", f.findings[0]);
        assert_eq!(f.findings[1].verdict, Verdict::Holds, "{:?}", f.findings[1]);
        assert_eq!(
            f.findings[3].verdict,
            Verdict::Holds,
            "bending peak for all three: {:?}",
            f.findings[3]
        );
        assert_eq!(
            f.findings[4].verdict,
            Verdict::Partly { holds: 1, of: 2 },
            "{:?}",
            f.findings[4]
        );
        assert!(f.findings[4].measured.contains("FE better") && f.findings[4].measured.contains("SysId NOT better"));
        assert!((mean_sse(&all[2]).unwrap() / mean_sse(&all[1]).unwrap() - 0.5).abs() < 1e-12);
        // A touchdown anywhere breaks "stable at all speeds".
        let mut bad = all;
        bad[3].points[4].touchdowns = 1;
        let f = evaluate(&bad, 6000.0, 1e-4);
        assert!(!f.controllers[3].levitated);
        assert_eq!(f.findings[0].verdict, Verdict::DoesNotHold);
        assert!(
            f.findings[0].measured.contains("1 touchdown(s)"),
            "{}",
            f.findings[0].measured
        );
    }
}
