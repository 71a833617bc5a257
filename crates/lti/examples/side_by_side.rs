//! Side-by-side timing driver: run it right before or after `python3 benches/peers.py` so the
//! ratios come from one quiet window (criterion benches: `cargo bench -p lti`).
//! `cargo run --release -p lti --example side_by_side`

#[path = "../tests/common.rs"]
mod common;
use std::time::Instant;
fn main() {
    let mut rng = common::Rng::new(1301);
    {
        let s = common::random_stable(&mut rng, 28, 4, 4, false);
        let d = lti::discretize::c2d(&s, 1e-4, lti::discretize::Discretization::Zoh).unwrap();
        let steps = 100_000;
        let u: Vec<f64> = (0..steps * 4).map(|k| ((k as f64) * 1e-3).sin()).collect();
        let t = Instant::now();
        for _ in 0..5 {
            let _ = lti::sim::lsim_discrete(&d, &u, None).unwrap();
        }
        let dt = t.elapsed().as_secs_f64() / 5.0;
        println!("lsim 28 states: {:.3e} steps/s", steps as f64 / dt);
    }
    for n in [20usize, 100, 400] {
        let s = common::random_stable(&mut rng, n, 4, 4, false);
        let q = lti::Mat::<f64>::identity(n, n);
        let rr = lti::Mat::<f64>::identity(4, 4);
        let reps = if n > 200 { 2 } else { 20 };
        let t = Instant::now();
        for _ in 0..reps {
            let _ = lti::norms::hinf_norm(&s).unwrap();
        }
        let th = t.elapsed() / reps;
        let t = Instant::now();
        for _ in 0..reps {
            let _ = lti::riccati::care(s.a().as_ref(), s.b().as_ref(), q.as_ref(), rr.as_ref()).unwrap();
        }
        let tc = t.elapsed() / reps;
        let h = lti::matrix::block_diag(&[s.a().as_ref(), s.a().as_ref()]);
        let t = Instant::now();
        for _ in 0..reps {
            let _ = lti::eig::ordered_schur(h.as_ref(), |z| z.re < 0.0).unwrap();
        }
        let ts = t.elapsed() / reps;
        let mut ev = lti::freq::FrequencyEvaluator::new(&s).unwrap();
        let t = Instant::now();
        for k in 0..1000 {
            let _ = ev.sigma_max(k as f64).unwrap();
        }
        let tf = t.elapsed() / 1000;
        println!("n={n}: hinf {th:?}, care {tc:?}, schur(2n) {ts:?}, sigma_max {tf:?}");
    }
}
