//! H-infinity output feedback by the two Riccati equations for general `D11` (Glover & Doyle,
//! "State-space formulae for all stabilizing controllers that satisfy an H-infinity norm
//! bound...", Systems & Control Letters 11, 1988; in the notation of Zhou, Doyle & Glover,
//! *Robust and Optimal Control*, 1996, Thm 17.1 / Sec. 17.2), on the normalised plant of
//! `crate::normalize` (`D12 = [0; I]`, `D21 = [0, I]`, `D22 = 0`).
//!
//! A controller with `||F_l(P, K)||_inf < gamma` exists iff (ZDG Thm 17.1)
//! (i) `gamma > max(sigma_max[D1111, D1112], sigma_max[D1111^T, D1121^T])`,
//! (ii) `X = Ric(H_inf) >= 0`, (iii) `Y = Ric(J_inf) >= 0`, (iv) `rho(X Y) < gamma^2`, with
//! `R = D1.^T D1. - diag(gamma^2 I, 0)`, `D1. = [D11, D12]`, and its dual `R~` on
//! `D.1 = [D11; D21]`. The central controller (Q = 0) is, with `F = -R^-1 (D1.^T C1 + B^T X)`
//! and `L = -(B1 D.1^T + Y C^T) R~^-1` partitioned as in ZDG Sec. 17.2,
//! `D^11 = -D1121 D1111^T (gamma^2 I - D1111 D1111^T)^-1 D1112 - D1122`,
//! `B^1 = -Z L2 + Z (B2 + L12) D^11`, `C^1 = F2 - D^11 (C2 + F12)`,
//! `A^ = A + B F - B^1 (C2 + F12)`, `Z = (I - gamma^-2 Y X)^-1` (the `D^12`, `D^21`
//! factors of ZDG cancel in the central controller).

mod gamma;
pub(crate) use gamma::riccati_synthesis;

use crate::error::Result;
use crate::plant::Blocks;
use faer::Scale;
use lti::matrix::{eye, norm_fro, singular_values, solve, stack_cols, stack_rows, symmetrize};
use lti::riccati::care_g;
use lti::{Mat, StateSpace};

/// Why a gamma failed the existence test (for reports and the bracket of an infeasible
/// target).
#[derive(Debug, Clone, PartialEq)]
pub enum GammaTest {
    /// All four conditions hold.
    Feasible,
    /// `gamma` is not above the `D11` bound (condition i).
    BelowD11Bound,
    /// `H_inf` has no stabilising solution or `X` is not positive semidefinite.
    X(String),
    /// `J_inf` has no stabilising solution or `Y` is not positive semidefinite.
    Y(String),
    /// `rho(X Y) >= gamma^2`.
    Coupling(f64),
}

/// The two Riccati solutions at one gamma.
#[derive(Debug, Clone)]
pub(crate) struct RiccatiPair {
    pub gamma: f64,
    /// `rho(X Y) / gamma^2` (below one).
    pub coupling: f64,
    pub x: Mat<f64>,
    pub y: Mat<f64>,
    pub f: Mat<f64>,
    pub l: Mat<f64>,
}

/// Lower bound (i) on gamma from `D11` alone.
pub(crate) fn d11_bound(b: &Blocks) -> Result<f64> {
    let (_, m1, m2, p1, p2) = b.dims();
    let d = b.d11.as_ref();
    let top = d.submatrix(0, 0, p1 - m2, m1); // [D1111, D1112]
    let left = d.submatrix(0, 0, p1, m1 - p2); // [D1111; D1121]
    let s1 = singular_values(top)?.first().copied().unwrap_or(0.0);
    let s2 = singular_values(left)?.first().copied().unwrap_or(0.0);
    Ok(s1.max(s2))
}

