//! The measurements the uncertainty study is built on: the plant's frequency response per
//! identification run, from the virtual rig ([`measure`]) or from a user's logs of the
//! experiment on a real rig ([`measure_logs`], `amb uncertainty identify --log`).

use super::{check_runs, grid, harmonics, WELCH_SEGMENT};
use crate::context::Study;
use crate::controller::ControllerSpec;
use crate::error::{Result, StudyError};
use crate::experiments::{identification_run_excited, ID_DURATION_S, ID_EXCITATION_A, REPEATED_RUN_STREAM};
use ident::data::IoData;
use lti::matrix::CMat;
use rayon::prelude::*;
use std::path::PathBuf;
use uncertainty::frf::{closed_loop_frf, Harmonics, Record};

/// What is in the loop during the identification experiment: the controller and the
/// excitation amplitude of every run. The plant's frequency response is estimated from the
/// excitation, `u` and `y` ([`uncertainty::frf::closed_loop_frf`]), so any stabilising
/// controller gives an estimate of the same plant; a better controller changes how well it
/// is excited and how much noise it sees.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentificationLoop {
    /// The controller.
    pub controller: ControllerSpec,
    /// Uniform excitation on every control current (A).
    pub excitation_a: f64,
}

impl IdentificationLoop {
    /// The seed's experiment: its PID, [`ID_EXCITATION_A`].
    pub fn seed() -> Self {
        IdentificationLoop {
            controller: ControllerSpec::SeedPid,
            excitation_a: ID_EXCITATION_A,
        }
    }

    /// [`measure_excited`] with this loop.
    pub fn measure(&self, study: &Study, runs: usize, progress: &(dyn Fn() + Sync)) -> Result<Measurements> {
        measure_excited(study, &self.controller, runs, self.excitation_a, progress)
    }
}

/// The measured frequency responses of the repeated identification experiment.
#[derive(Debug, Clone)]
pub struct Measurements {
    /// Frequency grid (Hz).
    pub freqs: Vec<f64>,
    /// `G(jw)` per run, per frequency.
    pub frfs: Vec<Vec<CMat>>,
    /// Whether the runs are this study's virtual rig, whose exact model error is known (the
    /// bounds are checked against it); `false` for logs.
    pub simulated: bool,
}

/// `G(jw)` on `freqs` of one record at `rpm` (the first rotor harmonics removed from `u` and
/// `y` first: they are the unbalance response, not the excitation's).
#[allow(clippy::too_many_arguments)]
pub(super) fn record_frf(
    dt: f64,
    harmonics: &Harmonics,
    u: &[f64],
    y: &[f64],
    r: &[f64],
    nu: usize,
    ny: usize,
    freqs: &[f64],
) -> Result<Vec<CMat>> {
    let (mut u, mut y) = (u.to_vec(), y.to_vec());
    harmonics.remove(&mut u, nu);
    harmonics.remove(&mut y, ny);
    let rec = Record {
        dt,
        u: &u,
        y: &y,
        r,
        nu,
        ny,
    };
    Ok(closed_loop_frf(&rec, freqs, WELCH_SEGMENT)?)
}

