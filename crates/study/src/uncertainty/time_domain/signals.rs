//! The time-domain route's data: the model-error signal of each run and the network's
//! data points (past errors and inputs, thinned).

use super::TimeDomainOptions;
use crate::error::Result;
use rig::sim::RunResult;
use uncertainty::frf::Harmonics;

/// One run's signals for the time-domain route: harmonics removed, in um and A.
pub(super) struct Signals {
    /// Rig inputs (A), sample-major.
    pub u: Vec<f64>,
    /// Model error (um), sample-major.
    pub e: Vec<f64>,
}

/// The network's input at sample `t >= history(opt)`: `e(t-l)` and `u(t-l)` of every channel
/// for `l = 1, 1 + d, .., 1 + (L - 1) d`.
pub(super) fn regressor(s: &Signals, t: usize, ny: usize, nu: usize, opt: &TimeDomainOptions) -> Vec<f64> {
    let mut row = Vec::with_capacity(opt.lags * (ny + nu));
    for k in 0..opt.lags {
        let l = 1 + k * opt.lag_step;
        row.extend_from_slice(&s.e[(t - l) * ny..(t - l + 1) * ny]);
        row.extend_from_slice(&s.u[(t - l) * nu..(t - l + 1) * nu]);
    }
    row
}

/// Samples of history the network's input needs.
pub(super) fn history(opt: &TimeDomainOptions) -> usize {
    1 + (opt.lags - 1) * opt.lag_step
}

/// One run's data points.
pub(super) struct RunPoints {
    /// Network inputs, one row per point.
    pub x: Vec<Vec<f64>>,
    /// The error of each channel at each point.
    pub e: Vec<Vec<f64>>,
}

/// Data points of `s` (every `decimation`-th sample after the settling time): rows of past
/// errors and inputs, and the error of each channel.
pub(super) fn points(s: &Signals, ny: usize, nu: usize, first: usize, opt: &TimeDomainOptions) -> RunPoints {
    let steps = s.e.len() / ny;
    let (mut x, mut e) = (Vec::new(), Vec::new());
    let mut t = first.max(history(opt));
    while t < steps {
        x.push(regressor(s, t, ny, nu, opt));
        e.push(s.e[t * ny..(t + 1) * ny].to_vec());
        t += opt.decimation;
    }
    RunPoints { x, e }
}

/// The signals of one run: the design model's closed-loop response to the run's excitation
/// subtracted from the rig's outputs, the rotor harmonics `h` removed first (`h` tabulated
/// for records of this run's length).
pub(super) fn signals(run: &RunResult, closed_loop: &lti::StateSpace, h: &Harmonics) -> Result<Signals> {
    let (ny, nu) = (run.sensors, run.actuators);
    let (mut y, mut u) = (run.y.clone(), run.u.clone());
    h.remove(&mut y, ny);
    h.remove(&mut u, nu);
    let model = lti::sim::lsim_discrete(closed_loop, &run.excitation, None)?;
    let e = y.iter().zip(&model.y).map(|(a, b)| 1e6 * (a - b)).collect();
    Ok(Signals { u, e })
}

/// `(x, e_channel)` of `runs`, thinned evenly to at most `max` points.
pub(super) fn gather(data: &[RunPoints], ch: usize, max: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
    let total: usize = data.iter().map(|p| p.x.len()).sum();
    let stride = total.div_ceil(max.max(1)).max(1);
    let mut k = 0usize;
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for p in data {
        for (r, v) in p.x.iter().zip(&p.e) {
            if k.is_multiple_of(stride) {
                xs.push(r.clone());
                ys.push(v[ch]);
            }
            k += 1;
        }
    }
    (xs, ys)
}
