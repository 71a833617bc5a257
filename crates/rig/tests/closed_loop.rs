//! Closed-loop runs of the virtual rig (issue 4): the seed's PID levitates the rig as built
//! (default config: one sample of computation delay, 2% modal damping) at 6.0 krpm with a
//! bounded orbit, and across 0-10 krpm; a zero-gain controller drops onto the touchdown
//! bearings and the run reports it (no NaN); SSE per cycle (seed Eq. 3.3) grows with a 1 g
//! test mass; halving the substep changes the SSE by < 1%; ramps run through the speed
//! bins; sweeps are deterministic for any thread count; bad input gives typed errors.

use rig::controller::{DecentralizedPid, DiscreteController, PidGains, StateSpaceController};
use rig::metrics::{peak_radius, sse_per_cycle, IsoZone};
use rig::plant::RigPlant;
use rig::profile::{SpeedProfile, Unbalance};
use rig::sim::{RunSpec, Simulator, Stop};
use rig::sweep::{sweep, SweepSpec};
use rig::{AsBuilt, RigError, VirtualRigConfig};
use rotor::fe::FeRotorConfig;

const DT: f64 = 1e-4;

fn plant(vr: &VirtualRigConfig) -> RigPlant {
    let fe = FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap();
    RigPlant::new(&fe, vr, &AsBuilt::default()).unwrap()
}

fn pid() -> DecentralizedPid {
    DecentralizedPid::new(PidGains::seed(), 4, DT).unwrap()
}

/// A controller writing a constant command (zero: no control at all; NaN: a broken one).
struct Constant(f64);
impl DiscreteController for Constant {
    fn inputs(&self) -> usize {
        4
    }
    fn outputs(&self) -> usize {
        4
    }
    fn step(&mut self, _y: &[f64], _w: f64, u: &mut [f64]) {
        u.iter_mut().for_each(|v| *v = self.0);
    }
    fn reset(&mut self) {}
}

#[test]
fn seed_pid_levitates_at_6krpm_with_delay() {
    let vr = VirtualRigConfig::default();
    assert_eq!(
        vr.delay_samples, 1,
        "the default rig has one sample of computation delay"
    );
    let p = plant(&vr);
    let sim = Simulator::new(&p, &vr, DT, 10000.0).unwrap();
    let run = sim.run(&mut pid(), &RunSpec::constant(6000.0, 0.6)).unwrap();
    assert!(
        run.levitated(),
        "seed PID: touchdowns {:?}, stop {:?}",
        run.touchdowns.first(),
        run.stop
    );
    // After the start transient the orbit stays within 10 um (touchdown clearance 250 um;
    // noise 0.1 um, runout 1 um, G2.5 unbalance not applied here).
    let peak = peak_radius(&run, run.samples() - 2000);
    assert!(peak < 1e-5, "seed PID at 6 krpm: late peak radius {peak:e} m");
    assert_eq!(IsoZone::of(peak, vr.touchdown_clearance_m), IsoZone::A);
    let (per, sum) = sse_per_cycle(&run, 6000.0, 20).unwrap();
    assert!(sum.is_finite() && per.len() == 2 && sum > 0.0);
}

#[test]
fn zero_gain_touches_down_and_reports_it() {
    let vr = VirtualRigConfig {
        fe_elements: 48,
        ..VirtualRigConfig::default()
    };
    let p = plant(&vr);
    let sim = Simulator::new(&p, &vr, DT, 10000.0).unwrap();
    // 2 krpm: at 3 krpm the calibrated rotor (heavier journals) goes into a dry-friction
    // backward whirl that leaves the air gap, which the run reports as a stop instead.
    let run = sim.run(&mut Constant(0.0), &RunSpec::constant(2000.0, 0.5)).unwrap();
    let td = run
        .touchdowns
        .first()
        .expect("an uncontrolled AMB rotor must touch down");
    assert!(td.t_s < 0.2 && td.peak_radius_m >= vr.touchdown_clearance_m, "{td:?}");
    assert!(run.stop.is_none(), "it rests on the touchdown bearings: {:?}", run.stop);
    assert!(
        run.contact_samples > 1000,
        "in contact most of the time ({} samples)",
        run.contact_samples
    );
    assert!(run.y.iter().all(|v| v.is_finite()), "no NaN");
    // Contact is stiff enough that the journal never reaches the magnet poles, 250 um beyond
    // the touchdown clearance. Measured: 42 um on the drawing's rotor, 158 um on the
    // calibrated one (journals of 50 mm instead of 37 mm, twice the mass at the bearings,
    // and the uncontrolled magnets pulling harder as the gap closes); the bound keeps 50 um
    // to the poles.
    let deepest = run.touchdowns.iter().map(|t| t.peak_radius_m).fold(0.0f64, f64::max) - vr.touchdown_clearance_m;
    assert!(deepest < 2e-4, "penetration {deepest:e} m");
    eprintln!(
        "zero gain: {} touchdowns, deepest penetration {deepest:.2e} m",
        run.touchdowns.len()
    );
}

