//! MIMO ARX models, seed Eq. (2.17)-(2.21):
//! `y(t) + A1 y(t-1) + .. + Ap y(t-p) = B1 u(t-1) + .. + Bq u(t-q) + e(t)`,
//! i.e. `y(t) = Theta^T phi(t)` with the regressor (2.19)
//! `phi(t) = [-y(t-1); ..; -y(t-p); u(t-1); ..; u(t-q)]` and `Theta^T = [A1 .. Ap B1 .. Bq]`.
//!
//! Two estimators from the same data: batch least squares by Householder QR of the stacked
//! regressors (never the normal equations, whose condition number is the square; Ljung,
//! *System Identification*, 2nd ed., Sec. 10.1), and recursive least squares, seed Eq.
//! (2.21), with forgetting factor `lambda` (Ljung Sec. 11.2): `K = P phi / (lambda + phi^T P
//! phi)`, `Theta += K (y - Theta^T phi)^T`, `P = (P - K phi^T P) / lambda`. Every signal is
//! scaled by its RMS before the regression (and the parameters scaled back), so metres and
//! amperes do not meet in one matrix.
//!
//! Closed-loop data: the rig's `u` depends on past `y` through the controller. The LS
//! estimate is consistent when the equation error `e(t)` is white and uncorrelated with the
//! regressors, which holds for the ARX structure whatever the feedback, because `phi(t)`
//! holds only past samples (Ljung Sec. 13.4, the direct approach). The injected excitation
//! makes the regressors persistently exciting. What the estimator assumes and the rig does
//! not satisfy exactly: the rig's sensor noise enters as output (not equation) error, so a
//! low-order ARX is slightly biased; a higher ARX order absorbs the noise model, and the
//! model is then reduced ([`crate::realize`]).
//!
//! Deterministic disturbances: a rig log contains a constant offset (the gravity
//! feed-forward and sensor offsets are not in `u`) and once-per-revolution components
//! (unbalance response, runout) that are neither white nor small. Both pass through `A(q)`
//! unchanged in form (`A(q)` of a constant is a constant, of a sinusoid a sinusoid of the same
//! frequency), so they are modelled exactly by extra regressors `1, cos(w t), sin(w t)` per
//! output ([`Disturbances`]); their coefficients are estimated with the model and discarded.

use crate::rls::Rls;

use crate::data::IoData;
use crate::error::{IdentError, Result};
use lti::{Mat, StateSpace, TimeDomain};

/// ARX orders: `p` output lags (A polynomial), `q` input lags (B polynomial).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ArxOrders {
    /// Output lags.
    pub p: usize,
    /// Input lags.
    pub q: usize,
}

/// An ARX model.
#[derive(Debug, Clone, PartialEq)]
pub struct ArxModel {
    /// Orders.
    pub orders: ArxOrders,
    /// `A1..Ap` (ny x ny each).
    pub a: Vec<Mat<f64>>,
    /// `B1..Bq` (ny x nu each).
    pub b: Vec<Mat<f64>>,
    /// Sample time (s).
    pub dt: f64,
}

/// Deterministic disturbance terms added to the regression.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Disturbances {
    /// A constant per output.
    pub offset: bool,
    /// A sinusoid of this frequency (Hz) per output, e.g. the rotor speed (1x).
    pub sync_hz: Option<f64>,
}

impl Disturbances {
    fn count(&self) -> usize {
        self.offset as usize + 2 * self.sync_hz.is_some() as usize
    }
}

/// Estimation method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Batch least squares (QR).
    Batch,
    /// Recursive least squares, seed Eq. (2.21).
    Rls {
        /// Forgetting factor in (0, 1]; 1 = no forgetting.
        forgetting: f64,
    },
    /// Extended instrumental variables with the logged excitation as instruments: consistent
    /// in closed loop under any output noise (Soderstrom & Stoica, *System Identification*,
    /// 1989, Ch. 8; Gilson & Van den Hof, Automatica 41, 2005). Needs [`IoData::r`].
    InstrumentalVariables {
        /// Lags of the excitation used as instruments (>= p + q).
        instrument_lags: usize,
    },
}

/// RMS scaling per signal (1 for a signal that is identically zero).
fn rms(v: &[f64], n: usize, ch: usize) -> Vec<f64> {
    (0..ch)
        .map(|i| {
            let s = (v.iter().skip(i).step_by(ch).map(|x| x * x).sum::<f64>() / n as f64).sqrt();
            if s > 0.0 {
                s
            } else {
                1.0
            }
        })
        .collect()
}

