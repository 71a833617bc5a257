//! Linear programs in standard form with bounded variables and few equality constraints,
//! `min c^T x  s.t.  A x = b,  0 <= x <= u` (`A` is `m x n`, `m` small, `n` large), by a
//! primal-dual interior-point method with Mehrotra's predictor-corrector (Mehrotra, SIAM J.
//! Optim. 2, 1992). The bounds are kept as slacks `s = u - x` with their own multipliers
//! `w`, so the Newton system reduces to the `m x m` normal matrix `A Theta A^T` with
//! `Theta = (Z/X + W/S)^{-1}` (Lustig, Marsten & Shanno, Linear Algebra Appl. 152, 1991):
//! `O(n m^2)` per iteration.
//!
//! This is the form of the dual of quantile regression, and the method is the Frisch-Newton
//! algorithm of Portnoy & Koenker (Statistical Science 12, 1997), which solves it from the
//! interior point `x = (1 - q) 1` that the quantile problem hands it.

use super::normal::{column_major, dot, inverse_norm, max_step, mul, mul_t, norm, Normal};
use super::{MAX_ITER, TOL_FEAS, TOL_GAP};
use crate::error::{LtiError, Result};

/// The solution of a bounded standard-form LP.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundedLpSolution {
    /// Primal variables.
    pub x: Vec<f64>,
    /// Multipliers of `A x = b` (the dual: `max b^T y - u^T w  s.t.  A^T y + z - w = c`).
    pub y: Vec<f64>,
    /// `c^T x`.
    pub objective: f64,
    /// Interior-point iterations.
    pub iterations: usize,
}

/// Fraction of the step to the boundary taken (Portnoy & Koenker 1997 take 0.99995).
const STEP: f64 = 0.99995;

/// Solves `min c^T x s.t. A x = b, 0 <= x <= u`; `at` is `A^T` row-major (`n = c.len()`
/// rows, `m = b.len()` columns: one row per variable). `start`, if given, must lie strictly
/// inside the bounds (feasible for `A x = b` or not); without it the method starts at
/// `u / 2`. Errors: mismatched sizes, non-finite data, a bound not positive, or no
/// convergence in the iteration limit (an infeasible program ends there).
pub fn solve_bounded_lp(
    what: &str,
    c: &[f64],
    at: &[f64],
    b: &[f64],
    u: &[f64],
    start: Option<&[f64]>,
) -> Result<BoundedLpSolution> {
    let (n, m) = (c.len(), b.len());
    let shape = |name: &str, expected: String, found: usize| LtiError::DimensionMismatch {
        what: format!("{what}: {name}"),
        expected,
        found: format!("{found} entries"),
    };
    if n == 0 || m == 0 || at.len() != n * m {
        return Err(shape("A^T", format!("{n}x{m} (non-empty)"), at.len()));
    }
    if u.len() != n {
        return Err(shape("u", n.to_string(), u.len()));
    }
    if let Some(x0) = start {
        if x0.len() != n || x0.iter().zip(u).any(|(x, ub)| !(*x > 0.0 && x < ub)) {
            return Err(shape("start (strictly inside the bounds)", n.to_string(), x0.len()));
        }
    }
    if let Some(k) = c.iter().chain(at).chain(b).chain(u).position(|v| !v.is_finite()) {
        return Err(LtiError::NonFinite {
            what: format!("{what}: c, A, b or u"),
            row: k,
            col: 0,
        });
    }
    if let Some(j) = u.iter().position(|v| *v <= 0.0) {
        return Err(LtiError::Solver {
            what: what.to_string(),
            status: format!("upper bound {j} is {}, not positive", u[j]),
        });
    }
    // Equilibration: the rows of A (columns of A^T) by their norms, c by its largest entry:
    // A~ = R A, b~ = R b, c~ = c / gamma; then y = gamma R y~, x unchanged.
    let mut r = vec![0.0; m];
    for row in at.chunks_exact(m) {
        for (rk, v) in r.iter_mut().zip(row) {
            *rk += v * v;
        }
    }
    r.iter_mut().for_each(|v| *v = inverse_norm(std::iter::once(v.sqrt())));
    let gamma = c.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(f64::MIN_POSITIVE);
    let mut ats = at.to_vec();
    for row in ats.chunks_exact_mut(m) {
        row.iter_mut().zip(&r).for_each(|(v, rk)| *v *= rk);
    }
    let bs: Vec<f64> = b.iter().zip(&r).map(|(v, rk)| v * rk).collect();
    let cs: Vec<f64> = c.iter().map(|v| v / gamma).collect();
    let mut ipm = Ipm::new(&ats, &bs, &cs, u, start, what)?;
    let iterations = ipm.run(what)?;
    let y: Vec<f64> = ipm.y.iter().zip(&r).map(|(v, rk)| gamma * v * rk).collect();
    let objective = dot(c, &ipm.x);
    Ok(BoundedLpSolution {
        x: ipm.x,
        y,
        objective,
        iterations,
    })
}