/// Relative tolerance of the semidefiniteness tests: eigenvalues of `X` above
/// `-PSD_TOL (||X||_F + ||C1||_F^2 / ||A||_F)` (dually `||B1||_F^2`) count as nonnegative.
/// Zero eigenvalues (modes not reached by the disturbance or not seen by the performance
/// output) come out as rounding noise of the size of the equation's gross data,
/// `||C1||^2 / ||A||`, not of `X`, which can itself be zero (a measurement without noise
/// makes `Y = 0` exact).
const PSD_TOL: f64 = 1e-9;

/// Residual of `A^T X + X A - X G X + Q = 0` relative to the size of its terms,
/// `2 ||A|| ||X|| + ||G|| ||X||^2 + ||Q|| + gross`, where `gross` (`||C1||^2` or `||B1||^2`)
/// stands for the terms whose difference `Q` is: when `X` and `Q` vanish by cancellation
/// (a noise-free measurement makes `Y = 0`), the residual is measured against the data, not
/// against rounding noise.
fn residual(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>, x: &Mat<f64>, gross: f64) -> f64 {
    let res = a.transpose() * x + x * a - x * g * x + q;
    let nx = norm_fro(x.as_ref());
    let denom = 2.0 * norm_fro(a.as_ref()) * nx + norm_fro(g.as_ref()) * nx * nx + norm_fro(q.as_ref()) + gross;
    norm_fro(res.as_ref()) / denom.max(f64::MIN_POSITIVE)
}

/// A Riccati solution whose relative residual (see `residual`) exceeds this is not trusted:
/// the gamma counts as failed, which can only make the result conservative (the certificate
/// is checked anyway).
const RESIDUAL_TOL: f64 = 1e-6;

fn min_sym_eig(x: &Mat<f64>) -> Result<f64> {
    if x.nrows() == 0 {
        return Ok(0.0);
    }
    let ev = x
        .as_ref()
        .self_adjoint_eigenvalues(faer::Side::Lower)
        .map_err(|_| lti::LtiError::Decomposition {
            what: "symmetric eigenvalues of a Riccati solution".into(),
        })?;
    Ok(ev.into_iter().fold(f64::INFINITY, f64::min))
}

