//! The closed-loop rig simulation at constant speed: exact ZOH discretisation of the linear
//! modal dynamics over each substep (forces held over the substep), nonlinear AMB forces from
//! the coil currents and the actuator displacements, current amplifiers, gravity, unbalance
//! (phase = integral of Omega), sensor noise and ADC quantisation, a sampled controller with
//! computation delay, and touchdown detection that stops the run with a report.
//!
//! Not yet here (issue 4, open): speed ramps, sensor anti-alias filter and runout, contact
//! dynamics after touchdown, the `[as_built]` deviations.

use crate::config::VirtualRigConfig;
use crate::controller::DiscreteController;
use crate::error::{Result, RigError};
use crate::plant::RigPlant;
use lti::discretize::{c2d, Discretization};
use lti::sim::DiscreteStepper;

/// An unbalance: mass times eccentricity (kg m) on a disk, with an angular position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unbalance {
    /// Index into [[fe.disks]].
    pub disk: usize,
    /// m e (kg m).
    pub me_kg_m: f64,
    /// Angle at t = 0 (rad).
    pub phase_rad: f64,
}

/// A touchdown: the rotor reached the touchdown clearance at an actuator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touchdown {
    /// Time (s).
    pub t_s: f64,
    /// Actuator index.
    pub actuator: usize,
    /// Radial displacement reached (m).
    pub radius_m: f64,
}

/// Logged result of a run: control-rate samples up to the end or the touchdown.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Sample time (s).
    pub dt: f64,
    /// Sensor channels per sample.
    pub sensors: usize,
    /// Command channels per sample.
    pub actuators: usize,
    /// Sensor readings, sample-major `[s1 x, s2 x, .., s1 y, ..]` per sample (m).
    pub y: Vec<f64>,
    /// Commands, sample-major (A).
    pub u: Vec<f64>,
    /// The touchdown that stopped the run, if any.
    pub touchdown: Option<Touchdown>,
}

