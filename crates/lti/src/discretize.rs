//! Discretisation: zero-order hold (exact, matrix exponential of the augmented matrix) and
//! Tustin (bilinear) with optional prewarping; and the inverse bilinear map.
//!
//! The matrix exponential is Higham's scaling-and-squaring Pade algorithm
//! (Higham, "The scaling and squaring method for the matrix exponential revisited",
//! SIAM J. Matrix Anal. Appl. 26, 2005, Algorithm 2.3, with its theta_m table).

use crate::error::{LtiError, Result};
use crate::matrix::{add_block, eye, norm_1, solve};
use crate::ss::{StateSpace, TimeDomain};
use faer::{Mat, MatRef, Scale};

/// Discretisation method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Discretization {
    /// Zero-order hold on the input: exact for piecewise-constant inputs.
    Zoh,
    /// Tustin (bilinear) transform; `prewarp_rad_s` makes the map exact at that frequency.
    Tustin {
        /// Frequency (rad/s) at which the continuous and discrete responses coincide.
        prewarp_rad_s: Option<f64>,
    },
}

const THETA: [(usize, f64); 5] = [
    (3, 1.495585217958292e-2),
    (5, 2.539_398_330_063_23e-1),
    (7, 9.504178996162932e-1),
    (9, 2.097847961257068e0),
    (13, 5.371920351148152e0),
];

fn pade_coefficients(m: usize) -> &'static [f64] {
    match m {
        3 => &[120.0, 60.0, 12.0, 1.0],
        5 => &[30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0],
        7 => &[17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0],
        9 => &[
            17643225600.0,
            8821612800.0,
            2075673600.0,
            302702400.0,
            30270240.0,
            2162160.0,
            110880.0,
            3960.0,
            90.0,
            1.0,
        ],
        _ => &[
            64764752532480000.0,
            32382376266240000.0,
            7771770303897600.0,
            1187353796428800.0,
            129060195264000.0,
            10559470521600.0,
            670442572800.0,
            33522128640.0,
            1323241920.0,
            40840800.0,
            960960.0,
            16380.0,
            182.0,
            1.0,
        ],
    }
}

/// Matrix exponential `e^A` (Higham 2005, Alg. 2.3).
pub fn expm(a: MatRef<'_, f64>) -> Result<Mat<f64>> {
    crate::matrix::check_square("expm argument", a)?;
    crate::matrix::check_finite("expm argument", a)?;
    let n = a.nrows();
    let nrm = norm_1(a);
    let (m, s) = match THETA.iter().find(|(_, th)| nrm <= *th) {
        Some(&(m, _)) => (m, 0),
        None => (13, ((nrm / THETA[4].1).log2().ceil().max(0.0)) as i32),
    };
    let a = a * Scale(0.5f64.powi(s));
    let b = pade_coefficients(m);
    let a2 = &a * &a;
    // U = A * sum_k b_{2k+1} A^{2k}, V = sum_k b_{2k} A^{2k}
    let mut u_poly = eye(n) * Scale(b[1]);
    let mut v = eye(n) * Scale(b[0]);
    let mut pow = eye(n);
    for k in 1..=(m / 2) {
        pow = &pow * &a2;
        v += &pow * Scale(b[2 * k]);
        if 2 * k < m {
            u_poly += &pow * Scale(b[2 * k + 1]);
        }
    }
    let u = &a * &u_poly;
    let mut r = solve("Pade denominator V - U", (&v - &u).as_ref(), (&v + &u).as_ref())?;
    for _ in 0..s {
        r = &r * &r;
    }
    Ok(r)
}

