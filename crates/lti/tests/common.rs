//! Shared helpers for the lti integration tests (random systems, dense frequency sweeps).
#![allow(dead_code)]

use lti::freq::FrequencyEvaluator;
use lti::{Mat, StateSpace};

/// Seeded generator for test problems (lti's xorshift64*).
pub struct Rng(lti::rng::Xorshift64);
impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(lti::rng::Xorshift64::new(seed))
    }
    pub fn uniform(&mut self) -> f64 {
        self.0.uniform()
    }
    pub fn normal(&mut self) -> f64 {
        self.0.normal()
    }
    pub fn mat(&mut self, r: usize, c: usize) -> Mat<f64> {
        Mat::from_fn(r, c, |_, _| self.normal())
    }
}

/// Random stable continuous system: A = random shifted so that its spectral abscissa is -margin.
pub fn random_stable(rng: &mut Rng, n: usize, m: usize, p: usize, with_d: bool) -> StateSpace {
    let mut a = rng.mat(n, n);
    let ev = lti::eig::eigenvalues(a.as_ref()).unwrap();
    let alpha = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    let shift = alpha + 0.1 + rng.uniform();
    for i in 0..n {
        a[(i, i)] -= shift;
    }
    let d = if with_d { rng.mat(p, m) } else { Mat::zeros(p, m) };
    StateSpace::continuous(a, rng.mat(n, m), rng.mat(p, n), d).unwrap()
}

/// Maximum of sigma_max over a log grid, refined by golden-section search around the best
/// grid points (a lower bound of the true peak).
pub fn dense_peak(sys: &StateSpace, lo: f64, hi: f64, points: usize) -> (f64, f64) {
    let mut ev = FrequencyEvaluator::new(sys).unwrap();
    let grid = lti::freq::logspace(lo, hi, points);
    let vals: Vec<f64> = grid.iter().map(|&w| ev.sigma_max(w).unwrap()).collect();
    // The peak may sit at w = 0 (outside any log grid).
    let mut best = (ev.sigma_max(0.0).unwrap(), 0.0);
    let mut idx: Vec<usize> = (0..grid.len()).collect();
    idx.sort_by(|&i, &j| vals[j].total_cmp(&vals[i]));
    for &k in idx.iter().take(5) {
        let (mut a, mut b) = (grid[k.saturating_sub(1)], grid[(k + 1).min(grid.len() - 1)]);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..100 {
            let c = b - g * (b - a);
            let d = a + g * (b - a);
            if ev.sigma_max(c).unwrap() > ev.sigma_max(d).unwrap() {
                b = d;
            } else {
                a = c;
            }
        }
        let w = 0.5 * (a + b);
        let v = ev.sigma_max(w).unwrap().max(vals[k]);
        if v > best.0 {
            best = (v, w);
        }
    }
    best
}
