//! A small builder for semidefinite programs with matrix variables, assembled for clarabel
//! (Goulart & Chen, "Clarabel: an interior-point solver for conic programs with quadratic
//! objectives", 2024). Constraints are `S(x) = F0 + sum_v x_v F_v >= 0` for symmetric `S`,
//! written blockwise as affine expressions `L V R` of matrix variables, and handed to
//! `lti::conic` as PSD-triangle blocks (the scaled `svec` of `S`).

use crate::error::Result;
use faer::MatRef;
use lti::conic::{psd_row, Cone, ConicOutcome, ConicProgram, ConicSettings, PSD_OFF_DIAGONAL_SCALE};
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

/// One linear matrix inequality `S(x) >= 0` of size `size`, stored as the entries of the
/// constant and of each variable's coefficient (full symmetric pattern; the upper triangle is
/// taken at assembly).
pub(crate) struct Lmi {
    size: usize,
    constant: Mat<f64>,
    /// (variable index, row, col, coefficient), both triangles.
    terms: Vec<(usize, usize, usize, f64)>,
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

    /// Adds `k s I` (`s` a scalar variable at index `var`) on the diagonal from `r0`.
    pub fn scalar_identity(&mut self, r0: usize, len: usize, var: usize, k: f64) {
        for i in 0..len {
            self.terms.push((var, r0 + i, r0 + i, k));
        }
    }

    /// Adds `k s M` (`s` the scalar variable at index `var`) at block position `(r0, c0)`,
    /// and its transpose at `(c0, r0)` when `mirror`.
    pub fn scalar_matrix(&mut self, r0: usize, c0: usize, var: usize, m: MatRef<'_, f64>, k: f64, mirror: bool) {
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                let v = k * m[(i, j)];
                if v != 0.0 {
                    self.terms.push((var, r0 + i, c0 + j, v));
                    if mirror {
                        self.terms.push((var, c0 + j, r0 + i, v));
                    }
                }
            }
        }
    }

    /// Adds `k L V R` at block position `(r0, c0)` and, when `mirror`, its transpose at
    /// `(c0, r0)`. `None` for `L` or `R` means the identity.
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
        let (vr, vc) = match v {
            Var::Sym { n, .. } => (n, n),
            Var::Full { rows, cols, .. } => (rows, cols),
        };
        // Column `a` of L and row `b` of R as sparse lists.
        let lcol = |a: usize| -> Vec<(usize, f64)> {
            match l {
                None => vec![(a, 1.0)],
                Some(l) => (0..l.nrows())
                    .filter(|&i| l[(i, a)] != 0.0)
                    .map(|i| (i, l[(i, a)]))
                    .collect(),
            }
        };
        let rrow = |b: usize| -> Vec<(usize, f64)> {
            match r {
                None => vec![(b, 1.0)],
                Some(r) => (0..r.ncols())
                    .filter(|&j| r[(b, j)] != 0.0)
                    .map(|j| (j, r[(b, j)]))
                    .collect(),
            }
        };
        let lcols: Vec<Vec<(usize, f64)>> = (0..vr).map(lcol).collect();
        let rrows: Vec<Vec<(usize, f64)>> = (0..vc).map(rrow).collect();
        let push = |idx: usize, a: usize, b: usize, terms: &mut Vec<(usize, usize, usize, f64)>| {
            for &(i, li) in &lcols[a] {
                for &(j, rj) in &rrows[b] {
                    let c = k * li * rj;
                    terms.push((idx, r0 + i, c0 + j, c));
                    if mirror {
                        terms.push((idx, c0 + j, r0 + i, c));
                    }
                }
            }
        };
        match v {
            Var::Sym { offset, n } => {
                for b in 0..n {
                    for a in 0..=b {
                        let idx = offset + b * (b + 1) / 2 + a;
                        push(idx, a, b, &mut self.terms);
                        if a != b {
                            push(idx, b, a, &mut self.terms);
                        }
                    }
                }
            }
            Var::Full { offset, rows, .. } => {
                for b in 0..vc {
                    for a in 0..vr {
                        push(offset + b * rows + a, a, b, &mut self.terms);
                    }
                }
            }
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
                .terms
                .iter()
                .filter(|t| t.1 <= t.2)
                .map(|&(v, i, j, c)| (psd_row(i, j), v, -scale(i, j) * c))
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
