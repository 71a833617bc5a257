//! The rig against its own linear models (issue 4, "small-signal response"):
//! 1. with every mode of the mesh kept and no modal damping, the rig's linear part from an
//!    actuator force to the actuator displacements equals the FE model's frequency response,
//!    solved directly from `(K + K_act - w^2 M + j w Omega G) x = f` (Friswell et al. 2010,
//!    Eq. 3.71 with the AMB negative stiffness), to 1e-6 relative;
//! 2. the simulator itself, at small signal without noise, quantisation, runout and gravity,
//!    reproduces the sampled closed loop (ZOH, computation delay, seed PID) to 1e-6:
//!    integration, delay queue, sampling and the nonlinear-remainder bookkeeping are exact
//!    where they should be.
//! 3. the undamped free rotor (modal model without actuators) conserves energy.

use lti::Mat;
use rig::controller::{DecentralizedPid, PidGains};
use rig::plant::RigPlant;
use rig::sim::{RunSpec, Simulator};
use rig::{AsBuilt, VirtualRigConfig};
use rotor::fe::{FeRotor, FeRotorConfig};

fn rotor_cfg() -> FeRotorConfig {
    FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap()
}

#[test]
fn linear_part_equals_fe_frequency_response_with_all_modes() {
    let fe = rotor_cfg();
    let elements = 20;
    let vr = VirtualRigConfig {
        fe_elements: elements,
        max_mode_hz: 1e12,
        modal_damping: 0.0,
        ..VirtualRigConfig::default()
    };
    let plant = RigPlant::new(&fe, &vr, &AsBuilt::nominal(2, 2, 2)).unwrap();
    let rotor = FeRotor::with_elements(&fe, elements).unwrap();
    assert_eq!(plant.modes(), rotor.ndof(), "every mode kept");
    let omega = rotor::rpm_to_rad_s(6000.0);
    let lin = plant.linear_part(omega, 0.0).unwrap();
    let lay = plant.layout();
    let k = &(&rotor.k_shaft + &rotor.k_coupling) + &rotor.k_actuators;
    let n = rotor.ndof();
    let act_nodes: Vec<usize> = fe
        .actuators
        .iter()
        .map(|a| rotor.node_at(a.position_m).unwrap())
        .collect();
    let act_dofs: Vec<usize> = [rotor::fe::assembly::X, rotor::fe::assembly::Y]
        .iter()
        .flat_map(|&d| act_nodes.iter().map(move |&nd| rotor::fe::assembly::dof(nd, d)))
        .collect();
    let mut ev = lti::freq::FrequencyEvaluator::new(&lin).unwrap();
    let mut h = lti::matrix::CMat::zeros(lin.outputs(), lin.inputs());
    for &f_hz in &[3.0, 47.0, 150.0, 210.0, 880.0, 2500.0] {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        // Real form of the complex FE equation.
        let dyn_k = &k - &(&rotor.m * lti::matrix::scale(w * w));
        let wg = &rotor.g * lti::matrix::scale(w * omega);
        let big = lti::matrix::block(&[
            vec![Some(dyn_k.as_ref()), Some((&wg * lti::matrix::scale(-1.0)).as_ref())],
            vec![Some(wg.as_ref()), Some(dyn_k.as_ref())],
        ])
        .unwrap();
        let mut rhs = Mat::<f64>::zeros(2 * n, act_dofs.len());
        for (j, &d) in act_dofs.iter().enumerate() {
            rhs[(d, j)] = 1.0;
        }
        let x = lti::matrix::solve("FE frequency response", big.as_ref(), rhs.as_ref()).unwrap();
        ev.eval(w, &mut h).unwrap();
        let mut scale = 0.0f64;
        let mut err = 0.0f64;
        for (i, &di) in act_dofs.iter().enumerate() {
            for j in 0..act_dofs.len() {
                let fe_val = lti::Complex64::new(x[(di, j)], x[(n + di, j)]);
                let rig_val = h.get(i, lay.input_force() + j);
                scale = scale.max(fe_val.norm());
                err = err.max((fe_val - rig_val).norm());
            }
        }
        // Measured: below 6e-12 relative at every frequency (after the frequency evaluator's
        // balancing; without it the unbalanced modal form lost 1e-5). The issue asks 1e-6.
        assert!(
            err <= 1e-6 * scale,
            "Friswell Eq. 3.71 vs rig linear part at {f_hz} Hz, 6 krpm: error {err:e}, scale {scale:e}"
        );
    }
}

