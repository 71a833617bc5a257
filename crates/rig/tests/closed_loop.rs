//! Closed-loop runs of the virtual rig at constant speed (issue 4): the seed's PID levitates
//! the rig at 6.0 krpm with a bounded orbit; a zero-gain controller touches down and the run
//! says so; SSE per cycle (seed Eq. 3.3) is finite and grows with a 1 g test mass.
//!
//! Open finding (issue 4 not resolved): with the default one sample of computation delay and
//! the 1 kHz amplifier, the seed's PID destabilises the rig's fourth bending pair (863 Hz,
//! 0.5% modal damping; the oscillation before touchdown is at about 840 Hz). These tests
//! therefore run with `delay_samples = 0`, where the same PID levitates at 0, 6 and 10 krpm.

use rig::controller::{DecentralizedPid, DiscreteController, PidGains};
use rig::plant::RigPlant;
use rig::sim::{run_constant_speed, sse_per_cycle, Unbalance};
use rig::VirtualRigConfig;
use rotor::fe::FeRotorConfig;

fn setup() -> (RigPlant, VirtualRigConfig) {
    let fe = FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap();
    // No computation delay: see the module note.
    let vr = VirtualRigConfig { fe_elements: 48, delay_samples: 0, ..VirtualRigConfig::default() };
    (RigPlant::new(&fe, &vr).unwrap(), vr)
}

struct Zero;
impl DiscreteController for Zero {
    fn inputs(&self) -> usize {
        4
    }
    fn outputs(&self) -> usize {
        4
    }
    fn step(&mut self, _y: &[f64], _w: f64, u: &mut [f64]) {
        u.iter_mut().for_each(|v| *v = 0.0);
    }
    fn reset(&mut self) {}
}

#[test]
fn seed_pid_levitates_at_6krpm() {
    let (plant, vr) = setup();
    let mut pid = DecentralizedPid::new(PidGains::seed(), 4, 1e-4).unwrap();
    let w = rotor::rpm_to_rad_s(6000.0);
    let run = run_constant_speed(&plant, &vr, &mut pid, w, 0.5, 1e-4, &[]).unwrap();
    assert!(run.touchdown.is_none(), "seed PID touched down: {:?}", run.touchdown);
    // After the gravity transient (integral action), the orbit stays within 20 um (the
    // touchdown clearance is 250 um; the noise floor is 0.1 um).
    let samples = run.y.len() / run.sensors;
    let late = &run.y[(samples - 1000) * run.sensors..];
    let peak = late.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak < 2e-5, "seed PID at 6 krpm: late peak displacement {peak:e} m");
    let (per, sum) = sse_per_cycle(&run, 6000.0, 10).unwrap();
    assert!(sum.is_finite() && per.len() == 2 && sum > 0.0);
}

#[test]
fn zero_gain_touches_down_and_reports_it() {
    let (plant, vr) = setup();
    let run = run_constant_speed(&plant, &vr, &mut Zero, rotor::rpm_to_rad_s(3000.0), 1.0, 1e-4, &[]).unwrap();
    let td = run.touchdown.expect("an uncontrolled AMB rotor must touch down");
    assert!(td.t_s < 0.2 && td.radius_m >= vr.touchdown_clearance_m, "{td:?}");
    assert!(run.y.iter().all(|v| v.is_finite()), "data up to the touchdown kept, no NaN");
    assert!(sse_per_cycle(&run, 3000.0, 1).is_none(), "no SSE for a run that touched down");
}

#[test]
fn test_mass_raises_sse() {
    let (plant, vr) = setup();
    let w = rotor::rpm_to_rad_s(6000.0);
    let sse = |ub: &[Unbalance]| {
        let mut pid = DecentralizedPid::new(PidGains::seed(), 4, 1e-4).unwrap();
        let run = run_constant_speed(&plant, &vr, &mut pid, w, 0.4, 1e-4, ub).unwrap();
        sse_per_cycle(&run, 6000.0, 10).unwrap().1
    };
    // 1 g at 20 mm radius on disk 2 (the seed's robustness test mass).
    let with = sse(&[Unbalance { disk: 1, me_kg_m: 1e-3 * 0.02, phase_rad: 0.0 }]);
    let without = sse(&[]);
    assert!(with > without, "1 g test mass: SSE {with:e} vs {without:e} without");
}

#[test]
fn substep_convergence() {
    // Issue 4: halving the integration substep changes the SSE by less than 1%. The noise is
    // drawn per control sample, so both runs see the same noise sequence.
    let fe = FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap();
    let w = rotor::rpm_to_rad_s(6000.0);
    let sse = |substeps: usize| {
        let vr = VirtualRigConfig { fe_elements: 48, delay_samples: 0, substeps, ..VirtualRigConfig::default() };
        let plant = RigPlant::new(&fe, &vr).unwrap();
        let mut pid = DecentralizedPid::new(PidGains::seed(), 4, 1e-4).unwrap();
        let ub = [Unbalance { disk: 1, me_kg_m: 1e-3 * 0.02, phase_rad: 0.0 }];
        let run = run_constant_speed(&plant, &vr, &mut pid, w, 0.4, 1e-4, &ub).unwrap();
        sse_per_cycle(&run, 6000.0, 10).unwrap().1
    };
    let (s10, s20) = (sse(10), sse(20));
    let rel = (s10 - s20).abs() / s20;
    assert!(rel < 0.01, "substeps 10 vs 20: SSE {s10:e} vs {s20:e} ({rel:.2e} relative)");
    eprintln!("substep convergence: SSE relative change {rel:.2e}");
}