/// The scaled regression: rows `phi(t)^T` and targets `y(t)^T` for `t = lag..N`, and the
/// instruments `z(t)^T` (empty unless `instrument_lags > 0`).
struct Regression {
    phi: Mat<f64>,
    target: Mat<f64>,
    z: Mat<f64>,
    sy: Vec<f64>,
    su: Vec<f64>,
}

fn regression(d: &IoData, o: ArxOrders, dist: &Disturbances, instrument_lags: usize) -> Result<Regression> {
    if o.p == 0 && o.q == 0 || o.p > 100 || o.q > 100 {
        return Err(IdentError::InvalidParameter {
            field: "ARX orders".into(),
            value: format!("p = {}, q = {}", o.p, o.q),
            allowed: "0..=100 each, not both 0".into(),
        });
    }
    let (n, ny, nu) = (d.len(), d.ny, d.nu);
    let lag = o.p.max(o.q).max(instrument_lags);
    let core = ny * o.p + nu * o.q;
    let dim = core + dist.count();
    let rows = n.saturating_sub(lag);
    if rows < 2 * dim {
        return Err(IdentError::NotEnoughData {
            what: format!("ARX with {dim} parameters per output"),
            needed: lag + 2 * dim,
            have: n,
        });
    }
    let (sy, su) = (rms(&d.y, n, ny), rms(&d.u, n, nu));
    let w = 2.0 * std::f64::consts::PI * dist.sync_hz.unwrap_or(0.0) * d.dt;
    let phi = Mat::from_fn(rows, dim, |r, c| {
        let t = r + lag;
        if c >= core {
            let k = c - core;
            return match (dist.offset, k) {
                (true, 0) => 1.0,
                (true, 1) | (false, 0) => (w * t as f64).cos(),
                _ => (w * t as f64).sin(),
            };
        }
        if c < ny * o.p {
            let (k, i) = (c / ny + 1, c % ny);
            -d.y[(t - k) * ny + i] / sy[i]
        } else {
            let c = c - ny * o.p;
            let (k, i) = (c / nu + 1, c % nu);
            d.u[(t - k) * nu + i] / su[i]
        }
    });
    let target = Mat::from_fn(rows, ny, |r, i| d.y[(r + lag) * ny + i] / sy[i]);
    let z = if instrument_lags > 0 {
        let sr = rms(&d.r, n, nu);
        let nz = nu * instrument_lags;
        Mat::from_fn(rows, nz + dist.count(), |r, c| {
            if c >= nz {
                return phi[(r, core + c - nz)];
            }
            let t = r + lag;
            let (k, i) = (c / nu + 1, c % nu);
            d.r[(t - k) * nu + i] / sr[i]
        })
    } else {
        Mat::zeros(0, 0)
    };
    Ok(Regression { phi, target, z, sy, su })
}

/// Unscales `Theta` (dim x ny, scaled units) into the model.
fn model_from_theta(theta: &Mat<f64>, o: ArxOrders, ny: usize, nu: usize, sy: &[f64], su: &[f64], dt: f64) -> ArxModel {
    // Scaled: y_s(t) = sum -A'_k y_s(t-k) + sum B'_k u_s(t-k), y_s = Sy^-1 y, u_s = Su^-1 u;
    // so A_k = Sy A'_k Sy^-1 and B_k = Sy B'_k Su^-1, with A'_k[i][j] = Theta[(k-1) ny + j][i].
    let a = (0..o.p)
        .map(|k| Mat::from_fn(ny, ny, |i, j| sy[i] * theta[(k * ny + j, i)] / sy[j]))
        .collect();
    let b = (0..o.q)
        .map(|k| Mat::from_fn(ny, nu, |i, j| sy[i] * theta[(ny * o.p + k * nu + j, i)] / su[j]))
        .collect();
    ArxModel { orders: o, a, b, dt }
}

impl ArxModel {
    /// Estimates an ARX model from `data` by the chosen method.
    pub fn fit(data: &IoData, orders: ArxOrders, method: Method) -> Result<Self> {
        Self::fit_with(data, orders, method, &Disturbances::default())
    }

