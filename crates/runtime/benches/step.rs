//! One controller step (issue 18 target: < 1 us in f64 for a 44-state 4 x 4 controller):
//! the runtime's state-space step in f64 and f32 for 20, 30 and 44 states, the LPV step
//! (two vertex matrices interpolated), and `lti::sim::DiscreteStepper` (the stepper the rig
//! used before, explicit FMA kernel) as the peer measured in the same run.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use lti::rng::Xorshift64;
use lti::sim::{fused_matrix, DiscreteStepper};
use lti::{Mat, StateSpace, TimeDomain};
use runtime::lpv::LpvController;
use runtime::state_space::{Controller, Dims};

fn controller(seed: u64, n: usize) -> StateSpace {
    let mut r = Xorshift64::new(seed);
    let mut a = Mat::from_fn(n, n, |_, _| r.normal());
    let f = a.norm_l2();
    a = &a * faer::Scale(0.95 / f);
    let b = Mat::from_fn(n, 4, |_, _| r.normal());
    let c = Mat::from_fn(4, n, |_, _| r.normal());
    let d = Mat::from_fn(4, 4, |_, _| r.normal());
    StateSpace::new(a, b, c, d, TimeDomain::Discrete(1e-4)).expect("controller")
}

fn dims(n: usize) -> Dims {
    Dims {
        states: n,
        inputs: 4,
        outputs: 4,
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("controller_step");
    let y64 = [1e-5, -2e-5, 3e-5, 5e-6];
    let y32 = [1e-5f32, -2e-5, 3e-5, 5e-6];
    for n in [20usize, 30, 44] {
        let k = controller(n as u64, n);
        let f = fused_matrix(&k);
        let mut rt = Controller::new(
            dims(n),
            f.clone(),
            None,
            None,
            vec![0.0; n + 4],
            vec![0.0; n + 4],
            vec![0.0; 4],
        )
        .expect("runtime");
        let mut u = [0.0; 4];
        g.bench_function(format!("runtime_f64_{n}_states"), |b| {
            b.iter(|| rt.step(black_box(&y64), &mut u))
        });
        let f32m: Vec<f32> = f.iter().map(|&v| v as f32).collect();
        let mut rt32 = Controller::new(
            dims(n),
            f32m,
            None,
            None,
            vec![0f32; n + 4],
            vec![0f32; n + 4],
            vec![0f32; 4],
        )
        .expect("runtime f32");
        let mut u32_ = [0f32; 4];
        g.bench_function(format!("runtime_f32_{n}_states"), |b| {
            b.iter(|| rt32.step(black_box(&y32), &mut u32_))
        });
        let mut st = DiscreteStepper::new(&k).expect("stepper");
        g.bench_function(format!("lti_stepper_f64_{n}_states"), |b| {
            b.iter(|| st.step(black_box(&y64), &mut u))
        });
    }
    let n = 44;
    let mut lpv = LpvController::new(
        dims(n),
        [fused_matrix(&controller(1, n)), fused_matrix(&controller(2, n))].concat(),
        (0.0, 1047.0),
        vec![0.0; n + 4],
        vec![0.0; n + 4],
    )
    .expect("lpv");
    let mut u = [0.0; 4];
    g.bench_function("runtime_lpv_f64_44_states", |b| {
        b.iter(|| lpv.step(black_box(&y64), black_box(600.0), &mut u))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
