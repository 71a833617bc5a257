//! Dense linear programs with few variables and many inequalities,
//! `min c^T x  s.t.  G x <= h` (`x` free), by a primal-dual interior-point method with
//! Mehrotra's predictor-corrector (Mehrotra, SIAM J. Optim. 2, 1992; the steps as in
//! Nocedal & Wright, *Numerical Optimization* 2006, Alg. 14.3, written for the inequality
//! form with slacks `s = h - G x` and multipliers `z`).
//!
//! The Newton system is reduced to the `n x n` normal matrix `G^T (Z/S) G`, factorised
//! densely: `O(m n^2)` per iteration, against a sparse LDL of the `(m + n)`-square KKT
//! matrix in a general conic solver, which the dense columns of such a `G` fill. The
//! problem is equilibrated first (rows of `G` and `h` by the row norms of `G`, columns by
//! the column norms), which changes neither the feasible set nor the solution.
//!
//! Used for the W_delta fit (a dozen coefficients, a thousand frequency constraints, many
//! thousand programs per study); a program that does not converge here is reported as an
//! error, so the caller can fall back on [`crate::conic`].

use crate::error::{LtiError, Result};
use normal::{column_major, dot, inverse_norm, max_step, mul, mul_t, norm, Normal};

mod bounded;
mod normal;

pub use bounded::{solve_bounded_lp, BoundedLpSolution};

/// The solution of a dense LP.
#[derive(Debug, Clone, PartialEq)]
pub struct LpSolution {
    /// Primal variables.
    pub x: Vec<f64>,
    /// Multipliers of the inequalities (`>= 0`).
    pub z: Vec<f64>,
    /// `c^T x`.
    pub objective: f64,
    /// Interior-point iterations.
    pub iterations: usize,
}

/// Iteration limit (both LP solvers).
const MAX_ITER: usize = 100;
/// Relative primal and dual residual tolerance of the equilibrated problem, both LP solvers
/// (clarabel's default feasibility tolerance).
const TOL_FEAS: f64 = 1e-8;
/// Duality gap tolerance, relative to the objective (both LP solvers).
const TOL_GAP: f64 = 1e-9;
/// The worst of the three relative measures accepted when the full tolerance is not reached
/// (the normal matrix's conditioning limits the dual residual): the reduced accuracy the
/// conic solver's callers accept.
const REDUCED: f64 = 1e-6;
/// Iterations without a better iterate after which the method stops.
const STALL: usize = 20;
/// Fraction of the step to the boundary taken.
const STEP: f64 = 0.99;

/// Solves `min c^T x s.t. G x <= h`; `g` is `G` row-major (`h.len()` rows, `c.len()`
/// columns). Errors: mismatched sizes, non-finite data, or no convergence in the iteration
/// limit (an infeasible or unbounded program ends there too).
pub fn solve_dense_lp(what: &str, c: &[f64], g: &[f64], h: &[f64]) -> Result<LpSolution> {
    let (n, m) = (c.len(), h.len());
    if n == 0 || m == 0 || g.len() != m * n {
        return Err(LtiError::DimensionMismatch {
            what: format!("{what}: G"),
            expected: format!("{m}x{n} (non-empty)"),
            found: format!("{} entries", g.len()),
        });
    }
    if let Some(k) = c.iter().chain(g).chain(h).position(|v| !v.is_finite()) {
        return Err(LtiError::NonFinite {
            what: format!("{what}: c, G or h"),
            row: k,
            col: 0,
        });
    }
    // Equilibration: G~ = R G C, h~ = R h, c~ = C c; x = C x~, z = R z~.
    let r: Vec<f64> = g.chunks_exact(n).map(|row| inverse_norm(row.iter().copied())).collect();
    let mut col = vec![0.0; n];
    for (row, ri) in g.chunks_exact(n).zip(&r) {
        for (cj, v) in col.iter_mut().zip(row) {
            *cj += (v * ri) * (v * ri);
        }
    }
    col.iter_mut()
        .for_each(|v| *v = if *v > 0.0 { 1.0 / v.sqrt() } else { 1.0 });
    let mut gs = g.to_vec();
    for (row, ri) in gs.chunks_exact_mut(n).zip(&r) {
        for (v, cj) in row.iter_mut().zip(&col) {
            *v *= ri * cj;
        }
    }
    let hs: Vec<f64> = h.iter().zip(&r).map(|(v, ri)| v * ri).collect();
    let cs: Vec<f64> = c.iter().zip(&col).map(|(v, cj)| v * cj).collect();
    let mut ipm = Ipm::new(&gs, &hs, &cs, what)?;
    let iterations = ipm.iterate(what)?;
    let x: Vec<f64> = ipm.x.iter().zip(&col).map(|(v, cj)| v * cj).collect();
    let z: Vec<f64> = ipm.z.iter().zip(&r).map(|(v, ri)| v * ri).collect();
    let objective = c.iter().zip(&x).map(|(a, b)| a * b).sum();
    Ok(LpSolution {
        x,
        z,
        objective,
        iterations,
    })
}