/// Tests conditions (i)-(iv) at `gamma`; on success returns `X`, `Y`, `F`, `L`.
pub(crate) fn test_gamma(b: &Blocks, gamma: f64, d11_lb: f64) -> Result<(GammaTest, Option<RiccatiPair>)> {
    if gamma <= d11_lb * (1.0 + 1e-12) {
        return Ok((GammaTest::BelowD11Bound, None));
    }
    let (_, m1, _, p1, _) = b.dims();
    let g2 = gamma * gamma;
    // X: H_inf, ZDG Sec. 17.2.
    let bb = stack_cols(b.b1.as_ref(), b.b2.as_ref());
    let d1 = stack_cols(b.d11.as_ref(), b.d12.as_ref());
    let mut r = d1.transpose() * &d1;
    for i in 0..m1 {
        r[(i, i)] -= g2;
    }
    let rinv_d1t_c1 = solve(
        "R = D1.^T D1. - diag(gamma^2 I, 0)",
        r.as_ref(),
        (d1.transpose() * &b.c1).as_ref(),
    )?;
    let rinv_bt = solve("R = D1.^T D1. - diag(gamma^2 I, 0)", r.as_ref(), bb.transpose())?;
    let ax = &b.a - &bb * &rinv_d1t_c1;
    let gx = symmetrize((&bb * &rinv_bt).as_ref());
    let qx = symmetrize((b.c1.transpose() * &b.c1 - b.c1.transpose() * &d1 * &rinv_d1t_c1).as_ref());
    let x = match care_g(ax.as_ref(), gx.as_ref(), qx.as_ref()) {
        Ok(s) => match residual(&ax, &gx, &qx, &s.x, norm_fro(b.c1.as_ref()).powi(2)) {
            r if r <= RESIDUAL_TOL => s.x,
            r => {
                return Ok((
                    GammaTest::X(format!(
                        "relative residual {r:.2e} of the X equation above {RESIDUAL_TOL:.0e}"
                    )),
                    None,
                ))
            }
        },
        Err(e) => return Ok((GammaTest::X(e.to_string()), None)),
    };
    let xmin = min_sym_eig(&x)?;
    if xmin
        < -PSD_TOL
            * (norm_fro(x.as_ref()) + norm_fro(b.c1.as_ref()).powi(2) / norm_fro(b.a.as_ref()).max(f64::MIN_POSITIVE))
    {
        return Ok((
            GammaTest::X(format!("X not positive semidefinite (smallest eigenvalue {xmin:.3e})")),
            None,
        ));
    }
    // Y: J_inf, the dual.
    let cc = stack_rows(b.c1.as_ref(), b.c2.as_ref());
    let dd1 = stack_rows(b.d11.as_ref(), b.d21.as_ref());
    let mut rt = &dd1 * dd1.transpose();
    for i in 0..p1 {
        rt[(i, i)] -= g2;
    }
    // R~ is symmetric: R~^-1 M = solve(R~, M).
    let rtinv_dd1_b1t = solve(
        "R~ = D.1 D.1^T - diag(gamma^2 I, 0)",
        rt.as_ref(),
        (&dd1 * b.b1.transpose()).as_ref(),
    )?;
    let rtinv_c = solve("R~ = D.1 D.1^T - diag(gamma^2 I, 0)", rt.as_ref(), cc.as_ref())?;
    let ay = &b.a - rtinv_dd1_b1t.transpose() * &cc;
    let gy = symmetrize((cc.transpose() * &rtinv_c).as_ref());
    let qy = symmetrize((&b.b1 * b.b1.transpose() - &b.b1 * dd1.transpose() * &rtinv_dd1_b1t).as_ref());
    let y = match care_g(ay.transpose(), gy.as_ref(), qy.as_ref()) {
        Ok(s) => match residual(
            &ay.transpose().to_owned(),
            &gy,
            &qy,
            &s.x,
            norm_fro(b.b1.as_ref()).powi(2),
        ) {
            r if r <= RESIDUAL_TOL => s.x,
            r => {
                return Ok((
                    GammaTest::Y(format!(
                        "relative residual {r:.2e} of the Y equation above {RESIDUAL_TOL:.0e}"
                    )),
                    None,
                ))
            }
        },
        Err(e) => return Ok((GammaTest::Y(e.to_string()), None)),
    };
    let ymin = min_sym_eig(&y)?;
    if ymin
        < -PSD_TOL
            * (norm_fro(y.as_ref()) + norm_fro(b.b1.as_ref()).powi(2) / norm_fro(b.a.as_ref()).max(f64::MIN_POSITIVE))
    {
        return Ok((
            GammaTest::Y(format!("Y not positive semidefinite (smallest eigenvalue {ymin:.3e})")),
            None,
        ));
    }
    let rho = lti::eig::eigenvalues((&x * &y).as_ref())?
        .into_iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    if rho >= g2 {
        return Ok((GammaTest::Coupling(rho / g2), None));
    }
    // F = -R^-1 (D1.^T C1 + B^T X), L = -(B1 D.1^T + Y C^T) R~^-1.
    let f = -(rinv_d1t_c1 + &rinv_bt * &x);
    let lt = solve("R~", rt.as_ref(), (&dd1 * b.b1.transpose() + &cc * &y).as_ref())?;
    let l = -lt.transpose().to_owned();
    Ok((
        GammaTest::Feasible,
        Some(RiccatiPair {
            gamma,
            coupling: rho / g2,
            x,
            y,
            f,
            l,
        }),
    ))
}

