//! Identification on the virtual rig (issue 5): the seed's experiment (PID at 6 krpm plus
//! uniform noise on the control currents) on the rig as built. Checked: the eighth-order
//! model's unstable poles are within 10% of the rig's true linearisation; its k = 10
//! prediction beats the analytic model's (the seed's finding that identified models track
//! better); the k-step predictor is sound (the true linearisation predicts better than the
//! analytic model) and predictions degrade with k (seed Figs. 3.1-3.2); the default modal
//! reduction is what makes the difference (balanced truncation to the same order predicts
//! worse than the analytic model on this rig). The test prints the numbers.

use ident::arx::Disturbances;
use ident::data::IoData;
use ident::realize::{continuous_poles, identify, lowpass, IdentOptions, ModelReduction};
use ident::validate::{predict, PredictorNoise};
use rig::controller::{DecentralizedPid, PidGains};
use rig::plant::RigPlant;
use rig::profile::rig_unbalance;
use rig::sim::{RunSpec, Simulator};
use rig::{AsBuilt, VirtualRigConfig};
use rotor::fe::FeRotorConfig;

const DT: f64 = 1e-4;

fn experiment(seconds: f64, stream: u64) -> (IoData, RigPlant) {
    let fe = FeRotorConfig::from_rig_toml(include_str!("../../../rigs/mbrotor.toml")).unwrap();
    let vr = VirtualRigConfig {
        fe_elements: 48,
        ..VirtualRigConfig::default()
    };
    let plant = RigPlant::new(&fe, &vr, &AsBuilt::default()).unwrap();
    let sim = Simulator::new(&plant, &vr, DT, 10000.0).unwrap();
    let mut pid = DecentralizedPid::new(PidGains::seed(), 4, DT).unwrap();
    let spec = RunSpec {
        excitation_a: 0.05,
        unbalance: rig_unbalance(&fe, &vr, plant.mass_kg, 0.0).unwrap(),
        stream,
        ..RunSpec::constant(6000.0, seconds)
    };
    let run = sim.run(&mut pid, &spec).unwrap();
    assert!(run.levitated());
    (IoData::new(DT, 4, 4, run.u, run.y).unwrap(), plant)
}

fn unstable(p: &[lti::Complex64]) -> Vec<f64> {
    let mut v: Vec<f64> = p.iter().filter(|z| z.re > 0.0).map(|z| z.norm()).collect();
    v.sort_by(f64::total_cmp);
    v
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn default_model_finds_the_rigs_unstable_poles() {
    let (data, plant) = experiment(3.0, 7);
    let (train, test) = (data.slice(0, 20_000), data.slice(20_000, 30_000));
    let truth = plant.linearisation(rotor::rpm_to_rad_s(6000.0)).unwrap();
    let true_unstable = unstable(&lti::analysis::poles(&truth).unwrap());
    let opt = IdentOptions {
        disturbances: Disturbances {
            offset: true,
            sync_hz: Some(100.0),
        },
        ..IdentOptions::default()
    };
    let id = identify(&train, &opt).unwrap();
    // The default order 12: four rigid-body modes and the first bending mode's two pairs.
    assert_eq!(id.continuous.order(), 12);
    assert_eq!(
        id.reduced.order(),
        12 + 4 * id.input_delay_samples,
        "the sampled model carries the input delay as shift states"
    );
    let found = unstable(&continuous_poles(&id).unwrap());
    assert_eq!(
        found.len(),
        true_unstable.len(),
        "number of unstable poles: {found:?} vs {true_unstable:?}"
    );
    for (f, t) in found.iter().zip(&true_unstable) {
        assert!(
            (f - t).abs() <= 0.10 * t,
            "unstable pole {f:.1} vs the rig's {t:.1} rad/s (issue 5: within 10%)"
        );
    }
    eprintln!("unstable poles (rad/s): identified {found:.1?}, rig {true_unstable:.1?}");
    // k-step validation in the band the models are for (both signals through the same
    // 400 Hz low-pass; the plant between them is unchanged).
    let test = lowpass(&test, 400.0, 1).unwrap();
    let analytic = rotor::AnalyticModel::new(&rotor::AnalyticParams::default())
        .unwrap()
        .state_space(rotor::rpm_to_rad_s(6000.0))
        .unwrap();
    let analytic = lti::discretize::c2d(&analytic, DT, lti::discretize::Discretization::Zoh).unwrap();
    let truth_d = plant.sampled_linearisation(rotor::rpm_to_rad_s(6000.0), DT, 1).unwrap();
    let noise = PredictorNoise {
        input_variance: 0.05f64.powi(2) / 3.0,
        sensor_variance: 1e-14,
        offset: true,
        sync_hz: Some(100.0),
    };
    let fit = |m: &lti::StateSpace, k: usize| mean(&predict(m, &test, k, &noise).unwrap().nrmse);
    let (an10, an20) = (fit(&analytic, 10), fit(&analytic, 20));
    let (id10, id20) = (fit(&id.reduced, 10), fit(&id.reduced, 20));
    let (tr10, tr20) = (fit(&truth_d, 10), fit(&truth_d, 20));
    eprintln!(
        "mean NRMSE k=10 / k=20: analytic {an10:.3} / {an20:.3}, identified {id10:.3} / {id20:.3}, true \
        linearisation {tr10:.3} / {tr20:.3}"
    );
    assert!(tr10 < an10 && tr20 < an20, "the predictor ranks the true model first");
    // Seed Sec. 3.1 (Figs. 3.1-3.2): the identified model tracks better than the analytic one.
    assert!(
        id10 < an10,
        "issue 5: identified k = 10 NRMSE {id10:.3} must beat the analytic model's {an10:.3}"
    );
    let balanced = identify(
        &train,
        &IdentOptions {
            reduction: ModelReduction::Balanced,
            ..opt
        },
    )
    .unwrap();
    let bt10 = fit(&balanced.reduced, 10);
    eprintln!(
        "balanced truncation instead of modal: k=10 {bt10:.3} (delay {} samples); modal: delay {} samples",
        balanced.input_delay_samples, id.input_delay_samples
    );
    assert!(
        bt10 > id10,
        "the modal reduction is the better model of this order on this rig: balanced {bt10:.3} vs modal {id10:.3}"
    );
    for (name, a, b) in [
        ("analytic", an10, an20),
        ("identified", id10, id20),
        ("true", tr10, tr20),
    ] {
        assert!(
            b > a,
            "{name}: prediction degrades with k (seed Figs. 3.1-3.2): k=10 {a}, k=20 {b}"
        );
    }
}
