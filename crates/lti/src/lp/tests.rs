//! The dense LP against analytic optima and clarabel.

use super::{solve_bounded_lp, solve_dense_lp};
use crate::conic::{Cone, ConicProgram, ConicSettings};
use crate::rng::Xorshift64;

/// A box `|x_j| <= u_j`: the optimum of `c^T x` is `-sum |c_j| u_j`, at `x = -sign(c) u`.
#[test]
fn box_constrained_lp_reaches_its_analytic_optimum() {
    let (c, u) = ([1.0, -2.0, 0.5], [3.0, 1e3, 1e-3]);
    let mut g = Vec::new();
    let mut h = Vec::new();
    for j in 0..3 {
        for sign in [1.0, -1.0] {
            let mut row = [0.0; 3];
            row[j] = sign;
            g.extend(row);
            h.push(u[j]);
        }
    }
    let sol = solve_dense_lp("box", &c, &g, &h).unwrap();
    let best: f64 = -c.iter().zip(&u).map(|(a, b): (&f64, &f64)| a.abs() * b).sum::<f64>();
    assert!(
        (sol.objective - best).abs() <= 1e-7 * best.abs(),
        "{} vs {best}",
        sol.objective
    );
    // Each coordinate to the tolerance its share of the objective allows (the gap is
    // relative to the objective, 2000 here; x[2]'s share is 5e-4).
    for j in 0..3 {
        let err = c[j].abs() * (sol.x[j] + c[j].signum() * u[j]).abs();
        assert!(err <= 1e-7 * best.abs(), "x[{j}] = {}", sol.x[j]);
    }
}

/// Random bounded programs (a box keeps them bounded, random rows cut it): the optimum
/// agrees with clarabel's on the same data, relative to the objective's size.
#[test]
fn random_lps_agree_with_the_conic_solver() {
    let mut rng = Xorshift64::new(11);
    for case in 0..20 {
        let (n, extra) = (2 + case % 12, 40 + 30 * case);
        let c: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let (mut g, mut h) = (Vec::new(), Vec::new());
        for j in 0..n {
            for sign in [1.0, -1.0] {
                let mut row = vec![0.0; n];
                row[j] = sign;
                g.extend(row);
                h.push(10.0);
            }
        }
        for _ in 0..extra {
            g.extend((0..n).map(|_| rng.normal() * 10f64.powi(case as i32 % 5 - 2)));
            h.push(1.0 + rng.normal().abs());
        }
        let m = h.len();
        let ours = solve_dense_lp("random", &c, &g, &h).unwrap();
        let mut lp = ConicProgram::new(n);
        for (j, cj) in c.iter().enumerate() {
            lp.set_objective(j, *cj).unwrap();
        }
        let entries: Vec<(usize, usize, f64)> = (0..m * n).map(|k| (k / n, k % n, g[k])).collect();
        lp.add_block(Cone::Nonnegative(m), &entries, &h).unwrap();
        let theirs = lp
            .solve("random", &ConicSettings::default())
            .unwrap()
            .solved_within("random", 1e-7)
            .unwrap();
        let scale = 1.0 + theirs.primal_objective.abs();
        assert!(
            (ours.objective - theirs.primal_objective).abs() <= 1e-6 * scale,
            "case {case} ({n} variables, {m} rows): {} vs clarabel {}",
            ours.objective,
            theirs.primal_objective
        );
        let worst = (0..m)
            .map(|i| (0..n).map(|j| g[i * n + j] * ours.x[j]).sum::<f64>() - h[i])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(worst <= 1e-7, "case {case}: constraint violated by {worst}");
    }
}

#[test]
fn an_unbounded_program_and_bad_data_are_errors() {
    // min -x s.t. -x <= 0: unbounded.
    assert!(solve_dense_lp("unbounded", &[-1.0], &[-1.0], &[0.0]).is_err());
    assert!(solve_dense_lp("shape", &[1.0, 1.0], &[1.0], &[1.0]).is_err());
    assert!(solve_dense_lp("nan", &[1.0], &[f64::NAN], &[1.0]).is_err());
}

/// `min c^T x s.t. sum x = k, 0 <= x <= 1`: the optimum takes the `k` smallest costs
/// (a fractional knapsack; `k` whole so the optimum is a vertex).
#[test]
fn bounded_lp_reaches_the_knapsack_optimum() {
    let mut rng = Xorshift64::new(5);
    for (n, k) in [(10usize, 3usize), (400, 37), (5000, 2500)] {
        let c: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let (at, u) = (vec![1.0; n], vec![1.0; n]);
        let sol = solve_bounded_lp("knapsack", &c, &at, &[k as f64], &u, None).unwrap();
        let mut sorted = c.clone();
        sorted.sort_by(f64::total_cmp);
        let best: f64 = sorted[..k].iter().sum();
        let scale = 1.0 + c.iter().map(|v| v.abs()).sum::<f64>();
        assert!(
            (sol.objective - best).abs() <= 1e-8 * scale,
            "n = {n}: {} vs the k smallest costs {best}",
            sol.objective
        );
        // The multiplier of the one constraint is the k-th / (k+1)-th cost boundary.
        assert!(
            sol.y[0] >= sorted[k - 1] - 1e-6 && sol.y[0] <= sorted[k] + 1e-6,
            "n = {n}: y = {}",
            sol.y[0]
        );
    }
}

