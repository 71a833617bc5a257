//! The linear maps of a factored LMI block: its value `S(x)`, the adjoint `<F_v, W>` and the
//! HKM Schur complement `M_vw = tr(F_v X F_w Z^-1)`, all from the factors `P, Q` of the terms.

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

/// The products of one term's factors with `X` and `Z^-1`.
struct Sided {
    xp: Mat<f64>,
    xq: Mat<f64>,
    zp: Mat<f64>,
    zq: Mat<f64>,
}

/// `M[v, w] += tr(F_v X F_w Zi)` over the block's terms (`M` dense, `m x m`, both triangles).
///
/// With `F_v`'s piece `u1 u2^T + u2 u1^T` (`u1 = P_f e_a`, `u2 = Q_f e_b`) and `F_w`'s
/// `w1 w2^T + w2 w1^T` (`w1 = P_g e_c`, `w2 = Q_g e_d`), the trace is the sum of the four
/// products `(beta^T X gamma)(delta^T Zi alpha)` over `(alpha, beta) in {(u1, u2), (u2, u1)}`
/// and `(gamma, delta) in {(w1, w2), (w2, w1)}`: entries of the `r x r` matrices
/// `Q_f^T X P_g`, `Q_g^T Zi P_f` and their three siblings.
pub(super) fn add_schur(b: &LmiBlock, x: &Mat<f64>, zi: &Mat<f64>, m: &mut Mat<f64>) {
    let sided: Vec<Sided> = b
        .terms
        .iter()
        .map(|t| Sided {
            xp: mul(x.as_ref(), t.p.as_ref()),
            xq: mul(x.as_ref(), t.q.as_ref()),
            zp: mul(zi.as_ref(), t.p.as_ref()),
            zq: mul(zi.as_ref(), t.q.as_ref()),
        })
        .collect();
    for (fi, f) in b.terms.iter().enumerate() {
        for (gi, g) in b.terms.iter().enumerate().skip(fi) {
            let (sf, sg) = (&sided[fi], &sided[gi]);
            let qxp = Dense::of(mul(f.q.transpose(), sg.xp.as_ref())); // r2f x r1g
            let qxq = Dense::of(mul(f.q.transpose(), sg.xq.as_ref())); // r2f x r2g
            let pxp = Dense::of(mul(f.p.transpose(), sg.xp.as_ref())); // r1f x r1g
            let pxq = Dense::of(mul(f.p.transpose(), sg.xq.as_ref())); // r1f x r2g
            let qzp = Dense::of(mul(g.q.transpose(), sf.zp.as_ref())); // r2g x r1f
            let pzp = Dense::of(mul(g.p.transpose(), sf.zp.as_ref())); // r1g x r1f
            let qzq = Dense::of(mul(g.q.transpose(), sf.zq.as_ref())); // r2g x r2f
            let pzq = Dense::of(mul(g.p.transpose(), sf.zq.as_ref())); // r1g x r2f
                                                                       // Only M[v, w] is written (v from f, w from g, the inner loop running down a
                                                                       // column); `symmetrize_schur` adds the transpose afterwards, so a pair f = g,
                                                                       // which meets both orders itself, counts half.
            let kk = f.k * g.k * if fi == gi { 0.5 } else { 1.0 };
            for &(c, d, w) in &g.entries {
                let col = m
                    .col_mut(w)
                    .try_as_col_major_mut()
                    .expect("an owned matrix's columns are contiguous")
                    .as_slice_mut();
                for &(a, bb, v) in &f.entries {
                    col[v] += kk
                        * (qxp.at(bb, c) * qzp.at(d, a)
                            + qxq.at(bb, d) * pzp.at(c, a)
                            + pxp.at(a, c) * qzq.at(d, bb)
                            + pxq.at(a, d) * pzq.at(c, bb));
                }
            }
        }
    }
}

/// `M <- M + M^T`: the Schur complement from the one-sided sums of [`add_schur`].
pub(super) fn symmetrize_schur(m: &mut Mat<f64>) {
    let n = m.nrows();
    for j in 0..n {
        for i in j..n {
            let v = m[(i, j)] + m[(j, i)];
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
}

/// A small matrix as a column-major slice, for the Schur loop's indexing.
struct Dense {
    data: Vec<f64>,
    rows: usize,
}

impl Dense {
    fn of(m: Mat<f64>) -> Self {
        let rows = m.nrows();
        let data = (0..m.ncols())
            .flat_map(|j| (0..rows).map(move |i| (i, j)))
            .map(|(i, j)| m[(i, j)])
            .collect();
        Dense { data, rows }
    }

    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.data[i + j * self.rows]
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Xorshift64 as Rng;

    fn random(rng: &mut Rng, r: usize, c: usize) -> Mat<f64> {
        Mat::from_fn(r, c, |_, _| rng.normal())
    }

    /// A block with a symmetric 3x3 variable (entries 0..6), a 2x3 general one (6..12) and a
    /// scalar (12) in factored terms of random factors, size 5.
    fn block(rng: &mut Rng) -> LmiBlock {
        let n = 5;
        let mut sym_entries = Vec::new();
        for b in 0..3 {
            for a in 0..3 {
                let (i, j) = if a <= b { (a, b) } else { (b, a) };
                sym_entries.push((a, b, j * (j + 1) / 2 + i));
            }
        }
        let full_entries = (0..3)
            .flat_map(|b| (0..2).map(move |a| (a, b, 6 + b * 2 + a)))
            .collect();
        LmiBlock {
            constant: Mat::zeros(n, n),
            terms: vec![
                FactoredTerm {
                    p: random(rng, n, 3),
                    q: random(rng, n, 3),
                    k: 0.7,
                    entries: sym_entries,
                },
                FactoredTerm {
                    p: random(rng, n, 2),
                    q: random(rng, n, 3),
                    k: -1.3,
                    entries: full_entries,
                },
                FactoredTerm {
                    p: random(rng, n, 1),
                    q: random(rng, n, 1),
                    k: 0.5,
                    entries: vec![(0, 0, 12)],
                },
            ],
        }
    }

    #[test]
    fn schur_complement_is_the_adjoint_of_the_hkm_map() {
        let mut rng = Rng::new(7);
        let b = block(&mut rng);
        let spd = |rng: &mut Rng| {
            let a = random(rng, 5, 5);
            &a * a.transpose() + crate::matrix::eye(5)
        };
        let (x, zi) = (spd(&mut rng), spd(&mut rng));
        let m = 13;
        let mut schur = Mat::zeros(m, m);
        add_schur(&b, &x, &zi, &mut schur);
        symmetrize_schur(&mut schur);
        let dx: Vec<f64> = (0..m).map(|_| rng.normal()).collect();
        let mut f = Mat::zeros(5, 5);
        add_linear(&b, &dx, &mut f);
        let k = &x * &f * &zi;
        let ks = Mat::from_fn(5, 5, |i, j| 0.5 * (k[(i, j)] + k[(j, i)]));
        let mut a = vec![0.0; m];
        add_adjoint(&b, &ks, &mut a);
        for v in 0..m {
            let mdx: f64 = (0..m).map(|w| schur[(v, w)] * dx[w]).sum();
            assert!(
                (mdx - a[v]).abs() <= 1e-10 * (1.0 + a[v].abs()),
                "row {v}: {mdx} vs {}",
                a[v]
            );
            for w in 0..m {
                assert!((schur[(v, w)] - schur[(w, v)]).abs() <= 1e-10 * (1.0 + schur[(v, w)].abs()));
            }
        }
    }
}