/// Runs the closed loop at constant speed for `duration_s`, sampling at `dt`.
pub fn run_constant_speed(
    plant: &RigPlant,
    vr: &VirtualRigConfig,
    controller: &mut dyn DiscreteController,
    omega_rad_s: f64,
    duration_s: f64,
    dt: f64,
    unbalance: &[Unbalance],
) -> Result<RunResult> {
    let (na, ns, r) = (plant.magnets.len(), plant.phi_sens.nrows() / 2, plant.modes());
    if controller.inputs() != 2 * ns {
        return Err(RigError::DimensionMismatch { what: "controller inputs vs rig sensor channels".into(), expected: 2 * ns, found: controller.inputs() });
    }
    if controller.outputs() != 2 * na {
        return Err(RigError::DimensionMismatch { what: "controller outputs vs rig actuator channels".into(), expected: 2 * na, found: controller.outputs() });
    }
    if !(duration_s > 0.0 && duration_s.is_finite() && dt > 0.0) {
        return Err(RigError::InvalidParameter { field: "duration_s".into(), value: duration_s.to_string(), allowed: "> 0 s".into() });
    }
    for u in unbalance {
        if u.disk >= plant.phi_disks.nrows() / 2 {
            return Err(RigError::InvalidParameter { field: "unbalance.disk".into(), value: u.disk.to_string(), allowed: format!("< {}", plant.phi_disks.nrows() / 2) });
        }
    }
    let h = dt / vr.substeps as f64;
    let lin = c2d(&plant.linear_model(omega_rad_s)?, h, Discretization::Zoh)?;
    let mut st = DiscreteStepper::new(&lin)?;
    let nout = lin.outputs();
    let (mut pos, mut dummy) = (vec![0.0; nout], vec![0.0; nout]);
    let mut q = vec![0.0; r];
    let mut amps: Vec<crate::actuator::Amplifier> = (0..2 * na).map(|_| crate::actuator::Amplifier::new(vr.amplifier_bandwidth_hz, vr.amplifier_limit_a, h)).collect::<Result<_>>()?;
    let mut noise = lti::rng::Xorshift64::new(vr.seed);
    let delay = vr.delay_samples;
    let mut queue = vec![vec![0.0; 2 * na]; delay + 1];
    let (mut ymeas, mut ucmd) = (vec![0.0; 2 * ns], vec![0.0; 2 * na]);
    let steps = (duration_s / dt).round() as usize;
    // Logs are reserved up front so the loop below does not allocate.
    let mut out = RunResult { dt, sensors: 2 * ns, actuators: 2 * na, y: Vec::with_capacity(steps * 2 * ns), u: Vec::with_capacity(steps * 2 * na), touchdown: None };
    let mut t = 0.0;
    for k in 0..steps {
        // Sample the sensors (noise, quantisation), run the controller, queue its command.
        st.peek(&mut pos);
        for i in 0..2 * ns {
            let mut v = pos[2 * na + i] + vr.sensor_noise_m * noise.normal();
            if vr.adc_resolution_m > 0.0 {
                v = (v / vr.adc_resolution_m).round() * vr.adc_resolution_m;
            }
            ymeas[i] = v;
        }
        controller.step(&ymeas, omega_rad_s, &mut ucmd);
        if ucmd.iter().any(|v| !v.is_finite()) {
            return Err(RigError::InvalidParameter { field: "controller output".into(), value: format!("non-finite at sample {k}"), allowed: "finite currents".into() });
        }
        queue[k % (delay + 1)].copy_from_slice(&ucmd);
        let applied = &queue[(k + 1) % (delay + 1)]; // the command from `delay` samples ago
        out.y.extend_from_slice(&ymeas);
        out.u.extend_from_slice(&ucmd);
        for _ in 0..vr.substeps {
            st.peek(&mut pos);
            q.iter_mut().zip(&plant.gravity).for_each(|(qi, g)| *qi = -vr.gravity_m_s2 * g);
            for a in 0..na {
                let (x, y) = (pos[a], pos[na + a]);
                let rad = (x * x + y * y).sqrt();
                if rad >= vr.touchdown_clearance_m || !rad.is_finite() {
                    out.touchdown = Some(Touchdown { t_s: t, actuator: a, radius_m: rad });
                    return Ok(out);
                }
                let m = &plant.magnets[a];
                let fx = m.force(x, amps[a].step(applied[a]));
                let fy = m.force(y, amps[na + a].step(applied[na + a] + plant.gravity_current_a[a]));
                for j in 0..r {
                    q[j] += plant.phi_act[(a, j)] * fx + plant.phi_act[(na + a, j)] * fy;
                }
            }
            let nd = plant.phi_disks.nrows() / 2;
            for ub in unbalance {
                let th = omega_rad_s * t + ub.phase_rad;
                let f = ub.me_kg_m * omega_rad_s * omega_rad_s;
                let (fx, fy) = (f * th.cos(), f * th.sin());
                for j in 0..r {
                    q[j] += plant.phi_disks[(ub.disk, j)] * fx + plant.phi_disks[(nd + ub.disk, j)] * fy;
                }
            }
            st.step(&q, &mut dummy);
            t += h;
        }
    }
    Ok(out)
}

/// SSE per rotor cycle, seed Eq. (3.3): `SSE = sum_{k=1..N} (r_d - r_m(kT))^2` with
/// `r_d = 0`, `r_m` the radial distance from the bearing centre at each sensor and `N` the
/// samples of one cycle; averaged over the complete cycles of the last `cycles` cycles.
/// Returns one value per sensor (bearing) plus their sum (m^2).
pub fn sse_per_cycle(run: &RunResult, rpm: f64, cycles: usize) -> Option<(Vec<f64>, f64)> {
    let n = (60.0 / (rpm.max(1e-9) * run.dt)).round() as usize;
    let total = n * cycles;
    let samples = run.y.len() / run.sensors.max(1);
    if n == 0 || samples < total || run.touchdown.is_some() {
        return None;
    }
    let ns = run.sensors / 2;
    let tail = &run.y[(samples - total) * run.sensors..];
    let per: Vec<f64> = (0..ns)
        .map(|s| tail.chunks_exact(run.sensors).map(|y| y[s] * y[s] + y[ns + s] * y[ns + s]).sum::<f64>() / cycles as f64)
        .collect();
    let sum = per.iter().sum();
    Some((per, sum))
}
