//! The primal-dual points of the interior-point iteration and SDPT3's starting point.

use super::{ops, LmiProgram};
use crate::matrix::{eye, norm_fro};
use crate::Mat;

/// A primal-dual point or direction.
#[derive(Clone)]
pub(super) struct Point {
    /// The variables.
    pub(super) x: Vec<f64>,
    /// The slack matrices `S_k = F_k(x)`, one per block.
    pub(super) s: Vec<Mat<f64>>,
    /// The block multipliers `L_k`.
    pub(super) l: Vec<Mat<f64>>,
    /// The linear rows' slacks `s = h - G x`.
    pub(super) sl: Vec<f64>,
    /// The linear rows' multipliers `l`.
    pub(super) ll: Vec<f64>,
}

/// SDPT3's infeasible starting point (Toh, Todd & Tütüncü 1999, Sec. 3.3), per block:
/// `L = xi I`, `S = eta I` with `xi = max(10, sqrt n, sqrt n max_v (1 + |c_v|) / (1 + ||F_v||))`
/// and `eta = max(10, sqrt n, ||F0||, max_v ||F_v||)`; the linear rows alike.
pub(super) fn start(p: &LmiProgram) -> Point {
    let m = p.objective.len();
    let mut s = Vec::new();
    let mut l = Vec::new();
    for b in &p.blocks {
        let n = b.constant.nrows();
        let rn = (n as f64).sqrt();
        let mut norms = vec![0.0; m];
        ops::add_coefficient_norms(b, &mut norms);
        let (mut xi, mut eta) = (10f64.max(rn), 10f64.max(rn).max(norm_fro(b.constant.as_ref())));
        for (v, &f) in norms.iter().enumerate() {
            if f > 0.0 {
                xi = xi.max(rn * (1.0 + p.objective[v].abs()) / (1.0 + f));
                eta = eta.max(f);
            }
        }
        s.push(eye(n) * faer::Scale(eta));
        l.push(eye(n) * faer::Scale(xi));
    }
    let (mut sl, mut ll) = (Vec::new(), Vec::new());
    for r in &p.linear {
        let gn = r.g.iter().map(|g| g.1 * g.1).sum::<f64>().sqrt();
        let cmax = r.g.iter().map(|&(v, _)| p.objective[v].abs()).fold(0.0, f64::max);
        sl.push(10f64.max(r.h.abs()).max(gn));
        ll.push(10f64.max((1.0 + cmax) / (1.0 + gn)));
    }
    Point {
        x: vec![0.0; m],
        s,
        l,
        sl,
        ll,
    }
}
