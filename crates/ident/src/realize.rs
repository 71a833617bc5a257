//! From data to a low-order state-space model, the seed's route for its eighth-order model
//! (Sec. 2.3, Eq. 2.22-2.23): a MIMO ARX model (of higher order than wanted, so that it
//! absorbs the noise model), its observable-canonical realisation, then a reduction that
//! keeps the unstable part exactly (the rig is open-loop unstable; the unstable poles carry
//! the "actuator frequency" of seed Table 2.2), then an input delay.
//!
//! Reduction ([`ModelReduction`]): by default modal truncation to the lowest-frequency modes
//! ([`lti::balred::modal_truncation`]), to order 12: the rigid-body modes and the first
//! bending pair that the data resolve (on the calibrated rig at 6 krpm the lightly damped
//! pairs at 615 and 686 rad/s, backward and forward whirl); order 8 is the rigid-only form.
//! Balanced truncation, the textbook choice, is available but ranks states by Hankel
//! singular values, in which lightly damped bending pairs outrank the stable rigid-body
//! poles; on this rig it predicts the orbit worse than the modal truncation of the same order
//! (tested in `tests/rig_identification.rs`).
//!
//! Input delay: the modes dropped by the reduction (amplifier, sensor filters, the
//! computation delay of the digital controller, absorbed by the ARX model as fast dynamics)
//! leave a phase lag the eight rigid-body states cannot hold. It is restored as a delay of
//! `d` samples at the data's rate on every input (as MATLAB's `InputDelay`), `d` in
//! `0..=max_delay` minimising the k-step prediction error on the estimation data (never the
//! validation data). The lag matters for the short-horizon response, not for the phase in
//! the rigid-body band (one sample is 2.5 degrees at 70 Hz), so a frequency-response match
//! does not find it (tried: it picks 0). The
//! sampled model carries the delay as `4 d` shift states ([`lti::discretize::input_delay`]);
//! its order as the seed counts it stays `order`.
//!
//! Decimation first: at 10 kHz the rig's signals are heavily oversampled for the dynamics an
//! eighth-order model can hold (below ~500 Hz), the lagged regressors are nearly collinear
//! and a sensor noise of 0.1 um (even ADC steps of 0.01 um) biases the high-order ARX
//! estimate by tens of percent (measured on the rig: unstable poles 244-400 rad/s against
//! the true 390-462). Both signals pass the same anti-alias filter (fourth-order
//! Butterworth at 0.8 times the new Nyquist frequency, so the plant between them is
//! unchanged) and are decimated (default by 5, to 2 kHz); the ARX model is estimated at
//! the low rate, reduced, converted to continuous time by the inverse ZOH map
//! ([`lti::discretize::d2c_zoh`]) and sampled again at the data's rate.
//!
//! Chosen over a subspace method (N4SID/MOESP) because the seed used ARX + RLS, ARX's
//! closed-loop behaviour is understood (direct method, see [`crate::arx`]), and plain
//! subspace methods are biased in closed loop unless modified (Ljung 1999, Sec. 10.6).

use crate::arx::{ArxModel, ArxOrders, Disturbances, Method};
use crate::data::IoData;
use crate::error::{IdentError, Result};
use crate::validate::{predict, PredictorNoise};
use lti::{Complex64, StateSpace};

/// How the high-order ARX realisation is reduced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ModelReduction {
    /// Unstable modes plus the lowest-frequency stable modes.
    #[default]
    LowFrequencyModes,
    /// Balanced truncation of the stable part.
    Balanced,
}

