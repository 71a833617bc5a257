//! A state-space controller scheduled on one parameter `p in [p_min, p_max]` (the rotor
//! speed): `N >= 2` vertex controllers at equally spaced points `p_i = p_min + i h`,
//! `h = (p_max - p_min) / (N - 1)`, and between two neighbours their fused matrices
//! interpolated every step, `K(p) = (1 - t) K_i + t K_(i+1)`, `t = (p - p_i) / h`. Two
//! vertices are the polytopic controller of `amb synth lpv --method polytopic`; more are a
//! speed grid (`--method interpolated`, conventional gain scheduling). All vertices are
//! discretised at the same sample time and share state coordinates. A parameter outside the
//! range is clamped to it and the step says so ([`StepStatus::schedule_clamped`]); the
//! controller is never extrapolated.

use crate::state_space::Dims;
use crate::{check_finite, check_len, matvec, matvec_acc, Real, RuntimeError, StepStatus};
use core::marker::PhantomData;

/// The scheduled controller over storage `M` (matrices) and `S` (buffers).
#[derive(Debug, Clone)]
pub struct LpvController<T, M, S> {
    dims: Dims,
    /// The vertices' fused matrices one after another.
    vertices: M,
    count: usize,
    range: (T, T),
    /// `(N - 1) / (p_max - p_min)` (f64: the coordinate is computed in double precision).
    inv_step: f64,
    xu: S,
    out: S,
    _t: PhantomData<T>,
}

impl<T: Real, M: AsRef<[T]>, S: AsRef<[T]> + AsMut<[T]>> LpvController<T, M, S> {
    /// From the vertices' fused matrices `[[C, D], [A, B]]` (column-major, the same state
    /// coordinates) stored one after another in `vertices` (`N >= 2` of them, at equally
    /// spaced points of `range`), the range and buffers `xu` (`n + m`) and `out` (`p + n`).
    pub fn new(dims: Dims, vertices: M, range: (f64, f64), mut xu: S, out: S) -> Result<Self, RuntimeError> {
        let one = dims.fused_len();
        let len = vertices.as_ref().len();
        if one == 0 || len % one != 0 || len / one < 2 {
            return Err(RuntimeError::Length {
                what: "vertex fused matrices (a multiple >= 2 of one fused matrix)",
                expected: 2 * one,
                found: len,
            });
        }
        check_finite("vertex fused matrix", vertices.as_ref())?;
        if !(range.0.is_finite() && range.1.is_finite() && range.1 > range.0) {
            return Err(RuntimeError::Range {
                what: "scheduling range (finite, p_min < p_max)",
            });
        }
        check_len("buffer xu", dims.states + dims.inputs, xu.as_ref().len())?;
        check_len("buffer out", dims.outputs + dims.states, out.as_ref().len())?;
        xu.as_mut().iter_mut().for_each(|v| *v = T::ZERO);
        let count = len / one;
        Ok(LpvController {
            dims,
            vertices,
            count,
            range: (T::from_f64(range.0), T::from_f64(range.1)),
            inv_step: (count - 1) as f64 / (range.1 - range.0),
            xu,
            out,
            _t: PhantomData,
        })
    }

    /// Number of vertices.
    pub fn vertices(&self) -> usize {
        self.count
    }

    /// One sample at parameter `p`: `[u; x+] = (1 - t) M_i [x; y] + t M_(i+1) [x; y]`.
    #[inline]
    pub fn step(&mut self, y: &[T], p: T, u: &mut [T]) -> StepStatus {
        let (n, np) = (self.dims.states, self.dims.outputs);
        let mut status = StepStatus::default();
        let pc = if p < self.range.0 {
            status.schedule_clamped = true;
            self.range.0
        } else if p > self.range.1 {
            status.schedule_clamped = true;
            self.range.1
        } else if p.finite() {
            p
        } else {
            status.schedule_clamped = true;
            self.range.0
        };
        // Grid coordinate s in [0, N - 1]: segment i = floor(s) (the last point belongs to
        // the last segment), t = s - i.
        // s >= 0 (pc is clamped into the range), so the cast truncates to floor(s) (no_std).
        let s = (pc.to_f64() - self.range.0.to_f64()) * self.inv_step;
        let i = (s as usize).min(self.count - 2);
        let t = T::from_f64((s - i as f64).clamp(0.0, 1.0));
        let one = self.dims.fused_len();
        let all = self.vertices.as_ref();
        let (m0, m1) = (&all[i * one..(i + 1) * one], &all[(i + 1) * one..(i + 2) * one]);
        let xu = self.xu.as_mut();
        xu[n..].copy_from_slice(y);
        let out = self.out.as_mut();
        matvec(m0, xu, out);
        for o in out.iter_mut() {
            *o = *o * (T::ONE - t);
        }
        matvec_acc(m1, xu, t, out);
        u.copy_from_slice(&out[..np]);
        xu[..n].copy_from_slice(&out[np..]);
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
}
