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
    /// An intelligent (CIN-weighted) H-infinity controller on a design model (seed Ch. 5).
    Intelligent(DesignModel),
    /// The robust-first intelligent controller (performance weight scaled down until the
    /// small-gain condition holds, `crate::intelligent::robust_first`).
    RobustIntelligent(DesignModel),
    /// The intelligent controller whose W_delta is fitted to the location-scale bound
    /// (`crate::uncertainty::location_scale`) instead of the CIN.
    LocationScaleIntelligent(DesignModel),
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

/// The speeds the seed's findings are about, computed from the rig (not fixed numbers).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpeedsOfInterest {
    /// The design speed (rpm); seed: 6 krpm.
    pub design_rpm: f64,
    /// The rig's actuator frequency as a speed (rpm): its lowest unstable pole; seed: about
    /// 2.5-3 krpm (Sec. 2.5, 3.3).
    pub actuator_rpm: f64,
    /// The rig's first-bending critical speed (rpm); seed: 8 krpm (Sec. 3.3).
    pub bending_rpm: f64,
}

/// "Near the design speed": a local minimum within this many rpm of it.
pub const NEAR_DESIGN_RPM: f64 = 1000.0;
/// "Near" the actuator frequency or the bending critical speed: a local maximum within this
/// many rpm of it.
pub const NEAR_RPM: f64 = 500.0;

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

/// A local extremum of SSE / N (mean square radius per sample) over the sweep speeds: a
/// speed whose value is below (minimum) or above (maximum) both neighbouring speeds'.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Extremum {
    /// Its speed (rpm).
    pub rpm: f64,
    /// SSE / N there (m^2).
    pub value: f64,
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
    /// The local minimum of SSE / N nearest the design speed, within [`NEAR_DESIGN_RPM`].
    pub best_near_design: Option<Extremum>,
    /// The local maximum of SSE / N within [`NEAR_RPM`] of the actuator frequency.
    pub worse_near_actuator: Option<Extremum>,
    /// The local maximum of SSE / N within [`NEAR_RPM`] of the first-bending critical speed.
    pub worse_near_bending: Option<Extremum>,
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

/// The local extremum of SSE / N (minimum when `min`) nearest `centre` within `half` rpm.
fn extremum(s: &Swept, dt: f64, centre: f64, half: f64, min: bool) -> Option<Extremum> {
    let pts: Vec<(f64, f64)> = s
        .points
        .iter()
        .filter(|p| p.rpm > 0.0)
        .filter_map(|p| mean_square(p, dt).map(|v| (p.rpm, v)))
        .collect();
    pts.windows(3)
        .filter(|w| {
            if min {
                w[1].1 < w[0].1 && w[1].1 < w[2].1
            } else {
                w[1].1 > w[0].1 && w[1].1 > w[2].1
            }
        })
        .map(|w| w[1])
        .filter(|(rpm, _)| (rpm - centre).abs() <= half)
        .min_by(|a, b| (a.0 - centre).abs().total_cmp(&(b.0 - centre).abs()))
        .map(|(rpm, value)| Extremum { rpm, value })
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

/// Evaluates the seed's Sec. 3.3 findings on the sweeps (`dt`: the sample time) at the rig's
/// speeds of interest.
pub fn evaluate(swept: &[Swept], at: &SpeedsOfInterest, dt: f64) -> Findings {
    let design_rpm = at.design_rpm;
    let controllers: Vec<ControllerFindings> = swept
        .iter()
        .map(|s| ControllerFindings {
            controller: s.controller,
            label: s.label.clone(),
            levitated: levitated(s),
            mean_sse_m2: mean_sse(s),
            min_sse_rpm: argmin(s, |p| p.sse_sum).map(|m| m.0),
            min_mean_square_rpm: argmin(s, |p| mean_square(p, dt)).map(|m| m.0),
            best_near_design: extremum(s, dt, at.design_rpm, NEAR_DESIGN_RPM, true),
            worse_near_actuator: extremum(s, dt, at.actuator_rpm, NEAR_RPM, false),
            worse_near_bending: extremum(s, dt, at.bending_rpm, NEAR_RPM, false),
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
    let count =
        |pick: &dyn Fn(&ControllerFindings) -> Option<Extremum>| nominal.iter().filter(|c| pick(c).is_some()).count();
    let list = |pick: &dyn Fn(&ControllerFindings) -> Option<Extremum>| {
        nominal
            .iter()
            .map(|c| {
                pick(c).map_or(format!("{}: none", c.label), |e| {
                    format!("{}: {:.0} rpm ({} um^2)", c.label, e.rpm, um2(e.value))
                })
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    type Pick = fn(&ControllerFindings) -> Option<Extremum>;
    let claims: [(String, f64, f64, &str, Pick); 3] = [
        (
            format!("Best near the design speed ({design_rpm:.0} rpm)"),
            at.design_rpm,
            NEAR_DESIGN_RPM,
            "minimum",
            |c| c.best_near_design,
        ),
        (
            format!(
                "Worse near the actuator frequency ({:.0} rpm on this rig)",
                at.actuator_rpm
            ),
            at.actuator_rpm,
            NEAR_RPM,
            "maximum",
            |c| c.worse_near_actuator,
        ),
        (
            format!(
                "Worse near the first bending mode ({:.0} rpm on this rig)",
                at.bending_rpm
            ),
            at.bending_rpm,
            NEAR_RPM,
            "maximum",
            |c| c.worse_near_bending,
        ),
    ];
    for (claim, centre, half, what, pick) in claims {
        findings.push(Finding {
            claim,
            measured: format!(
                "a local {what} of SSE/N within {half:.0} rpm of {centre:.0} rpm for {} of the {} H-infinity \
                 controllers ({})",
                count(&pick),
                nominal.len(),
                list(&pick)
            ),
            verdict: Verdict::count(count(&pick), nominal.len()),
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
            let swept = [DesignModel::Fe, DesignModel::SysId]
                .iter()
                .filter(|m| mean_of(**m).is_some())
                .count();
            Finding {
                claim: "FE- and SysId-based controllers track better than the analytic one".into(),
                measured: format!("mean SSE over the running speeds: {}", parts.join("; ")),
                verdict: Verdict::count(better, swept),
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
mod tests;
