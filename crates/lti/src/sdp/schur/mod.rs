//! The HKM Schur complement `M_vw = sum_k tr(F_kv L_k F_kw S_k^-1)` of a factored LMI
//! program, assembled from the factors `P, Q` of the terms (`super::ops`), its blocks split
//! over the threads in fixed groups.

mod pair;

use super::ops::mul;
use super::LmiBlock;
use crate::Mat;
use pair::{Dense, Pair};
use rayon::prelude::*;

/// Entry pairs (a rough count of the Schur loop's work, [`block_work`]) below which the
/// blocks are assembled on the calling thread: the extra `m x m` partial sums and the
/// thread hand-off are not worth it on small programs.
const PARALLEL_WORK: f64 = 1e6;

/// The Schur complement's assembly: the blocks in fixed groups, one per thread, each group
/// summed into its own `m x m` matrix and the groups added in their order, so that the
/// result does not depend on which thread ran first.
pub(super) struct SchurAssembly {
    groups: Vec<Vec<usize>>,
    /// Each block's terms' entries by variable ([`ByVariable`]).
    index: Vec<Vec<ByVariable>>,
    /// The partial sums of the groups after the first (the first sums into the output).
    parts: Vec<Mat<f64>>,
}

impl SchurAssembly {
    /// Groups for `blocks` (with their terms merged) and `m` variables: blocks by
    /// decreasing work, each to the group with the least so far (ties to the first), as
    /// many groups as the thread pool has threads.
    pub(super) fn new(blocks: &[LmiBlock], m: usize) -> Self {
        let small = blocks.iter().map(block_work).sum::<f64>() < PARALLEL_WORK;
        let k = if small { 1 } else { rayon::current_num_threads() };
        Self::grouped(blocks, m, k)
    }

    /// [`Self::new`] with `k` groups (at least one, at most one per block).
    fn grouped(blocks: &[LmiBlock], m: usize, k: usize) -> Self {
        let k = k.clamp(1, blocks.len().max(1));
        let work: Vec<f64> = blocks.iter().map(block_work).collect();
        let mut order: Vec<usize> = (0..blocks.len()).collect();
        order.sort_by(|&i, &j| work[j].total_cmp(&work[i]).then(i.cmp(&j)));
        let mut groups = vec![Vec::new(); k];
        let mut load = vec![0.0; k];
        for i in order {
            let g = (0..k).fold(0, |best, g| if load[g] < load[best] { g } else { best });
            load[g] += work[i];
            groups[g].push(i);
        }
        SchurAssembly {
            parts: (1..k).map(|_| Mat::zeros(m, m)).collect(),
            groups,
            index: blocks.iter().map(block_index).collect(),
        }
    }

    /// `schur <- M` for the multipliers `l` and the inverse slacks `s_inv` of `blocks`.
    pub(super) fn assemble(&mut self, blocks: &[LmiBlock], l: &[Mat<f64>], s_inv: &[Mat<f64>], schur: &mut Mat<f64>) {
        let index = &self.index;
        let sum = |group: &[usize], into: &mut Mat<f64>| {
            into.fill(0.0);
            for &k in group {
                add_schur(&blocks[k], &index[k], &l[k], &s_inv[k], into);
            }
        };
        let (first, rest) = self.groups.split_first().expect("one group at least");
        rayon::join(
            || sum(first, schur),
            || {
                rest.par_iter()
                    .zip(self.parts.par_iter_mut())
                    .for_each(|(g, part)| sum(g, part))
            },
        );
        for part in &self.parts {
            *schur += part;
        }
        symmetrize_schur(schur);
    }
}

/// A rough count of [`add_schur`]'s work on a block: entry pairs over its term pairs.
fn block_work(b: &LmiBlock) -> f64 {
    let sizes: Vec<f64> = b.terms.iter().map(|t| t.entries.len() as f64).collect();
    let total: f64 = sizes.iter().sum();
    0.5 * (total * total + sizes.iter().map(|s| s * s).sum::<f64>())
}