/// Random feasible bounded programs (the right-hand side from a point inside the box): the
/// optimum agrees with clarabel's on the same data, relative to the objective's size.
#[test]
fn random_bounded_lps_agree_with_the_conic_solver() {
    let mut rng = Xorshift64::new(17);
    for case in 0..12 {
        let (m, n) = (1 + case % 6, 30 + 90 * case);
        let c: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let at: Vec<f64> = (0..n * m)
            .map(|_| rng.normal() * 10f64.powi(case as i32 % 4 - 1))
            .collect();
        let u: Vec<f64> = (0..n).map(|_| 0.5 + rng.uniform()).collect();
        let inside: Vec<f64> = u.iter().map(|v| v * (0.1 + 0.8 * rng.uniform())).collect();
        let b: Vec<f64> = (0..m)
            .map(|k| (0..n).map(|j| at[j * m + k] * inside[j]).sum())
            .collect();
        let ours = solve_bounded_lp("random", &c, &at, &b, &u, None).unwrap();
        let mut lp = ConicProgram::new(n);
        for (j, cj) in c.iter().enumerate() {
            lp.set_objective(j, *cj).unwrap();
        }
        let eq: Vec<(usize, usize, f64)> = (0..n * m).map(|e| (e % m, e / m, at[e])).collect();
        lp.add_block(Cone::Zero(m), &eq, &b).unwrap();
        let mut bounds = Vec::new();
        let mut h = Vec::new();
        for (j, uj) in u.iter().enumerate() {
            bounds.push((2 * j, j, -1.0));
            bounds.push((2 * j + 1, j, 1.0));
            h.extend([0.0, *uj]);
        }
        lp.add_block(Cone::Nonnegative(2 * n), &bounds, &h).unwrap();
        let theirs = lp
            .solve("random", &ConicSettings::default())
            .unwrap()
            .solved_within("random", 1e-7)
            .unwrap();
        let scale = 1.0 + c.iter().map(|v| v.abs()).sum::<f64>();
        assert!(
            (ours.objective - theirs.primal_objective).abs() <= 1e-7 * scale,
            "case {case} ({m} x {n}): {} vs clarabel {}",
            ours.objective,
            theirs.primal_objective
        );
        let worst = (0..m)
            .map(|k| ((0..n).map(|j| at[j * m + k] * ours.x[j]).sum::<f64>() - b[k]).abs())
            .fold(0.0f64, f64::max);
        let bsize = 1.0 + b.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-7 * bsize, "case {case}: A x = b violated by {worst}");
        assert!(
            ours.x.iter().zip(&u).all(|(x, ub)| *x >= 0.0 && x <= ub),
            "case {case}: bounds"
        );
    }
}

#[test]
fn an_infeasible_bounded_program_and_bad_data_are_errors() {
    // sum x = 3 with 0 <= x <= 1, two variables: infeasible.
    assert!(solve_bounded_lp("infeasible", &[1.0, 1.0], &[1.0, 1.0], &[3.0], &[1.0, 1.0], None).is_err());
    assert!(solve_bounded_lp("shape", &[1.0], &[1.0, 1.0], &[1.0], &[1.0], None).is_err());
    assert!(solve_bounded_lp("bound", &[1.0], &[1.0], &[0.5], &[0.0], None).is_err());
    assert!(solve_bounded_lp("start", &[1.0], &[1.0], &[0.5], &[1.0], Some(&[1.0])).is_err());
    assert!(solve_bounded_lp("nan", &[f64::NAN], &[1.0], &[0.5], &[1.0], None).is_err());
}

/// `R v` and `R^T v` by the blocked kernels sum each entry in the order of the plain loops,
/// so they equal them to the last bit, at column counts that exercise every block width and
/// on both sides of the size where `R^T v` stops blocking.
#[test]
fn blocked_products_sum_as_the_plain_loops_do() {
    use super::normal::{column_major, mul, mul_t};
    let mut rng = Xorshift64::new(9);
    for (rows, cols) in [(7, 1), (40, 3), (395, 13), (101, 17), (3000, 12), (5000, 48)] {
        let r: Vec<f64> = (0..rows * cols).map(|_| rng.normal()).collect();
        let (v, x): (Vec<f64>, Vec<f64>) = (
            (0..rows).map(|_| rng.normal()).collect(),
            (0..cols).map(|_| rng.normal()).collect(),
        );
        let mut want_t = vec![0.0; cols];
        for (row, vi) in r.chunks_exact(cols).zip(&v) {
            for (o, a) in want_t.iter_mut().zip(row) {
                *o += a * vi;
            }
        }
        let mut got_t = vec![f64::NAN; cols];
        mul_t(&r, &v, &mut got_t);
        assert_eq!(got_t, want_t, "R^T v, {rows} x {cols}");
        let want: Vec<f64> = r
            .chunks_exact(cols)
            .map(|row| row.iter().zip(&x).fold(0.0, |acc, (a, b)| acc + a * b))
            .collect();
        let mut got = vec![f64::NAN; rows];
        mul(&column_major(&r, cols), &x, &mut got);
        assert_eq!(got, want, "R v, {rows} x {cols}");
    }
}
