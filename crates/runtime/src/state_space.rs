//! The discrete state-space controller `x+ = A x + B y`, `u = C x + D y` (`y` the sensor
//! readings, `u` the commands).
//!
//! **Saturation and anti-windup.** Each output is clamped to `[lower_i, upper_i]`; the
//! anti-windup is the observer form of Astrom & Wittenmark (*Computer-Controlled Systems*,
//! 3rd ed., 1997, Sec. 9.4; Astrom & Rundqwist, ACC 1989): the controller state is driven
//! by the command actually applied, `x+ = A x + B y + L (sat(u) - u)`, so that with `L` the
//! states follow `x+ = (A - L C) x + (B - L D) y + L sat(u)`, an observer of the controller
//! with its own (stable, chosen) dynamics `A - L C` while the output is saturated. Without
//! saturation the correction is zero and the controller is exactly the linear one. `amb
//! export` computes `L` from a discrete Riccati equation (`synthesis::export`).
//!
//! **Bumpless start.** [`Controller::bumpless_start`] sets the least-norm state with
//! `C x0 + D y0 = u0`, so the first command equals the one the previous controller gave.

use crate::{check_finite, check_len, matvec, matvec_acc, saturate, Real, RuntimeError, StepStatus};
use core::marker::PhantomData;

/// States, inputs (measurements) and outputs (commands).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dims {
    /// `n`.
    pub states: usize,
    /// `m`, the measurements read.
    pub inputs: usize,
    /// `p`, the commands written.
    pub outputs: usize,
}

impl Dims {
    /// Length of the fused matrix `[[C, D], [A, B]]`, `(p + n) (n + m)`.
    pub fn fused_len(&self) -> usize {
        (self.outputs + self.states) * (self.states + self.inputs)
    }
}

/// A state-space controller over any storage that can be viewed as slices (arrays, borrowed
/// slices, or `Vec` on a host): `M` holds the matrices, `S` the state buffers.
#[derive(Debug, Clone)]
pub struct Controller<T, M, S> {
    dims: Dims,
    fused: M,
    antiwindup: Option<M>,
    limits: Option<(M, M)>,
    /// `[x; y]`.
    xu: S,
    /// `[u; x+]`.
    out: S,
    /// `sat(u) - u`.
    excess: S,
    _t: PhantomData<T>,
}

impl<T: Real, M: AsRef<[T]>, S: AsRef<[T]> + AsMut<[T]>> Controller<T, M, S> {
    /// A controller from its fused matrix `[[C, D], [A, B]]` (column-major), an optional
    /// anti-windup gain `L` (`n x p`, column-major) and optional per-output limits, with
    /// buffers `xu` (`n + m`), `out` (`p + n`) and `excess` (`p`) that it owns from now on.
    /// Lengths and finiteness are checked; the state starts at zero.
    pub fn new(
        dims: Dims,
        fused: M,
        antiwindup: Option<M>,
        limits: Option<(M, M)>,
        mut xu: S,
        out: S,
        excess: S,
    ) -> Result<Self, RuntimeError> {
        let (n, m, p) = (dims.states, dims.inputs, dims.outputs);
        check_len("fused matrix [[C, D], [A, B]]", dims.fused_len(), fused.as_ref().len())?;
        check_finite("fused matrix [[C, D], [A, B]]", fused.as_ref())?;
        if let Some(l) = &antiwindup {
            check_len("anti-windup gain L", n * p, l.as_ref().len())?;
            check_finite("anti-windup gain L", l.as_ref())?;
        }
        if let Some((lo, hi)) = &limits {
            check_len("lower limits", p, lo.as_ref().len())?;
            check_len("upper limits", p, hi.as_ref().len())?;
            for i in 0..p {
                let (a, b) = (lo.as_ref()[i], hi.as_ref()[i]);
                // Infinite limits are allowed (no limit on that side); NaN is not.
                if a.nan() || b.nan() {
                    return Err(RuntimeError::NotFinite {
                        what: "saturation limits",
                    });
                }
                if a > b {
                    return Err(RuntimeError::Limits { channel: i });
                }
            }
        }
        check_len("buffer xu", n + m, xu.as_ref().len())?;
        check_len("buffer out", p + n, out.as_ref().len())?;
        check_len("buffer excess", p, excess.as_ref().len())?;
        xu.as_mut().iter_mut().for_each(|v| *v = T::ZERO);
        Ok(Controller {
            dims,
            fused,
            antiwindup,
            limits,
            xu,
            out,
            excess,
            _t: PhantomData,
        })
    }

