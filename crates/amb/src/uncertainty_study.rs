//! Intelligent uncertainty identification on the rig (seed Ch. 4, Figs. 4.1-4.5, Table 4.1):
//! the identification experiment repeated `runs` times ("multiple-time sampled data"), the
//! plant's frequency response from each run by the closed-loop cross-spectral ratio
//! (`uncertainty::frf`), model-error samples against a design model (additive
//! `sigma_max(G - G0)` and multiplicative `sigma_max((G - G0) G0^-1)`), a CIN over frequency
//! for the chosen bound (default 99.9%), and a fitted W_delta (`uncertainty::weight`).
//!
//! The design model is compared as the controller sees it: sampled (ZOH) at the rig's rate
//! with the rig's computation delay, so the error is model error, not sampling. The CIN
//! learns `log10 e` against `log10 f` (quantiles are equivariant under the monotone log).
//! Its bound is trained at the 0.95 quantile (many exceedances) and calibrated by
//! normalised split-conformal prediction to the target when there are enough calibration
//! samples (`ceil(q / (1 - q))`, 999 for 0.999); otherwise the network is trained at the
//! target directly and the result says it is uncalibrated. A quarter of the runs is held out
//! to measure the coverage of the raw and the calibrated bounds on fresh data.

use crate::config::RigConfig;
use crate::reproduce_rig::{ID_DURATION_S, ID_EXCITATION_A};
use crate::rig_commands::{controller_factory, plant};
use anyhow::{bail, Result};
use lti::{Complex64, StateSpace};
use rayon::prelude::*;
use rig::profile::{rig_unbalance, SpeedProfile};
use rig::sim::{RunSpec, Simulator};
use uncertainty::cin::{Cin, CinSpec, Training};
use uncertainty::frf::{closed_loop_frf, Record};
use uncertainty::rbf::Placement;
use uncertainty::weight::{fit_overbound, WeightFit};

/// Which design model the error is measured against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum DesignModel {
    /// The seed's analytic rigid-rotor model.
    Analytic,
    /// The reduced FE model.
    Fe,
    /// The identified eighth-order model.
    Sysid,
}

/// Study options.
#[derive(Debug, Clone, Copy)]
pub struct StudyOptions {
    /// Design model.
    pub model: DesignModel,
    /// Identification runs.
    pub runs: usize,
    /// Bound quantile.
    pub quantile: f64,
    /// W_delta order.
    pub order: usize,
    /// CIN neurons.
    pub neurons: usize,
}

/// One error form's results.
pub struct ErrorBound {
    /// Samples per run (training runs first, held-out last), per frequency.
    pub samples: Vec<Vec<f64>>,
    /// The CIN (on log10 f -> log10 e).
    pub cin: Cin,
    /// The bound on the grid.
    pub bound: Vec<f64>,
    /// Coverage of the raw network on the held-out runs.
    pub raw_coverage: f64,
    /// Coverage of the (calibrated) bound on the held-out runs.
    pub coverage: f64,
    /// The fitted weight.
    pub fit: WeightFit,
}

/// The study's results.
pub struct StudyResult {
    /// Frequency grid (Hz).
    pub freqs: Vec<f64>,
    /// Runs used for training (the rest are held out).
    pub train_runs: usize,
    /// Additive error.
    pub additive: ErrorBound,
    /// Multiplicative error.
    pub multiplicative: ErrorBound,
    /// Whether the CIN bounds are conformally calibrated.
    pub calibrated: bool,
}

/// The frequency grid: 5 Hz (two periods per 0.41 s Welch segment) to 1 kHz, without the
/// bins within 5 Hz of the first three rotor harmonics (deterministic 1x components).
pub fn grid(rpm: f64) -> Vec<f64> {
    let h = rpm / 60.0;
    lti::freq::logspace(5f64.log10(), 3.0, 64)
        .into_iter()
        .filter(|f| (1..=3).all(|k| (f - k as f64 * h).abs() > 5.0))
        .collect()
}

