//! Unit tests of the findings' evaluation.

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
    // SSE/N (mean square per sample) given directly: the PID flat; "analytic" with its
    // minimum at 6 krpm and a peak at 8 krpm; "FE" half of it everywhere (better),
    // "SysId" twice (worse). SSE = SSE/N * N, N = 60 / (rpm T).
    let dt = 1e-4;
    let ms = |r: f64| 1e-13 * (1.0 + ((r - 6000.0) / 4000.0).powi(2) + if r == 8000.0 { 3.0 } else { 0.0 });
    let sse = move |r: f64, k: f64| k * ms(r) * 60.0 / (r * dt);
    let all = vec![
        swept(Controller::SeedPid, move |r| 1e-13 * 60.0 / (r * dt)),
        swept(Controller::Nominal(DesignModel::Analytic), move |r| sse(r, 1.0)),
        swept(Controller::Nominal(DesignModel::Fe), move |r| sse(r, 0.5)),
        swept(Controller::Nominal(DesignModel::SysId), move |r| sse(r, 2.0)),
    ];
    let at = SpeedsOfInterest {
        design_rpm: 6000.0,
        actuator_rpm: 3100.0,
        bending_rpm: 7800.0,
    };
    let f = evaluate(&all, &at, dt);
    assert_eq!(f.controllers.len(), 4);
    assert_eq!(f.controllers[1].best_near_design.map(|e| e.rpm), Some(6000.0));
    // The 8 krpm peak is within 500 rpm of 7.8 krpm; nothing peaks near 3.1 krpm.
    assert_eq!(f.controllers[1].worse_near_bending.map(|e| e.rpm), Some(8000.0));
    assert!(f.controllers[1].worse_near_actuator.is_none());
    assert_eq!(f.findings[0].verdict, Verdict::Holds, "{:?}", f.findings[0]);
    assert_eq!(f.findings[1].verdict, Verdict::Holds, "{:?}", f.findings[1]);
    assert_eq!(f.findings[2].verdict, Verdict::DoesNotHold, "{:?}", f.findings[2]);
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
    // Moving the called-out speed away from the peak loses it.
    let far = evaluate(
        &all,
        &SpeedsOfInterest {
            bending_rpm: 9000.0,
            ..at
        },
        dt,
    );
    assert_eq!(far.findings[3].verdict, Verdict::DoesNotHold, "{:?}", far.findings[3]);
    assert!(f.findings[4].measured.contains("FE better") && f.findings[4].measured.contains("SysId NOT better"));
    assert!((mean_sse(&all[2]).unwrap() / mean_sse(&all[1]).unwrap() - 0.5).abs() < 1e-12);
    // A touchdown anywhere breaks "stable at all speeds".
    let mut bad = all;
    bad[3].points[4].touchdowns = 1;
    let f = evaluate(&bad, &at, 1e-4);
    assert!(!f.controllers[3].levitated);
    assert_eq!(f.findings[0].verdict, Verdict::DoesNotHold);
    assert!(
        f.findings[0].measured.contains("1 touchdown(s)"),
        "{}",
        f.findings[0].measured
    );
}