#[test]
fn simulator_matches_sampled_closed_loop_at_small_signal() {
    let fe = rotor_cfg();
    for delay in [0usize, 1, 2] {
        let vr = VirtualRigConfig {
            fe_elements: 48,
            delay_samples: delay,
            sensor_noise_m: 0.0,
            adc_resolution_m: 0.0,
            runout_m: 0.0,
            gravity_m_s2: 0.0,
            unbalance_grade_mm_s: 0.0,
            substeps: 3,
            ..VirtualRigConfig::default()
        };
        let plant = RigPlant::new(&fe, &vr, &AsBuilt::default()).unwrap();
        let sim = Simulator::new(&plant, &vr, 1e-4, 10000.0).unwrap();
        let mut pid = DecentralizedPid::new(PidGains::seed(), 4, 1e-4).unwrap();
        // 1e-6 A of excitation moves the rotor by ~1e-9 m: the force law's nonlinear
        // remainder is ~x/g0 ~ 1e-6 of the linear force, below the tolerance.
        let spec = RunSpec {
            excitation_a: 1e-6,
            ..RunSpec::constant(6000.0, 0.05)
        };
        let run = sim.run(&mut pid, &spec).unwrap();
        assert!(run.levitated());
        let g = plant
            .sampled_linearisation(rotor::rpm_to_rad_s(6000.0), 1e-4, delay)
            .unwrap();
        let k = pid.state_space().unwrap();
        let cl = lti::connect::feedback(&g, &k, lti::connect::FeedbackSign::Positive).unwrap();
        let resp = lti::sim::lsim_discrete(&cl, &run.excitation, None).unwrap();
        let scale = resp.y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = resp.y.iter().zip(&run.y).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(scale > 1e-11, "the excitation moves the rotor ({scale:e} m)");
        assert!(
            err <= 1e-6 * scale,
            "delay {delay}: simulator vs sampled linear loop: error {err:e} m, scale {scale:e} m"
        );
    }
}

#[test]
fn undamped_free_rotor_conserves_energy() {
    // Modal rotor without actuators at 10 krpm: E = |eta'|^2 / 2 + sum lambda eta^2 / 2 is
    // conserved (gyroscopic forces do no work). The ZOH step is exact, so the drift is
    // rounding only: the matrix exponential is accurate to ~eps relative to its norm in raw
    // coordinates, where eta and eta' of the 5 kHz modes differ in scale by w_max = 3.1e4
    // rad/s, so each step may err by ~eps w_max = 7e-12 in energy; over 2e4 steps that is
    // 1.4e-7 if the errors add up. 1e-6 allows that; a non-conservative scheme (explicit
    // Euler drifts by O(1) here) fails it. Measured: 9e-8.
    let fe = rotor_cfg();
    let vr = VirtualRigConfig {
        fe_elements: 48,
        modal_damping: 0.0,
        ..VirtualRigConfig::default()
    };
    let plant = RigPlant::new(&fe, &vr, &AsBuilt::nominal(2, 2, 2)).unwrap();
    let r = plant.modes();
    let omega = rotor::rpm_to_rad_s(10000.0);
    let a = Mat::from_fn(2 * r, 2 * r, |i, j| {
        if i < r {
            (j == r + i) as u8 as f64
        } else if j < r {
            if j == i - r {
                -plant.lambda[j]
            } else {
                0.0
            }
        } else {
            -omega * plant.g[(i - r, j - r)]
        }
    });
    let sys = lti::StateSpace::continuous(a, Mat::zeros(2 * r, 1), Mat::zeros(1, 2 * r), Mat::zeros(1, 1)).unwrap();
    let d = lti::discretize::c2d(&sys, 1e-4, lti::discretize::Discretization::Zoh).unwrap();
    let mut st = lti::sim::DiscreteStepper::new(&d).unwrap();
    let mut rng = lti::rng::Xorshift64::new(7);
    let x0: Vec<f64> = (0..2 * r)
        .map(|i| {
            if i < r {
                1e-6 * rng.normal()
            } else {
                1e-3 * rng.normal()
            }
        })
        .collect();
    st.set_state(&x0).unwrap();
    let energy = |x: &[f64]| {
        (0..r)
            .map(|i| 0.5 * x[r + i] * x[r + i] + 0.5 * plant.lambda[i] * x[i] * x[i])
            .sum::<f64>()
    };
    let e0 = energy(&x0);
    let mut y = [0.0];
    let mut worst = 0.0f64;
    for _ in 0..20_000 {
        st.step(&[0.0], &mut y);
        worst = worst.max((energy(st.state()) - e0).abs() / e0);
    }
    assert!(worst < 1e-6, "energy drift {worst:e} relative");
}