/// The design model, continuous, at the design speed.
pub fn design_model(cfg: &RigConfig, which: DesignModel) -> Result<StateSpace> {
    let w = rotor::rpm_to_rad_s(cfg.rig.design_speed_rpm);
    Ok(match which {
        DesignModel::Analytic => rotor::AnalyticModel::new(&cfg.analytic)?.state_space(w)?,
        DesignModel::Fe => {
            rotor::reduction::ReducedPlant::new(&rotor::fe::FeRotor::new(&cfg.fe)?, rotor::reduction::DEFAULT_MODES)?
                .state_space(w)?
        }
        DesignModel::Sysid => {
            let p = plant(cfg)?;
            let run = crate::reproduce_rig::identification_run(cfg, &p)?;
            let data = ident::data::IoData::new(cfg.rig.sample_time_s, run.actuators, run.sensors, run.u, run.y)?;
            let opt = ident::realize::IdentOptions {
                disturbances: ident::arx::Disturbances {
                    offset: true,
                    sync_hz: Some(cfg.rig.design_speed_rpm / 60.0),
                },
                ..Default::default()
            };
            ident::realize::identify(&data, &opt)?.continuous
        }
    })
}

fn sigma_max(m: &[Complex64], n: usize) -> Result<f64> {
    let mut c = lti::matrix::CMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            c.set(i, j, m[i * n + j]);
        }
    }
    Ok(c.singular_values()?.first().copied().unwrap_or(0.0))
}

fn bound_for(samples: &[Vec<f64>], freqs: &[f64], train_runs: usize, opt: &StudyOptions) -> Result<(ErrorBound, bool)> {
    let pts = |runs: std::ops::Range<usize>| -> (Vec<Vec<f64>>, Vec<f64>) {
        let mut x = Vec::new();
        let mut y = Vec::new();
        for r in runs {
            for (f, e) in freqs.iter().zip(&samples[r]) {
                x.push(vec![f.log10()]);
                y.push(e.max(1e-300).log10());
            }
        }
        (x, y)
    };
    let (x, y) = pts(0..train_runs);
    let (xh, yh) = pts(train_runs..samples.len());
    let needed = (opt.quantile / (1.0 - opt.quantile)).ceil() as f64;
    let fraction = (needed + 1.0) / x.len() as f64;
    let calibrated = fraction <= 0.7;
    let spec = if calibrated {
        CinSpec {
            lower_q: None,
            upper_q: Some(0.95_f64.min(opt.quantile)),
            placement: Placement {
                neurons: opt.neurons,
                overlap: 1.0,
                seed: 1,
            },
            training: Training::Batch,
            calibrate: fraction.max(0.3),
            normalised: opt.quantile > 0.95,
            target: Some(opt.quantile),
            seed: 2,
        }
    } else {
        CinSpec {
            lower_q: None,
            upper_q: Some(opt.quantile),
            placement: Placement {
                neurons: opt.neurons,
                overlap: 1.0,
                seed: 1,
            },
            training: Training::Batch,
            calibrate: 0.0,
            normalised: false,
            target: None,
            seed: 2,
        }
    };
    let cin = Cin::train(&x, &y, &spec)?;
    let bound: Vec<f64> = freqs.iter().map(|f| 10f64.powf(cin.bounds(&[f.log10()]).1)).collect();
    let raw_coverage =
        xh.iter().zip(&yh).filter(|(v, t)| **t <= cin.raw_bounds(v).1).count() as f64 / xh.len().max(1) as f64;
    let coverage = cin.coverage(&xh, &yh);
    let fit = fit_overbound(freqs, &bound, opt.order)?;
    Ok((
        ErrorBound {
            samples: samples.to_vec(),
            cin,
            bound,
            raw_coverage,
            coverage,
            fit,
        },
        calibrated,
    ))
}

/// The measured frequency responses of the repeated identification experiment.
pub struct Measurements {
    /// Frequency grid (Hz).
    pub freqs: Vec<f64>,
    /// `G(jw)` per run, per frequency.
    pub frfs: Vec<Vec<lti::matrix::CMatrix>>,
}