/// Runs the identification experiment with `controller` in the loop `runs` times (in
/// parallel; stream [`REPEATED_RUN_STREAM`] + k, so the result does not depend on the thread
/// count) and estimates `G(jw)` from each run; `progress` is called once per run.
pub fn measure(
    study: &Study,
    controller: &ControllerSpec,
    runs: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Measurements> {
    measure_excited(study, controller, runs, ID_EXCITATION_A, progress)
}

/// [`measure`] with excitation amplitude `excitation_a` (A) in every run.
pub fn measure_excited(
    study: &Study,
    controller: &ControllerSpec,
    runs: usize,
    excitation_a: f64,
    progress: &(dyn Fn() + Sync),
) -> Result<Measurements> {
    check_runs(runs, "runs")?;
    let cfg = study.config();
    let dt = cfg.rig.sample_time_s;
    let rpm = cfg.rig.design_speed_rpm;
    let plant = study.plant()?;
    let freqs = grid(rpm);
    // Tabulated once for all runs (a run of another length makes its own).
    let table = Harmonics::new((ID_DURATION_S / dt).round() as usize, dt, &harmonics(rpm));
    let frfs = (0..runs)
        .into_par_iter()
        .map(|k| -> Result<Vec<CMat>> {
            let run = identification_run_excited(cfg, plant, controller, REPEATED_RUN_STREAM + k as u64, excitation_a)?;
            let g = record_frf(
                dt,
                &table,
                &run.u,
                &run.y,
                &run.excitation,
                run.actuators,
                run.sensors,
                &freqs,
            )?;
            progress();
            Ok(g)
        })
        .collect::<Result<_>>()?;
    Ok(Measurements {
        freqs,
        frfs,
        simulated: true,
    })
}

/// Relative tolerance on a log's sample time against the rig's (printed times carry
/// rounding; a log at another rate is another experiment).
const SAMPLE_TIME_TOLERANCE: f64 = 1e-6;

/// `G(jw)` from logs of the identification experiment on a rig (seed Sec. 2.3; one log per
/// run, each with the injected excitation `r`), at the rig config's design speed and sample
/// time and with its actuator and sensor counts: the design model the error is measured
/// against is taken at that speed. Logs are checked before any is analysed; errors name the
/// file. `progress` is called once per log.
pub fn measure_logs(study: &Study, logs: &[(PathBuf, IoData)], progress: &(dyn Fn() + Sync)) -> Result<Measurements> {
    check_runs(logs.len(), "log")?;
    let cfg = study.config();
    let dt = cfg.rig.sample_time_s;
    let rpm = cfg.rig.design_speed_rpm;
    let plant = study.plant()?;
    let (nu, ny) = (plant.phi_act.nrows(), plant.phi_sens.nrows());
    for (path, d) in logs {
        let bad = |reason: String| Err(StudyError::file("identification log", path, reason));
        if (d.nu, d.ny) != (nu, ny) {
            return bad(format!(
                "{} inputs and {} outputs, the rig has {nu} actuator and {ny} sensor channels",
                d.nu, d.ny
            ));
        }
        if ((d.dt - dt) / dt).abs() > SAMPLE_TIME_TOLERANCE {
            return bad(format!(
                "sample time {:e} s, the rig config's is {dt:e} s ([rig] sample_time_s)",
                d.dt
            ));
        }
        if d.r.is_empty() || d.r.iter().all(|v| *v == 0.0) {
            return bad(
                "no excitation: the closed-loop FRF needs the injected excitation r (columns r1.. or MAT variable r)"
                    .into(),
            );
        }
        // The cross-spectra are nu x nu averages over 50 %-overlapping Welch segments: at
        // least twice as many segments as channels, or S_ur is (nearly) singular.
        let needed = WELCH_SEGMENT + (2 * nu - 1) * WELCH_SEGMENT / 2;
        if d.len() < needed {
            return bad(format!(
                "{} samples ({:.2} s), the FRF estimate needs at least {needed} ({:.2} s: {} Welch segments of \
                 {WELCH_SEGMENT} samples, twice the {nu} channels)",
                d.len(),
                d.len() as f64 * dt,
                needed as f64 * dt,
                2 * nu
            ));
        }
    }
    let freqs = grid(rpm);
    let frfs = logs
        .par_iter()
        .map(|(path, d)| -> Result<Vec<CMat>> {
            let table = Harmonics::new(d.len(), dt, &harmonics(rpm));
            let g = record_frf(dt, &table, &d.u, &d.y, &d.r, nu, ny, &freqs)
                .map_err(|e| StudyError::file("identification log", path, e))?;
            progress();
            Ok(g)
        })
        .collect::<Result<_>>()?;
    Ok(Measurements {
        freqs,
        frfs,
        simulated: false,
    })
}
