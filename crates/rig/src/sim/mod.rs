//! The closed-loop rig simulation.
//!
//! Integration (issue 4): the linear part of the rig ([`RigPlant::linear_part`]) is
//! discretised exactly (zero-order hold) over each substep `h = dt / substeps`; what is not
//! linear is evaluated once per substep and held over it: the remainder of the nonlinear AMB
//! force law beyond its linearisation at centre, touchdown contact (stiff spring-damper with
//! Coulomb friction), unbalance forces (evaluated at the substep's midpoint phase) and, on
//! speed ramps, the gyroscopic remainder `-(Omega - Omega_bin) G eta'` with the linear part
//! discretised at the centre of the current speed bin; that remainder (at most half a bin,
//! 26 rad/s by default) is applied to the modal velocities as an explicit Euler kick after
//! each substep, `eta' += h (-(Omega - Omega_bin) G eta')`, so the ramp path steps the same
//! matrices as the constant-speed one. The stepper's output matrix is
//! `C A_d` (`D = C B_d`), so one matrix-vector product per substep advances the state and
//! gives the outputs at the new state.
//!
//! Per control period: sample the sensors (anti-alias filtered, as-built gain, 1x runout,
//! Gaussian noise, ADC quantisation), run the controller, add the optional excitation
//! (uniform noise on the control currents: the identification experiment), queue the
//! command behind the computation delay, add the gravity feed-forward and the amplifier
//! saturation. The loop allocates nothing; logs are reserved up front.

use crate::config::VirtualRigConfig;
use crate::controller::DiscreteController;
use crate::error::{Result, RigError};
use crate::plant::RigPlant;
use lti::discretize::{c2d, Discretization};
use lti::rng::Xorshift64;
use lti::sim::DiscreteStepper;
use lti::{StateSpace, TimeDomain};
use rayon::prelude::*;
use std::f64::consts::PI;

mod run;
pub use run::{RunResult, RunSpec, Stop, Touchdown, DIVERGED_COMMAND_FACTOR, MAX_TOUCHDOWN_EVENTS};

/// What a controller factory returns (sweeps build one controller per speed).
pub type ControllerResult = Result<Box<dyn DiscreteController>>;

/// The linear part discretised at one speed, with the normal and (built on first contact in
/// this bin) the contact substep; each stepper advances `[x; y]` together.
struct Bin {
    omega: f64,
    steppers: [Option<DiscreteStepper>; 2],
}

impl Bin {
    fn get(&mut self, fine: usize) -> &mut DiscreteStepper {
        self.steppers[fine].as_mut().expect("stepper built before use")
    }
}

fn stepper(plant: &RigPlant, vr: &VirtualRigConfig, omega: f64, h: f64) -> Result<DiscreteStepper> {
    let d = c2d(&plant.linear_part(omega, vr.gravity_m_s2)?, h, Discretization::Zoh)?;
    // Outputs at the next state: y[k+1] = C (A x + B u) (see the module docs).
    let (a, b, c, _) = d.into_parts();
    let (cn, dn) = (&c * &a, &c * &b);
    Ok(DiscreteStepper::new(&StateSpace::new(
        a,
        b,
        cn,
        dn,
        TimeDomain::Discrete(h),
    )?)?)
}

fn bin(plant: &RigPlant, vr: &VirtualRigConfig, omega: f64, dt: f64) -> Result<Bin> {
    Ok(Bin {
        omega,
        steppers: [Some(stepper(plant, vr, omega, dt / vr.substeps as f64)?), None],
    })
}

/// Makes sure bin `b` has the stepper `which` (0 normal, 1 contact). Builds it on first use:
/// the one allocation outside set-up, once per bin and run, on the first touchdown.
fn ensure(bins: &mut [Bin], b: usize, which: usize, plant: &RigPlant, vr: &VirtualRigConfig, dt: f64) -> Result<()> {
    if bins[b].steppers[which].is_none() {
        let subs = if which == 1 { vr.contact_substeps } else { vr.substeps };
        bins[b].steppers[which] = Some(stepper(plant, vr, bins[b].omega, dt / subs as f64)?);
    }
    Ok(())
}

/// Journals closer to their touchdown bearing than this fraction of the clearance are
/// integrated with the contact substep.
const NEAR_CONTACT: f64 = 0.8;

