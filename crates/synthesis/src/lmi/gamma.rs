//! The optimal gamma of the output-feedback problem from the projected LMIs (controller
//! variables eliminated), re-solved in coordinates that balance `R` and `S`.

use crate::error::{Result, SynthesisError};
use crate::plant::Blocks;
use crate::sdp::{Backend, Lmi, Sdp, Var};
use lti::conic::{ConicOutcome, Inexact};
use lti::matrix::{eye, stack_cols};
use lti::Mat;

/// Orthonormal basis of the null space of `m` (SVD; singular values below `1e-12 sigma_max`
/// count as zero).
fn null_basis(m: &Mat<f64>) -> Result<Mat<f64>> {
    let svd = m.as_ref().svd().map_err(|_| lti::LtiError::Decomposition {
        what: "SVD for a null space".into(),
    })?;
    let s = svd.S().column_vector();
    let smax = if s.nrows() > 0 { s[0] } else { 0.0 };
    let r = (0..s.nrows())
        .filter(|&i| s[i] > 1e-12 * smax.max(f64::MIN_POSITIVE))
        .count();
    let nc = m.ncols();
    Ok(svd.V().submatrix(0, r, nc, nc - r).to_owned())
}

/// Minimal gamma of the conditioned plant from the projected LMIs of Gahinet & Apkarian
/// (1994, Thm 4.3), variables `R (= Y), S (= X)` and gamma only:
/// `N_R^T [[A R + R A^T, R C1^T, B1], [C1 R, -gI, D11], [B1^T, D11^T, -gI]] N_R < 0` with
/// `N_R = diag(ker [B2^T, D12^T], I)`, the dual inequality on `ker [C2, D21]`, and
/// `[[R, I], [I, S]] >= 0`. Eliminating the controller variables removes the free directions
/// that stall an interior-point method near the optimum. For a polytope (Apkarian, Gahinet &
/// Becker, "Self-scheduled H-infinity control of linear parameter-varying systems",
/// Automatica 31, 1995, Thm 4.2 / Apkarian & Gahinet, IEEE TAC 40, 1995, Thm 4.2) the two
/// projected inequalities hold at every vertex with one `R, S`; `B2, C2, D12, D21` are the
/// same at all vertices, so are the null spaces.
///
/// Objectives of one projected-LMI round and whether it converged.
pub(crate) struct Round {
    primal: f64,
    dual: f64,
    converged: bool,
}

/// The null spaces of the projected LMIs: of `[B2^T, D12^T]` (the primal inequality's `(x, z)`
/// rows) and of `[C2, D21]` (the dual's `(x, w)` rows); the same at every vertex of a polytope.
pub(super) fn null_bases(b: &Blocks) -> Result<(Mat<f64>, Mat<f64>)> {
    Ok((
        null_basis(&stack_cols(b.b2.transpose(), b.d12.transpose()))?,
        null_basis(&stack_cols(b.c2.as_ref(), b.d21.as_ref()))?,
    ))
}

/// One projected inequality in the generic form
/// `N^T [[a V + V a^T, V bin, cout], [bin^T V, -gI, d^T], [cout^T, d, -gI]] N < 0`,
/// `N = diag(basis, I)`, `basis` split into its `n` state rows and `nin` input rows.
pub(super) struct ProjectedForm<'a> {
    basis: &'a Mat<f64>,
    n: usize,
    nin: usize,
    a: Mat<f64>,
    bin: Mat<f64>,
    cout: Mat<f64>,
    d: Mat<f64>,
}

/// The primal form (`V = R = Y`, on `ker [B2^T, D12^T]`) and the dual form (`V = S = X`, on
/// `ker [C2, D21]`) of one vertex.
pub(super) fn projected_forms<'a>(b: &Blocks, nr: &'a Mat<f64>, ns: &'a Mat<f64>) -> [ProjectedForm<'a>; 2] {
    let (n, m1, _, p1, _) = b.dims();
    [
        ProjectedForm {
            basis: nr,
            n,
            nin: p1,
            a: b.a.clone(),
            bin: b.c1.transpose().to_owned(),
            cout: b.b1.clone(),
            d: b.d11.transpose().to_owned(),
        },
        ProjectedForm {
            basis: ns,
            n,
            nin: m1,
            a: b.a.transpose().to_owned(),
            bin: b.b1.clone(),
            cout: b.c1.transpose().to_owned(),
            d: b.d11.clone(),
        },
    ]
}