/// A term's entries grouped by variable, ascending: a symmetric matrix variable lists each
/// off-diagonal variable twice, `(a, b)` and `(b, a)`, which [`add_schur`] takes together
/// (one `T_cd + T_dc` formed, one read-add-write per variable instead of two).
pub(super) struct ByVariable {
    /// `(a1, b1, a2, b2, v)`: two places of variable `v`.
    pairs: Vec<(usize, usize, usize, usize, usize)>,
    /// `(a, b, v)`: a place left over (a diagonal entry, a general matrix's entry).
    singles: Vec<(usize, usize, usize)>,
    /// How the entries map to the variables.
    layout: Layout,
}

/// How a term's entries `(a, b)` map to its variables.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Layout {
    /// A whole symmetric `r x r` matrix variable, entry `(i, j)`, `i <= j`, at variable
    /// `offset + j (j + 1) / 2 + i` (packed upper triangle by columns): [`add_schur`] writes
    /// its part of a column of `M` contiguously.
    Packed(usize),
    /// A whole `r1 x r2` matrix variable, entry `(a, b)` at variable `offset + a + b r1`
    /// (column-major): written contiguously too.
    ColumnMajor(usize),
    /// Any other: gathered by [`ByVariable::pairs`] and [`ByVariable::singles`].
    Scattered,
}

impl ByVariable {
    fn of(t: &super::FactoredTerm) -> Self {
        let (r1, r2) = (t.p.ncols(), t.q.ncols());
        let offset = t.entries.first().map_or(0, |e| e.2);
        let whole = t.entries.len() == r1 * r2
            && t.entries
                .iter()
                .enumerate()
                .all(|(k, &(a, b, _))| (a, b) == (k % r1, k / r1));
        let packed = whole
            && r1 == r2
            && t.entries.iter().all(|&(a, b, v)| {
                let (i, j) = (a.min(b), a.max(b));
                v == offset + j * (j + 1) / 2 + i
            });
        let column_major = whole && t.entries.iter().enumerate().all(|(k, e)| e.2 == offset + k);
        let layout = match (packed, column_major) {
            (true, _) => Layout::Packed(offset),
            (_, true) => Layout::ColumnMajor(offset),
            _ => Layout::Scattered,
        };
        // The places by variable: for gathering (the scattered layout) and for summing
        // `T_cd` over the places of a variable of `g` (every layout).
        let mut sorted = t.entries.clone();
        sorted.sort_by_key(|&(a, b, v)| (v, b, a));
        let (mut pairs, mut singles) = (Vec::new(), Vec::new());
        let mut i = 0;
        while i < sorted.len() {
            let (a1, b1, v) = sorted[i];
            match sorted.get(i + 1) {
                Some(&(a2, b2, w)) if w == v => {
                    pairs.push((a1, b1, a2, b2, v));
                    i += 2;
                }
                _ => {
                    singles.push((a1, b1, v));
                    i += 1;
                }
            }
        }
        ByVariable { pairs, singles, layout }
    }
}

