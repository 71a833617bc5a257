//! Tests of the Schur complement's assembly.

use super::super::ops::{add_adjoint, add_linear};
use super::super::FactoredTerm;
use super::*;
use crate::rng::Xorshift64 as Rng;

fn random(rng: &mut Rng, r: usize, c: usize) -> Mat<f64> {
    Mat::from_fn(r, c, |_, _| rng.normal())
}

/// A block with a symmetric 3x3 variable (entries 0..6, in two terms), a 2x3 general one
/// (6..12) and a scalar (12, one entry of a 3x2 variable matrix) in factored terms of
/// random factors, size 5.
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
                entries: sym_entries.clone(),
            },
            FactoredTerm {
                p: random(rng, n, 2),
                q: random(rng, n, 3),
                k: -1.3,
                entries: full_entries,
            },
            // The symmetric variable again, its entries listed by rows: grouped in
            // pairs (`ByVariable::pairs`), scattered.
            FactoredTerm {
                p: random(rng, n, 3),
                q: random(rng, n, 3),
                k: -0.4,
                entries: sym_entries.iter().map(|&(a, b, v)| (b, a, v)).collect(),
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
    add_schur(&b, &block_index(&b), &x, &zi, &mut schur);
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
fn the_index_packs_whole_symmetric_variables_and_pairs_the_rest() {
    let b = block(&mut Rng::new(3));
    let index = block_index(&b);
    assert_eq!(index[0].layout, Layout::Packed(0), "the symmetric variable by columns");
    assert_eq!(index[1].layout, Layout::ColumnMajor(6), "the general variable");
    assert_eq!(index[2].layout, Layout::Scattered, "the symmetric variable by rows");
    assert!(index[2].pairs.len() == 3 && index[2].singles.len() == 3);
    assert_eq!(index[3].layout, Layout::Scattered, "one entry");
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
        add_schur(&blocks[k], &block_index(&blocks[k]), &l[k], &zi[k], &mut one);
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
