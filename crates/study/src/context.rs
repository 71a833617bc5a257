//! A study on one rig: the configuration and what every chapter shares (the rig as built,
//! the identification data set, the identified model), each built once on first use.

use crate::config::RigConfig;
use crate::controller::ControllerSpec;
use crate::error::Result;
use crate::experiments::{identification_run, ID_ESTIMATION_SAMPLES, ID_STREAM};
use ident::arx::Disturbances;
use ident::data::IoData;
use ident::realize::{identify, IdentOptions, Identified};
use rig::plant::RigPlant;
use rig::sim::RunResult;
use std::sync::OnceLock;

/// The shared state of a study.
pub struct Study {
    cfg: RigConfig,
    plant: OnceLock<RigPlant>,
    identification: OnceLock<RunResult>,
    identified: OnceLock<Identified>,
}

/// Returns the cell's value, building it with `make` on first use (an error leaves the cell
/// empty, so the next call tries again).
fn get_or_build<T>(cell: &OnceLock<T>, make: impl FnOnce() -> Result<T>) -> Result<&T> {
    if let Some(v) = cell.get() {
        return Ok(v);
    }
    let v = make()?;
    Ok(cell.get_or_init(|| v))
}

impl Study {
    /// A study on the rig described by `cfg`.
    pub fn new(cfg: RigConfig) -> Self {
        Study {
            cfg,
            plant: OnceLock::new(),
            identification: OnceLock::new(),
            identified: OnceLock::new(),
        }
    }

    /// The same rig with its design speed at `rpm` (checked against the rig's range; `name`
    /// is the option that gave it): the experiments of the new study run at that speed and
    /// its design models are taken there. The rig as built is shared, not rebuilt; the
    /// identification data set and the identified model are the new speed's own.
    pub fn at_speed(&self, name: &'static str, rpm: f64) -> Result<Study> {
        self.cfg.check_speed(name, rpm)?;
        let mut cfg = self.cfg.clone();
        cfg.rig.design_speed_rpm = rpm;
        let at = Study::new(cfg);
        if let Some(p) = self.plant.get() {
            let _ = at.plant.set(p.clone());
        }
        Ok(at)
    }

    /// The rig configuration.
    pub fn config(&self) -> &RigConfig {
        &self.cfg
    }

    /// The rig as built (`[fe]` with `[virtual_rig]` and `[as_built]`).
    pub fn plant(&self) -> Result<&RigPlant> {
        get_or_build(&self.plant, || {
            Ok(RigPlant::new(&self.cfg.fe, &self.cfg.virtual_rig, &self.cfg.as_built)?)
        })
    }

    /// The identification data set: the seed's PID at the design speed with uniform
    /// excitation (seed Sec. 2.3), noise stream [`ID_STREAM`].
    pub fn identification_run(&self) -> Result<&RunResult> {
        get_or_build(&self.identification, || {
            identification_run(&self.cfg, self.plant()?, &ControllerSpec::SeedPid, ID_STREAM)
        })
    }

    /// The identification data set as input-output data.
    pub fn identification_data(&self) -> Result<IoData> {
        let run = self.identification_run()?;
        Ok(IoData::new(
            self.cfg.rig.sample_time_s,
            run.actuators,
            run.sensors,
            run.u.clone(),
            run.y.clone(),
        )?)
    }

    /// The options of the seed's identification (Eq. 2.22): the defaults of `ident` with an
    /// offset and once-per-revolution terms at the design speed (none for a rotor at rest).
    pub fn ident_options(&self) -> IdentOptions {
        let rpm = self.cfg.rig.design_speed_rpm;
        IdentOptions {
            disturbances: Disturbances {
                offset: true,
                sync_hz: (rpm > 0.0).then_some(rpm / 60.0),
            },
            ..IdentOptions::default()
        }
    }

    /// The identified eighth-order model, estimated from the first
    /// [`ID_ESTIMATION_SAMPLES`] samples of the identification data set (the rest validate
    /// it); the SysId design model.
    pub fn identified(&self) -> Result<&Identified> {
        get_or_build(&self.identified, || {
            let data = self.identification_data()?;
            let estimation = data.slice(0, ID_ESTIMATION_SAMPLES.min(data.len()));
            Ok(identify(&estimation, &self.ident_options())?)
        })
    }
}
