//! A small builder for semidefinite programs with matrix variables. Constraints are
//! `S(x) = F0 + sum_v x_v F_v >= 0` for symmetric `S`, written blockwise as affine expressions
//! `L V R` of matrix variables and kept in that factored form.
//!
//! Solved by `lti::sdp`, the structured interior-point method that assembles its Schur
//! complement from the factors (on p1's output-feedback LMIs 7-15 ms per iteration against
//! clarabel's 150-300 ms, and a more accurate optimum: 1e-6 from the Riccati gamma against
//! 4e-4), and, where it stops short of clarabel's reduced tolerances, by clarabel (Goulart &
//! Chen, "Clarabel: an interior-point solver for conic programs with quadratic objectives",
//! 2024) on the expanded program: PSD-triangle blocks (the scaled `svec` of `S`) in
//! `lti::conic`. clarabel's homogeneous embedding copes with programs whose multipliers have
//! no interior and certifies infeasibility, which the structured method only suspects.

use crate::error::Result;
use faer::MatRef;
use lti::conic::{psd_row, Cone, ConicOutcome, ConicProgram, ConicSettings, Inexact, PSD_OFF_DIAGONAL_SCALE};
use lti::matrix::eye;
use lti::sdp::{FactoredTerm, IpmSettings, LinearRow, LmiBlock, LmiProgram};
use lti::Mat;

/// A matrix variable: its offset in the variable vector and its shape.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Var {
    /// Symmetric `n x n`, `n (n + 1) / 2` scalars (upper triangle, column-major).
    Sym { offset: usize, n: usize },
    /// General `rows x cols`, column-major.
    Full { offset: usize, rows: usize, cols: usize },
}

impl Var {
    fn len(&self) -> usize {
        match *self {
            Var::Sym { n, .. } => n * (n + 1) / 2,
            Var::Full { rows, cols, .. } => rows * cols,
        }
    }

    /// Index of the diagonal entry `(i, i)` of a symmetric variable (`None` for a general
    /// one or out of range).
    pub fn diagonal_index(&self, i: usize) -> Option<usize> {
        match *self {
            Var::Sym { offset, n } if i < n => Some(offset + i * (i + 1) / 2 + i),
            _ => None,
        }
    }

    /// The value of the variable in a solution vector.
    pub fn value(&self, x: &[f64]) -> Mat<f64> {
        match *self {
            Var::Sym { offset, n } => Mat::from_fn(n, n, |i, j| {
                let (a, b) = if i <= j { (i, j) } else { (j, i) };
                x[offset + b * (b + 1) / 2 + a]
            }),
            Var::Full { offset, rows, cols } => Mat::from_fn(rows, cols, |i, j| x[offset + j * rows + i]),
        }
    }
}

/// One linear matrix inequality `S(x) >= 0` of size `size`: a constant and factored terms
/// `k (P V Q^T + Q V^T P^T)` ([`lti::sdp::FactoredTerm`]), kept factored for the structured
/// interior-point method and expanded entry by entry for clarabel.
pub(crate) struct Lmi {
    size: usize,
    constant: Mat<f64>,
    terms: Vec<FactoredTerm>,
}

/// `m` (`rows x cols`) placed at row `r0` of a `size x cols` matrix.
fn embed(size: usize, r0: usize, m: MatRef<'_, f64>) -> Mat<f64> {
    let mut e = Mat::zeros(size, m.ncols());
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            e[(r0 + i, j)] = m[(i, j)];
        }
    }
    e
}

impl Lmi {
    /// An empty inequality of the given size.
    pub fn new(size: usize) -> Self {
        Lmi {
            size,
            constant: Mat::zeros(size, size),
            terms: Vec::new(),
        }
    }