/// A rig ready to run experiments: the plant, its physics parameters, the sample time.
#[derive(Debug, Clone)]
pub struct Simulator<'a> {
    plant: &'a RigPlant,
    vr: &'a VirtualRigConfig,
    dt: f64,
    max_rpm: f64,
}

impl<'a> Simulator<'a> {
    /// A simulator sampling the controller every `dt` s, accepting speeds up to `max_rpm`.
    pub fn new(plant: &'a RigPlant, vr: &'a VirtualRigConfig, dt: f64, max_rpm: f64) -> Result<Self> {
        vr.validate()?;
        if !(dt > 0.0 && dt <= 1.0) {
            return Err(RigError::InvalidParameter {
                field: "sample_time_s".into(),
                value: dt.to_string(),
                allowed: "0 < dt <= 1 s".into(),
            });
        }
        Ok(Simulator { plant, vr, dt, max_rpm })
    }

    /// The plant.
    pub fn plant(&self) -> &RigPlant {
        self.plant
    }

    /// Sample time (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Touchdown clearance (m), the `C_min` of ISO 14839-2.
    pub fn touchdown_clearance_m(&self) -> f64 {
        self.vr.touchdown_clearance_m
    }

    /// Runs the closed loop. Errors for bad input (dimensions, speeds, durations); a run that
    /// diverges or whose controller fails returns `Ok` with [`RunResult::stop`] set and the
    /// data up to that moment.
    pub fn run(&self, controller: &mut dyn DiscreteController, spec: &RunSpec) -> Result<RunResult> {
        let (plant, vr, dt) = (self.plant, self.vr, self.dt);
        let ramp = !spec.profile.is_constant();
        let lay = plant.layout();
        let (na, ns, r) = (lay.act, lay.sens, lay.modes);
        if controller.inputs() != ns {
            return Err(RigError::DimensionMismatch {
                what: "controller inputs vs rig sensor channels".into(),
                expected: ns,
                found: controller.inputs(),
            });
        }
        if controller.outputs() != na {
            return Err(RigError::DimensionMismatch {
                what: "controller outputs vs rig actuator channels".into(),
                expected: na,
                found: controller.outputs(),
            });
        }
        if !(spec.duration_s > 0.0 && spec.duration_s <= 3600.0) {
            return Err(RigError::InvalidParameter {
                field: "duration_s".into(),
                value: spec.duration_s.to_string(),
                allowed: "0 < duration <= 3600 s".into(),
            });
        }
        if !(spec.excitation_a >= 0.0 && spec.excitation_a <= vr.amplifier_limit_a) {
            return Err(RigError::InvalidParameter {
                field: "excitation_a".into(),
                value: spec.excitation_a.to_string(),
                allowed: format!("0 to the amplifier limit {} A", vr.amplifier_limit_a),
            });
        }
        spec.profile.validate(self.max_rpm)?;
        for u in &spec.unbalance {
            if u.disk >= lay.disks || !u.me_kg_m.is_finite() {
                return Err(RigError::InvalidParameter {
                    field: "unbalance.disk".into(),
                    value: u.disk.to_string(),
                    allowed: format!("< {} disks, finite m e", lay.disks),
                });
            }
        }
        // Speed bins: one exact discretisation for a constant speed; on ramps one per bin.
        let (lo, hi) = spec.profile.range();
        let width = rotor::rpm_to_rad_s(vr.speed_bin_rpm);
        let mut bins: Vec<Bin> = if ramp {
            let (b0, b1) = (
                (rotor::rpm_to_rad_s(lo) / width).round() as i64,
                (rotor::rpm_to_rad_s(hi) / width).round() as i64,
            );
            // The bins are independent: discretise them in parallel (the set-up dominates short ramps).
            (b0..=b1)
                .into_par_iter()
                .map(|k| bin(plant, vr, k as f64 * width, dt))
                .collect::<Result<_>>()?
        } else {
            vec![bin(plant, vr, rotor::rpm_to_rad_s(lo), dt)?]
        };
        let bin0 = (rotor::rpm_to_rad_s(lo) / width).round() as i64;
        let steps = (spec.duration_s / dt).round() as usize;
        let mut out = RunResult {
            dt,
            sensors: ns,
            actuators: na,
            y: Vec::with_capacity(steps * ns),
            u: Vec::with_capacity(steps * na),
            excitation: Vec::with_capacity(if spec.excitation_a > 0.0 { steps * na } else { 0 }),
            rpm: Vec::with_capacity(steps),
            touchdowns: Vec::with_capacity(16),
            contact_samples: 0,
            stop: None,
        };
        let mut noise = Xorshift64::stream(vr.seed, 2 * spec.stream);
        let mut excite = Xorshift64::stream(vr.seed, 2 * spec.stream + 1);
        let mut phase_rng = Xorshift64::new(vr.seed);
        let runout_phase: Vec<f64> = (0..ns / 2).map(|_| 2.0 * PI * phase_rng.uniform()).collect();
        let mut ys = vec![0.0; lay.outputs()]; // outputs at the present state (zero state)
        let mut v = vec![0.0; lay.inputs()];
        let mut queue = vec![vec![0.0; na]; vr.delay_samples + 1];
        let (mut ymeas, mut ucmd) = (vec![0.0; ns], vec![0.0; na]);
        let mut in_contact = vec![None::<usize>; na / 2];
        let consts: Vec<(f64, f64)> = (0..na).map(|a| plant.axis_constants(a)).collect();
        let (mut t, mut theta) = (0.0f64, 0.0f64);
        let (mut cur, mut fine) = (0usize, 0usize);
        let mut scratch = vec![0.0; lay.states()];
        let mut kick = vec![0.0; r];
        let nax = na / 2;
        for k in 0..steps {
            let rpm_now = spec.profile.rpm(t);
            let omega_now = rotor::rpm_to_rad_s(rpm_now);
            // Sample the sensors.
            for s in 0..ns {
                let (p, axis_y) = (s % (ns / 2), s >= ns / 2);
                let ro = if axis_y {
                    (theta + runout_phase[p]).sin()
                } else {
                    (theta + runout_phase[p]).cos()
                };
                let mut val = plant.sensor_gain[s] * ys[lay.output_sensor() + s]
                    + vr.runout_m * ro
                    + vr.sensor_noise_m * noise.normal();
                if vr.adc_resolution_m > 0.0 {
                    val = (val / vr.adc_resolution_m).round() * vr.adc_resolution_m;
                }
                ymeas[s] = val;
            }
            controller.step(&ymeas, omega_now, &mut ucmd);
            let diverged = DIVERGED_COMMAND_FACTOR * vr.amplifier_limit_a;
            if let Some(ch) = ucmd.iter().position(|x| !(x.abs() <= diverged)) {
                out.stop = Some(Stop::ControllerOutput {
                    t_s: t,
                    channel: ch,
                    value_a: ucmd[ch],
                });
                return Ok(out);
            }
            if spec.excitation_a > 0.0 {
                for u in ucmd.iter_mut() {
                    let e = spec.excitation_a * (2.0 * excite.uniform() - 1.0);
                    *u += e;
                    out.excitation.push(e);
                }
            }
            out.y.extend_from_slice(&ymeas);
            out.u.extend_from_slice(&ucmd);
            out.rpm.push(rpm_now);
            let slot = k % queue.len();
            queue[slot].copy_from_slice(&ucmd);
            let applied = (k + 1) % queue.len(); // the command from `delay` samples ago
            for a in 0..na {
                let ff = if a >= nax {
                    plant.gravity_current_a[a - nax]
                } else {
                    0.0
                };
                v[a] = (queue[applied][a] + ff).clamp(-vr.amplifier_limit_a, vr.amplifier_limit_a);
            }
            v[lay.input_gravity()] = 1.0;
            let mut touched = false;
            let near = (0..nax)
                .any(|p| (ys[p] * ys[p] + ys[nax + p] * ys[nax + p]).sqrt() > NEAR_CONTACT * vr.touchdown_clearance_m);
            if near as usize != fine {
                scratch.copy_from_slice(bins[cur].get(fine).state());
                fine = near as usize;
                ensure(&mut bins, cur, fine, plant, vr, dt)?;
                bins[cur].get(fine).set_state(&scratch)?;
            }
            let (nsub, h) = if near {
                (vr.contact_substeps, dt / vr.contact_substeps as f64)
            } else {
                (vr.substeps, dt / vr.substeps as f64)
            };
            for _ in 0..nsub {
                let omega = rotor::rpm_to_rad_s(spec.profile.rpm(t + 0.5 * h));
                let alpha = rotor::rpm_to_rad_s(spec.profile.rpm(t + h) - spec.profile.rpm(t)) / h;
                // Nonlinear remainder of the force law beyond f = ki i - ks x.
                for a in 0..na {
                    let (x, i) = (ys[a], ys[2 * na + a]);
                    let (ks, ki) = consts[a];
                    v[lay.input_force() + a] = plant.magnets[a % nax].force(x, i) - (ki * i - ks * x);
                }
                // Touchdown bearings at the actuators.
                for p in 0..nax {
                    let (x, y) = (ys[p], ys[nax + p]);
                    let rad = (x * x + y * y).sqrt();
                    if !(rad < vr.air_gap_m) {
                        out.stop = Some(Stop::Diverged {
                            t_s: t,
                            actuator: p,
                            radius_m: rad,
                        });
                        return Ok(out);
                    }
                    if rad > vr.touchdown_clearance_m {
                        touched = true;
                        let (nx, ny) = (x / rad, y / rad);
                        let (vx, vy) = (ys[na + p], ys[na + nax + p]);
                        let vn = vx * nx + vy * ny;
                        let fn_ = (vr.contact_stiffness_n_per_m * (rad - vr.touchdown_clearance_m)
                            + vr.contact_damping_n_s_per_m * vn)
                            .max(0.0);
                        // Surface speed of the journal against the bearing, along t = (-ny, nx).
                        let vt = omega * vr.journal_radius_m + (-vx * ny + vy * nx);
                        let ft = -vr.contact_friction * fn_ * (vt / 1e-3).tanh(); // regularised Coulomb
                        v[lay.input_force() + p] += -fn_ * nx - ft * ny;
                        v[lay.input_force() + nax + p] += -fn_ * ny + ft * nx;
                        match in_contact[p] {
                            Some(e) => out.touchdowns[e].peak_radius_m = out.touchdowns[e].peak_radius_m.max(rad),
                            None => {
                                if out.touchdowns.len() < MAX_TOUCHDOWN_EVENTS {
                                    out.touchdowns.push(Touchdown {
                                        t_s: t,
                                        actuator: p,
                                        peak_radius_m: rad,
                                    });
                                    in_contact[p] = Some(out.touchdowns.len() - 1);
                                }
                            }
                        }
                    } else {
                        in_contact[p] = None;
                    }
                }
                let th_mid = theta + 0.5 * h * omega;
                for d in 0..2 * lay.disks {
                    v[lay.input_disk() + d] = 0.0;
                }
                for ub in &spec.unbalance {
                    let (fx, fy) = ub.force(th_mid, omega, alpha);
                    v[lay.input_disk() + ub.disk] += fx;
                    v[lay.input_disk() + lay.disks + ub.disk] += fy;
                }
                if ramp {
                    let want = ((omega / width).round() as i64 - bin0).clamp(0, bins.len() as i64 - 1) as usize;
                    if want != cur {
                        ensure(&mut bins, want, fine, plant, vr, dt)?;
                        scratch.copy_from_slice(bins[cur].get(fine).state());
                        bins[want].get(fine).set_state(&scratch)?;
                        cur = want;
                    }
                    // Gyroscopic remainder from the velocities at the start of the substep.
                    let dw = omega - bins[cur].omega;
                    let x = bins[cur].get(fine).state();
                    for (i, k) in kick.iter_mut().enumerate().take(r) {
                        let acc: f64 = (0..r).map(|j| plant.g[(i, j)] * x[r + j]).sum();
                        *k = -dw * h * acc;
                    }
                }
                bins[cur].get(fine).step(&v, &mut ys);
                if ramp {
                    let x = bins[cur].get(fine).state_mut();
                    for i in 0..r {
                        x[r + i] += kick[i];
                    }
                    // The velocity outputs follow the kicked state.
                    for a in 0..na {
                        ys[na + a] += (0..r).map(|i| plant.phi_act[(a, i)] * kick[i]).sum::<f64>();
                    }
                }
                theta += h * omega;
                t += h;
            }
            if touched {
                out.contact_samples += 1;
            }
        }
        Ok(out)
    }
}
