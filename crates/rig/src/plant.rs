//! The rig's plant: the FE rotor of the rig file, as built (see [`crate::config::AsBuilt`]),
//! on a fine mesh, reduced to its free-free modes (with the drive coupling) up to
//! `max_mode_hz`, light modal damping on the flexible modes, gyroscopics at the rotor speed,
//! and the rows that map modal coordinates to actuator, sensor and disk displacements.
//!
//! Modal equations (Friswell et al. 2010, Sec. 6.6): `eta'' + (2 zeta w + Omega G_r) eta'
//! + w^2 eta = Phi^T f`, with `Phi^T M Phi = I`.
//!
//! [`RigPlant::linear_part`] is everything of the rig that is linear: the modal rotor, the
//! AMB forces linearised at the bearing centre (`f = ki i - ks x`, Schweitzer & Maslen 2009,
//! Eq. 2.30), the current amplifiers (first-order lag) and the sensors' anti-alias filters.
//! The simulator discretises it exactly and adds the nonlinear remainder of the force law,
//! contact and unbalance as inputs (and, on speed ramps, a gyroscopic correction of the
//! modal velocities).

use crate::actuator::Electromagnet;
use crate::config::{AsBuilt, VirtualRigConfig};
use crate::error::{Result, RigError};
use lti::matrix::symmetric_generalized_eigen;
use lti::{Mat, StateSpace};
use rotor::fe::assembly::{dof, X, Y};
use rotor::fe::{FeRotor, FeRotorConfig};
use std::f64::consts::{PI, SQRT_2};

/// The reduced structural model of the rig with its actuators and sensors.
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
    /// Sensor displacement rows, same ordering (as-built sensor positions).
    pub phi_sens: Mat<f64>,
    /// Generalized gravity force per unit g on -y (modal), `Phi^T M 1_y`.
    pub gravity: Vec<f64>,
    /// Disk displacement rows (x, y per disk, in [[fe.disks]] order, as-built positions).
    pub phi_disks: Mat<f64>,
    /// One electromagnet model per actuator (as built; same for its x and y axes).
    pub magnets: Vec<Electromagnet>,
    /// Static current per actuator (A, vertical axis) that carries the rotor's weight at the
    /// bearing centre: the steady state the rig's integrators reach once levitated, applied
    /// as a feed-forward so runs start levitated (rigid-body statics: `F_a + F_b = m g`,
    /// `F_a z_a + F_b z_b = m g z_cm`; at x = 0 the force law is exactly `ki i`).
    pub gravity_current_a: Vec<f64>,
    /// Gain per sensor channel (as built).
    pub sensor_gain: Vec<f64>,
    /// Amplifier bandwidth (Hz, as built).
    pub amplifier_bandwidth_hz: f64,
    /// Anti-alias filter cut-off (Hz).
    pub anti_alias_hz: f64,
    /// Rotor mass (kg).
    pub mass_kg: f64,
}

/// Where each signal sits in the state, input and output vectors of
/// [`RigPlant::linear_part`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Retained modes r (states `0..r` are eta, `r..2r` are eta').
    pub modes: usize,
    /// Actuator axes (2 per actuator).
    pub act: usize,
    /// Sensor channels (2 per sensor).
    pub sens: usize,
    /// Disks.
    pub disks: usize,
}

impl Layout {
    /// First amplifier-current state.
    pub fn amp_state(&self) -> usize {
        2 * self.modes
    }
    /// First anti-alias filter state (two per sensor channel).
    pub fn filter_state(&self) -> usize {
        2 * self.modes + self.act
    }
    /// Number of states.
    pub fn states(&self) -> usize {
        2 * self.modes + self.act + 2 * self.sens
    }
    /// Inputs: current commands `0..act`, nonlinear force remainder `act..2 act`, disk forces
    /// (x then y per disk), gravity (one input, value 1 = standard weight).
    pub fn input_force(&self) -> usize {
        self.act
    }
    /// First disk-force input.
    pub fn input_disk(&self) -> usize {
        2 * self.act
    }
    /// The gravity input.
    pub fn input_gravity(&self) -> usize {
        2 * self.act + 2 * self.disks
    }
    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.input_gravity() + 1
    }
    /// Outputs: actuator displacements `0..act`, actuator velocities `act..2 act`, amplifier
    /// currents `2 act..3 act`, filtered sensor displacements `3 act..3 act + sens`.
    pub fn output_sensor(&self) -> usize {
        3 * self.act
    }
    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        3 * self.act + self.sens
    }
}