/// Runs the identification experiment `runs` times (in parallel; stream 2000 + k, so the
/// result does not depend on the thread count) and estimates `G(jw)` from each run.
pub fn measure(cfg: &RigConfig, runs: usize, progress: &(dyn Fn() + Sync)) -> Result<Measurements> {
    if !(4..=1000).contains(&runs) {
        bail!("invalid --runs {runs}: allowed 4..=1000 (a quarter is held out)");
    }
    let dt = cfg.rig.sample_time_s;
    let p = plant(cfg)?;
    let freqs = grid(cfg.rig.design_speed_rpm);
    let sim = Simulator::new(&p, &cfg.virtual_rig, dt, cfg.rig.max_speed_rpm)?;
    let make = controller_factory("pid", cfg)?;
    let unbalance = rig_unbalance(&cfg.fe, &cfg.virtual_rig, p.mass_kg, 0.0)?;
    let frfs = (0..runs)
        .into_par_iter()
        .map(|k| -> Result<Vec<lti::matrix::CMatrix>> {
            let spec = RunSpec {
                profile: SpeedProfile::Constant(cfg.rig.design_speed_rpm),
                duration_s: ID_DURATION_S,
                unbalance: unbalance.clone(),
                excitation_a: ID_EXCITATION_A,
                stream: 2000 + k as u64,
            };
            let mut c = make()?;
            let run = sim.run(c.as_mut(), &spec)?;
            if !run.levitated() {
                bail!("uncertainty run {k} touched down or stopped");
            }
            let g = closed_loop_frf(
                &Record {
                    dt,
                    u: &run.u,
                    y: &run.y,
                    r: &run.excitation,
                    nu: run.actuators,
                    ny: run.sensors,
                },
                &freqs,
                4096,
            )?;
            progress();
            Ok(g)
        })
        .collect::<Result<_>>()?;
    Ok(Measurements { freqs, frfs })
}

/// Error samples, CIN bounds and weights of the measurements against one design model.
pub fn analyse(cfg: &RigConfig, m: &Measurements, opt: &StudyOptions) -> Result<StudyResult> {
    if !(opt.quantile > 0.5 && opt.quantile < 1.0) {
        bail!(
            "invalid --quantile {}: allowed 0.5 < q < 1 (an upper bound)",
            opt.quantile
        );
    }
    let dt = cfg.rig.sample_time_s;
    let g0 = design_model(cfg, opt.model)?;
    let g0d = lti::discretize::input_delay(
        &lti::discretize::c2d(&g0, dt, lti::discretize::Discretization::Zoh)?,
        cfg.virtual_rig.delay_samples,
    )?;
    let freqs = m.freqs.clone();
    let h0 = lti::freq::freqresp(
        &g0d,
        &freqs.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect::<Vec<_>>(),
    )?;
    let n = g0d.outputs();
    let mut add = Vec::with_capacity(m.frfs.len());
    let mut mul = Vec::with_capacity(m.frfs.len());
    for g in &m.frfs {
        let (mut a, mut u) = (Vec::with_capacity(freqs.len()), Vec::with_capacity(freqs.len()));
        for (gi, h) in g.iter().zip(&h0) {
            let diff: Vec<Complex64> = (0..n * n).map(|t| gi.get(t / n, t % n) - h.get(t / n, t % n)).collect();
            a.push(sigma_max(&diff, n)?);
            let g0m: Vec<Complex64> = (0..n * n).map(|t| h.get(t / n, t % n)).collect();
            let rel = uncertainty::frf::complex_right_divide(&diff, &g0m, n, n)?; // (G - G0) G0^-1
            u.push(sigma_max(&rel, n)?);
        }
        add.push(a);
        mul.push(u);
    }
    let train_runs = m.frfs.len() - m.frfs.len() / 4;
    let (additive, calibrated) = bound_for(&add, &freqs, train_runs, opt)?;
    let (multiplicative, _) = bound_for(&mul, &freqs, train_runs, opt)?;
    Ok(StudyResult {
        freqs,
        train_runs,
        additive,
        multiplicative,
        calibrated,
    })
}

/// Measures and analyses against `opt.model`.
pub fn run_study(cfg: &RigConfig, opt: &StudyOptions, progress: &(dyn Fn() + Sync)) -> Result<StudyResult> {
    let m = measure(cfg, opt.runs, progress)?;
    analyse(cfg, &m, opt)
}
