//! The structured LMI interior-point method (`lti::sdp`) on programs with known optima
//! (Vandenberghe & Boyd, "Semidefinite programming", SIAM Review 38, 1996, Sec. 2: the
//! largest eigenvalue and the Lyapunov inequality as SDPs) and against clarabel
//! (`lti::conic`) on the same random programs.

use lti::conic::{psd_row, Cone, ConicOutcome, ConicProgram, ConicSettings, Inexact, PSD_OFF_DIAGONAL_SCALE};
use lti::matrix::eye;
use lti::rng::Xorshift64;
use lti::sdp::{FactoredTerm, IpmSettings, LinearRow, LmiBlock, LmiProgram};
use lti::Mat;

fn random(rng: &mut Xorshift64, r: usize, c: usize) -> Mat<f64> {
    Mat::from_fn(r, c, |_, _| rng.normal())
}

fn solved(out: ConicOutcome, row: &str) -> lti::conic::ConicSolution {
    match out {
        ConicOutcome::Solved(s) => s,
        ConicOutcome::Inexact {
            solution,
            reason: Inexact::ReducedAccuracy,
        } => solution,
        other => panic!("{row}: {}", other.status_text()),
    }
}

/// `t I - A >= 0`: the scalar `t` as one factored term `t I`.
fn lambda_max_program(a: &Mat<f64>) -> LmiProgram {
    let n = a.nrows();
    LmiProgram {
        objective: vec![1.0],
        blocks: vec![LmiBlock {
            constant: -a.clone(),
            terms: vec![FactoredTerm {
                p: eye(n),
                q: eye(n),
                k: 0.5,
                entries: (0..n).map(|i| (i, i, 0)).collect(),
            }],
        }],
        linear: vec![],
    }
}

#[test]
fn largest_eigenvalue_is_the_optimum() {
    let mut rng = Xorshift64::new(11);
    for n in [3, 8, 20] {
        let b = random(&mut rng, n, n);
        let a = Mat::from_fn(n, n, |i, j| 0.5 * (b[(i, j)] + b[(j, i)]));
        let s = solved(
            lambda_max_program(&a)
                .solve("lambda max", &IpmSettings::default())
                .unwrap(),
            "Vandenberghe & Boyd 1996, largest eigenvalue",
        );
        let e = a.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        let lmax = e.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        // The solve's relative gap tolerance is 1e-9; the eigenvalues are O(sqrt n).
        assert!(
            (s.x[0] - lmax).abs() <= 1e-7 * (1.0 + lmax.abs()),
            "Vandenberghe & Boyd 1996, largest eigenvalue, n = {n}: {} vs {lmax}",
            s.x[0]
        );
    }
}

/// `min trace P` s.t. `-(A^T P + P A) - Q >= 0`, `P` symmetric (Lyapunov inequality):
/// for a stable `A` the optimum is the solution of `A^T P + P A + Q = 0` (the inequality is
/// tight at the minimal trace), here checked against the trace of the Lyapunov solution.
#[test]
fn lyapunov_inequality_reaches_the_lyapunov_solution() {
    let n = 4;
    let a = Mat::from_fn(n, n, |i, j| match (i, j) {
        _ if i == j => -1.0 - i as f64,
        _ if j == i + 1 => 0.5,
        _ => 0.0,
    });
    let q = eye(n);
    let mut entries = Vec::new();
    let mut objective = vec![0.0; n * (n + 1) / 2];
    for b in 0..n {
        for r in 0..n {
            let (i, j) = if r <= b { (r, b) } else { (b, r) };
            entries.push((r, b, j * (j + 1) / 2 + i));
        }
        objective[b * (b + 1) / 2 + b] = 1.0;
    }
    // -(A^T P + P A) = k (P_f V Q_f^T + Q_f V^T P_f^T) with P_f = A^T, Q_f = I, k = -1.
    let program = LmiProgram {
        objective,
        blocks: vec![LmiBlock {
            constant: -q.clone(),
            terms: vec![FactoredTerm {
                p: a.transpose().to_owned(),
                q: eye(n),
                k: -1.0,
                entries,
            }],
        }],
        linear: vec![],
    };
    let s = solved(program.solve("lyapunov", &IpmSettings::default()).unwrap(), "Lyapunov");
    let p = lti::lyap::lyap(a.transpose(), q.as_ref()).unwrap().x;
    let trace: f64 = (0..n).map(|i| p[(i, i)]).sum();
    assert!(
        (s.primal_objective - trace).abs() <= 1e-6 * trace,
        "Vandenberghe & Boyd 1996, Lyapunov inequality: trace {} vs {trace}",
        s.primal_objective
    );
}