/// What to identify.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentOptions {
    /// ARX orders.
    pub orders: ArxOrders,
    /// Estimator.
    pub method: Method,
    /// Order of the reduced state-space model. Default 12: a rotor in two planes has four
    /// rigid-body modes (eight real poles, the unstable "actuator" poles among them) and its
    /// first bending mode split by gyroscopics into a forward and a backward whirl pair (four
    /// states). The seed's eighth order (three rigid pairs and one flexible pair, Eq. 2.22)
    /// has no two-plane counterpart; `order = 8` keeps the rigid-body part only.
    pub order: usize,
    /// Deterministic disturbance terms (offset, 1x).
    pub disturbances: Disturbances,
    /// Decimation factor (1 = none).
    pub decimation: usize,
    /// Reduction of the ARX realisation.
    pub reduction: ModelReduction,
    /// Largest input delay tried, in samples at the data's rate (0 = no delay).
    pub max_delay: usize,
}

impl Default for IdentOptions {
    fn default() -> Self {
        IdentOptions {
            orders: ArxOrders { p: 12, q: 12 },
            method: Method::Batch,
            order: 12,
            disturbances: Disturbances {
                offset: true,
                sync_hz: None,
            },
            decimation: 5,
            reduction: ModelReduction::default(),
            max_delay: 5,
        }
    }
}

/// An identified model.
#[derive(Debug, Clone)]
pub struct Identified {
    /// The ARX model (at the decimated rate).
    pub arx: ArxModel,
    /// Its full realisation (discrete, decimated rate).
    pub full: StateSpace,
    /// The reduced model in continuous time (`order` states).
    pub continuous: StateSpace,
    /// The reduced model sampled (ZOH) at the data's sample time, with the input delay
    /// (`order + inputs * input_delay_samples` states).
    pub reduced: StateSpace,
    /// The estimated input delay in samples at the data's rate.
    pub input_delay_samples: usize,
    /// Hankel singular values of the stable part of the full realisation.
    pub hankel_singular_values: Vec<f64>,
}

/// Both signals through the same fourth-order Butterworth low-pass at `fc_hz` (ZOH
/// sections with damping 0.3827 and 0.9239), keeping every `factor`-th sample (1 = all).
/// The plant between the filtered signals is the plant between the raw ones.
pub fn lowpass(data: &IoData, fc_hz: f64, factor: usize) -> Result<IoData> {
    if factor == 0 || factor > 1000 {
        return Err(IdentError::InvalidParameter {
            field: "decimation".into(),
            value: factor.to_string(),
            allowed: "1..=1000".into(),
        });
    }
    if !(fc_hz > 0.0 && fc_hz < 0.5 / data.dt) {
        return Err(IdentError::InvalidParameter {
            field: "low-pass cut-off".into(),
            value: fc_hz.to_string(),
            allowed: format!("0 < fc < {} Hz", 0.5 / data.dt),
        });
    }
    let wc = 2.0 * std::f64::consts::PI * fc_hz;
    let s1 = lti::weights::second_order_lowpass(1.0, wc, 0.382_683_432_365_089_8)?;
    let s2 = lti::weights::second_order_lowpass(1.0, wc, 0.923_879_532_511_286_7)?;
    let lp = lti::discretize::c2d(
        &lti::connect::series(&s1, &s2)?,
        data.dt,
        lti::discretize::Discretization::Zoh,
    )?;
    let n = data.len() / factor;
    let filt = |v: &[f64], ch: usize| -> Result<Vec<f64>> {
        let mut out = vec![0.0; n * ch];
        for c in 0..ch {
            let x: Vec<f64> = v.iter().skip(c).step_by(ch).copied().collect();
            let r = lti::sim::lsim_discrete(&lp, &x, None)?;
            for k in 0..n {
                out[k * ch + c] = r.y[k * factor];
            }
        }
        Ok(out)
    };
    let out = IoData::new(
        data.dt * factor as f64,
        data.nu,
        data.ny,
        filt(&data.u, data.nu)?,
        filt(&data.y, data.ny)?,
    )?;
    // The logged excitation (the instruments) goes through the same filter.
    if data.r.is_empty() {
        Ok(out)
    } else {
        out.with_excitation(filt(&data.r, data.nu)?)
    }
}