/// Discretises a continuous system with sample time `ts`.
pub fn c2d(sys: &StateSpace, ts: f64, method: Discretization) -> Result<StateSpace> {
    if !sys.domain().is_continuous() {
        return Err(LtiError::WrongTimeDomain {
            what: "c2d".into(),
            needed: "continuous",
        });
    }
    if !(ts > 0.0 && ts.is_finite()) {
        return Err(LtiError::invalid("sample time", ts, "a finite number > 0 s"));
    }
    let (n, m) = (sys.order(), sys.inputs());
    let out = match method {
        Discretization::Zoh => {
            // exp([[A, B], [0, 0]] ts) = [[Ad, Bd], [0, I]]  (Van Loan 1978)
            let mut big = Mat::<f64>::zeros(n + m, n + m);
            add_block(&mut big, 0, 0, (sys.a() * Scale(ts)).as_ref());
            add_block(&mut big, 0, n, (sys.b() * Scale(ts)).as_ref());
            let e = expm(big.as_ref())?;
            let ad = e.as_ref().submatrix(0, 0, n, n).to_owned();
            let bd = e.as_ref().submatrix(0, n, n, m).to_owned();
            StateSpace::new(ad, bd, sys.c().clone(), sys.d().clone(), TimeDomain::Discrete(ts))?
        }
        Discretization::Tustin { prewarp_rad_s } => {
            let t = tustin_period(ts, prewarp_rad_s)?;
            let alpha = t / 2.0;
            let ima = eye(n) - sys.a() * Scale(alpha);
            let ad = solve(
                "Tustin: I - A T/2",
                ima.as_ref(),
                (eye(n) + sys.a() * Scale(alpha)).as_ref(),
            )?;
            let ib = solve("Tustin: I - A T/2", ima.as_ref(), sys.b().as_ref())?;
            let ict = solve("Tustin: I - A T/2", ima.transpose(), sys.c().transpose())?;
            let sq = t.sqrt();
            let bd = &ib * Scale(sq);
            let cd = ict.transpose() * Scale(sq);
            let dd = sys.d() + (sys.c() * &ib) * Scale(alpha);
            StateSpace::new(ad, bd, cd.to_owned(), dd, TimeDomain::Discrete(ts))?
        }
    };
    out.with_names(sys.names().clone())
}

/// The effective period `T'` of the (prewarped) bilinear map `s = (2/T') (z-1)/(z+1)`.
fn tustin_period(ts: f64, prewarp: Option<f64>) -> Result<f64> {
    match prewarp {
        None => Ok(ts),
        Some(w) => {
            if !(w > 0.0 && w * ts < std::f64::consts::PI) {
                return Err(LtiError::invalid(
                    "Tustin prewarp frequency",
                    w,
                    format!("0 < w < pi/Ts = {}", std::f64::consts::PI / ts),
                ));
            }
            Ok(2.0 * (w * ts / 2.0).tan() / w)
        }
    }
}

/// Inverse bilinear (Tustin) map of a discrete system to continuous time:
/// `G_c(s) = G_d(z)` with `s = (2/T)(z-1)/(z+1)`. Exact inverse of [`c2d`] with
/// `Tustin { prewarp_rad_s: None }`; preserves H-infinity norms and maps the discrete
/// frequency `w_d` to `w_c = (2/T) tan(w_d T / 2)`. Errors when `A_d` has an eigenvalue at -1.
pub fn d2c_bilinear(sys: &StateSpace) -> Result<StateSpace> {
    let t = sys.domain().sample_time().ok_or(LtiError::WrongTimeDomain {
        what: "d2c".into(),
        needed: "discrete",
    })?;
    let n = sys.order();
    let f = crate::matrix::inverse("bilinear map: I + A_d (pole at z = -1)", (eye(n) + sys.a()).as_ref())?;
    let a = (&f * (sys.a() - eye(n))) * Scale(2.0 / t);
    let k = 2.0 / t.sqrt();
    let b = (&f * sys.b()) * Scale(k);
    let c = (sys.c() * &f) * Scale(k);
    let d = sys.d() - sys.c() * &f * sys.b();
    StateSpace::new(a, b, c, d, TimeDomain::Continuous)?.with_names(sys.names().clone())
}

/// A discrete system with every input delayed by `samples` samples: `y[k] = G(u[k - d])`.
/// The delay line is appended to the state (`d m` extra states, the newest sample first),
/// as a computation delay is modelled in sampled-data control (Franklin, Powell & Workman,
/// *Digital Control of Dynamic Systems*, 3rd ed., Sec. 4.3.4).
pub fn input_delay(sys: &StateSpace, samples: usize) -> Result<StateSpace> {
    let ts = match sys.domain() {
        TimeDomain::Discrete(ts) => ts,
        TimeDomain::Continuous => {
            return Err(LtiError::WrongTimeDomain {
                what: "input_delay".into(),
                needed: "discrete",
            })
        }
    };
    if samples == 0 {
        return Ok(sys.clone());
    }
    let (n, m, p) = (sys.order(), sys.inputs(), sys.outputs());
    let nd = samples * m;
    let mut a = Mat::<f64>::zeros(n + nd, n + nd);
    let mut b = Mat::<f64>::zeros(n + nd, m);
    let mut c = Mat::<f64>::zeros(p, n + nd);
    let oldest = n + (samples - 1) * m;
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = sys.a()[(i, j)];
        }
        for j in 0..m {
            a[(i, oldest + j)] = sys.b()[(i, j)];
        }
    }
    for i in 0..p {
        for j in 0..n {
            c[(i, j)] = sys.c()[(i, j)];
        }
        for j in 0..m {
            c[(i, oldest + j)] = sys.d()[(i, j)];
        }
    }
    for j in 0..m {
        b[(n + j, j)] = 1.0; // newest slot takes u[k]
    }
    for s in 1..samples {
        for j in 0..m {
            a[(n + s * m + j, n + (s - 1) * m + j)] = 1.0; // shift toward the oldest slot
        }
    }
    StateSpace::new(a, b, c, Mat::zeros(p, m), TimeDomain::Discrete(ts))
}