#[test]
fn non_finite_controller_output_stops_the_run_and_keeps_the_data() {
    let vr = VirtualRigConfig {
        fe_elements: 48,
        ..VirtualRigConfig::default()
    };
    let p = plant(&vr);
    let sim = Simulator::new(&p, &vr, DT, 10000.0).unwrap();
    // The seed's PID for ten samples, then a NaN on channel 2.
    struct Breaks(DecentralizedPid, usize);
    impl DiscreteController for Breaks {
        fn inputs(&self) -> usize {
            4
        }
        fn outputs(&self) -> usize {
            4
        }
        fn step(&mut self, y: &[f64], w: f64, u: &mut [f64]) {
            self.0.step(y, w, u);
            self.1 += 1;
            if self.1 > 10 {
                u[2] = f64::NAN;
            }
        }
        fn reset(&mut self) {}
    }
    let run = sim.run(&mut Breaks(pid(), 0), &RunSpec::constant(3000.0, 0.1)).unwrap();
    assert!(
        matches!(run.stop, Some(Stop::ControllerOutput { channel: 2, .. })),
        "{:?}",
        run.stop
    );
    assert_eq!(run.samples(), 10, "the samples before the failure are kept");
    assert!(run.y.iter().chain(&run.u).all(|v| v.is_finite()));
}

#[test]
fn a_diverging_controller_stops_the_run_before_its_numbers_overflow() {
    let vr = VirtualRigConfig {
        fe_elements: 48,
        ..VirtualRigConfig::default()
    };
    let p = plant(&vr);
    let sim = Simulator::new(&p, &vr, DT, 10000.0).unwrap();
    // The PID plus an unstable internal mode on channel 0 that doubles every sample.
    struct Doubling(DecentralizedPid, f64);
    impl DiscreteController for Doubling {
        fn inputs(&self) -> usize {
            4
        }
        fn outputs(&self) -> usize {
            4
        }
        fn step(&mut self, y: &[f64], w: f64, u: &mut [f64]) {
            self.0.step(y, w, u);
            self.1 *= 2.0;
            u[0] += self.1;
        }
        fn reset(&mut self) {}
    }
    let run = sim
        .run(&mut Doubling(pid(), 1e-3), &RunSpec::constant(0.0, 0.1))
        .unwrap();
    let limit = rig::sim::DIVERGED_COMMAND_FACTOR * vr.amplifier_limit_a;
    match run.stop {
        Some(Stop::ControllerOutput {
            channel: 0, value_a, ..
        }) => {
            assert!(value_a.is_finite() && value_a.abs() > limit, "{value_a}")
        }
        other => panic!("expected a diverged controller, got {other:?}"),
    }
    // 1e-3 * 2^k passes 3e6 A after about 32 samples: stopped long before the 1000 of the run.
    assert!((25..40).contains(&run.samples()), "{} samples", run.samples());
    assert!(
        run.u.iter().all(|v| v.abs() <= limit),
        "the log holds only commands below the limit"
    );
    let text = run.stop.unwrap().to_string();
    assert!(text.contains("diverged") && text.contains("channel 0"), "{text}");
}