impl ProjectedForm<'_> {
    /// The inequality as `-(...) - t I >= 0` with `V = sum_i c_i V_i` (`v`), `k Q` added to
    /// the `a V + V a^T` block when `extra = Some((Q, k))`, gamma the scalar variable `g` and
    /// the margin `t` the scalar variable `margin` (none: 0).
    pub fn lmi(&self, v: &[(Var, f64)], extra: Option<(Var, f64)>, g: usize, margin: Option<usize>) -> Lmi {
        let (n, nin) = (self.n, self.nin);
        let k = self.basis.ncols();
        let nout = self.cout.ncols();
        let nx = self.basis.as_ref().subrows(0, n).to_owned();
        let nz = self.basis.as_ref().subrows(n, nin).to_owned();
        let mut l = Lmi::new(k + nout);
        let nxt_a = nx.transpose() * &self.a;
        let nzt_bint = nz.transpose() * self.bin.transpose();
        for &(var, c) in v {
            l.term((0, 0), Some(nxt_a.as_ref()), var, Some(nx.as_ref()), -c, true);
            l.term((0, 0), Some(nzt_bint.as_ref()), var, Some(nx.as_ref()), -c, true);
        }
        if let Some((q, c)) = extra {
            l.term((0, 0), Some(nx.transpose()), q, Some(nx.as_ref()), -c, false);
        }
        l.scalar_matrix(0, 0, g, (nz.transpose() * &nz).as_ref(), 1.0, false);
        let off = nx.transpose() * &self.cout + nz.transpose() * self.d.transpose();
        l.constant(0, k, off.as_ref(), -1.0, true);
        l.scalar_identity(k, nout, g, 1.0);
        if let Some(t) = margin {
            l.scalar_identity(0, k + nout, t, -1.0);
        }
        l
    }
}

fn projected_gamma(vertices: &[Blocks], backend: Backend, regularization: f64) -> Result<(Round, Mat<f64>, Mat<f64>)> {
    let n = vertices[0].a.nrows();
    let mut sdp = Sdp::new();
    sdp.backend = backend;
    // A round that stops short is still used for its coordinates: no clarabel re-solve per
    // round ([`optimal_gamma_round`] repeats the rounds with clarabel when none converged).
    sdp.fallback = false;
    // The coordinates are chosen by `optimal_gamma` (contragredient balancing of R and S);
    // clarabel's equilibration rescales R and S unevenly again. Measured on p1: 2.40082 without
    // it, 2.40223 with it (Riccati 2.39982).
    sdp.equilibrate = false;
    sdp.regularization = regularization;
    let r = sdp.sym(n);
    let s = sdp.sym(n);
    let g = sdp.scalar();
    sdp.c[g] = 1.0;
    let (nr, ns) = null_bases(&vertices[0])?;
    for b in vertices {
        let [primal, dual] = projected_forms(b, &nr, &ns);
        sdp.add(primal.lmi(&[(r, 1.0)], None, g, None));
        sdp.add(dual.lmi(&[(s, 1.0)], None, g, None));
    }
    let mut c = Lmi::new(2 * n);
    c.term((0, 0), None, r, None, 1.0, false);
    c.term((n, n), None, s, None, 1.0, false);
    c.constant(n, 0, eye(n).as_ref(), 1.0, true);
    sdp.add(c);
    let what = "H-infinity LMI (projected), minimal gamma";
    let (sol, converged) = match sdp.solve(what)? {
        ConicOutcome::Solved(sol) => (sol, true),
        // Reduced accuracy counts as a converged round: the gamma found is only a target for
        // the controller SDP, whose result is certified independently on the plant.
        ConicOutcome::Inexact {
            solution,
            reason: Inexact::ReducedAccuracy,
        } => (solution, true),
        // Iteration limit or numerical stall: the last iterate still gives coordinates for the
        // next balancing round, but its gamma is not used.
        ConicOutcome::Inexact { solution, .. } => (solution, false),
        other @ ConicOutcome::Infeasible { .. } => {
            return Err(SynthesisError::Solver {
                what: what.into(),
                status: other.status_text(),
            })
        }
    };
    let (rv, sv) = (r.value(&sol.x), s.value(&sol.x));
    Ok((
        Round {
            primal: sol.primal_objective,
            dual: sol.dual_objective,
            converged,
        },
        rv,
        sv,
    ))
}

/// Symmetric eigendecomposition `M = U diag(l) U^T`.
pub(super) fn sym_eig(m: &Mat<f64>) -> Result<(Vec<f64>, Mat<f64>)> {
    let e = lti::matrix::symmetrize(m.as_ref())
        .as_ref()
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|_| lti::LtiError::Decomposition {
            what: "symmetric eigendecomposition".into(),
        })?;
    let n = m.nrows();
    Ok(((0..n).map(|i| e.S().column_vector()[i]).collect(), e.U().to_owned()))
}