/// The equilibrated program, its iterate and the work vectors, allocated once: the
/// iterations allocate nothing.
struct Ipm<'a> {
    g: &'a [f64],
    /// The same matrix column-major (for [`mul`]).
    g_cols: Vec<f64>,
    h: &'a [f64],
    c: &'a [f64],
    x: Vec<f64>,
    s: Vec<f64>,
    z: Vec<f64>,
    /// The normal matrix `G^T (Z/S) G` and its factor.
    normal: Normal,
    rp: Vec<f64>,
    rd: Vec<f64>,
    /// `z / s`.
    w: Vec<f64>,
    /// Complementarity target.
    rc: Vec<f64>,
    /// Work of length `m` and `n`.
    tm: Vec<f64>,
    tn: Vec<f64>,
    aff: Direction,
    cor: Direction,
}

/// One Newton direction.
struct Direction {
    dx: Vec<f64>,
    ds: Vec<f64>,
    dz: Vec<f64>,
}

impl Direction {
    fn zeros(n: usize, m: usize) -> Self {
        Direction {
            dx: vec![0.0; n],
            ds: vec![0.0; m],
            dz: vec![0.0; m],
        }
    }
}

impl<'a> Ipm<'a> {
    /// The starting point of CVXOPT's `lp` (Vandenberghe, *The CVXOPT linear and quadratic
    /// cone program solvers*, 2010): least-squares `x`, least-norm `z` with `G^T z = -c`,
    /// both `s` and `z` shifted into the interior.
    fn new(g: &'a [f64], h: &'a [f64], c: &'a [f64], what: &str) -> Result<Self> {
        let (n, m) = (c.len(), h.len());
        let mut ipm = Ipm {
            g,
            g_cols: column_major(g, n),
            h,
            c,
            x: vec![0.0; n],
            s: vec![0.0; m],
            z: vec![0.0; m],
            normal: Normal::new(m, n),
            rp: vec![0.0; m],
            rd: vec![0.0; n],
            w: vec![1.0; m],
            rc: vec![0.0; m],
            tm: vec![0.0; m],
            tn: vec![0.0; n],
            aff: Direction::zeros(n, m),
            cor: Direction::zeros(n, m),
        };
        ipm.normal.factor(&ipm.g_cols, &ipm.w, what)?;
        mul_t(g, h, &mut ipm.x);
        ipm.normal.solve(&mut ipm.x);
        mul(&ipm.g_cols, &ipm.x, &mut ipm.tm);
        for ((s, hi), gx) in ipm.s.iter_mut().zip(h).zip(&ipm.tm) {
            *s = hi - gx;
        }
        ipm.tn.copy_from_slice(c);
        ipm.normal.solve(&mut ipm.tn);
        mul(&ipm.g_cols, &ipm.tn, &mut ipm.z);
        ipm.z.iter_mut().for_each(|v| *v = -*v);
        for v in [&mut ipm.s, &mut ipm.z] {
            let lowest = v.iter().copied().fold(f64::INFINITY, f64::min);
            if lowest <= 0.0 {
                v.iter_mut().for_each(|a| *a += 1.0 - lowest);
            }
        }
        Ok(ipm)
    }

    /// The direction for the complementarity target `self.rc` (`s dz + z ds = rc`), into
    /// `self.cor` (`corrector`) or `self.aff`.
    #[inline(always)]
    fn direction(&mut self, corrector: bool) {
        // Row loops over zipped slices (no bounds checks, so they vectorise).
        for (t, (w, (rp, (rc, s)))) in self
            .tm
            .iter_mut()
            .zip(self.w.iter().zip(self.rp.iter().zip(self.rc.iter().zip(&self.s))))
        {
            *t = w * rp + rc / s;
        }
        let d = if corrector { &mut self.cor } else { &mut self.aff };
        mul_t(self.g, &self.tm, &mut d.dx);
        for (a, b) in d.dx.iter_mut().zip(&self.rd) {
            *a = -*a - b;
        }
        self.normal.solve(&mut d.dx);
        mul(&self.g_cols, &d.dx, &mut d.dz);
        let rows = self
            .w
            .iter()
            .zip(&self.rp)
            .zip(self.rc.iter().zip(&self.s))
            .zip(&self.z);
        for ((dz, ds), (((w, rp), (rc, s)), z)) in d.dz.iter_mut().zip(d.ds.iter_mut()).zip(rows) {
            *dz = w * (*dz + rp) + rc / s;
            *ds = (rc - s * *dz) / z;
        }
    }

