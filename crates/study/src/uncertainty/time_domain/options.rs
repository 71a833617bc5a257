//! The time-domain route's options, their defaults and their validation.

use super::super::check_runs;
use crate::design::DesignModel;
use crate::error::{Result, StudyError};
use serde::Serialize;

/// Options of the time-domain route.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeDomainOptions {
    /// Design model.
    pub model: DesignModel,
    /// Identification runs (a quarter held out).
    pub runs: usize,
    /// Past samples of each channel in the network's input (`L`).
    pub lags: usize,
    /// Samples between two lags (`d`): the input holds `t - 1, t - 1 - d, ..`, so that a few
    /// lags span a period of the error's dynamics (at 10 kHz one sample is 0.1 ms, while
    /// the error varies over 1-30 ms).
    pub lag_step: usize,
    /// Every `decimation`-th sample is a data point (neighbouring samples are nearly equal).
    pub decimation: usize,
    /// Basis functions of each network.
    pub neurons: usize,
    /// Coverage of the calibrated interval.
    pub coverage: f64,
    /// Largest number of points that train a channel's networks (evenly thinned).
    pub max_train_points: usize,
}

impl TimeDomainOptions {
    /// The defaults for `model` with `runs` runs: one lag, every 10th sample, 40 neurons,
    /// 0.999 coverage, at most 5000 training points per channel. One lag was measured best
    /// on the rig (analytic model, 12 runs): explained variance 0.85-0.86 on every channel,
    /// intervals 24-49 % narrower than the best constant band on three channels; two lags
    /// (1 or 10 samples apart) and four (5 apart) explained 0.66-0.86 with wider intervals.
    pub fn new(model: DesignModel, runs: usize) -> Self {
        TimeDomainOptions {
            model,
            runs,
            lags: 1,
            lag_step: 1,
            decimation: 10,
            neurons: 40,
            coverage: 0.999,
            max_train_points: 5000,
        }
    }

    /// Checks the options; errors name the option.
    pub fn validate(&self) -> Result<()> {
        check_runs(self.runs, "runs")?;
        if !(1..=16).contains(&self.lags) {
            return Err(StudyError::invalid("lags", self.lags, "1..=16"));
        }
        if !(1..=1000).contains(&self.lag_step) {
            return Err(StudyError::invalid("lag_step", self.lag_step, "1..=1000"));
        }
        if !(1..=1000).contains(&self.decimation) {
            return Err(StudyError::invalid("decimation", self.decimation, "1..=1000"));
        }
        if !(1..=1000).contains(&self.neurons) {
            return Err(StudyError::invalid("neurons", self.neurons, "1..=1000"));
        }
        if !(self.coverage > 0.5 && self.coverage < 1.0) {
            return Err(StudyError::invalid("coverage", self.coverage, "0.5 < coverage < 1"));
        }
        if !(100..=100_000).contains(&self.max_train_points) {
            return Err(StudyError::invalid(
                "max_train_points",
                self.max_train_points,
                "100..=100000",
            ));
        }
        Ok(())
    }
}
