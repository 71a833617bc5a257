//! The runtime against `lti::sim::DiscreteStepper` (the stepper every earlier result of amb
//! was computed with) and its variants against each other.

mod common;
use common::{inputs, random_controller};
use lti::sim::{fused_matrix, DiscreteStepper};
use runtime::state_space::{Controller, Dims, FixedController};

const DT: f64 = 1e-4;

fn runtime_controller(k: &lti::StateSpace) -> Controller<f64, Vec<f64>, Vec<f64>> {
    let (n, m, p) = (k.order(), k.inputs(), k.outputs());
    let dims = Dims {
        states: n,
        inputs: m,
        outputs: p,
    };
    Controller::new(
        dims,
        fused_matrix(k),
        None,
        None,
        vec![0.0; n + m],
        vec![0.0; p + n],
        vec![0.0; p],
    )
    .unwrap()
}

#[test]
fn runtime_equals_the_lti_stepper_over_1e5_steps() {
    let k = random_controller(7, 30, 4, 4, DT);
    let mut rt = runtime_controller(&k);
    let mut st = DiscreteStepper::new(&k).unwrap();
    let steps = 100_000;
    let ys = inputs(8, steps, 4);
    let (mut u1, mut u2) = ([0.0; 4], [0.0; 4]);
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for y in ys.chunks_exact(4) {
        rt.step(y, &mut u1);
        st.step(y, &mut u2);
        for i in 0..4 {
            worst = worst.max((u1[i] - u2[i]).abs());
            scale = scale.max(u2[i].abs());
        }
    }
    // 1e-14 relative (issue 18): both sum the same products, the stepper with fused
    // multiply-adds where the CPU has them; ||A|| <= 0.95 keeps the rounding from growing.
    assert!(
        worst <= 1e-14 * scale,
        "runtime vs lti stepper: max |du| {worst:e} against max |u| {scale:e}"
    );
}

#[test]
fn fixed_size_controller_equals_the_slice_one() {
    const N: usize = 6;
    let k = random_controller(3, N, 4, 4, DT);
    let mut rt = runtime_controller(&k);
    let row = |m: &lti::Mat<f64>, i: usize, cols: usize| -> Vec<f64> { (0..cols).map(|j| m[(i, j)]).collect() };
    let mut fixed = FixedController::<f64, N, 4, 4> {
        a: core::array::from_fn(|i| row(k.a(), i, N).try_into().unwrap()),
        b: core::array::from_fn(|i| row(k.b(), i, 4).try_into().unwrap()),
        c: core::array::from_fn(|i| row(k.c(), i, N).try_into().unwrap()),
        d: core::array::from_fn(|i| row(k.d(), i, 4).try_into().unwrap()),
        l: [[0.0; 4]; N],
        limits: None,
        x: [0.0; N],
    };
    let ys = inputs(4, 10_000, 4);
    let (mut u1, mut u2) = ([0.0; 4], [0.0; 4]);
    for y in ys.chunks_exact(4) {
        rt.step(y, &mut u1);
        fixed.step(&[y[0], y[1], y[2], y[3]], &mut u2);
        for i in 0..4 {
            // Same products, summed in a different order (rows vs columns): rounding only.
            assert!((u1[i] - u2[i]).abs() <= 1e-13 * (1.0 + u1[i].abs()), "{u1:?} vs {u2:?}");
        }
    }
}

#[test]
fn bumpless_start_gives_the_requested_first_command() {
    let k = random_controller(11, 12, 4, 4, DT);
    let mut rt = runtime_controller(&k);
    let (y0, u0) = ([1e-5, -2e-5, 3e-6, 0.0], [0.3, -0.2, 0.1, 0.05]);
    let mut scratch = [0.0; 20];
    rt.bumpless_start(&y0, &u0, &mut scratch).unwrap();
    let mut u = [0.0; 4];
    rt.step(&y0, &mut u);
    for i in 0..4 {
        assert!((u[i] - u0[i]).abs() <= 1e-12, "bumpless start: {u:?} vs {u0:?}");
    }
    // Bad lengths are typed errors, not panics.
    let e = rt.bumpless_start(&y0, &u0, &mut [0.0; 3]).unwrap_err();
    assert!(matches!(e, runtime::RuntimeError::Length { .. }), "{e}");
}

#[test]
fn f32_stays_close_to_f64() {
    let k = random_controller(5, 20, 4, 4, DT);
    let (n, m, p) = (20, 4, 4);
    let dims = Dims {
        states: n,
        inputs: m,
        outputs: p,
    };
    let f64m = fused_matrix(&k);
    let f32m: Vec<f32> = f64m.iter().map(|&v| v as f32).collect();
    let mut k64 = runtime_controller(&k);
    let mut k32 = Controller::new(
        dims,
        f32m,
        None,
        None,
        vec![0f32; n + m],
        vec![0f32; p + n],
        vec![0f32; p],
    )
    .unwrap();
    let ys = inputs(6, 100_000, 4);
    let (mut u64_, mut u32_) = ([0.0f64; 4], [0.0f32; 4]);
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for y in ys.chunks_exact(4) {
        let y32 = [y[0] as f32, y[1] as f32, y[2] as f32, y[3] as f32];
        k64.step(y, &mut u64_);
        k32.step(&y32, &mut u32_);
        for i in 0..4 {
            worst = worst.max((u64_[i] - u32_[i] as f64).abs());
            scale = scale.max(u64_[i].abs());
        }
    }
    // f32 rounds matrices and signals to 6e-8 relative; with ||A|| <= 0.95 the error settles
    // at a few hundred times that (the sum of 1 / (1 - 0.95) steps of 24-term dot products).
    assert!(worst <= 1e-4 * scale, "f32 vs f64: {worst:e} of {scale:e}");
}
