//! The linear maps of a factored LMI block: its value `S(x)` and the adjoint `<F_v, W>`, from
//! the factors `P, Q` of the terms (the Schur complement is `super::schur`'s).

use super::{FactoredTerm, LmiBlock};
use crate::Mat;
use faer::{Accum, MatRef, Par};

/// `a b` on the calling thread: the products here are small (tens of rows) and many, and
/// faer's thread pool costs more than it gains on them (measured on p1: 1.7 s against 2.4 s
/// for the controller program).
pub(super) fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut c = Mat::zeros(a.nrows(), b.ncols());
    faer::linalg::matmul::matmul(c.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    c
}

/// `a b c` on the calling thread.
pub(super) fn mul3(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Mat<f64> {
    mul(mul(a, b).as_ref(), c)
}

/// The `r1 x r2` variable matrix of a term at `x`.
fn gather(t: &FactoredTerm, x: &[f64]) -> Mat<f64> {
    let mut v = Mat::zeros(t.p.ncols(), t.q.ncols());
    for &(a, b, i) in &t.entries {
        v[(a, b)] += x[i];
    }
    v
}

/// `F0 + sum_v x_v F_v` of a block.
pub(super) fn block_value(b: &LmiBlock, x: &[f64]) -> Mat<f64> {
    let mut s = b.constant.clone();
    add_linear(b, x, &mut s);
    s
}

/// `s += sum_v x_v F_v` (the constant left out).
pub(super) fn add_linear(b: &LmiBlock, x: &[f64], s: &mut Mat<f64>) {
    for t in &b.terms {
        let pvq = mul3(t.p.as_ref(), gather(t, x).as_ref(), t.q.transpose());
        let n = s.nrows();
        for j in 0..n {
            for i in 0..n {
                s[(i, j)] += t.k * (pvq[(i, j)] + pvq[(j, i)]);
            }
        }
    }
}

/// `out_v += <F_v, W>` for a symmetric `W`.
pub(super) fn add_adjoint(b: &LmiBlock, w: &Mat<f64>, out: &mut [f64]) {
    for t in &b.terms {
        let ptwq = mul3(t.p.transpose(), w.as_ref(), t.q.as_ref());
        for &(a, c, v) in &t.entries {
            out[v] += 2.0 * t.k * ptwq[(a, c)];
        }
    }
}

/// A rough `||F_v||_F` per variable (the sum over its entries of `2 |k| |P e_a| |Q e_b|`), for
/// the starting point.
pub(super) fn add_coefficient_norms(b: &LmiBlock, out: &mut [f64]) {
    for t in &b.terms {
        let pn: Vec<f64> = (0..t.p.ncols()).map(|a| col_norm(&t.p, a)).collect();
        let qn: Vec<f64> = (0..t.q.ncols()).map(|c| col_norm(&t.q, c)).collect();
        for &(a, c, v) in &t.entries {
            out[v] += 2.0 * t.k.abs() * pn[a] * qn[c];
        }
    }
}

fn col_norm(m: &Mat<f64>, j: usize) -> f64 {
    (0..m.nrows()).map(|i| m[(i, j)] * m[(i, j)]).sum::<f64>().sqrt()
}

/// Merges terms of one block that share their entries and one factor: `k1 P V Q1^T + k2 P V
/// Q2^T = P V (k1 Q1 + k2 Q2)^T` (and alike for a shared `Q`). Control LMIs place a variable
/// in several blocks of one row or column (`X A` and `X B1` in row 1); merged, each variable
/// is one term and the Schur complement's term pairs fall by the square of that factor.
pub(super) fn merge_terms(terms: Vec<FactoredTerm>) -> Vec<FactoredTerm> {
    let count = terms.len();
    let mut out: Vec<FactoredTerm> = Vec::new();
    'next: for t in terms {
        for o in out.iter_mut() {
            if o.entries != t.entries {
                continue;
            }
            if o.p == t.p && o.q.ncols() == t.q.ncols() {
                o.q = &o.q * faer::Scale(o.k) + &t.q * faer::Scale(t.k);
                o.k = 1.0;
                continue 'next;
            }
            if o.q == t.q && o.p.ncols() == t.p.ncols() {
                o.p = &o.p * faer::Scale(o.k) + &t.p * faer::Scale(t.k);
                o.k = 1.0;
                continue 'next;
            }
        }
        out.push(t);
    }
    // A merge can make two merged terms share a factor: repeat until nothing changes.
    if out.len() < count {
        merge_terms(out)
    } else {
        out
    }
}
