//! Virtual-rig speed (issue 4): simulated seconds per wall second of the closed loop with the
//! seed's PID at 6 krpm (96-element rig mesh, modes to 5 kHz, 10 substeps per 0.1 ms).
//! criterion reports the time for 0.1 s simulated: real-time factor = 0.1 s / that time.

use criterion::{criterion_group, criterion_main, Criterion};
use rig::controller::{DecentralizedPid, PidGains};
use rig::plant::RigPlant;
use rig::sim::run_constant_speed;
use rig::VirtualRigConfig;
use rotor::fe::FeRotorConfig;

fn bench(c: &mut Criterion) {
    let fe = FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap();
    let vr = VirtualRigConfig { delay_samples: 0, ..VirtualRigConfig::default() };
    let plant = RigPlant::new(&fe, &vr).unwrap();
    let w = rotor::rpm_to_rad_s(6000.0);
    let mut g = c.benchmark_group("rig");
    g.sample_size(10);
    g.bench_function("pid_6krpm_0.1s_simulated", |b| {
        b.iter(|| {
            let mut pid = DecentralizedPid::new(PidGains::seed(), 4, 1e-4).unwrap();
            run_constant_speed(&plant, &vr, &mut pid, w, 0.1, 1e-4, &[]).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
