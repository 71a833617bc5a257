//! Seeded test controllers (each test binary uses part of this).
#![allow(dead_code)]

use lti::rng::Xorshift64;
use lti::{Mat, StateSpace, TimeDomain};

/// A stable discrete controller with `n` states, `m` inputs, `p` outputs (seeded): `A` a
/// random matrix scaled to Frobenius norm 0.95, so `||A||_2 <= 0.95` and no state grows.
pub fn random_controller(seed: u64, n: usize, m: usize, p: usize, dt: f64) -> StateSpace {
    let mut r = Xorshift64::new(seed);
    let mut a = Mat::from_fn(n, n, |_, _| r.normal());
    let f = a.norm_l2();
    a = &a * faer::Scale(0.95 / f);
    let b = Mat::from_fn(n, m, |_, _| r.normal());
    let c = Mat::from_fn(p, n, |_, _| r.normal());
    let d = Mat::from_fn(p, m, |_, _| r.normal());
    StateSpace::new(a, b, c, d, TimeDomain::Discrete(dt)).unwrap()
}

/// A seeded measurement sequence, `steps` samples of `m` channels.
pub fn inputs(seed: u64, steps: usize, m: usize) -> Vec<f64> {
    let mut r = Xorshift64::new(seed);
    (0..steps * m).map(|_| r.normal()).collect()
}