    /// Adds `k M` at block position `(r0, c0)` and, when `mirror`, its transpose at `(c0, r0)`.
    pub fn constant(&mut self, r0: usize, c0: usize, m: MatRef<'_, f64>, k: f64, mirror: bool) {
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                let v = k * m[(i, j)];
                if v != 0.0 {
                    self.constant[(r0 + i, c0 + j)] += v;
                    if mirror {
                        self.constant[(c0 + j, r0 + i)] += v;
                    }
                }
            }
        }
    }

    /// A term's coefficient: a mirrored term is `k (P V Q^T + its transpose)`; an unmirrored
    /// one is symmetric by itself (a diagonal block), `k P V Q^T = (k / 2) (P V Q^T + its
    /// transpose)`.
    fn coefficient(k: f64, mirror: bool) -> f64 {
        if mirror {
            k
        } else {
            0.5 * k
        }
    }

    /// Adds `k s I` (`s` a scalar variable at index `var`) on the diagonal from `r0`.
    pub fn scalar_identity(&mut self, r0: usize, len: usize, var: usize, k: f64) {
        let e = embed(self.size, r0, eye(len).as_ref());
        self.terms.push(FactoredTerm {
            p: e.clone(),
            q: e,
            k: 0.5 * k,
            entries: (0..len).map(|i| (i, i, var)).collect(),
        });
    }

    /// Adds `k s M` (`s` the scalar variable at index `var`) at block position `(r0, c0)`,
    /// and its transpose at `(c0, r0)` when `mirror` (otherwise `M` is symmetric, `r0 = c0`).
    pub fn scalar_matrix(&mut self, r0: usize, c0: usize, var: usize, m: MatRef<'_, f64>, k: f64, mirror: bool) {
        debug_assert!(mirror || r0 == c0);
        self.terms.push(FactoredTerm {
            p: embed(self.size, r0, m),
            q: embed(self.size, c0, eye(m.ncols()).as_ref()),
            k: Self::coefficient(k, mirror),
            entries: (0..m.ncols()).map(|b| (b, b, var)).collect(),
        });
    }

    /// Adds `k L V R` at block position `(r0, c0)` and, when `mirror`, its transpose at
    /// `(c0, r0)` (otherwise `L V R` is symmetric, `r0 = c0`). `None` for `L` or `R` means
    /// the identity.
    pub fn term(
        &mut self,
        (r0, c0): (usize, usize),
        l: Option<MatRef<'_, f64>>,
        v: Var,
        r: Option<MatRef<'_, f64>>,
        k: f64,
        mirror: bool,
    ) {
        if k == 0.0 {
            return;
        }
        debug_assert!(mirror || r0 == c0);
        let (vr, vc) = match v {
            Var::Sym { n, .. } => (n, n),
            Var::Full { rows, cols, .. } => (rows, cols),
        };
        let p = match l {
            Some(l) => embed(self.size, r0, l),
            None => embed(self.size, r0, eye(vr).as_ref()),
        };
        let q = match r {
            Some(r) => embed(self.size, c0, r.transpose()),
            None => embed(self.size, c0, eye(vc).as_ref()),
        };
        let mut entries = Vec::with_capacity(vr * vc);
        for b in 0..vc {
            for a in 0..vr {
                let idx = match v {
                    Var::Sym { offset, .. } => {
                        let (i, j) = if a <= b { (a, b) } else { (b, a) };
                        offset + j * (j + 1) / 2 + i
                    }
                    Var::Full { offset, rows, .. } => offset + b * rows + a,
                };
                entries.push((a, b, idx));
            }
        }
        self.terms.push(FactoredTerm {
            p,
            q,
            k: Self::coefficient(k, mirror),
            entries,
        });
    }

    /// The upper-triangle entries `(variable, row, col, coefficient)`, `row <= col`, of the
    /// variable part (duplicates not summed): clarabel's input.
    fn upper_entries(&self) -> Vec<(usize, usize, usize, f64)> {
        let mut out = Vec::new();
        for t in &self.terms {
            let nz = |m: &Mat<f64>, c: usize| -> Vec<(usize, f64)> {
                (0..m.nrows())
                    .filter(|&i| m[(i, c)] != 0.0)
                    .map(|i| (i, m[(i, c)]))
                    .collect()
            };
            let pc: Vec<_> = (0..t.p.ncols()).map(|c| nz(&t.p, c)).collect();
            let qc: Vec<_> = (0..t.q.ncols()).map(|c| nz(&t.q, c)).collect();
            for &(a, b, v) in &t.entries {
                // k (p q^T + q p^T) with p = P e_a, q = Q e_b.
                for &(i, pi) in &pc[a] {
                    for &(j, qj) in &qc[b] {
                        let c = t.k * pi * qj;
                        let (r, s) = if i <= j { (i, j) } else { (j, i) };
                        out.push((v, r, s, if i == j { 2.0 * c } else { c }));
                    }
                }
            }
        }
        out
    }

    fn block(&self) -> LmiBlock {
        LmiBlock {
            constant: self.constant.clone(),
            terms: self.terms.clone(),
        }
    }
}