/// Contragredient transformation `T` with `T^T S T = T^-1 R T^-T = Sigma` (diagonal), from
/// `R^1/2 S R^1/2 = W Sigma^2 W^T`: `T = R^1/2 W Sigma^-1/2` (Laub, Heath, Paige & Ward,
/// IEEE TAC 32, 1987, the balancing of two Gramians). `None` unless both are positive
/// definite.
pub(super) fn contragredient(r: &Mat<f64>, s: &Mat<f64>) -> Result<Option<Mat<f64>>> {
    let n = r.nrows();
    let (lr, ur) = sym_eig(r)?;
    if lr.iter().any(|&v| !(v > 0.0)) {
        return Ok(None);
    }
    let rh = Mat::from_fn(n, n, |i, j| {
        (0..n).map(|k| ur[(i, k)] * lr[k].sqrt() * ur[(j, k)]).sum::<f64>()
    });
    let (l2, w) = sym_eig(&(&rh * s * &rh))?;
    if l2.iter().any(|&v| !(v > 0.0)) {
        return Ok(None);
    }
    Ok(Some(Mat::from_fn(n, n, |i, j| {
        (0..n).map(|k| rh[(i, k)] * w[(k, j)]).sum::<f64>() / l2[j].sqrt().sqrt()
    })))
}

/// The optimal gamma by the projected LMIs, re-solved in the coordinates that balance the
/// previous round's `R` and `S` (at most four rounds, until gamma moves by less than 1e-5).
/// Near the optimum `R` and `S` span many decades on a badly scaled plant and the interior-
/// point method stalls; after one contragredient balancing both are close to the identity.
/// Returns `(primal, dual, vertices in the final coordinates)`.
pub(crate) fn optimal_gamma(vertices: &[Blocks]) -> Result<(f64, f64, Vec<Blocks>)> {
    optimal_gamma_round(vertices).map(|b| (b.primal, b.dual, b.blocks))
}

/// The best round of [`optimal_gamma`]: its objectives, coordinates and `R (= Y), S (= X)`.
pub(crate) struct BestRound {
    /// Primal objective (gamma).
    pub primal: f64,
    /// Dual objective.
    pub dual: f64,
    /// The vertices in the round's coordinates.
    pub blocks: Vec<Blocks>,
    /// `R`.
    pub r: Mat<f64>,
    /// `S`.
    pub s: Mat<f64>,
}

/// [`optimal_gamma`] with the best round's `R` and `S`: the rounds by the structured
/// interior-point method, and when none of them converged, again by clarabel.
pub(crate) fn optimal_gamma_round(vertices: &[Blocks]) -> Result<BestRound> {
    rounds(vertices, Backend::Structured).or_else(|_| rounds(vertices, Backend::Clarabel))
}

fn rounds(vertices: &[Blocks], backend: Backend) -> Result<BestRound> {
    let mut cur = vertices.to_vec();
    let mut best: Option<BestRound> = None;
    let mut first: Option<f64> = None;
    for round in 0..5 {
        let (mut sol, mut r, mut s) = projected_gamma(&cur, backend, super::settings::REGULARIZATIONS[0])?;
        if round == 0 && !sol.converged && backend == Backend::Clarabel {
            // The first round in the conditioned coordinates: with a stronger KKT
            // regularisation when the default stops short (measured on the rig's FE model
            // without electronics: "numerical" at the first iteration).
            (sol, r, s) = projected_gamma(&cur, backend, super::settings::REGULARIZATIONS[1])?;
        }
        let (p, d) = (sol.primal, sol.dual);
        first.get_or_insert(p);
        let t = contragredient(&r, &s)?;
        if sol.converged {
            match &best {
                // Worse than the best round: the last balancing overshot; stop there.
                Some(b) if p >= b.primal * (1.0 - 1e-5) => break,
                _ => {
                    best = Some(BestRound {
                        primal: p,
                        dual: d,
                        blocks: cur.clone(),
                        r,
                        s,
                    })
                }
            }
        }
        match t {
            Some(t) => cur = cur.iter().map(|b| transform_blocks(b, &t)).collect::<Result<_>>()?,
            None => break,
        }
    }
    best.ok_or_else(|| SynthesisError::Solver {
        what: "H-infinity LMI (projected), minimal gamma".into(),
        status: format!(
            "no round converged (last primal objective {:.6e})",
            first.expect("one round")
        ),
    })
}

/// State transformation `x = T x~` of the blocks.
pub(super) fn transform_blocks(b: &Blocks, t: &Mat<f64>) -> Result<Blocks> {
    let ti = lti::matrix::inverse("state transformation of the LMI conditioning", t.as_ref())?;
    Ok(Blocks {
        a: &ti * &b.a * t,
        b1: &ti * &b.b1,
        b2: &ti * &b.b2,
        c1: &b.c1 * t,
        c2: &b.c2 * t,
        d11: b.d11.clone(),
        d12: b.d12.clone(),
        d21: b.d21.clone(),
        d22: b.d22.clone(),
    })
}