    /// The dimensions.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// One sample: reads `y` (`m`), writes `u` (`p`), advances the state. Allocation-free;
    /// slice lengths are debug-checked only (this is the hot loop).
    #[inline]
    pub fn step(&mut self, y: &[T], u: &mut [T]) -> StepStatus {
        let Dims {
            states: n, outputs: p, ..
        } = self.dims;
        debug_assert_eq!(y.len(), self.dims.inputs);
        debug_assert_eq!(u.len(), p);
        let xu = self.xu.as_mut();
        xu[n..].copy_from_slice(y);
        let out = self.out.as_mut();
        matvec(self.fused.as_ref(), xu, out);
        let (cmd, next) = out.split_at_mut(p);
        let mut status = StepStatus::default();
        if let Some((lo, hi)) = &self.limits {
            let excess = self.excess.as_mut();
            status.saturated = saturate(cmd, lo.as_ref(), hi.as_ref(), excess);
            if status.saturated {
                if let Some(l) = &self.antiwindup {
                    matvec_acc(l.as_ref(), excess, T::ONE, next);
                }
            }
        }
        u.copy_from_slice(cmd);
        xu[..n].copy_from_slice(next);
        status
    }

    /// Back to the zero state.
    pub fn reset(&mut self) {
        let n = self.dims.states;
        self.xu.as_mut()[..n].iter_mut().for_each(|v| *v = T::ZERO);
    }

    /// The state.
    pub fn state(&self) -> &[T] {
        &self.xu.as_ref()[..self.dims.states]
    }

    /// Sets the state (length and finiteness checked).
    pub fn set_state(&mut self, x: &[T]) -> Result<(), RuntimeError> {
        check_len("state", self.dims.states, x.len())?;
        check_finite("state", x)?;
        self.xu.as_mut()[..x.len()].copy_from_slice(x);
        Ok(())
    }

    /// Bumpless start: the least-norm state `x0 = C^T (C C^T)^-1 (u0 - D y0)`, so that the
    /// first step with `y0` commands `u0` (before saturation). `scratch` holds `p (p + 1)`
    /// values.
    pub fn bumpless_start(&mut self, y0: &[T], u0: &[T], scratch: &mut [T]) -> Result<(), RuntimeError> {
        let Dims {
            states: n,
            inputs: m,
            outputs: p,
        } = self.dims;
        check_len("y0", m, y0.len())?;
        check_len("u0", p, u0.len())?;
        check_len("bumpless scratch", p * (p + 1), scratch.len())?;
        check_finite("y0", y0)?;
        check_finite("u0", u0)?;
        let rows = p + n;
        let f = self.fused.as_ref();
        let c = |i: usize, j: usize| f[j * rows + i];
        let d = |i: usize, k: usize| f[(n + k) * rows + i];
        let (g, r) = scratch.split_at_mut(p * p);
        for i in 0..p {
            let mut ri = u0[i];
            for (k, &yk) in y0.iter().enumerate() {
                ri = ri - d(i, k) * yk;
            }
            r[i] = ri;
            for j in 0..p {
                let mut acc = T::ZERO;
                for s in 0..n {
                    acc += c(i, s) * c(j, s);
                }
                g[i * p + j] = acc;
            }
        }
        solve_in_place(g, r, p)?;
        let xu = self.xu.as_mut();
        for s in 0..n {
            let mut acc = T::ZERO;
            for i in 0..p {
                acc += c(i, s) * r[i];
            }
            xu[s] = acc;
        }
        Ok(())
    }
}

