//! No allocation in any `step` (issue 18): a counting global allocator around the system
//! one; buffers are allocated before counting starts. One test function only, so no other
//! test thread allocates while the count runs.

mod common;
use common::random_controller;
use lti::sim::fused_matrix;
use runtime::lpv::LpvController;
use runtime::pid::{PidChannel, PidParams};
use runtime::state_space::{Controller, Dims};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn steps_allocate_nothing() {
    let (n, m, p) = (44, 4, 4);
    let dims = Dims {
        states: n,
        inputs: m,
        outputs: p,
    };
    let k0 = random_controller(1, n, m, p, 1e-4);
    let k1 = random_controller(2, n, m, p, 1e-4);
    let mut ss = Controller::new(
        dims,
        fused_matrix(&k0),
        Some(vec![0.01; n * p]),
        Some((vec![-1.0; p], vec![1.0; p])),
        vec![0.0; n + m],
        vec![0.0; p + n],
        vec![0.0; p],
    )
    .unwrap();
    let mut lpv = LpvController::new(
        dims,
        [fused_matrix(&k0), fused_matrix(&k1)].concat(),
        (0.0, 1047.0),
        vec![0.0; n + m],
        vec![0.0; p + n],
    )
    .unwrap();
    let params = PidParams {
        kp: -145.0,
        ki: -120.0,
        kd: -0.3,
        total_gain: 3e-5,
        derivative_filter_s: 8e-5,
        dt: 1e-4,
        error_scale: 1e6,
    };
    let mut pid = [PidChannel::<f64>::new(&params, Some((-3.0, 3.0))).unwrap(); 4];
    let y = [1.0, -2.0, 3.0, 0.5];
    let mut u = [0.0; 4];
    let mut saturated = 0;
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for i in 0..10_000 {
        saturated += ss.step(&y, &mut u).saturated as usize;
        lpv.step(&y, i as f64 * 0.2, &mut u);
        for (c, &yk) in pid.iter_mut().zip(&y) {
            c.step(yk);
        }
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "allocations during 10 000 steps of each controller");
    // The saturating branch (anti-windup) ran too, so it is covered by the count.
    assert!(saturated > 0);
}
