//! The rig's structural plant: the FE rotor of the rig file on a fine mesh, reduced to its
//! free-free modes (with the drive coupling) up to `max_mode_hz`, light modal damping on the
//! flexible modes, gyroscopics at the rotor speed, and the rows that map modal coordinates
//! to actuator, sensor and disk displacements. AMB forces are not linearised here: the
//! simulator applies the nonlinear force law of [`crate::actuator`] at the actuator rows.
//!
//! Modal equations (Friswell et al. 2010, Sec. 6.6): `eta'' + (2 zeta w + Omega G_r) eta'
//! + w^2 eta = Phi^T f`, with `Phi^T M Phi = I`.

use crate::actuator::Electromagnet;
use crate::config::VirtualRigConfig;
use crate::error::{Result, RigError};
use lti::matrix::symmetric_generalized_eigen;
use lti::Mat;
use rotor::fe::assembly::{dof, X, Y};
use rotor::fe::{FeRotor, FeRotorConfig};

/// The reduced structural model of the rig.
#[derive(Debug, Clone)]
pub struct RigPlant {
    /// Modal stiffness w^2 (1/s^2).
    pub lambda: Vec<f64>,
    /// Modal damping 2 zeta w (1/s); zero for the rigid-body modes.
    pub damping: Vec<f64>,
    /// Projected gyroscopic matrix per rad/s.
    pub g: Mat<f64>,
    /// Actuator displacement rows, `[a1 x, a2 x, .., a1 y, a2 y, ..]` x modes.
    pub phi_act: Mat<f64>,
    /// Sensor displacement rows, same ordering.
    pub phi_sens: Mat<f64>,
    /// Generalized gravity force per unit g on -y (modal), `Phi^T M 1_y`.
    pub gravity: Vec<f64>,
    /// Disk displacement rows (x, y per disk, in [[fe.disks]] order).
    pub phi_disks: Mat<f64>,
    /// One electromagnet model per actuator (same for its x and y axes).
    pub magnets: Vec<Electromagnet>,
    /// Static current per actuator (A, vertical axis) that carries the rotor's weight at the
    /// bearing centre: the steady state the rig's integrators reach once levitated, applied
    /// as a feed-forward so runs start levitated (rigid-body statics: `F_a + F_b = m g`,
    /// `F_a z_a + F_b z_b = m g z_cm`; at x = 0 the force law is exactly `ki i`).
    pub gravity_current_a: Vec<f64>,
}

impl RigPlant {
    /// Builds the plant from the rotor description and the virtual-rig parameters.
    pub fn new(fe: &FeRotorConfig, vr: &VirtualRigConfig) -> Result<Self> {
        vr.validate()?;
        let rotor = FeRotor::with_elements(fe, vr.fe_elements).map_err(|e| RigError::InvalidParameter { field: "fe".into(), value: e.to_string(), allowed: "a valid FE rotor".into() })?;
        if fe.actuators.is_empty() || fe.sensors.is_empty() {
            return Err(RigError::InvalidParameter { field: "fe.actuators / fe.sensors".into(), value: "none".into(), allowed: "at least one of each".into() });
        }
        let k = &rotor.k_shaft + &rotor.k_coupling;
        let (lam, v) = symmetric_generalized_eigen(k.as_ref(), rotor.m.as_ref())?;
        let wmax = (2.0 * std::f64::consts::PI * vr.max_mode_hz).powi(2);
        let r = lam.iter().take_while(|&&l| l <= wmax).count().max(1);
        let phi = v.as_ref().subcols(0, r).to_owned();
        let rigid_tol = (2.0 * std::f64::consts::PI * 20.0).powi(2); // below 20 Hz: rigid-body-like
        let lambda: Vec<f64> = lam[..r].iter().map(|&l| l.max(0.0)).collect();
        let damping = lambda.iter().map(|&l| if l > rigid_tol { 2.0 * vr.modal_damping * l.sqrt() } else { 0.0 }).collect();
        let g = phi.transpose() * &rotor.g * &phi;
        let rows = |zs: &[f64]| -> Result<Mat<f64>> {
            let nodes: Vec<usize> = zs.iter().map(|&z| rotor.node_at(z)).collect::<std::result::Result<_, _>>().map_err(|e| RigError::InvalidParameter { field: "position".into(), value: e.to_string(), allowed: "a mesh node".into() })?;
            let n = nodes.len();
            Ok(Mat::from_fn(2 * n, r, |i, j| if i < n { phi[(dof(nodes[i], X), j)] } else { phi[(dof(nodes[i - n], Y), j)] }))
        };
        let phi_act = rows(&fe.actuators.iter().map(|a| a.position_m).collect::<Vec<_>>())?;
        let phi_sens = rows(&fe.sensors.iter().map(|s| s.position_m).collect::<Vec<_>>())?;
        let phi_disks = rows(&fe.disks.iter().map(|d| d.position_m).collect::<Vec<_>>())?;
        let nd = rotor.ndof();
        let ones_y = Mat::from_fn(nd, 1, |i, _| if i % 4 == Y { 1.0 } else { 0.0 });
        let gy = phi.transpose() * &rotor.m * &ones_y;
        let magnets = fe
            .actuators
            .iter()
            .map(|a| Electromagnet::from_linearisation(a.ks_n_per_m, a.ki_n_per_a, vr.air_gap_m, vr.coil_limit_factor))
            .collect::<Result<Vec<_>>>()?;
        let rb = rotor.rigid_body();
        let weight = rb.mass * vr.gravity_m_s2;
        let gravity_current_a = match fe.actuators.as_slice() {
            [a] => vec![weight / a.ki_n_per_a],
            [a, b] => {
                let fb = weight * (rb.z_cm - a.position_m) / (b.position_m - a.position_m);
                vec![(weight - fb) / a.ki_n_per_a, fb / b.ki_n_per_a]
            }
            _ => return Err(RigError::InvalidParameter { field: "fe.actuators".into(), value: fe.actuators.len().to_string(), allowed: "one or two radial actuators".into() }),
        };
        Ok(RigPlant { lambda, damping, g, phi_act, phi_sens, gravity: (0..r).map(|i| gy[(i, 0)]).collect(), phi_disks, magnets, gravity_current_a })
    }

    /// Number of retained modes.
    pub fn modes(&self) -> usize {
        self.lambda.len()
    }

    /// The linear modal dynamics at speed `omega` with generalized force input:
    /// state `[eta; eta']`, input `q` (modal forces), outputs `[Phi_act eta; Phi_sens eta]`.
    pub fn linear_model(&self, omega: f64) -> Result<lti::StateSpace> {
        let r = self.modes();
        let mut a = Mat::<f64>::zeros(2 * r, 2 * r);
        for i in 0..r {
            a[(i, r + i)] = 1.0;
            a[(r + i, i)] = -self.lambda[i];
            a[(r + i, r + i)] = -self.damping[i];
            for j in 0..r {
                a[(r + i, r + j)] -= omega * self.g[(i, j)];
            }
        }
        let b = Mat::from_fn(2 * r, r, |i, j| if i == r + j { 1.0 } else { 0.0 });
        let c = lti::matrix::stack_cols(lti::matrix::stack_rows(self.phi_act.as_ref(), self.phi_sens.as_ref()).as_ref(), Mat::<f64>::zeros(self.phi_act.nrows() + self.phi_sens.nrows(), r).as_ref());
        let p = c.nrows();
        Ok(lti::StateSpace::continuous(a, b, c, Mat::zeros(p, r))?)
    }
}
