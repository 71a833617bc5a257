//! Modal reduction of the FE rotor to a state-space model from the AMB coil currents to the
//! sensor displacements (seed Sec. 2.2, Eq. (2.5)-(2.16)).
//!
//! The basis is the lowest `count` mass-normalised modes of the non-rotating open-loop
//! rotor, `(K_shaft + K_actuators + K_coupling) phi = lambda M phi` — its rigid-body-like
//! modes come out unstable (`lambda < 0`) because of the AMB negative stiffness. In modal
//! coordinates `q = Phi eta`:
//! `eta'' + (Phi^T C Phi + Omega Phi^T G Phi) eta' + diag(lambda) eta = Phi^T B_u i`, `y = C_s Phi eta`,
//! so `A(Omega) = A0 + Omega A1` with the gyroscopic term projected (`A1`). At standstill the
//! retained eigenvalues are exactly those of the full model (the basis is invariant); at
//! speed the truncated modes' gyroscopic coupling makes them approximate (measured in the
//! tests and the report). The seed's eighth-order choice corresponds to `count = 4` (the
//! four rigid-body modes of the lateral motion); the default adds the first bending pair.
//! With `count = 4` and four sensors the state can be expressed in physical coordinates
//! `[y; y']` (seed Eq. 2.12-2.14) by [`ReducedPlant::physical`].
//!
//! [`ReducedPlant::two_point`] adds the displacement shapes (real and imaginary parts) of the
//! retained modes at a second speed to the basis. By the Galerkin argument (an eigenvector
//! inside the span of the basis is an eigenvector of the projected problem with the same
//! eigenvalue) the retained eigenvalues are then exact at both speeds, at the price of a
//! larger model; A(Omega) = A0 + Omega A1 still holds.

use crate::error::{Result, RotorError};
use crate::fe::FeRotor;
use lti::matrix::{block, eye, symmetric_generalized_eigen, zeros};
use lti::{Mat, StateSpace};

/// The reduced open-loop plant.
#[derive(Debug, Clone)]
pub struct ReducedPlant {
    /// Standstill system matrix.
    pub a0: Mat<f64>,
    /// Gyroscopic part per rad/s.
    pub a1: Mat<f64>,
    /// Input matrix (currents).
    pub b: Mat<f64>,
    /// Output matrix (sensor displacements).
    pub c: Mat<f64>,
    /// Retained modal eigenvalues `lambda = omega^2` (negative: unstable); for a two-point
    /// basis, the diagonal of the projected stiffness.
    pub modal_lambda: Vec<f64>,
}

/// The default number of retained modes: four rigid-body modes plus the first bending pair.
pub const DEFAULT_MODES: usize = 6;
/// The seed's eighth-order model: four modes.
pub const SEED_EIGHTH_ORDER_MODES: usize = 4;

impl ReducedPlant {
    /// Reduces `rotor` to its lowest `count` open-loop modes.
    pub fn new(rotor: &FeRotor, count: usize) -> Result<Self> {
        let n = rotor.ndof();
        if count == 0 || count > n {
            return Err(RotorError::InvalidParameter {
                field: "modes".into(),
                value: count.to_string(),
                allowed: format!("1..={n}"),
            });
        }
        if rotor.b_current.ncols() == 0 || rotor.c_sensors.nrows() == 0 {
            return Err(RotorError::Unsupported {
                what: "modal reduction".into(),
                reason: "the rotor has no actuators or no sensors".into(),
            });
        }
        let k = &rotor.k_shaft + &rotor.k_actuators + &rotor.k_coupling;
        let (lam, v) = symmetric_generalized_eigen(k.as_ref(), rotor.m.as_ref())?;
        let phi = v.as_ref().subcols(0, count).to_owned();
        // Open loop: the AMBs are the only supports, undamped; the modal stiffness is diag(lambda).
        let mut plant = Self::project(rotor, &phi, &k)?;
        plant.modal_lambda = lam[..count].to_vec();
        Ok(plant)
    }

