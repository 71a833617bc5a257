//! Time response: allocation-free discrete stepping and `lsim`.
//!
//! Continuous systems are simulated through their exact zero-order-hold discretisation
//! (inputs piecewise constant over each step), so no integration error is added.

use crate::discretize::{c2d, Discretization};
use crate::error::{LtiError, Result};
use crate::ss::{StateSpace, TimeDomain};

/// A discrete system prepared for fast stepping: `[C D; A B]` stored column-major so one
/// pass of column AXPYs computes `[y; x+]` from `[x; u]`, plus state buffers.
/// [`DiscreteStepper::step`] performs no allocation. On x86-64 CPUs with AVX2 and FMA the
/// kernel is compiled for them (detected once at construction); results then differ from the
/// portable kernel by rounding only (fused multiply-add), and are identical run to run.
#[derive(Debug, Clone)]
pub struct DiscreteStepper {
    n: usize,
    m: usize,
    p: usize,
    mat: Vec<f64>, // (p + n) x (n + m), column-major
    xu: Vec<f64>,  // [x; u]
    out: Vec<f64>, // [y; x+]
    fused: bool,
}

impl DiscreteStepper {
    /// Prepares a discrete system (errors for continuous ones).
    pub fn new(sys: &StateSpace) -> Result<Self> {
        if sys.domain().is_continuous() {
            return Err(LtiError::WrongTimeDomain {
                what: "DiscreteStepper".into(),
                needed: "discrete",
            });
        }
        let (n, m, p) = (sys.order(), sys.inputs(), sys.outputs());
        #[cfg(target_arch = "x86_64")]
        let fused = std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma");
        #[cfg(not(target_arch = "x86_64"))]
        let fused = false;
        Ok(DiscreteStepper {
            n,
            m,
            p,
            mat: fused_matrix(sys),
            xu: vec![0.0; n + m],
            out: vec![0.0; n + p],
            fused,
        })
    }

    /// Sets the state (length checked).
    pub fn set_state(&mut self, x: &[f64]) -> Result<()> {
        if x.len() != self.n {
            return Err(LtiError::dims("initial state length", self.n, x.len()));
        }
        self.xu[..self.n].copy_from_slice(x);
        Ok(())
    }

    /// Zeroes the state.
    pub fn reset(&mut self) {
        self.xu.iter_mut().for_each(|v| *v = 0.0);
    }

    /// The current state.
    pub fn state(&self) -> &[f64] {
        &self.xu[..self.n]
    }

    /// The current state, mutable (for corrections applied between steps).
    pub fn state_mut(&mut self) -> &mut [f64] {
        &mut self.xu[..self.n]
    }

    /// `y = C x + D u_last` at the present state without advancing (`u_last` is the input of
    /// the previous step, zero initially). Allocation-free.
    pub fn peek(&self, y: &mut [f64]) {
        let rows = self.n + self.p;
        for (i, yi) in y.iter_mut().enumerate().take(self.p) {
            let mut acc = 0.0;
            for (j, &v) in self.xu.iter().enumerate() {
                acc += self.mat[j * rows + i] * v;
            }
            *yi = acc;
        }
    }