/// The [`ByVariable`] index of each of `b`'s terms.
pub(super) fn block_index(b: &LmiBlock) -> Vec<ByVariable> {
    b.terms.iter().map(ByVariable::of).collect()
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
/// `Q_f^T X P_g`, `P_f^T Zi Q_g` and their six siblings. For one entry `(c, d)` of `g` the
/// traces over all `(a, b)` of `f` form the `r1f x r2f` matrix `T_cd` of rank four,
/// `T_cd(a, b) = (P_f^T Zi Q_g)(a, d) (Q_f^T X P_g)(b, c) + (P_f^T Zi P_g)(a, c) (Q_f^T X
/// Q_g)(b, d) + (P_f^T X P_g)(a, c) (Q_f^T Zi Q_g)(b, d) + (P_f^T X Q_g)(a, d) (Q_f^T Zi
/// P_g)(b, c)`. A term whose entries fill most of its variable matrix (a matrix variable)
/// has `T_cd` formed by contiguous, vectorised loops (the sum over the places of `g`'s
/// variable, [`ByVariable`]) and gathered by `f`'s variables; a sparse one (a scalar, a few
/// entries) has each trace formed alone. `index` is `b`'s [`block_index`].
pub(super) fn add_schur(b: &LmiBlock, index: &[ByVariable], x: &Mat<f64>, zi: &Mat<f64>, m: &mut Mat<f64>) {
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
    let mut t_cd = Vec::new();
    for (fi, f) in b.terms.iter().enumerate() {
        for (gi, g) in b.terms.iter().enumerate().skip(fi) {
            let sg = &sided[gi];
            // Column-indexed by g's (c, d), contiguous in f's (a, b).
            let pair = Pair {
                qxp: Dense::of(mul(f.q.transpose(), sg.xp.as_ref())), // r2f x r1g
                qxq: Dense::of(mul(f.q.transpose(), sg.xq.as_ref())), // r2f x r2g
                pxp: Dense::of(mul(f.p.transpose(), sg.xp.as_ref())), // r1f x r1g
                pxq: Dense::of(mul(f.p.transpose(), sg.xq.as_ref())), // r1f x r2g
                pzq: Dense::of(mul(f.p.transpose(), sg.zq.as_ref())), // r1f x r2g
                pzp: Dense::of(mul(f.p.transpose(), sg.zp.as_ref())), // r1f x r1g
                qzq: Dense::of(mul(f.q.transpose(), sg.zq.as_ref())), // r2f x r2g
                qzp: Dense::of(mul(f.q.transpose(), sg.zp.as_ref())), // r2f x r1g
            };
            // Only M[v, w] is written (v from f, w from g, the inner loop running down a
            // column); `symmetrize_schur` adds the transpose afterwards, so a pair f = g,
            // which meets both orders itself, counts half.
            let kk = f.k * g.k * if fi == gi { 0.5 } else { 1.0 };
            let (r1, r2) = (f.p.ncols(), f.q.ncols());
            if 2 * f.entries.len() >= r1 * r2 {
                let (fx, gx) = (&index[fi], &index[gi]);
                let places = gx
                    .pairs
                    .iter()
                    .map(|&(c1, d1, c2, d2, w)| ([(c1, d1), (c2, d2)], 2, w))
                    .chain(gx.singles.iter().map(|&(c, d, w)| ([(c, d), (c, d)], 1, w)));
                for (cd, count, w) in places {
                    let col = col_slice(m, w);
                    match fx.layout {
                        Layout::Packed(offset) => {
                            pair.add_packed(&cd[..count], r1, kk, &mut col[offset..]);
                            continue;
                        }
                        Layout::ColumnMajor(offset) => {
                            pair.add_column_major(&cd[..count], r1, kk, &mut col[offset..offset + r1 * r2]);
                            continue;
                        }
                        Layout::Scattered => {}
                    }
                    t_cd.clear();
                    t_cd.resize(r1 * r2, 0.0);
                    pair.add_column_major(&cd[..count], r1, 1.0, &mut t_cd);
                    for &(a1, b1, a2, b2, v) in &fx.pairs {
                        col[v] += kk * (t_cd[a1 + b1 * r1] + t_cd[a2 + b2 * r1]);
                    }
                    for &(a, bb, v) in &fx.singles {
                        col[v] += kk * t_cd[a + bb * r1];
                    }
                }
            } else {
                for &(c, d, w) in &g.entries {
                    let col = col_slice(m, w);
                    for &(a, bb, v) in &f.entries {
                        col[v] += kk * pair.at(a, bb, c, d);
                    }
                }
            }
        }
    }
}

/// Column `w` of `m` as a slice.
fn col_slice(m: &mut Mat<f64>, w: usize) -> &mut [f64] {
    m.col_mut(w)
        .try_as_col_major_mut()
        .expect("an owned matrix's columns are contiguous")
        .as_slice_mut()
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

#[cfg(test)]
mod tests;