/// A semidefinite program `min c^T x` subject to LMIs and scalar inequalities `g_i^T x <= h_i`.
pub(crate) struct Sdp {
    nvars: usize,
    /// Objective.
    pub c: Vec<f64>,
    lmis: Vec<Lmi>,
    linear: Vec<(Vec<(usize, f64)>, f64)>,
    /// Clarabel's Ruiz equilibration of the constraint matrix (on by default). Off where the
    /// caller has already chosen well-conditioned coordinates for the variables: the
    /// equilibration scales the variables unevenly and undoes that choice.
    pub equilibrate: bool,
    /// Gap and feasibility tolerance of the solve (default 1e-10).
    pub tolerance: f64,
    /// clarabel's static regularisation of the KKT system (default clarabel's 1e-8).
    pub regularization: f64,
    /// Which interior-point method solves it first.
    pub backend: Backend,
    /// With [`Backend::Structured`]: whether clarabel re-solves what the structured method
    /// leaves short (off where the caller has its own fallback).
    pub fallback: bool,
}

/// The interior-point method of an [`Sdp`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Backend {
    /// clarabel on the expanded program (PSD-triangle cones, dense KKT blocks).
    Clarabel,
    /// `lti::sdp`: HKM with the Schur complement assembled from the factored terms, clarabel
    /// where it stops short.
    Structured,
}

impl Sdp {
    /// An empty program.
    pub fn new() -> Self {
        Sdp {
            nvars: 0,
            c: Vec::new(),
            lmis: Vec::new(),
            linear: Vec::new(),
            equilibrate: true,
            tolerance: 1e-10,
            regularization: lti::conic::DEFAULT_STATIC_REGULARIZATION,
            backend: Backend::Structured,
            fallback: true,
        }
    }

    /// Declares a symmetric `n x n` variable.
    pub fn sym(&mut self, n: usize) -> Var {
        let v = Var::Sym { offset: self.nvars, n };
        self.nvars += v.len();
        self.c.resize(self.nvars, 0.0);
        v
    }

    /// Declares a general `rows x cols` variable.
    pub fn full(&mut self, rows: usize, cols: usize) -> Var {
        let v = Var::Full {
            offset: self.nvars,
            rows,
            cols,
        };
        self.nvars += v.len();
        self.c.resize(self.nvars, 0.0);
        v
    }

    /// Declares a scalar variable; returns its index.
    pub fn scalar(&mut self) -> usize {
        self.nvars += 1;
        self.c.resize(self.nvars, 0.0);
        self.nvars - 1
    }

    /// Adds an LMI `S(x) >= 0`.
    pub fn add(&mut self, lmi: Lmi) {
        self.lmis.push(lmi);
    }