fn invalid(field: &str, value: impl ToString, allowed: &str) -> RigError {
    RigError::InvalidParameter {
        field: field.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

/// The nominal rotor moved and scaled to the as-built one.
fn as_built_rotor(fe: &FeRotorConfig, ab: &AsBuilt) -> FeRotorConfig {
    let mut fe = fe.clone();
    for (d, off) in fe.disks.iter_mut().zip(&ab.disk_offset_m) {
        d.position_m += off;
    }
    for (s, off) in fe.sensors.iter_mut().zip(&ab.sensor_offset_m) {
        s.position_m += off;
    }
    for (a, (fs, fi)) in fe.actuators.iter_mut().zip(ab.ks_factor.iter().zip(&ab.ki_factor)) {
        a.ks_n_per_m *= fs;
        a.ki_n_per_a *= fi;
    }
    if let Some(c) = fe.coupling.as_mut() {
        c.k_n_per_m *= ab.coupling_factor;
    }
    fe
}

impl RigPlant {
    /// Builds the plant of the rig as built from the nominal rotor description.
    pub fn new(fe_nominal: &FeRotorConfig, vr: &VirtualRigConfig, ab: &AsBuilt) -> Result<Self> {
        vr.validate()?;
        ab.validate(
            fe_nominal.actuators.len(),
            fe_nominal.sensors.len(),
            fe_nominal.disks.len(),
        )?;
        if fe_nominal.actuators.is_empty() || fe_nominal.sensors.is_empty() {
            return Err(invalid("fe.actuators / fe.sensors", "none", "at least one of each"));
        }
        let fe = as_built_rotor(fe_nominal, ab);
        fe.validate("fe (as built)")
            .map_err(|e| invalid("as_built", e, "offsets that keep every feature on the shaft"))?;
        let rotor = FeRotor::with_elements(&fe, vr.fe_elements).map_err(|e| invalid("fe", e, "a valid FE rotor"))?;
        let k = &rotor.k_shaft + &rotor.k_coupling;
        let (lam, v) = symmetric_generalized_eigen(k.as_ref(), rotor.m.as_ref())?;
        let wmax = (2.0 * PI * vr.max_mode_hz).powi(2);
        let r = lam.iter().take_while(|&&l| l <= wmax).count().max(1);
        let phi = v.as_ref().subcols(0, r).to_owned();
        let rigid_tol = (2.0 * PI * 20.0).powi(2); // below 20 Hz: rigid-body-like
        let lambda: Vec<f64> = lam[..r].iter().map(|&l| l.max(0.0)).collect();
        // Flexible modes come in (x, y) pairs of equal frequency, ascending: pair k gets
        // `bending_damping[k]` when given.
        let mut flexible = 0usize;
        let damping = lambda
            .iter()
            .map(|&l| {
                if l > rigid_tol {
                    let zeta = vr
                        .bending_damping
                        .get(flexible / 2)
                        .copied()
                        .unwrap_or(vr.modal_damping);
                    flexible += 1;
                    2.0 * zeta * l.sqrt()
                } else {
                    0.0
                }
            })
            .collect();
        let g = phi.transpose() * &rotor.g * &phi;
        let rows = |zs: &[f64]| -> Result<Mat<f64>> {
            let nodes: Vec<usize> = zs
                .iter()
                .map(|&z| rotor.node_at(z))
                .collect::<std::result::Result<_, _>>()
                .map_err(|e| invalid("position", e, "a mesh node"))?;
            let n = nodes.len();
            Ok(Mat::from_fn(2 * n, r, |i, j| {
                if i < n {
                    phi[(dof(nodes[i], X), j)]
                } else {
                    phi[(dof(nodes[i - n], Y), j)]
                }
            }))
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
            _ => {
                return Err(invalid(
                    "fe.actuators",
                    fe.actuators.len(),
                    "one or two radial actuators",
                ))
            }
        };
        Ok(RigPlant {
            lambda,
            damping,
            g,
            phi_act,
            phi_sens,
            gravity: (0..r).map(|i| gy[(i, 0)]).collect(),
            phi_disks,
            magnets,
            gravity_current_a,
            sensor_gain: ab.sensor_gain.clone(),
            amplifier_bandwidth_hz: vr.amplifier_bandwidth_hz * ab.amplifier_bandwidth_factor,
            anti_alias_hz: vr.anti_alias_hz,
            mass_kg: rb.mass,
        })
    }

    /// Number of retained modes.
    pub fn modes(&self) -> usize {
        self.lambda.len()
    }

    /// The signal layout of [`RigPlant::linear_part`].
    pub fn layout(&self) -> Layout {
        Layout {
            modes: self.modes(),
            act: self.phi_act.nrows(),
            sens: self.phi_sens.nrows(),
            disks: self.phi_disks.nrows() / 2,
        }
    }

    /// `(ks, ki)` of actuator axis `a` (x axes first, then y).
    pub fn axis_constants(&self, a: usize) -> (f64, f64) {
        self.magnets[a % self.magnets.len()].linearisation()
    }

    /// The linear part of the rig at speed `omega` (rad/s), signals as in [`Layout`]:
    /// modal rotor with the actuators linearised at centre (`f = ki i - ks x`), amplifiers
    /// `i' = w_a (u - i)`, and per sensor channel the Butterworth filter
    /// `w'' + sqrt 2 w_f w' + w_f^2 w = w_f^2 (Phi_s eta)`. Gravity enters as
    /// `-g Phi^T M 1_y` per unit input.
    pub fn linear_part(&self, omega: f64, gravity_m_s2: f64) -> Result<StateSpace> {
        let l = self.layout();
        let (r, na, ns) = (l.modes, l.act, l.sens);
        let (n, m, p) = (l.states(), l.inputs(), l.outputs());
        let (wa, wf) = (2.0 * PI * self.amplifier_bandwidth_hz, 2.0 * PI * self.anti_alias_hz);
        let (ia, iflt) = (l.amp_state(), l.filter_state());
        let mut a = Mat::<f64>::zeros(n, n);
        let mut b = Mat::<f64>::zeros(n, m);
        let mut c = Mat::<f64>::zeros(p, n);
        for i in 0..r {
            a[(i, r + i)] = 1.0;
            a[(r + i, i)] = -self.lambda[i];
            a[(r + i, r + i)] = -self.damping[i];
            for j in 0..r {
                a[(r + i, r + j)] -= omega * self.g[(i, j)];
            }
            b[(r + i, l.input_gravity())] = -gravity_m_s2 * self.gravity[i];
        }
        for ax in 0..na {
            let (ks, ki) = self.axis_constants(ax);
            for i in 0..r {
                let pi = self.phi_act[(ax, i)];
                for j in 0..r {
                    a[(r + i, j)] -= pi * ks * self.phi_act[(ax, j)]; // f = -ks x
                }
                a[(r + i, ia + ax)] += pi * ki; // f = ki i
                b[(r + i, l.input_force() + ax)] = pi;
                c[(ax, i)] = pi;
                c[(na + ax, r + i)] = pi;
            }
            a[(ia + ax, ia + ax)] = -wa;
            b[(ia + ax, ax)] = wa;
            c[(2 * na + ax, ia + ax)] = 1.0;
        }
        for d in 0..2 * l.disks {
            for i in 0..r {
                b[(r + i, l.input_disk() + d)] = self.phi_disks[(d, i)];
            }
        }
        for s in 0..ns {
            let (w, wd) = (iflt + 2 * s, iflt + 2 * s + 1);
            a[(w, wd)] = 1.0;
            a[(wd, w)] = -wf * wf;
            a[(wd, wd)] = -SQRT_2 * wf;
            for j in 0..r {
                a[(wd, j)] = wf * wf * self.phi_sens[(s, j)];
            }
            c[(l.output_sensor() + s, w)] = 1.0;
        }
        Ok(StateSpace::continuous(a, b, c, Mat::zeros(p, m))?)
    }

    /// The rig's true small-signal model at speed `omega` (rad/s): control-current commands
    /// (A) to sensor readings (m, as-built gains), with amplifiers, anti-alias filters and
    /// the actuators linearised at centre; continuous time, without the controller's sampling
    /// and computation delay. This is what identification should recover.
    pub fn linearisation(&self, omega: f64) -> Result<StateSpace> {
        let full = self.linear_part(omega, 0.0)?;
        let l = self.layout();
        let gains = lti::matrix::diag(&self.sensor_gain);
        let c = &gains * full.c().subrows(l.output_sensor(), l.sens);
        Ok(StateSpace::continuous(
            full.a().to_owned(),
            full.b().subcols(0, l.act).to_owned(),
            c,
            Mat::zeros(l.sens, l.act),
        )?)
    }

    /// The loop the controller sees at speed `omega`: [`RigPlant::linearisation`] sampled
    /// with a zero-order hold at `dt` and the computation delay of `delay` samples on its
    /// input (discrete, commands in A to readings in m).
    pub fn sampled_linearisation(&self, omega: f64, dt: f64, delay: usize) -> Result<StateSpace> {
        let d = lti::discretize::c2d(&self.linearisation(omega)?, dt, lti::discretize::Discretization::Zoh)?;
        Ok(lti::discretize::input_delay(&d, delay)?)
    }
}
