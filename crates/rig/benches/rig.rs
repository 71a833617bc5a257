//! Virtual-rig speed (issue 4): simulated seconds per wall second of the full-fidelity rig
//! (96-element mesh, modes to 5 kHz, nonlinear AMBs, amplifiers, anti-alias filters, 2
//! substeps per 0.1 ms, contact checks) in closed loop with the seed's PID and with a
//! 30-state discrete controller, at constant speed and on a 0 -> 10 krpm ramp. criterion
//! reports the time for 0.2 s simulated: real-time factor = 0.2 s / that time, and for a 2 s
//! run-up 0 -> 10 krpm. The discretisation at each speed (bin) is part of the measured time.

use criterion::{criterion_group, criterion_main, Criterion};
use rig::controller::{DecentralizedPid, DiscreteController, PidGains, StateSpaceController};
use rig::plant::RigPlant;
use rig::profile::SpeedProfile;
use rig::sim::{RunSpec, Simulator};
use rig::{AsBuilt, VirtualRigConfig};
use rotor::fe::FeRotorConfig;

const DT: f64 = 1e-4;

/// The seed PID (12 states) in parallel with an 18-state stable filter of negligible gain:
/// a 30-state controller that still levitates the rig.
fn thirty_state() -> lti::StateSpace {
    let pid = DecentralizedPid::new(PidGains::seed(), 4, DT)
        .unwrap()
        .state_space()
        .unwrap();
    let mut rng = lti::rng::Xorshift64::new(11);
    let n = 18;
    let a = lti::Mat::from_fn(n, n, |i, j| if i == j { 0.9 } else { 0.01 * rng.normal() });
    let b = lti::Mat::from_fn(n, 4, |_, _| rng.normal());
    let c = lti::Mat::from_fn(4, n, |_, _| 1e-9 * rng.normal());
    let extra = lti::StateSpace::new(a, b, c, lti::Mat::zeros(4, 4), lti::TimeDomain::Discrete(DT)).unwrap();
    lti::connect::parallel(&pid, &extra).unwrap()
}

fn bench(c: &mut Criterion) {
    let fe = FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap();
    let vr = VirtualRigConfig::default();
    let plant = RigPlant::new(&fe, &vr, &AsBuilt::default()).unwrap();
    let sim = Simulator::new(&plant, &vr, DT, 10000.0).unwrap();
    let k30 = thirty_state();
    assert_eq!(k30.order(), 30);
    let constant = RunSpec::constant(6000.0, 0.2);
    let ramp = RunSpec {
        profile: SpeedProfile::ramp(0.0, 10000.0, 0.2).unwrap(),
        ..RunSpec::constant(0.0, 0.2)
    };
    let mut g = c.benchmark_group("rig_0.2s_simulated");
    g.sample_size(10);
    for (name, spec) in [("constant_6krpm", &constant), ("ramp_0_10krpm", &ramp)] {
        g.bench_function(format!("pid_{name}"), |b| {
            b.iter(|| {
                let mut k = DecentralizedPid::new(PidGains::seed(), 4, DT).unwrap();
                let r = sim.run(&mut k, spec).unwrap();
                assert!(r.levitated());
                r
            })
        });
        g.bench_function(format!("ss30_{name}"), |b| {
            b.iter(|| {
                let mut k: Box<dyn DiscreteController> = Box::new(StateSpaceController::<f64>::new(&k30, DT).unwrap());
                let r = sim.run(k.as_mut(), spec).unwrap();
                assert!(r.levitated());
                r
            })
        });
    }
    g.finish();
    // A run-up as a rig would do it: 0 -> 10 krpm in 2 s (the bins' set-up is amortised).
    let runup = RunSpec {
        profile: SpeedProfile::ramp(0.0, 10000.0, 2.0).unwrap(),
        ..RunSpec::constant(0.0, 2.0)
    };
    let mut g = c.benchmark_group("rig_2s_simulated");
    g.sample_size(10);
    g.bench_function("pid_runup_0_10krpm", |b| {
        b.iter(|| {
            let mut k = DecentralizedPid::new(PidGains::seed(), 4, DT).unwrap();
            let r = sim.run(&mut k, &runup).unwrap();
            assert!(r.levitated());
            r
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