    /// Adds `|v_i| <= b` for every scalar `v_i` of `var` (`b` the scalar variable at index
    /// `bound`).
    pub fn bound_entries(&mut self, var: Var, bound: usize) {
        let offset = match var {
            Var::Sym { offset, .. } | Var::Full { offset, .. } => offset,
        };
        for i in offset..offset + var.len() {
            self.leq(vec![(i, 1.0), (bound, -1.0)], 0.0);
            self.leq(vec![(i, -1.0), (bound, -1.0)], 0.0);
        }
    }

    /// Adds `sum g_i x_i <= h`.
    pub fn leq(&mut self, g: Vec<(usize, f64)>, h: f64) {
        self.linear.push((g, h));
    }

    /// Assembles the program for clarabel (`lti::conic`) and solves it. The outcome says
    /// whether the solve reached full accuracy, stopped inexact, or proved infeasibility;
    /// every caller decides what it accepts.
    pub fn solve(&self, what: &str) -> Result<ConicOutcome> {
        if self.backend == Backend::Structured {
            // The structured method first; what it does not solve (a stall short of the
            // reduced tolerances, typically a program whose multipliers have no interior, or
            // an infeasibility it can only suspect) goes to clarabel, whose homogeneous
            // embedding handles those cases and certifies infeasibility.
            match self.solve_structured(what)? {
                out @ (ConicOutcome::Solved(_)
                | ConicOutcome::Inexact {
                    reason: Inexact::ReducedAccuracy,
                    ..
                }) => return Ok(out),
                out if !self.fallback => return Ok(out),
                _ => {}
            }
        }
        let mut p = ConicProgram::new(self.nvars);
        for (v, c) in self.c.iter().enumerate() {
            p.set_objective(v, *c)?;
        }
        if !self.linear.is_empty() {
            let entries: Vec<(usize, usize, f64)> = self
                .linear
                .iter()
                .enumerate()
                .flat_map(|(row, (g, _))| g.iter().map(move |&(v, a)| (row, v, a)))
                .collect();
            let rhs: Vec<f64> = self.linear.iter().map(|(_, h)| *h).collect();
            p.add_block(Cone::Nonnegative(self.linear.len()), &entries, &rhs)?;
        }
        for lmi in &self.lmis {
            let nn = lmi.size;
            let scale = |i: usize, j: usize| if i == j { 1.0 } else { PSD_OFF_DIAGONAL_SCALE };
            let mut rhs = vec![0.0; nn * (nn + 1) / 2];
            for j in 0..nn {
                for i in 0..=j {
                    rhs[psd_row(i, j)] = scale(i, j) * lmi.constant[(i, j)];
                }
            }
            // s = svec(F0 + sum x F) = b - A x  =>  A = -svec(F_v).
            let entries: Vec<(usize, usize, f64)> = lmi
                .upper_entries()
                .into_iter()
                .map(|(v, i, j, c)| (psd_row(i, j), v, -scale(i, j) * c))
                .collect();
            p.add_block(Cone::PsdTriangle(nn), &entries, &rhs)?;
        }
        let settings = ConicSettings {
            max_iter: 300,
            tol_gap: self.tolerance,
            tol_feas: self.tolerance,
            equilibrate: self.equilibrate,
            static_regularization: self.regularization,
        };
        Ok(p.solve(what, &settings)?)
    }
}

impl Sdp {
    /// Solves by `lti::sdp`'s structured interior-point method.
    fn solve_structured(&self, what: &str) -> Result<ConicOutcome> {
        let program = LmiProgram {
            objective: self.c.clone(),
            blocks: self.lmis.iter().map(Lmi::block).collect(),
            linear: self
                .linear
                .iter()
                .map(|(g, h)| LinearRow { g: g.clone(), h: *h })
                .collect(),
        };
        let settings = IpmSettings {
            max_iter: 150,
            tol_gap: self.tolerance,
            tol_feas: self.tolerance,
        };
        Ok(program.solve(what, &settings)?)
    }
}