    /// Two-point basis: the lowest `count` open-loop modes at standstill plus the displacement
    /// shapes of the corresponding modes of the full model at `omega1_rad_s`, M-orthonormalised
    /// (rank-revealing, relative tolerance 1e-9). Exact retained eigenvalues at 0 and `omega1`.
    pub fn two_point(rotor: &FeRotor, count: usize, omega1_rad_s: f64) -> Result<Self> {
        let one = Self::new(rotor, count)?;
        let k = &rotor.k_shaft + &rotor.k_actuators + &rotor.k_coupling;
        let (_, v0) = symmetric_generalized_eigen(k.as_ref(), rotor.m.as_ref())?;
        let n = rotor.ndof();
        let a = crate::modal::first_order(&rotor.m, &k, &(&rotor.g * lti::matrix::scale(omega1_rad_s)))?;
        let (ev, vecs) = lti::eig::eigenvectors(a.as_ref())?;
        // The full-model eigenvalues continuing the retained ones: nearest to the one-point
        // model's eigenvalues at omega1.
        let target = lti::analysis::poles(&one.state_space(omega1_rad_s)?)?;
        let mut cols: Vec<Vec<f64>> = (0..count).map(|j| (0..n).map(|i| v0[(i, j)]).collect()).collect();
        for t in &target {
            let j = (0..ev.len())
                .min_by(|&x, &y| (ev[x] - t).norm().total_cmp(&(ev[y] - t).norm()))
                .unwrap_or(0);
            cols.push((0..n).map(|i| vecs[(i, j)].re).collect());
            cols.push((0..n).map(|i| vecs[(i, j)].im).collect());
        }
        // M-orthonormal Gram-Schmidt (twice) with rank truncation.
        let mut basis: Vec<Vec<f64>> = Vec::new();
        let mdot = |x: &[f64], y: &[f64]| -> f64 {
            let mut s = 0.0;
            for (i, xi) in x.iter().enumerate().take(n) {
                let r: f64 = y.iter().enumerate().take(n).map(|(j, yj)| rotor.m[(i, j)] * yj).sum();
                s += xi * r;
            }
            s
        };
        for mut c in cols {
            let norm0 = mdot(&c, &c).sqrt();
            for _ in 0..2 {
                for b in &basis {
                    let p = mdot(b, &c);
                    for i in 0..n {
                        c[i] -= p * b[i];
                    }
                }
            }
            let nrm = mdot(&c, &c).sqrt();
            if nrm > 1e-9 * norm0 {
                basis.push(c.iter().map(|x| x / nrm).collect());
            }
        }
        let r = basis.len();
        let phi = Mat::from_fn(n, r, |i, j| basis[j][i]);
        Self::project(rotor, &phi, &k)
    }

    fn project(rotor: &FeRotor, phi: &Mat<f64>, k: &Mat<f64>) -> Result<Self> {
        let r = phi.ncols();
        let kr = phi.transpose() * k * phi;
        let gr = phi.transpose() * &rotor.g * phi;
        let z = zeros(r, r);
        let a0 = block(&[
            vec![Some(z.as_ref()), Some(eye(r).as_ref())],
            vec![Some((-&kr).as_ref()), Some(z.as_ref())],
        ])?;
        let a1 = block(&[
            vec![Some(z.as_ref()), Some(z.as_ref())],
            vec![Some(z.as_ref()), Some((-gr).as_ref())],
        ])?;
        let b = lti::matrix::stack_rows(
            zeros(r, rotor.b_current.ncols()).as_ref(),
            (phi.transpose() * &rotor.b_current).as_ref(),
        );
        let c = lti::matrix::stack_cols(
            (&rotor.c_sensors * phi).as_ref(),
            zeros(rotor.c_sensors.nrows(), r).as_ref(),
        );
        let modal_lambda = (0..r).map(|i| kr[(i, i)]).collect();
        Ok(ReducedPlant {
            a0,
            a1,
            b,
            c,
            modal_lambda,
        })
    }

    /// The continuous model at speed `omega_rad_s`.
    pub fn state_space(&self, omega_rad_s: f64) -> Result<StateSpace> {
        let a = &self.a0 + &self.a1 * lti::matrix::scale(omega_rad_s);
        let (p, m) = (self.c.nrows(), self.b.ncols());
        Ok(StateSpace::continuous(
            a,
            self.b.clone(),
            self.c.clone(),
            Mat::zeros(p, m),
        )?)
    }

    /// The same model with state `[y; y']` in physical sensor coordinates (seed Eq. 2.12-2.14);
    /// needs as many modes as sensor channels and an invertible `C_s Phi`.
    pub fn physical(&self, omega_rad_s: f64) -> Result<StateSpace> {
        let r = self.a0.nrows() / 2;
        if self.c.nrows() != r {
            return Err(RotorError::Unsupported {
                what: "physical coordinates".into(),
                reason: format!(
                    "{} sensor channels but {r} modes: the transformation is square only when they \
                    agree (the seed's 8th-order model)",
                    self.c.nrows()
                ),
            });
        }
        let cp = self.c.as_ref().submatrix(0, 0, r, r).to_owned();
        let t = lti::matrix::block_diag(&[cp.as_ref(), cp.as_ref()]);
        // x_phys = T x_modal  =>  A_p = T A T^-1
        let ti = lti::matrix::inverse("sensor mode-shape matrix C_s Phi", t.as_ref())?;
        Ok(self.state_space(omega_rad_s)?.transform(&ti)?)
    }
}