/// The central controller of ZDG Sec. 17.2 for the normalised plant at the pair's gamma.
pub(crate) fn central_controller(b: &Blocks, s: &RiccatiPair) -> Result<StateSpace> {
    let (n, m1, m2, p1, p2) = b.dims();
    let g2 = s.gamma * s.gamma;
    let d = b.d11.as_ref();
    let (ra, ca) = (p1 - m2, m1 - p2);
    let d1111 = d.submatrix(0, 0, ra, ca);
    let d1112 = d.submatrix(0, ca, ra, p2);
    let d1121 = d.submatrix(ra, 0, m2, ca);
    let d1122 = d.submatrix(ra, ca, m2, p2);
    // D^11 = -D1121 D1111^T (gamma^2 I - D1111 D1111^T)^-1 D1112 - D1122.
    let dhat11 = if ra == 0 || ca == 0 {
        -d1122.to_owned()
    } else {
        let gm = eye(ra) * Scale(g2) - d1111 * d1111.transpose();
        -(d1121 * d1111.transpose() * solve("gamma^2 I - D1111 D1111^T", gm.as_ref(), d1112)?) - d1122
    };
    // F = [F11; F12; F2] (rows m1 - p2, p2, m2); L = [L11, L12, L2] (cols p1 - m2, m2, p2).
    let f12 = s.f.as_ref().subrows(ca, p2);
    let f2 = s.f.as_ref().subrows(m1, m2);
    let l12 = s.l.as_ref().subcols(ra, m2);
    let l2 = s.l.as_ref().subcols(p1, p2);
    // Z = (I - gamma^-2 Y X)^-1 applied by solves.
    let zm = eye(n) - &s.y * &s.x * Scale(1.0 / g2);
    let c2f = &b.c2 + f12;
    let bhat1 = solve(
        "I - gamma^-2 Y X",
        zm.as_ref(),
        (-l2.to_owned() + (&b.b2 + l12) * &dhat11).as_ref(),
    )?;
    let chat1 = f2.to_owned() - &dhat11 * &c2f;
    let bb = stack_cols(b.b1.as_ref(), b.b2.as_ref());
    let ahat = &b.a + &bb * &s.f - &bhat1 * &c2f;
    Ok(StateSpace::continuous(ahat, bhat1, chat1, dhat11)?)
}

/// The H2-optimal (LQG) controller of the normalised plant (ZDG Thm 14.7 with the
/// simplifications undone: `A - B2 D12^T C1`, `A - B1 D21^T C2`). Any stabilising controller
/// gives a sound upper bound on the optimal gamma; this one is usually within a factor of a
/// few.
pub(crate) fn h2_controller(b: &Blocks) -> Result<StateSpace> {
    let (_, _, m2, p1, p2) = b.dims();
    let d12t_c1 = b.d12.transpose() * &b.c1;
    let ax = &b.a - &b.b2 * &d12t_c1;
    let qx = b.c1.transpose() * (eye(p1) - &b.d12 * b.d12.transpose()) * &b.c1;
    let x2 = care_g(
        ax.as_ref(),
        symmetrize((&b.b2 * b.b2.transpose()).as_ref()).as_ref(),
        symmetrize(qx.as_ref()).as_ref(),
    )?
    .x;
    let f2 = -(b.b2.transpose() * &x2 + &d12t_c1);
    let b1_d21t = &b.b1 * b.d21.transpose();
    let ay = &b.a - &b1_d21t * &b.c2;
    let qy = &b.b1 * (eye(b.b1.ncols()) - b.d21.transpose() * &b.d21) * b.b1.transpose();
    let y2 = care_g(
        ay.transpose(),
        symmetrize((b.c2.transpose() * &b.c2).as_ref()).as_ref(),
        symmetrize(qy.as_ref()).as_ref(),
    )?
    .x;
    let l2 = -(&y2 * b.c2.transpose() + &b1_d21t);
    let ak = &b.a + &b.b2 * &f2 + &l2 * &b.c2;
    Ok(StateSpace::continuous(ak, -l2, f2, Mat::zeros(m2, p2))?)
}