/// The equilibrated program, its iterate and the work vectors, allocated once.
struct Ipm<'a> {
    at: &'a [f64],
    /// The same matrix column-major (for [`mul`]).
    at_cols: Vec<f64>,
    b: &'a [f64],
    c: &'a [f64],
    u: &'a [f64],
    x: Vec<f64>,
    s: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    w: Vec<f64>,
    normal: Normal,
    /// `Theta`.
    theta: Vec<f64>,
    /// Residuals `b - A x` and `c - A^T y - z + w`.
    rb: Vec<f64>,
    rc: Vec<f64>,
    /// Complementarity targets of `x z` and `s w`.
    r1: Vec<f64>,
    r2: Vec<f64>,
    /// Work of length `n`.
    tn: Vec<f64>,
    aff: Direction,
    cor: Direction,
}

/// One Newton direction (`ds = -dx`).
struct Direction {
    dx: Vec<f64>,
    dy: Vec<f64>,
    dz: Vec<f64>,
    dw: Vec<f64>,
}

impl Direction {
    fn zeros(n: usize, m: usize) -> Self {
        Direction {
            dx: vec![0.0; n],
            dy: vec![0.0; m],
            dz: vec![0.0; n],
            dw: vec![0.0; n],
        }
    }
}

impl<'a> Ipm<'a> {
    /// Starts at `start` (or `u / 2`), `y` the least-squares solution of `A^T y = c`, and
    /// `z`, `w` the positive and negative parts of the dual residual, both shifted by the
    /// same amount into the interior (so the dual residual stays zero).
    fn new(at: &'a [f64], b: &'a [f64], c: &'a [f64], u: &'a [f64], start: Option<&[f64]>, what: &str) -> Result<Self> {
        let (n, m) = (c.len(), b.len());
        let x = start.map_or_else(|| u.iter().map(|v| 0.5 * v).collect(), <[f64]>::to_vec);
        let s: Vec<f64> = u.iter().zip(&x).map(|(ub, xi)| ub - xi).collect();
        let mut ipm = Ipm {
            at,
            at_cols: column_major(at, m),
            b,
            c,
            u,
            x,
            s,
            y: vec![0.0; m],
            z: vec![0.0; n],
            w: vec![0.0; n],
            normal: Normal::new(n, m),
            theta: vec![1.0; n],
            rb: vec![0.0; m],
            rc: vec![0.0; n],
            r1: vec![0.0; n],
            r2: vec![0.0; n],
            tn: vec![0.0; n],
            aff: Direction::zeros(n, m),
            cor: Direction::zeros(n, m),
        };
        ipm.normal.factor(&ipm.at_cols, &ipm.theta, what)?;
        mul_t(at, c, &mut ipm.y);
        ipm.normal.solve(&mut ipm.y);
        mul(&ipm.at_cols, &ipm.y, &mut ipm.tn);
        let mut size = 0.0;
        for (j, (cj, tj)) in c.iter().zip(&ipm.tn).enumerate() {
            let r = cj - tj;
            (ipm.z[j], ipm.w[j]) = (r.max(0.0), (-r).max(0.0));
            size += r.abs();
        }
        // The shift: a tenth of the mean dual residual, at least a millionth of the (unit)
        // cost scale, so no multiplier starts on its bound.
        let shift = (0.1 * size / n as f64).max(1e-6);
        ipm.z.iter_mut().chain(ipm.w.iter_mut()).for_each(|v| *v += shift);
        Ok(ipm)
    }

