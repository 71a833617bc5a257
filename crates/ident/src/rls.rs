//! Recursive least squares, seed Eq. (2.21), with forgetting factor `lambda` (Ljung,
//! *System Identification*, 2nd ed., Sec. 11.2): the recursive form of the ARX estimate of
//! [`crate::arx`].

use crate::error::{IdentError, Result};
use lti::Mat;

/// Recursive least squares for `y = Theta^T phi` with a common covariance for all outputs
/// (seed Eq. 2.21). Allocation-free updates.
#[derive(Debug, Clone)]
pub struct Rls {
    p: Vec<f64>,     // d x d, row-major
    theta: Vec<f64>, // d x ny, row-major
    k: Vec<f64>,
    pphi: Vec<f64>,
    d: usize,
    ny: usize,
    lambda: f64,
}

impl Rls {
    /// `d` regressors, `ny` outputs, forgetting factor `lambda` in (0, 1], initial
    /// covariance `p0 I` (large: little trust in the zero start).
    pub fn new(d: usize, ny: usize, lambda: f64, p0: f64) -> Result<Self> {
        if !(lambda > 0.0 && lambda <= 1.0) {
            return Err(IdentError::InvalidParameter {
                field: "forgetting factor".into(),
                value: lambda.to_string(),
                allowed: "0 < lambda <= 1".into(),
            });
        }
        if !(p0 > 0.0 && p0.is_finite()) {
            return Err(IdentError::InvalidParameter {
                field: "initial covariance".into(),
                value: p0.to_string(),
                allowed: "> 0".into(),
            });
        }
        let mut p = vec![0.0; d * d];
        for i in 0..d {
            p[i * d + i] = p0;
        }
        Ok(Rls {
            p,
            theta: vec![0.0; d * ny],
            k: vec![0.0; d],
            pphi: vec![0.0; d],
            d,
            ny,
            lambda,
        })
    }

    /// One sample: regressor `phi` (length d), target `y` (length ny); writes the a-priori
    /// prediction error into `err`.
    pub fn update(&mut self, phi: &[f64], y: &[f64], err: &mut [f64]) {
        let (d, ny) = (self.d, self.ny);
        for i in 0..d {
            let row = &self.p[i * d..(i + 1) * d];
            self.pphi[i] = row.iter().zip(phi).map(|(a, b)| a * b).sum();
        }
        let denom = self.lambda + phi.iter().zip(&self.pphi).map(|(a, b)| a * b).sum::<f64>();
        for i in 0..d {
            self.k[i] = self.pphi[i] / denom;
        }
        for (j, (e, yj)) in err.iter_mut().zip(y).enumerate().take(ny) {
            let pred: f64 = (0..d).map(|i| self.theta[i * ny + j] * phi[i]).sum();
            *e = yj - pred;
        }
        for i in 0..d {
            for (j, e) in err.iter().enumerate().take(ny) {
                self.theta[i * ny + j] += self.k[i] * e;
            }
        }
        // P = (P - K (P phi)^T) / lambda  (P symmetric, so phi^T P = (P phi)^T).
        let inv = 1.0 / self.lambda;
        for i in 0..d {
            for j in 0..d {
                self.p[i * d + j] = (self.p[i * d + j] - self.k[i] * self.pphi[j]) * inv;
            }
        }
    }

    /// The present estimate (d x ny).
    pub fn theta(&self) -> Mat<f64> {
        Mat::from_fn(self.d, self.ny, |i, j| self.theta[i * self.ny + j])
    }
}