/// The identified model's poles in the s-plane (the seed quotes its Eq. 2.22 eigenvalues
/// so), sorted by real part; the delay states are not poles of the model.
pub fn continuous_poles(id: &Identified) -> Result<Vec<Complex64>> {
    let mut p = lti::analysis::poles(&id.continuous)?;
    p.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Ok(p)
}

/// Identifies a reduced model from data.
pub fn identify(data: &IoData, opt: &IdentOptions) -> Result<Identified> {
    let low = if opt.decimation == 1 {
        data.clone()
    } else {
        lowpass(data, 0.4 / (data.dt * opt.decimation as f64), opt.decimation)?
    };
    let arx = ArxModel::fit_with(&low, opt.orders, opt.method, &opt.disturbances)?;
    let full = arx.to_state_space()?;
    if opt.order == 0 || opt.order > full.order() {
        return Err(IdentError::InvalidParameter {
            field: "order".into(),
            value: opt.order.to_string(),
            allowed: format!("1..={} (the ARX realisation's order)", full.order()),
        });
    }
    if opt.max_delay > 1000 {
        return Err(IdentError::InvalidParameter {
            field: "max_delay".into(),
            value: opt.max_delay.to_string(),
            allowed: "0..=1000 samples".into(),
        });
    }
    let order_error = |e: lti::LtiError| match e {
        lti::LtiError::InvalidArgument { allowed, .. } => IdentError::InvalidParameter {
            field: "order".into(),
            value: opt.order.to_string(),
            allowed,
        },
        other => IdentError::Lti(other),
    };
    let (low_order, hankel_singular_values) = match opt.reduction {
        ModelReduction::LowFrequencyModes => {
            let hsv = lti::balred::hankel_singular_values(&lti::balred::stable_unstable_split(&full)?.1)?;
            (
                lti::balred::modal_truncation(&full, opt.order).map_err(order_error)?,
                hsv,
            )
        }
        ModelReduction::Balanced => {
            let bt = lti::balred::balanced_truncation_unstable(&full, opt.order).map_err(order_error)?;
            (bt.reduced, bt.hankel_singular_values)
        }
    };
    let continuous = lti::discretize::d2c_zoh(&low_order)?;
    let sampled = lti::discretize::c2d(&continuous, data.dt, lti::discretize::Discretization::Zoh)?;
    let input_delay_samples = estimate_delay(data, &sampled, opt)?;
    let reduced = lti::discretize::input_delay(&sampled, input_delay_samples)?;
    Ok(Identified {
        arx,
        full,
        continuous,
        reduced,
        input_delay_samples,
        hankel_singular_values,
    })
}

/// Horizon of the k-step prediction that selects the input delay (the seed's shorter
/// validation horizon, Fig. 3.1).
pub const DELAY_HORIZON: usize = 10;

/// The input delay (samples of `data.dt`, `0..=max_delay`) of the sampled reduced model
/// that predicts the estimation data best: the minimiser of the mean
/// [`DELAY_HORIZON`]-step NRMSE on `data` through the model band's low-pass (the same
/// predictor and noise assumptions as the validation, [`PredictorNoise::for_data`]).
fn estimate_delay(data: &IoData, sampled: &StateSpace, opt: &IdentOptions) -> Result<usize> {
    if opt.max_delay == 0 {
        return Ok(0);
    }
    let band = lowpass(data, 0.2 / (data.dt * opt.decimation as f64), 1)?;
    let noise = PredictorNoise {
        offset: opt.disturbances.offset,
        ..PredictorNoise::for_data(&band, opt.disturbances.sync_hz)
    };
    let mut best = (f64::INFINITY, 0);
    for d in 0..=opt.max_delay {
        let fit = predict(&lti::discretize::input_delay(sampled, d)?, &band, DELAY_HORIZON, &noise)?.nrmse;
        let cost = fit.iter().sum::<f64>() / fit.len() as f64;
        if cost < best.0 {
            best = (cost, d);
        }
    }
    Ok(best.1)
}
