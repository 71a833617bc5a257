//! A small builder for semidefinite programs with matrix variables, assembled for clarabel
//! (Goulart & Chen, "Clarabel: an interior-point solver for conic programs with quadratic
//! objectives", 2024). Constraints are `S(x) = F0 + sum_v x_v F_v >= 0` for symmetric `S`,
//! written blockwise as affine expressions `L V R` of matrix variables; clarabel's
//! `PSDTriangleConeT` wants `s = b - A x` as the scaled `svec` of `S` (upper triangle,
//! column-major, off-diagonal entries times `sqrt 2`).

use crate::error::{Result, SynthesisError};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, PSDTriangleConeT, SolverStatus, SupportedConeT,
};
use faer::MatRef;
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
        r0: usize,
        c0: usize,
        l: Option<MatRef<'_, f64>>,
        v: Var,
        r: Option<MatRef<'_, f64>>,
        k: f64,
        mirror: bool,
    ) {
        let (vr, vc) = match v {
            Var::Sym { n, .. } => (n, n),
            Var::Full { rows, cols, .. } => (rows, cols),
        };
        // Column `a` of L and row `b` of R as sparse lists.
        let lcol = |a: usize| -> Vec<(usize, f64)> {
            match l {
                None => vec![(a, 1.0)],
                Some(l) => (0..l.nrows())
                    .filter_map(|i| (l[(i, a)] != 0.0).then(|| (i, l[(i, a)])))
                    .collect(),
            }
        };
        let rrow = |b: usize| -> Vec<(usize, f64)> {
            match r {
                None => vec![(b, 1.0)],
                Some(r) => (0..r.ncols())
                    .filter_map(|j| (r[(b, j)] != 0.0).then(|| (j, r[(b, j)])))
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
}

/// A solved SDP.
pub(crate) struct SdpSolution {
    pub x: Vec<f64>,
    pub primal_objective: f64,
    pub dual_objective: f64,
    /// Solved or AlmostSolved.
    pub converged: bool,
    /// Clarabel's status.
    pub status: String,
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

    /// Adds `sum g_i x_i <= h`.
    pub fn leq(&mut self, g: Vec<(usize, f64)>, h: f64) {
        self.linear.push((g, h));
    }

    /// Assembles and solves with clarabel; errors unless the status is (almost) solved.
    pub fn solve(&self, what: &str) -> Result<SdpSolution> {
        let s = self.solve_any(what)?;
        if s.converged {
            Ok(s)
        } else {
            Err(SynthesisError::Solver {
                what: what.into(),
                status: s.status,
            })
        }
    }

    /// Assembles and solves; returns the last iterate whatever the status, except for
    /// (primal or dual) infeasibility, which is an error.
    pub fn solve_any(&self, what: &str) -> Result<SdpSolution> {
        let sqrt2 = std::f64::consts::SQRT_2;
        // Rows: linear inequalities first (nonnegative cone: s = h - g^T x), then each LMI.
        let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); self.nvars];
        let mut b = Vec::new();
        let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
        for (g, h) in &self.linear {
            let row = b.len();
            for &(i, v) in g {
                cols[i].push((row, v));
            }
            b.push(*h);
        }
        if !self.linear.is_empty() {
            cones.push(NonnegativeConeT(self.linear.len()));
        }
        for lmi in &self.lmis {
            let base = b.len();
            let nn = lmi.size;
            let svec = |i: usize, j: usize| j * (j + 1) / 2 + i;
            for j in 0..nn {
                for i in 0..=j {
                    let s = if i == j { 1.0 } else { sqrt2 };
                    b.push(s * lmi.constant[(i, j)]);
                }
            }
            // s = svec(F0 + sum x F) = b - A x  =>  A = -svec(F_v).
            for &(v, i, j, c) in &lmi.terms {
                if i <= j {
                    let s = if i == j { 1.0 } else { sqrt2 };
                    cols[v].push((base + svec(i, j), -s * c));
                }
            }
            cones.push(PSDTriangleConeT(nn));
        }
        let m = b.len();
        let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
        for col in cols.iter_mut() {
            col.sort_by_key(|e| e.0);
            let mut last: Option<usize> = None;
            for &(r, v) in col.iter() {
                if last == Some(r) {
                    *nzval.last_mut().expect("entry") += v;
                } else {
                    rowval.push(r);
                    nzval.push(v);
                    last = Some(r);
                }
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, self.nvars, colptr, rowval, nzval);
        let p = CscMatrix::<f64>::zeros((self.nvars, self.nvars));
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(300)
            .tol_gap_abs(1e-10)
            .tol_gap_rel(1e-10)
            .tol_feas(1e-10)
            .equilibrate_enable(self.equilibrate)
            .build()
            .map_err(|e| SynthesisError::Solver {
                what: what.into(),
                status: format!("settings: {e:?}"),
            })?;
        let mut solver =
            DefaultSolver::new(&p, &self.c, &a, &b, &cones, settings).map_err(|e| SynthesisError::Solver {
                what: what.into(),
                status: format!("set-up: {e:?}"),
            })?;
        solver.solve();
        let st = solver.solution.status;
        match st {
            SolverStatus::PrimalInfeasible
            | SolverStatus::DualInfeasible
            | SolverStatus::AlmostPrimalInfeasible
            | SolverStatus::AlmostDualInfeasible => Err(SynthesisError::Solver {
                what: what.into(),
                status: format!("{st:?}"),
            }),
            _ => Ok(SdpSolution {
                x: solver.solution.x.clone(),
                primal_objective: solver.solution.obj_val,
                dual_objective: solver.solution.obj_val_dual,
                converged: matches!(st, SolverStatus::Solved | SolverStatus::AlmostSolved),
                status: format!("{st:?}"),
            }),
        }
    }
}