fn abs<T: Real>(v: T) -> T {
    if v < T::ZERO {
        -v
    } else {
        v
    }
}

/// Solves `G z = r` (`G` row-major `p x p`, overwritten) by Gaussian elimination with partial
/// pivoting; `z` replaces `r`. A pivot below `1e-12` of the largest diagonal entry of `G`
/// (`C C^T`, positive semidefinite) means an unreachable output.
fn solve_in_place<T: Real>(g: &mut [T], r: &mut [T], p: usize) -> Result<(), RuntimeError> {
    let mut top = T::ZERO;
    for i in 0..p {
        if abs(g[i * p + i]) > top {
            top = abs(g[i * p + i]);
        }
    }
    let tiny = top * T::from_f64(1e-12);
    for col in 0..p {
        let mut piv = col;
        for row in col + 1..p {
            if abs(g[row * p + col]) > abs(g[piv * p + col]) {
                piv = row;
            }
        }
        if !(abs(g[piv * p + col]) > tiny) {
            return Err(RuntimeError::Unreachable);
        }
        if piv != col {
            for j in 0..p {
                g.swap(col * p + j, piv * p + j);
            }
            r.swap(col, piv);
        }
        let inv = recip(g[col * p + col]);
        for row in col + 1..p {
            let f = g[row * p + col] * inv;
            for j in col..p {
                g[row * p + j] = g[row * p + j] - f * g[col * p + j];
            }
            r[row] = r[row] - f * r[col];
        }
    }
    for col in (0..p).rev() {
        let mut acc = r[col];
        for j in col + 1..p {
            acc = acc - g[col * p + j] * r[j];
        }
        r[col] = acc * recip(g[col * p + col]);
    }
    Ok(())
}

fn recip<T: Real>(v: T) -> T {
    T::from_f64(1.0 / v.to_f64())
}

/// A fixed-size controller (const generics: `N` states, `M` measurements, `P` commands),
/// row-major arrays, for targets where the sizes are known at compile time.
#[derive(Debug, Clone, Copy)]
pub struct FixedController<T, const N: usize, const M: usize, const P: usize> {
    /// `A` (row-major).
    pub a: [[T; N]; N],
    /// `B`.
    pub b: [[T; M]; N],
    /// `C`.
    pub c: [[T; N]; P],
    /// `D`.
    pub d: [[T; M]; P],
    /// Anti-windup gain `L` (zero: none).
    pub l: [[T; P]; N],
    /// Per-output `(lower, upper)` limits, if any.
    pub limits: Option<([T; P], [T; P])>,
    /// The state.
    pub x: [T; N],
}

impl<T: Real, const N: usize, const M: usize, const P: usize> FixedController<T, N, M, P> {
    /// One sample (module documentation); allocation-free, no bounds to check at run time.
    #[inline]
    pub fn step(&mut self, y: &[T; M], u: &mut [T; P]) -> StepStatus {
        for i in 0..P {
            let mut acc = T::ZERO;
            for j in 0..N {
                acc += self.c[i][j] * self.x[j];
            }
            for k in 0..M {
                acc += self.d[i][k] * y[k];
            }
            u[i] = acc;
        }
        let mut next = [T::ZERO; N];
        for (i, nx) in next.iter_mut().enumerate() {
            let mut acc = T::ZERO;
            for j in 0..N {
                acc += self.a[i][j] * self.x[j];
            }
            for k in 0..M {
                acc += self.b[i][k] * y[k];
            }
            *nx = acc;
        }
        let mut status = StepStatus::default();
        if let Some((lo, hi)) = &self.limits {
            let mut excess = [T::ZERO; P];
            status.saturated = saturate(u, lo, hi, &mut excess);
            if status.saturated {
                for (i, nx) in next.iter_mut().enumerate() {
                    for k in 0..P {
                        *nx += self.l[i][k] * excess[k];
                    }
                }
            }
        }
        self.x = next;
        status
    }

    /// Back to the zero state.
    pub fn reset(&mut self) {
        self.x = [T::ZERO; N];
    }
}
