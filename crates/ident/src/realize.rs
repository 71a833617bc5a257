//! From data to a low-order state-space model, the seed's route for its eighth-order model
//! (Sec. 2.3, Eq. 2.22-2.23): a MIMO ARX model (of higher order than wanted, so that it
//! absorbs the noise model), its observable-canonical realisation, then balanced
//! truncation with the unstable part kept exactly (the rig is open-loop unstable; the
//! unstable poles carry the "actuator frequency" of seed Table 2.2).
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
use lti::{Complex64, StateSpace};

/// What to identify.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentOptions {
    /// ARX orders.
    pub orders: ArxOrders,
    /// Estimator.
    pub method: Method,
    /// Order of the reduced state-space model (the seed's: 8).
    pub order: usize,
    /// Deterministic disturbance terms (offset, 1x).
    pub disturbances: Disturbances,
    /// Decimation factor (1 = none).
    pub decimation: usize,
}

impl Default for IdentOptions {
    fn default() -> Self {
        IdentOptions { orders: ArxOrders { p: 12, q: 12 }, method: Method::Batch, order: 8, disturbances: Disturbances { offset: true, sync_hz: None }, decimation: 5 }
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
    /// The reduced model sampled (ZOH) at the data's sample time.
    pub reduced: StateSpace,
    /// Hankel singular values of the stable part of the full realisation.
    pub hankel_singular_values: Vec<f64>,
}

/// Both signals through the same fourth-order Butterworth low-pass at `fc_hz` (ZOH
/// sections with damping 0.3827 and 0.9239), keeping every `factor`-th sample (1 = all).
/// The plant between the filtered signals is the plant between the raw ones.
pub fn lowpass(data: &IoData, fc_hz: f64, factor: usize) -> Result<IoData> {
    if factor == 0 || factor > 1000 {
        return Err(IdentError::InvalidParameter { field: "decimation".into(), value: factor.to_string(), allowed: "1..=1000".into() });
    }
    if !(fc_hz > 0.0 && fc_hz < 0.5 / data.dt) {
        return Err(IdentError::InvalidParameter { field: "low-pass cut-off".into(), value: fc_hz.to_string(), allowed: format!("0 < fc < {} Hz", 0.5 / data.dt) });
    }
    let wc = 2.0 * std::f64::consts::PI * fc_hz;
    let s1 = lti::weights::second_order_lowpass(1.0, wc, 0.382_683_432_365_089_8)?;
    let s2 = lti::weights::second_order_lowpass(1.0, wc, 0.923_879_532_511_286_7)?;
    let lp = lti::discretize::c2d(&lti::connect::series(&s1, &s2)?, data.dt, lti::discretize::Discretization::Zoh)?;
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
    IoData::new(data.dt * factor as f64, data.nu, data.ny, filt(&data.u, data.nu)?, filt(&data.y, data.ny)?)
}

/// Continuous-time equivalents `ln(z) / dt` of a discrete system's poles (the seed quotes
/// its Eq. 2.22 eigenvalues in the s-plane), sorted by real part.
pub fn continuous_poles(sys: &StateSpace) -> Result<Vec<Complex64>> {
    let dt = sys.domain().sample_time().ok_or(IdentError::InvalidParameter { field: "model".into(), value: "continuous".into(), allowed: "a discrete model".into() })?;
    let mut p: Vec<Complex64> = lti::analysis::poles(sys)?.iter().map(|z| z.ln() / dt).collect();
    p.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Ok(p)
}

/// Identifies a reduced model from data.
pub fn identify(data: &IoData, opt: &IdentOptions) -> Result<Identified> {
    let low = if opt.decimation == 1 { data.clone() } else { lowpass(data, 0.4 / (data.dt * opt.decimation as f64), opt.decimation)? };
    let arx = ArxModel::fit_with(&low, opt.orders, opt.method, &opt.disturbances)?;
    let full = arx.to_state_space()?;
    if opt.order == 0 || opt.order > full.order() {
        return Err(IdentError::InvalidParameter { field: "order".into(), value: opt.order.to_string(), allowed: format!("1..={} (the ARX realisation's order)", full.order()) });
    }
    let bt = lti::balred::balanced_truncation_unstable(&full, opt.order).map_err(|e| match e {
        lti::LtiError::InvalidArgument { allowed, .. } => IdentError::InvalidParameter { field: "order".into(), value: opt.order.to_string(), allowed },
        other => IdentError::Lti(other),
    })?;
    let continuous = lti::discretize::d2c_zoh(&bt.reduced)?;
    let reduced = lti::discretize::c2d(&continuous, data.dt, lti::discretize::Discretization::Zoh)?;
    Ok(Identified { arx, full, continuous, reduced, hankel_singular_values: bt.hankel_singular_values })
}