    /// One step: writes `y[k] = C x[k] + D u[k]` and advances `x[k+1] = A x[k] + B u[k]`.
    /// Slices must have lengths `m` and `p` (debug-checked only, this is the hot loop).
    #[inline]
    pub fn step(&mut self, u: &[f64], y: &mut [f64]) {
        let (n, p) = (self.n, self.p);
        debug_assert_eq!(u.len(), self.m);
        debug_assert_eq!(y.len(), p);
        self.xu[n..].copy_from_slice(u);
        #[cfg(target_arch = "x86_64")]
        {
            if self.fused {
                // SAFETY: `fused` is true only when the CPU reports AVX2 and FMA.
                unsafe { matvec_fma(&self.mat, &self.xu, &mut self.out) };
            } else {
                matvec(&self.mat, &self.xu, &mut self.out);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        matvec(&self.mat, &self.xu, &mut self.out);
        y.copy_from_slice(&self.out[..p]);
        self.xu[..n].copy_from_slice(&self.out[p..]);
    }
}

/// The fused matrix `[[C, D], [A, B]]` of a system, column-major (`(p + n) x (n + m)`):
/// one pass of column AXPYs over `[x; u]` gives `[y; x+]` (the layout of
/// [`DiscreteStepper`], of the `runtime` crate and of `amb export`).
pub fn fused_matrix(sys: &StateSpace) -> Vec<f64> {
    let top = crate::matrix::stack_cols(sys.c().as_ref(), sys.d().as_ref());
    let bottom = crate::matrix::stack_cols(sys.a().as_ref(), sys.b().as_ref());
    crate::matrix::to_col_major(crate::matrix::stack_rows(top.as_ref(), bottom.as_ref()).as_ref())
}

/// `out = M x` for column-major `M` (rows = out.len()); `FUSED` selects `mul_add` (one
/// rounding per term), which is fast only where FMA is enabled. Each output is summed over
/// the columns in order, as column AXPYs would sum it, but a block of rows at a time in
/// registers (16, then 8, 4 and 1 for the rest): `out` is written once instead of loaded and
/// stored once per column (the column-AXPY form was store-bound; the rig's 0.2 s at 6 krpm,
/// 76 x 73 matrix, 7.25 -> 4.96 ms with blocks of 16 alone).
#[inline(always)]
fn matvec_impl<const FUSED: bool>(mat: &[f64], x: &[f64], out: &mut [f64]) {
    let rows = out.len();
    if rows == 0 {
        return;
    }
    let mut r0 = 0;
    r0 = row_blocks::<16, FUSED>(mat, x, out, r0);
    r0 = row_blocks::<8, FUSED>(mat, x, out, r0);
    r0 = row_blocks::<4, FUSED>(mat, x, out, r0);
    row_blocks::<1, FUSED>(mat, x, out, r0);
}

/// Rows `r0..` of `out = M x` in blocks of `B` while a whole block fits; returns the first
/// row left.
#[inline(always)]
fn row_blocks<const B: usize, const FUSED: bool>(mat: &[f64], x: &[f64], out: &mut [f64], mut r0: usize) -> usize {
    let rows = out.len();
    while r0 + B <= rows {
        let mut acc = [0.0f64; B];
        for (col, &xj) in mat.chunks_exact(rows).zip(x) {
            let block: &[f64; B] = col[r0..r0 + B].try_into().expect("block inside the column");
            for (a, &c) in acc.iter_mut().zip(block) {
                *a = if FUSED { c.mul_add(xj, *a) } else { *a + c * xj };
            }
        }
        out[r0..r0 + B].copy_from_slice(&acc);
        r0 += B;
    }
    r0
}

/// `out = M x` for column-major `M` (`out.len()` rows), separate multiplies and adds:
/// the portable stepper kernel, also the interior-point LPs' `G v` (inlined, so it takes
/// the vector width of the caller's target features).
#[inline(always)]
pub(crate) fn matvec(mat: &[f64], x: &[f64], out: &mut [f64]) {
    matvec_impl::<false>(mat, x, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn matvec_fma(mat: &[f64], x: &[f64], out: &mut [f64]) {
    matvec_impl::<true>(mat, x, out)
}

/// Simulated response: `y[k]` for each input sample (row-major `steps x p`) and the final state.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Outputs, `steps x p` row-major.
    pub y: Vec<f64>,
    /// Number of outputs per step.
    pub outputs: usize,
    /// State after the last step.
    pub final_state: Vec<f64>,
}

/// Simulates a discrete system for inputs `u` (row-major `steps x m`) from `x0` (zero if
/// `None`).
pub fn lsim_discrete(sys: &StateSpace, u: &[f64], x0: Option<&[f64]>) -> Result<Response> {
    let (m, p) = (sys.inputs(), sys.outputs());
    let steps = u
        .len()
        .checked_div(m)
        .ok_or_else(|| LtiError::invalid("lsim input count", 0, ">= 1 input"))?;
    if u.len() != steps * m {
        return Err(LtiError::dims(
            "lsim input samples (multiple of the input count)",
            format!("k * {m}"),
            u.len(),
        ));
    }
    if let Some((k, v)) = u.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(LtiError::invalid(
            format!("lsim input sample {} channel {}", k / m, k % m),
            v,
            "finite values",
        ));
    }
    let mut st = DiscreteStepper::new(sys)?;
    if let Some(x0) = x0 {
        st.set_state(x0)?;
    }
    let mut y = vec![0.0; steps * p];
    for (uk, yk) in u.chunks_exact(m).zip(y.chunks_exact_mut(p.max(1))) {
        st.step(uk, yk);
    }
    Ok(Response {
        y,
        outputs: p,
        final_state: st.state().to_vec(),
    })
}

/// Simulates a system with samples `dt` apart: discrete systems must have sample time `dt`,
/// continuous ones are discretised exactly with a zero-order hold on `u`.
pub fn lsim(sys: &StateSpace, u: &[f64], dt: f64, x0: Option<&[f64]>) -> Result<Response> {
    match sys.domain() {
        TimeDomain::Continuous => lsim_discrete(&c2d(sys, dt, Discretization::Zoh)?, u, x0),
        TimeDomain::Discrete(t) => {
            if (t - dt).abs() > 1e-12 * t {
                return Err(LtiError::invalid(
                    "lsim time step",
                    dt,
                    format!("the system's sample time {t}"),
                ));
            }
            lsim_discrete(sys, u, x0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::matvec_impl;

    /// The row-blocked kernel sums each output over the columns in order, as column AXPYs
    /// do: equal to the last bit to that reference at every row count that exercises the
    /// blocks of 16, 8, 4 and the single rows (portable arithmetic, no fused multiply-add).
    #[test]
    fn row_blocks_sum_as_column_axpys_do() {
        let mut rng = crate::rng::Xorshift64::new(5);
        for rows in [1, 3, 4, 7, 8, 13, 16, 17, 29, 31, 76] {
            let cols = 9;
            let mat: Vec<f64> = (0..rows * cols).map(|_| rng.normal()).collect();
            let x: Vec<f64> = (0..cols).map(|_| rng.normal()).collect();
            let mut want = vec![0.0; rows];
            for (col, &xj) in mat.chunks_exact(rows).zip(&x) {
                for (o, &c) in want.iter_mut().zip(col) {
                    *o += c * xj;
                }
            }
            let mut got = vec![f64::NAN; rows];
            matvec_impl::<false>(&mat, &x, &mut got);
            assert_eq!(got, want, "{rows} rows");
        }
    }
}