/// Principal matrix logarithm by inverse scaling and squaring (Higham, *Functions of
/// Matrices*, SIAM 2008, Sec. 11.5): square roots by the Denman-Beavers iteration until
/// `||M^(1/2^s) - I||_1 <= 0.05`, then the Gregory series of `log(I + X)` (truncated at
/// `X^30`, below `1e-18` relative there), times `2^s`. Errors when `M` has eigenvalues on the
/// closed negative real axis (no real logarithm) or the iteration does not converge.
pub fn logm(m: MatRef<'_, f64>) -> Result<Mat<f64>> {
    crate::matrix::check_square("logm", m)?;
    crate::matrix::check_finite("logm", m)?;
    let n = m.nrows();
    if let Some(z) = crate::lapack::eigenvalues(m)?
        .into_iter()
        .find(|z| z.re <= 0.0 && z.im.abs() <= 1e-12 * z.norm().max(1e-300))
    {
        return Err(LtiError::invalid(
            "matrix logarithm argument",
            format!("eigenvalue {z}"),
            "no eigenvalues on the closed negative real axis",
        ));
    }
    let id = eye(n);
    let mut y = m.to_owned();
    let mut s = 0u32;
    while norm_1((&y - &id).as_ref()) > 0.05 {
        if s >= 60 {
            return Err(LtiError::NoConvergence {
                what: "logm square roots".into(),
                iterations: 60,
            });
        }
        // Denman-Beavers: Y -> sqrt(M), Z -> sqrt(M)^-1.
        let (mut yk, mut zk) = (y.clone(), id.clone());
        let mut converged = false;
        for _ in 0..100 {
            let yi = crate::matrix::inverse("Denman-Beavers Y", yk.as_ref())?;
            let zi = crate::matrix::inverse("Denman-Beavers Z", zk.as_ref())?;
            let yn = (&yk + &zi) * Scale(0.5);
            let zn = (&zk + &yi) * Scale(0.5);
            let change = norm_1((&yn - &yk).as_ref()) / norm_1(yn.as_ref()).max(1e-300);
            yk = yn;
            zk = zn;
            if change < 1e-15 {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(LtiError::NoConvergence {
                what: "Denman-Beavers square root".into(),
                iterations: 100,
            });
        }
        y = yk;
        s += 1;
    }
    let x = &y - &id;
    let mut term = x.clone();
    let mut sum = x.clone();
    for k in 2..=30 {
        term = &term * &x;
        let sign = if k % 2 == 0 { -1.0 } else { 1.0 };
        sum += &term * Scale(sign / k as f64);
    }
    Ok(sum * Scale(2f64.powi(s as i32)))
}

/// Inverse of the zero-order-hold discretisation: the continuous system whose ZOH sampling
/// at the system's sample time is `sys`, from `log([[A, B], [0, I]]) / T` (the inverse of the
/// Van Loan construction in [`c2d`]). Errors when `A` has eigenvalues on the closed negative
/// real axis (such a discrete system is no sampled continuous one).
pub fn d2c_zoh(sys: &StateSpace) -> Result<StateSpace> {
    let ts = match sys.domain() {
        TimeDomain::Discrete(ts) => ts,
        TimeDomain::Continuous => {
            return Err(LtiError::WrongTimeDomain {
                what: "d2c_zoh".into(),
                needed: "discrete",
            })
        }
    };
    let (n, m) = (sys.order(), sys.inputs());
    let mut big = Mat::<f64>::zeros(n + m, n + m);
    add_block(&mut big, 0, 0, sys.a().as_ref());
    add_block(&mut big, 0, n, sys.b().as_ref());
    for i in 0..m {
        big[(n + i, n + i)] = 1.0;
    }
    let l = logm(big.as_ref())? * Scale(1.0 / ts);
    StateSpace::continuous(
        l.as_ref().submatrix(0, 0, n, n).to_owned(),
        l.as_ref().submatrix(0, n, n, m).to_owned(),
        sys.c().clone(),
        sys.d().clone(),
    )
}
