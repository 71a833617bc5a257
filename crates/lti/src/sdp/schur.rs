//! The HKM Schur complement `M_vw = sum_k tr(F_kv L_k F_kw S_k^-1)` of a factored LMI
//! program, assembled from the factors `P, Q` of the terms (`super::ops`), its blocks split
//! over the threads in fixed groups.

use super::ops::mul;
use super::LmiBlock;
use crate::Mat;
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
        }
    }

    /// `schur <- M` for the multipliers `l` and the inverse slacks `s_inv` of `blocks`.
    pub(super) fn assemble(&mut self, blocks: &[LmiBlock], l: &[Mat<f64>], s_inv: &[Mat<f64>], schur: &mut Mat<f64>) {
        let sum = |group: &[usize], into: &mut Mat<f64>| {
            into.fill(0.0);
            for &k in group {
                add_schur(&blocks[k], &l[k], &s_inv[k], into);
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
/// has `T_cd` formed by contiguous, vectorised loops and gathered by its entries; a sparse
/// one (a scalar, a few entries) has each trace formed alone. Both sum the same products in
/// the same order.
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
            let dense = 2 * f.entries.len() >= r1 * r2;
            for &(c, d, w) in &g.entries {
                let col = m
                    .col_mut(w)
                    .try_as_col_major_mut()
                    .expect("an owned matrix's columns are contiguous")
                    .as_slice_mut();
                if dense {
                    pair.fill(c, d, r1, r2, &mut t_cd);
                    for &(a, bb, v) in &f.entries {
                        col[v] += kk * t_cd[a + bb * r1];
                    }
                } else {
                    for &(a, bb, v) in &f.entries {
                        col[v] += kk * pair.at(a, bb, c, d);
                    }
                }
            }
        }
    }
}

/// The eight products of a term pair's factors with `X` and `Zi` ([`add_schur`]).
struct Pair {
    qxp: Dense,
    qxq: Dense,
    pxp: Dense,
    pxq: Dense,
    pzq: Dense,
    pzp: Dense,
    qzq: Dense,
    qzp: Dense,
}

impl Pair {
    /// `T_cd(a, b)`.
    #[inline(always)]
    fn at(&self, a: usize, b: usize, c: usize, d: usize) -> f64 {
        self.qxp.at(b, c) * self.pzq.at(a, d)
            + self.qxq.at(b, d) * self.pzp.at(a, c)
            + self.pxp.at(a, c) * self.qzq.at(b, d)
            + self.pxq.at(a, d) * self.qzp.at(b, c)
    }

    /// `out <- T_cd`, `r1 x r2` column-major.
    fn fill(&self, c: usize, d: usize, r1: usize, r2: usize, out: &mut Vec<f64>) {
        out.clear();
        out.resize(r1 * r2, 0.0);
        let (zq_d, zp_c, xp_c, xq_d) = (self.pzq.col(d), self.pzp.col(c), self.pxp.col(c), self.pxq.col(d));
        let (xp_c2, xq_d2, zq_d2, zp_c2) = (self.qxp.col(c), self.qxq.col(d), self.qzq.col(d), self.qzp.col(c));
        for (bb, t) in out.chunks_exact_mut(r1).enumerate() {
            let (k1, k2, k3, k4) = (xp_c2[bb], xq_d2[bb], zq_d2[bb], zp_c2[bb]);
            for (a, ta) in t.iter_mut().enumerate() {
                *ta = k1 * zq_d[a] + k2 * zp_c[a] + xp_c[a] * k3 + xq_d[a] * k4;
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

    /// Column `j`.
    fn col(&self, j: usize) -> &[f64] {
        &self.data[j * self.rows..(j + 1) * self.rows]
    }
}

#[cfg(test)]
mod tests {
    use super::super::ops::{add_adjoint, add_linear};
    use super::super::FactoredTerm;
    use super::*;
    use crate::rng::Xorshift64 as Rng;

    fn random(rng: &mut Rng, r: usize, c: usize) -> Mat<f64> {
        Mat::from_fn(r, c, |_, _| rng.normal())
    }

    /// A block with a symmetric 3x3 variable (entries 0..6), a 2x3 general one (6..12) and a
    /// scalar (12, one entry of a 3x2 variable matrix) in factored terms of random factors, size 5.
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
                // One entry of a 3 x 2 variable matrix: the sparse path of `add_schur`.
                FactoredTerm {
                    p: random(rng, n, 3),
                    q: random(rng, n, 2),
                    k: 0.5,
                    entries: vec![(2, 1, 12)],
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

    #[test]
    fn grouped_assembly_is_the_sum_over_the_blocks() {
        let mut rng = Rng::new(11);
        let blocks: Vec<LmiBlock> = (0..5).map(|_| block(&mut rng)).collect();
        let spd = |rng: &mut Rng| {
            let a = random(rng, 5, 5);
            &a * a.transpose() + crate::matrix::eye(5)
        };
        let l: Vec<Mat<f64>> = (0..5).map(|_| spd(&mut rng)).collect();
        let zi: Vec<Mat<f64>> = (0..5).map(|_| spd(&mut rng)).collect();
        let m = 13;
        let mut one = Mat::zeros(m, m);
        for k in 0..5 {
            add_schur(&blocks[k], &l[k], &zi[k], &mut one);
        }
        symmetrize_schur(&mut one);
        for groups in [1, 2, 3, 5] {
            let mut a = SchurAssembly::grouped(&blocks, m, groups);
            assert_eq!(a.groups.len(), groups);
            let mut all: Vec<usize> = a.groups.concat();
            all.sort();
            assert_eq!(all, (0..5).collect::<Vec<_>>(), "each block in one group");
            // Twice: the partial sums are cleared between assemblies.
            let mut out = Mat::zeros(m, m);
            for _ in 0..2 {
                a.assemble(&blocks, &l, &zi, &mut out);
            }
            let scale = crate::matrix::norm_fro(one.as_ref());
            let diff = crate::matrix::norm_fro((&out - &one).as_ref());
            assert!(diff <= 1e-13 * scale, "{groups} groups: {diff} against {scale}");
        }
    }
}
