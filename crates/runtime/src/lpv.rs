//! A state-space controller scheduled on one parameter `p in [p_min, p_max]` (the rotor
//! speed): `K(p) = (1 - l) K_0 + l K_1`, `l = (p - p_min) / (p_max - p_min)`, the fused
//! matrices of the two vertex controllers interpolated every step (`amb synth lpv`'s file,
//! both vertices discretised at the same sample time). A parameter outside the range is
//! clamped to it and the step says so ([`StepStatus::schedule_clamped`]); the controller is
//! never extrapolated.

use crate::state_space::Dims;
use crate::{check_finite, check_len, matvec, matvec_acc, Real, RuntimeError, StepStatus};
use core::marker::PhantomData;

/// The scheduled controller over storage `M` (matrices) and `S` (buffers).
#[derive(Debug, Clone)]
pub struct LpvController<T, M, S> {
    dims: Dims,
    vertices: [M; 2],
    range: (T, T),
    /// `1 / (p_max - p_min)` (f64: the coordinate is computed in double precision).
    inv_width: f64,
    xu: S,
    out: S,
    _t: PhantomData<T>,
}

impl<T: Real, M: AsRef<[T]>, S: AsRef<[T]> + AsMut<[T]>> LpvController<T, M, S> {
    /// From the two vertices' fused matrices `[[C, D], [A, B]]` (column-major, the same
    /// state coordinates), the range and buffers `xu` (`n + m`) and `out` (`p + n`).
    pub fn new(dims: Dims, vertices: [M; 2], range: (f64, f64), mut xu: S, out: S) -> Result<Self, RuntimeError> {
        for v in &vertices {
            check_len("vertex fused matrix", dims.fused_len(), v.as_ref().len())?;
            check_finite("vertex fused matrix", v.as_ref())?;
        }
        if !(range.0.is_finite() && range.1.is_finite() && range.1 > range.0) {
            return Err(RuntimeError::Range {
                what: "scheduling range (finite, p_min < p_max)",
            });
        }
        check_len("buffer xu", dims.states + dims.inputs, xu.as_ref().len())?;
        check_len("buffer out", dims.outputs + dims.states, out.as_ref().len())?;
        xu.as_mut().iter_mut().for_each(|v| *v = T::ZERO);
        Ok(LpvController {
            dims,
            vertices,
            range: (T::from_f64(range.0), T::from_f64(range.1)),
            inv_width: 1.0 / (range.1 - range.0),
            xu,
            out,
            _t: PhantomData,
        })
    }

    /// One sample at parameter `p`: `[u; x+] = (1 - l) M_0 [x; y] + l M_1 [x; y]`.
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
        let l = T::from_f64((pc.to_f64() - self.range.0.to_f64()) * self.inv_width);
        let xu = self.xu.as_mut();
        xu[n..].copy_from_slice(y);
        let out = self.out.as_mut();
        matvec(self.vertices[0].as_ref(), xu, out);
        for o in out.iter_mut() {
            *o = *o * (T::ONE - l);
        }
        matvec_acc(self.vertices[1].as_ref(), xu, l, out);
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