    /// Largest step in `(0, 1]` keeping `s + a ds, z + a dz >= 0`.
    #[inline(always)]
    fn max_step(&self, d: &Direction) -> f64 {
        max_step(
            self.s
                .iter()
                .zip(d.ds.iter().copied())
                .chain(self.z.iter().zip(d.dz.iter().copied())),
        )
    }

    /// [`Ipm::run`], compiled for AVX2 where the CPU has it: the row loops four wide. Only
    /// the vector width changes (no fused multiply-add), so the iterates are the portable
    /// build's to the last bit.
    fn iterate(&mut self, what: &str) -> Result<usize> {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU reports AVX2.
                return unsafe { self.run_avx2(what) };
            }
        }
        self.run(what)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_avx2(&mut self, what: &str) -> Result<usize> {
        self.run(what)
    }

    /// Iterates to the tolerance; returns the iteration count. Keeps the best iterate (the
    /// smallest worst relative measure) for a program that stalls short of the tolerance.
    #[inline(always)]
    fn run(&mut self, what: &str) -> Result<usize> {
        let (n, m) = (self.c.len(), self.h.len());
        let hn = 1.0f64.max(norm(self.h));
        let cn = 1.0f64.max(norm(self.c));
        let (mut best, mut best_it) = (f64::INFINITY, 0usize);
        let (mut best_x, mut best_z) = (vec![0.0; n], vec![0.0; m]);
        for it in 0..MAX_ITER {
            mul(&self.g_cols, &self.x, &mut self.rp);
            for (rp, (s, h)) in self.rp.iter_mut().zip(self.s.iter().zip(self.h)) {
                *rp += s - h;
            }
            mul_t(self.g, &self.z, &mut self.rd);
            for j in 0..n {
                self.rd[j] += self.c[j];
            }
            let gap = dot(&self.s, &self.z);
            let rgap = gap / 1.0f64.max(dot(self.c, &self.x).abs());
            let (pres, dres) = (norm(&self.rp) / hn, norm(&self.rd) / cn);
            if !(pres.is_finite() && dres.is_finite() && rgap.is_finite()) {
                break;
            }
            if pres <= TOL_FEAS && dres <= TOL_FEAS && rgap <= TOL_GAP {
                return Ok(it);
            }
            let worst = pres.max(dres).max(rgap);
            if worst < best {
                (best, best_it) = (worst, it);
                best_x.copy_from_slice(&self.x);
                best_z.copy_from_slice(&self.z);
            } else if it >= best_it + STALL {
                break;
            }
            for ((w, rc), (z, s)) in self
                .w
                .iter_mut()
                .zip(self.rc.iter_mut())
                .zip(self.z.iter().zip(&self.s))
            {
                *w = z / s;
                *rc = -s * z;
            }
            if self.normal.factor(&self.g_cols, &self.w, what).is_err() {
                break;
            }
            let mu = gap / m as f64;
            self.direction(false);
            let a = self.max_step(&self.aff);
            let d = &self.aff;
            let mu_aff = (0..m)
                .map(|i| (self.s[i] + a * d.ds[i]) * (self.z[i] + a * d.dz[i]))
                .sum::<f64>()
                / m as f64;
            let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
            for (rc, ((s, z), (ds, dz))) in self
                .rc
                .iter_mut()
                .zip(self.s.iter().zip(&self.z).zip(d.ds.iter().zip(&d.dz)))
            {
                *rc = -s * z - ds * dz + sigma * mu;
            }
            self.direction(true);
            let a = (STEP * self.max_step(&self.cor)).min(1.0);
            let d = &self.cor;
            for j in 0..n {
                self.x[j] += a * d.dx[j];
            }
            for ((s, z), (ds, dz)) in self.s.iter_mut().zip(self.z.iter_mut()).zip(d.ds.iter().zip(&d.dz)) {
                *s += a * ds;
                *z += a * dz;
            }
        }
        if best <= REDUCED {
            self.x.copy_from_slice(&best_x);
            self.z.copy_from_slice(&best_z);
            return Ok(best_it);
        }
        Err(LtiError::Solver {
            what: what.to_string(),
            status: format!("dense LP stopped at relative residual / gap {best:.1e} (tolerance {REDUCED:.0e})"),
        })
    }
}

#[cfg(test)]
mod tests;