#[test]
fn bad_input_gives_typed_errors() {
    let vr = VirtualRigConfig {
        fe_elements: 48,
        ..VirtualRigConfig::default()
    };
    let p = plant(&vr);
    let sim = Simulator::new(&p, &vr, DT, 10000.0).unwrap();
    let k3 = lti::StateSpace::new(
        lti::Mat::zeros(1, 1),
        lti::Mat::zeros(1, 3),
        lti::Mat::zeros(4, 1),
        lti::Mat::zeros(4, 3),
        lti::TimeDomain::Discrete(DT),
    )
    .unwrap();
    let mut k3 = StateSpaceController::<f64>::new(&k3, DT).unwrap();
    assert!(matches!(
        sim.run(&mut k3, &RunSpec::constant(1000.0, 0.1)),
        Err(RigError::DimensionMismatch {
            expected: 4,
            found: 3,
            ..
        })
    ));
    for (spec, what) in [
        (RunSpec::constant(12000.0, 0.1), "speed above the range"),
        (RunSpec::constant(1000.0, -1.0), "negative duration"),
    ] {
        let r = sim.run(&mut pid(), &spec);
        assert!(matches!(r, Err(RigError::InvalidParameter { .. })), "{what}");
    }
    let bad_disk = RunSpec {
        unbalance: vec![Unbalance::test_mass(5, 1.0, 0.02, 0.0)],
        ..RunSpec::constant(1000.0, 0.1)
    };
    assert!(
        matches!(sim.run(&mut pid(), &bad_disk), Err(RigError::InvalidParameter { .. })),
        "unbalance on a missing disk"
    );
    let bad_vr = VirtualRigConfig {
        touchdown_clearance_m: 1e-3,
        ..VirtualRigConfig::default()
    };
    match bad_vr.validate() {
        Err(RigError::InvalidParameter { field, .. }) => assert_eq!(field, "virtual_rig.touchdown_clearance_m"),
        other => panic!("{other:?}"),
    }
    let ab = AsBuilt {
        ks_factor: vec![1.0],
        ..AsBuilt::default()
    };
    match ab.validate(2, 2, 2) {
        Err(RigError::InvalidParameter { field, .. }) => assert_eq!(field, "as_built.ks_factor"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn test_mass_raises_sse() {
    let vr = VirtualRigConfig {
        fe_elements: 48,
        ..VirtualRigConfig::default()
    };
    let p = plant(&vr);
    let sim = Simulator::new(&p, &vr, DT, 10000.0).unwrap();
    let sse = |ub: Vec<Unbalance>| {
        let run = sim
            .run(
                &mut pid(),
                &RunSpec {
                    unbalance: ub,
                    ..RunSpec::constant(6000.0, 0.4)
                },
            )
            .unwrap();
        sse_per_cycle(&run, 6000.0, 10).unwrap().1
    };
    // 1 g at 20 mm radius on disk 2 (the seed's robustness test mass).
    let with = sse(vec![Unbalance::test_mass(1, 1.0, 0.02, 0.0)]);
    let without = sse(vec![]);
    assert!(
        with > 1.5 * without,
        "1 g test mass: SSE {with:e} vs {without:e} without"
    );
}

#[test]
fn substep_convergence() {
    // Issue 4: halving the integration substep changes the SSE by less than 1%. The noise is
    // drawn per control sample, so both runs see the same noise sequence.
    let sse = |substeps: usize| {
        let vr = VirtualRigConfig {
            fe_elements: 48,
            substeps,
            ..VirtualRigConfig::default()
        };
        let p = plant(&vr);
        let sim = Simulator::new(&p, &vr, DT, 10000.0).unwrap();
        let ub = vec![Unbalance::test_mass(1, 1.0, 0.02, 0.0)];
        let run = sim
            .run(
                &mut pid(),
                &RunSpec {
                    unbalance: ub,
                    ..RunSpec::constant(6000.0, 0.4)
                },
            )
            .unwrap();
        sse_per_cycle(&run, 6000.0, 10).unwrap().1
    };
    let (s2, s4) = (sse(2), sse(4));
    let rel = (s2 - s4).abs() / s4;
    assert!(rel < 0.01, "substeps 2 vs 4: SSE {s2:e} vs {s4:e} ({rel:.2e} relative)");
    eprintln!("substep convergence: SSE relative change {rel:.2e}");
}

#[test]
fn ramp_through_the_speed_range_stays_levitated() {
    // 0 -> 10 krpm in 1 s through 6 speed bins of 2000 rpm; the gyroscopic remainder is
    // applied as a velocity kick.
    let vr = VirtualRigConfig {
        fe_elements: 48,
        speed_bin_rpm: 2000.0,
        ..VirtualRigConfig::default()
    };
    let p = plant(&vr);
    let sim = Simulator::new(&p, &vr, DT, 10000.0).unwrap();
    let spec = RunSpec {
        profile: SpeedProfile::ramp(0.0, 10000.0, 1.0).unwrap(),
        unbalance: vec![Unbalance::test_mass(1, 1.0, 0.02, 0.0)],
        ..RunSpec::constant(0.0, 1.2)
    };
    let run = sim.run(&mut pid(), &spec).unwrap();
    assert!(run.levitated(), "ramp: {:?} {:?}", run.touchdowns.first(), run.stop);
    assert!((run.rpm[5000] - 5000.0).abs() < 1.0 && *run.rpm.last().unwrap() == 10000.0);
    // The gyroscopic remainder is handled: 2000 rpm bins (remainder up to 105 rad/s) and
    // 50 rpm bins give the same orbit to 0.2% of its peak (measured 3.2e-4; without the
    // remainder's correction the difference is 5.9e-3 and this fails).
    let vr50 = VirtualRigConfig {
        speed_bin_rpm: 50.0,
        ..vr.clone()
    };
    let sim50 = Simulator::new(&p, &vr50, DT, 10000.0).unwrap();
    let run50 = sim50.run(&mut pid(), &spec).unwrap();
    let peak = peak_radius(&run, 0);
    let diff = run
        .y
        .iter()
        .zip(&run50.y)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        diff < 2e-3 * peak,
        "bins 2000 vs 50 rpm: max difference {diff:e} m of peak {peak:e} m"
    );
}

#[test]
fn sweep_is_deterministic_for_any_thread_count() {
    let vr = VirtualRigConfig {
        fe_elements: 48,
        ..VirtualRigConfig::default()
    };
    let p = plant(&vr);
    let sim = Simulator::new(&p, &vr, DT, 10000.0).unwrap();
    let spec = SweepSpec {
        speeds_rpm: SweepSpec::speeds(0.0, 10000.0, 2500.0).unwrap(),
        settle_s: 0.2,
        cycles: 5,
        unbalance: vec![Unbalance::test_mass(1, 1.0, 0.02, 0.0)],
    };
    let make = || -> Result<Box<dyn DiscreteController>, RigError> { Ok(Box::new(pid())) };
    let go = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| sweep(&sim, &make, &spec, &|| {}).unwrap())
    };
    let (a, b) = (go(1), go(3));
    assert_eq!(a.len(), 5);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.sse_sum, y.sse_sum, "at {} rpm", x.rpm);
        assert_eq!(x.orbit, y.orbit);
        assert!(
            x.stop.is_none() && x.touchdowns == 0,
            "seed PID at {} rpm: {:?}",
            x.rpm,
            x.stop
        );
    }
    assert!(
        a[0].sse_sum.is_none() && a[1].sse_sum.is_some(),
        "no SSE per cycle at standstill"
    );
    assert_ne!(a[1].orbit, a[2].orbit);
}

#[test]
fn seed_pid_loop_is_stable_over_the_speed_range() {
    // Linear check behind the sweeps: the sampled loop (ZOH, one-sample delay) of the rig's
    // linearisation with the seed's PID has all poles inside the unit circle, 0-10 krpm.
    let vr = VirtualRigConfig::default();
    let p = plant(&vr);
    let k = pid().state_space().unwrap();
    for rpm in [0.0, 2500.0, 6000.0, 8000.0, 10000.0] {
        let g = p
            .sampled_linearisation(rotor::rpm_to_rad_s(rpm), DT, vr.delay_samples)
            .unwrap();
        let cl = lti::connect::feedback(&g, &k, lti::connect::FeedbackSign::Positive).unwrap();
        let rho = lti::analysis::spectral_abscissa(&cl).unwrap().unwrap();
        assert!(rho < 1.0, "seed PID on the rig at {rpm} rpm: spectral radius {rho}");
    }
}