    /// Estimates an ARX model with deterministic disturbance terms in the regression.
    pub fn fit_with(data: &IoData, orders: ArxOrders, method: Method, dist: &Disturbances) -> Result<Self> {
        if let Some(f) = dist.sync_hz {
            if !(f > 0.0 && f < 0.5 / data.dt) {
                return Err(IdentError::InvalidParameter {
                    field: "sync_hz".into(),
                    value: f.to_string(),
                    allowed: format!("0 < f < Nyquist {} Hz", 0.5 / data.dt),
                });
            }
        }
        let iv_lags = match method {
            Method::InstrumentalVariables { instrument_lags } => {
                if data.r.is_empty() {
                    return Err(IdentError::InvalidParameter {
                        field: "method".into(),
                        value: "instrumental variables".into(),
                        allowed: "data with the logged excitation (r columns)".into(),
                    });
                }
                if instrument_lags < orders.p + orders.q || instrument_lags > 1000 {
                    return Err(IdentError::InvalidParameter {
                        field: "instrument_lags".into(),
                        value: instrument_lags.to_string(),
                        allowed: format!("p + q = {} ..= 1000", orders.p + orders.q),
                    });
                }
                instrument_lags
            }
            _ => 0,
        };
        let reg = regression(data, orders, dist, iv_lags)?;
        let theta = match method {
            Method::Batch => {
                match lti::matrix::least_squares("ARX regression", reg.phi.as_ref(), reg.target.as_ref()) {
                    Err(lti::LtiError::Singular { rcond, .. }) => {
                        return Err(IdentError::RankDeficient {
                            what: format!("ARX regressors, R diagonal ratio {rcond:e} (is the data exciting?)"),
                        });
                    }
                    other => other?,
                }
            }
            Method::InstrumentalVariables { .. } => {
                // Extended IV: Theta = argmin || Z^T (Y - Phi Theta) ||, a small LS problem.
                let zt = reg.z.transpose();
                match lti::matrix::least_squares(
                    "IV normal matrix Z^T Phi",
                    (zt * &reg.phi).as_ref(),
                    (zt * &reg.target).as_ref(),
                ) {
                    Err(lti::LtiError::Singular { rcond, .. }) => {
                        return Err(IdentError::RankDeficient {
                            what: format!(
                                "IV matrix Z^T Phi, R diagonal ratio \
                            {rcond:e} (is the excitation logged and exciting?)"
                            ),
                        });
                    }
                    other => other?,
                }
            }
            Method::Rls { forgetting } => {
                let mut rls = Rls::new(reg.phi.ncols(), data.ny, forgetting, 1e6)?;
                let mut e = vec![0.0; data.ny];
                for r in 0..reg.phi.nrows() {
                    let phi: Vec<f64> = (0..reg.phi.ncols()).map(|c| reg.phi[(r, c)]).collect();
                    let y: Vec<f64> = (0..data.ny).map(|c| reg.target[(r, c)]).collect();
                    rls.update(&phi, &y, &mut e);
                }
                rls.theta()
            }
        };
        Ok(model_from_theta(
            &theta, orders, data.ny, data.nu, &reg.sy, &reg.su, data.dt,
        ))
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.a
            .first()
            .map(|m| m.nrows())
            .or_else(|| self.b.first().map(|m| m.nrows()))
            .unwrap_or(0)
    }

    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.b.first().map(|m| m.ncols()).unwrap_or(0)
    }

    /// The model as a discrete state space in MIMO observable canonical form (order
    /// `ny max(p, q)`): `A = [[-A1, I, 0 ..], [-A2, 0, I ..], .., [-An, 0 .. 0]]`,
    /// `B = [B1; ..; Bn]`, `C = [I 0 .. 0]`, `D = 0` (Kailath, *Linear Systems*, 1980,
    /// Sec. 6.4; missing A_k or B_k are zero).
    pub fn to_state_space(&self) -> Result<StateSpace> {
        let (ny, nu) = (self.outputs(), self.inputs());
        let n = self.orders.p.max(self.orders.q);
        let mut a = Mat::<f64>::zeros(n * ny, n * ny);
        let mut b = Mat::<f64>::zeros(n * ny, nu);
        for k in 0..n {
            for i in 0..ny {
                for j in 0..ny {
                    if k < self.orders.p {
                        a[(k * ny + i, j)] = -self.a[k][(i, j)];
                    }
                }
                if k + 1 < n {
                    a[(k * ny + i, (k + 1) * ny + i)] = 1.0;
                }
                for j in 0..nu {
                    if k < self.orders.q {
                        b[(k * ny + i, j)] = self.b[k][(i, j)];
                    }
                }
            }
        }
        let c = Mat::from_fn(ny, n * ny, |i, j| if i == j { 1.0 } else { 0.0 });
        Ok(StateSpace::new(
            a,
            b,
            c,
            Mat::zeros(ny, nu),
            TimeDomain::Discrete(self.dt),
        )?)
    }
}