/// A random feasible, bounded program: two blocks with a symmetric 3x3 and a general 2x3
/// variable, `x_v <= 5` rows; solved here and by clarabel on the expanded form.
#[test]
fn random_programs_agree_with_clarabel() {
    for seed in 1..4 {
        let mut rng = Xorshift64::new(seed);
        let nvar = 6 + 6;
        let mut blocks = Vec::new();
        for size in [5, 7] {
            let mut sym = Vec::new();
            for b in 0..3 {
                for a in 0..3 {
                    let (i, j) = if a <= b { (a, b) } else { (b, a) };
                    sym.push((a, b, j * (j + 1) / 2 + i));
                }
            }
            let full = (0..3)
                .flat_map(|b| (0..2).map(move |a| (a, b, 6 + b * 2 + a)))
                .collect();
            // A positive definite constant keeps x = 0 strictly feasible.
            let c = random(&mut rng, size, size);
            blocks.push(LmiBlock {
                constant: &c * c.transpose() + eye(size),
                terms: vec![
                    FactoredTerm {
                        p: random(&mut rng, size, 3),
                        q: random(&mut rng, size, 3),
                        k: 0.3,
                        entries: sym,
                    },
                    FactoredTerm {
                        p: random(&mut rng, size, 2),
                        q: random(&mut rng, size, 3),
                        k: -0.4,
                        entries: full,
                    },
                ],
            });
        }
        let objective: Vec<f64> = (0..nvar).map(|_| rng.normal()).collect();
        let linear: Vec<LinearRow> = (0..nvar)
            .flat_map(|v| {
                [
                    LinearRow {
                        g: vec![(v, 1.0)],
                        h: 5.0,
                    },
                    LinearRow {
                        g: vec![(v, -1.0)],
                        h: 5.0,
                    },
                ]
            })
            .collect();
        let program = LmiProgram {
            objective: objective.clone(),
            blocks,
            linear,
        };
        let ours = solved(
            program.clone().solve("random", &IpmSettings::default()).unwrap(),
            &format!("random program, seed {seed}"),
        );
        // The same program for clarabel: each block's svec, the box as nonnegative rows.
        let mut c = ConicProgram::new(nvar);
        for (v, o) in objective.iter().enumerate() {
            c.set_objective(v, *o).unwrap();
        }
        let rows: Vec<(usize, usize, f64)> = program
            .linear
            .iter()
            .enumerate()
            .flat_map(|(r, row)| row.g.iter().map(move |&(v, g)| (r, v, g)))
            .collect();
        let rhs: Vec<f64> = program.linear.iter().map(|r| r.h).collect();
        c.add_block(Cone::Nonnegative(rhs.len()), &rows, &rhs).unwrap();
        for (k, b) in program.blocks.iter().enumerate() {
            let n = b.constant.nrows();
            let scale = |i: usize, j: usize| if i == j { 1.0 } else { PSD_OFF_DIAGONAL_SCALE };
            let mut rhs = vec![0.0; n * (n + 1) / 2];
            let mut entries = Vec::new();
            for j in 0..n {
                for i in 0..=j {
                    rhs[psd_row(i, j)] = scale(i, j) * b.constant[(i, j)];
                }
            }
            // F_v from the structured program itself: S(e_v) - S(0).
            let zero = program.lmi_values(&vec![0.0; nvar]);
            for v in 0..nvar {
                let mut e = vec![0.0; nvar];
                e[v] = 1.0;
                let f = &program.lmi_values(&e)[k] - &zero[k];
                for j in 0..n {
                    for i in 0..=j {
                        if f[(i, j)] != 0.0 {
                            entries.push((psd_row(i, j), v, -scale(i, j) * f[(i, j)]));
                        }
                    }
                }
            }
            c.add_block(Cone::PsdTriangle(n), &entries, &rhs).unwrap();
        }
        let theirs = solved(
            c.solve("random", &ConicSettings::default()).unwrap(),
            &format!("clarabel on the random program, seed {seed}"),
        );
        // Both to ~1e-8 relative gap; the optima agree to 1e-6 relative.
        assert!(
            (ours.primal_objective - theirs.primal_objective).abs() <= 1e-6 * (1.0 + theirs.primal_objective.abs()),
            "random program, seed {seed}: structured {} vs clarabel {}",
            ours.primal_objective,
            theirs.primal_objective
        );
        // The returned point satisfies every LMI (smallest eigenvalue >= -1e-8 scaled).
        for s in program.lmi_values(&ours.x) {
            let e = s.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
            assert!(e[0] >= -1e-8 * (1.0 + e[e.len() - 1].abs()), "seed {seed}: {e:?}");
        }
    }
}

/// `t I - I >= 0` and `t <= 0`: no point. The solver must not report a solution.
#[test]
fn an_infeasible_program_is_never_solved() {
    let mut p = lambda_max_program(&eye(3));
    p.linear.push(LinearRow {
        g: vec![(0, 1.0)],
        h: 0.0,
    });
    let out = p.solve("infeasible", &IpmSettings::default()).unwrap();
    assert!(
        !matches!(out, ConicOutcome::Solved(_))
            && !matches!(
                out,
                ConicOutcome::Inexact {
                    reason: Inexact::ReducedAccuracy,
                    ..
                }
            ),
        "{out:?}"
    );
}

#[test]
fn bad_programs_are_refused() {
    let mut p = lambda_max_program(&eye(2));
    p.blocks[0].terms[0].entries.push((0, 0, 3));
    assert!(p.solve("bad", &IpmSettings::default()).is_err());
    let mut p = lambda_max_program(&eye(2));
    p.objective[0] = f64::NAN;
    assert!(p.solve("bad", &IpmSettings::default()).is_err());
    let mut p = lambda_max_program(&eye(2));
    p.blocks[0].terms[0].p = eye(3);
    assert!(p.solve("bad", &IpmSettings::default()).is_err());
}
