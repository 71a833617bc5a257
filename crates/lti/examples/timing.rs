#[path = "../tests/common.rs"]
mod common;
use std::time::Instant;
fn main() {
    let mut rng = common::Rng(1301);
    for n in [20usize, 100, 400] {
        let s = common::random_stable(&mut rng, n, 4, 4, false);
        let t = Instant::now();
        let r = lti::norms::hinf_norm(&s).unwrap();
        let t1 = t.elapsed();
        let t = Instant::now();
        let _ = lti::lapack::eigenvalues(lti::matrix::block_diag(&[s.a().as_ref(), s.a().as_ref()]).as_ref()).unwrap();
        let t2 = t.elapsed();
        let t = Instant::now();
        let q = lti::Mat::<f64>::identity(n, n);
        let rr = lti::Mat::<f64>::identity(4, 4);
        let _ = lti::riccati::care(s.a().as_ref(), s.b().as_ref(), q.as_ref(), rr.as_ref()).unwrap();
        let t3 = t.elapsed();
        println!("n={n} hinf {:?} ({}), one 2n dgeev {:?}, care {:?}", t1, r.norm, t2, t3);
    }
}