    /// The Newton direction for the targets `r1`, `r2`, into `cor` or `aff`.
    fn direction(&mut self, corrector: bool) {
        let n = self.c.len();
        for j in 0..n {
            let rho = self.rc[j] - self.r1[j] / self.x[j] + self.r2[j] / self.s[j];
            self.tn[j] = self.theta[j] * rho;
        }
        let d = if corrector { &mut self.cor } else { &mut self.aff };
        mul_t(self.at, &self.tn, &mut d.dy);
        for (a, r) in d.dy.iter_mut().zip(&self.rb) {
            *a += r;
        }
        self.normal.solve(&mut d.dy);
        mul(&self.at_cols, &d.dy, &mut d.dx);
        for j in 0..n {
            let dx = self.theta[j] * d.dx[j] - self.tn[j];
            d.dx[j] = dx;
            d.dz[j] = (self.r1[j] - self.z[j] * dx) / self.x[j];
            d.dw[j] = (self.r2[j] + self.w[j] * dx) / self.s[j];
        }
    }

    /// The primal and dual step lengths to the boundary along `d`.
    fn steps(&self, d: &Direction) -> (f64, f64) {
        let primal = max_step(
            self.x
                .iter()
                .zip(d.dx.iter().copied())
                .chain(self.s.iter().zip(d.dx.iter().map(|v| -v))),
        );
        let dual = max_step(
            self.z
                .iter()
                .zip(d.dz.iter().copied())
                .chain(self.w.iter().zip(d.dw.iter().copied())),
        );
        (primal, dual)
    }

    /// Iterates to the tolerance; returns the iteration count.
    fn run(&mut self, what: &str) -> Result<usize> {
        let (n, m) = (self.c.len(), self.b.len());
        let bn = 1.0 + norm(self.b);
        let cn = 1.0 + norm(self.c);
        let mut worst = f64::INFINITY;
        for it in 0..MAX_ITER {
            mul_t(self.at, &self.x, &mut self.rb);
            for k in 0..m {
                self.rb[k] = self.b[k] - self.rb[k];
            }
            mul(&self.at_cols, &self.y, &mut self.rc);
            for j in 0..n {
                self.rc[j] = self.c[j] - self.rc[j] - self.z[j] + self.w[j];
            }
            let gap = dot(&self.x, &self.z) + dot(&self.s, &self.w);
            let rgap = gap / (1.0 + dot(self.c, &self.x).abs());
            let (pres, dres) = (norm(&self.rb) / bn, norm(&self.rc) / cn);
            worst = pres.max(dres).max(rgap);
            if !worst.is_finite() {
                break;
            }
            if pres <= TOL_FEAS && dres <= TOL_FEAS && rgap <= TOL_GAP {
                return Ok(it);
            }
            for j in 0..n {
                self.theta[j] = 1.0 / (self.z[j] / self.x[j] + self.w[j] / self.s[j]);
                self.r1[j] = -self.x[j] * self.z[j];
                self.r2[j] = -self.s[j] * self.w[j];
            }
            if self.normal.factor(&self.at_cols, &self.theta, what).is_err() {
                break;
            }
            let mu = gap / (2 * n) as f64;
            self.direction(false);
            let (ap, ad) = self.steps(&self.aff);
            let d = &self.aff;
            let mu_aff = (0..n)
                .map(|j| {
                    (self.x[j] + ap * d.dx[j]) * (self.z[j] + ad * d.dz[j])
                        + (self.s[j] - ap * d.dx[j]) * (self.w[j] + ad * d.dw[j])
                })
                .sum::<f64>()
                / (2 * n) as f64;
            let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
            for j in 0..n {
                self.r1[j] = sigma * mu - self.x[j] * self.z[j] - d.dx[j] * d.dz[j];
                self.r2[j] = sigma * mu - self.s[j] * self.w[j] + d.dx[j] * d.dw[j];
            }
            self.direction(true);
            let (ap, ad) = self.steps(&self.cor);
            let (ap, ad) = ((STEP * ap).min(1.0), (STEP * ad).min(1.0));
            let d = &self.cor;
            for j in 0..n {
                self.x[j] += ap * d.dx[j];
                self.s[j] -= ap * d.dx[j];
                self.z[j] += ad * d.dz[j];
                self.w[j] += ad * d.dw[j];
            }
            for k in 0..m {
                self.y[k] += ad * d.dy[k];
            }
            // Keep x + s = u exact where rounding would let them drift apart.
            for j in 0..n {
                if self.x[j] > self.s[j] {
                    self.x[j] = self.u[j] - self.s[j];
                } else {
                    self.s[j] = self.u[j] - self.x[j];
                }
            }
        }
        Err(LtiError::Solver {
            what: what.to_string(),
            status: format!("bounded LP stopped at relative residual / gap {worst:.1e} (tolerance {TOL_FEAS:.0e})"),
        })
    }
}
