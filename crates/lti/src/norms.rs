//! System norms: H2 (via Gramians) and H-infinity / L-infinity by the Bruinsma-Steinbuch
//! imaginary-axis eigenvalue iteration.
//!
//! Bruinsma & Steinbuch, "A fast algorithm to compute the H-infinity norm of a transfer
//! function matrix", Systems & Control Letters 14 (1990): for `gamma` above `sigma_max(D)`,
//! `sigma_max(G(jw)) = gamma` exactly at the imaginary eigenvalues `jw` of
//! `H(gamma) = [[A + B R^-1 D^T C, gamma B R^-1 B^T], [-gamma C^T S^-1 C, -(A + B R^-1 D^T C)^T]]`,
//! `R = gamma^2 I - D^T D`, `S = gamma^2 I - D D^T`; the lower bound is raised to the largest
//! singular value at the midpoints of those intervals until none remain (quadratic
//! convergence). The eigenvalues of `H` come from Van Loan's square-reduced method
//! ([`crate::hamiltonian`]): one Hessenberg QR of order n instead of a general one of order
//! 2n, with imaginary eigenvalues kept exactly on the axis. Discrete systems are mapped by the
//! norm-preserving bilinear transform (`discretize::d2c_bilinear`) and the peak frequency
//! mapped back.

use crate::analysis::{poles, require_stable};
use crate::discretize::d2c_bilinear;
use crate::error::{LtiError, Result};
use crate::freq::FrequencyEvaluator;
use crate::hamiltonian::SquareReduced;
use crate::lyap::{dlyap, lyap};
use crate::matrix::{eye, norm_fro, singular_values, solve, symmetrize};
use crate::ss::{StateSpace, TimeDomain};
use faer::Scale;
use num_complex::Complex64;

/// A peak gain and where it occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakGain {
    /// The norm.
    pub norm: f64,
    /// Angular frequency of the peak (rad/s); `f64::INFINITY` when the peak is at infinite
    /// frequency (continuous `D` dominates).
    pub peak_rad_s: f64,
    /// How many Hamiltonian eigenvalue problems (order 2n) the iteration solved.
    pub hamiltonian_checks: usize,
}

/// Relative tolerance of [`hinf_norm`]: the result `g` satisfies
/// `g <= ||G||_inf <= g (1 + 2 HINF_TOL)`.
pub const HINF_TOL: f64 = 1e-9;

/// H-infinity norm of a stable system.
pub fn hinf_norm(sys: &StateSpace) -> Result<PeakGain> {
    let poles = require_stable(sys, "H-infinity norm")?;
    match sys.domain() {
        // The stability check's poles are the iteration's (one eigenvalue problem, not two).
        TimeDomain::Continuous => linf_continuous(sys, Some(poles)),
        TimeDomain::Discrete(_) => linf_norm(sys),
    }
}

/// L-infinity norm (peak gain over the imaginary axis / unit circle) of a system without
/// poles on the stability boundary.
pub fn linf_norm(sys: &StateSpace) -> Result<PeakGain> {
    match sys.domain() {
        TimeDomain::Continuous => linf_continuous(sys, None),
        TimeDomain::Discrete(t) => {
            let c = d2c_bilinear(sys)?;
            let pk = linf_continuous(&c, None)?;
            let wd = if pk.peak_rad_s.is_infinite() {
                std::f64::consts::PI / t
            } else {
                2.0 / t * (pk.peak_rad_s * t / 2.0).atan()
            };
            Ok(PeakGain {
                norm: pk.norm,
                peak_rad_s: wd,
                hamiltonian_checks: pk.hamiltonian_checks,
            })
        }
    }
}

/// The continuous-time iteration; `poles` of `A` when the caller has them already.
fn linf_continuous(sys: &StateSpace, poles_known: Option<Vec<Complex64>>) -> Result<PeakGain> {
    let (n, m, p) = (sys.order(), sys.inputs(), sys.outputs());
    let sd = singular_values(sys.d().as_ref())?.first().copied().unwrap_or(0.0);
    if n == 0 || m == 0 || p == 0 {
        return Ok(PeakGain {
            norm: sd,
            peak_rad_s: f64::INFINITY,
            hamiltonian_checks: 0,
        });
    }
    let pl = match poles_known {
        Some(p) => p,
        None => poles(sys)?,
    };
    // On the axis: a real part at the rounding level of the eigenvalue computation, 1e-12
    // relative to the pole plus 10 eps ||A_bal|| with A_bal the dgebal-balanced A (what the
    // eigenvalue routine sees). A fixed 1e-12 ||A|| flagged a pole at -1.26 of an AMB closed
    // loop (||A|| ~ 1e15 unbalanced, anti-alias filters at 3e4 rad/s) as on the axis.
    let dbal = crate::lapack::balance_scaling(sys.a().as_ref())?;
    let a = faer::Mat::from_fn(n, n, |i, j| sys.a()[(i, j)] * dbal[j] / dbal[i]);
    let anorm = norm_fro(a.as_ref()).max(1.0);
    let axis_tol = |z: &Complex64| 1e-12 * z.norm() + 10.0 * f64::EPSILON * anorm;
    if let Some(z) = pl.iter().find(|z| z.re.abs() <= axis_tol(z)) {
        return Err(LtiError::invalid(
            "system for the L-infinity norm",
            format!(
                "pole {:.4e}{:+.4e}i on the imaginary axis (|Re| <= {:.1e}, the rounding level of the poles)",
                z.re,
                z.im,
                axis_tol(z)
            ),
            "no poles on the imaginary axis",
        ));
    }
    let mut ev = FrequencyEvaluator::new(sys)?;
    let (mut glb, mut wpk) = initial_lower_bound(&mut ev, &pl, sd)?;
    if glb == 0.0 {
        return Ok(PeakGain {
            norm: 0.0,
            peak_rad_s: 0.0,
            hamiltonian_checks: 0,
        });
    }
    // The Hamiltonian of the dgebal-balanced realisation `(D^-1 A D, D^-1 B, C D)`: a
    // symplectic similarity `diag(D^-1, D)` of the unbalanced one, same eigenvalues, and the
    // square-reduced method's `eps ||H||^2` error is taken on the balanced norm.
    let b = faer::Mat::from_fn(n, m, |i, j| sys.b()[(i, j)] / dbal[i]);
    let c = faer::Mat::from_fn(p, n, |i, j| sys.c()[(i, j)] * dbal[j]);
    let d = sys.d();
    let mut square_reduced = SquareReduced::new(n);
    for iter in 0..60 {
        let g = (1.0 + 2.0 * HINF_TOL) * glb;
        let r = eye(m) * Scale(g * g) - d.transpose() * d;
        let s = eye(p) * Scale(g * g) - d * d.transpose();
        let rinv_bt = solve("gamma^2 I - D^T D", r.as_ref(), b.transpose())?;
        let rinv_dt_c = solve("gamma^2 I - D^T D", r.as_ref(), (d.transpose() * &c).as_ref())?;
        let sinv_c = solve("gamma^2 I - D D^T", s.as_ref(), c.as_ref())?;
        let ae = &a + &b * &rinv_dt_c;
        // The off-diagonal blocks are symmetric to rounding as formed; the square-reduced
        // method relies on exact symmetry.
        let h12 = symmetrize((&b * &rinv_bt).as_ref()) * Scale(g);
        let h21 = symmetrize((c.transpose() * &sinv_c).as_ref()) * Scale(-g);
        let hn =
            (2.0 * norm_fro(ae.as_ref()).powi(2) + norm_fro(h12.as_ref()).powi(2) + norm_fro(h21.as_ref()).powi(2))
                .sqrt();
        // Crossings `jw` are `mu = -w^2` of `H^2` (Van Loan 1984). A real negative `mu` is on
        // the axis exactly (the structure keeps it real); a complex pair counts as a
        // candidate when its imaginary part is within the axis test of the general solver
        // this replaced (`|Re lambda| <= 1e-8 |lambda| + 1e-13 ||H||`, squared:
        // `|Im mu| = 2 |Re lambda| |Im lambda|`) or within the method's own rounding,
        // `100 eps ||H||^2`; real `mu` up to that rounding above zero count as `w = 0`. A
        // candidate that is not a crossing costs one frequency evaluation, never the
        // result: the midpoint test below decides.
        let mu_tol = 100.0 * f64::EPSILON * hn * hn;
        let mut ws: Vec<f64> = square_reduced
            .squared_eigenvalues(ae.as_ref(), h12.as_ref(), h21.as_ref())?
            .into_iter()
            .filter(|z| z.im >= 0.0 && z.re <= mu_tol)
            .filter(|z| z.im == 0.0 || z.im <= 2e-8 * z.norm() + 2e-13 * hn * z.norm().sqrt() + mu_tol)
            .map(|z| z.sqrt().im.abs())
            .collect();
        ws.sort_by(f64::total_cmp);
        if ws.is_empty() {
            return Ok(PeakGain {
                norm: glb,
                peak_rad_s: wpk,
                hamiltonian_checks: iter + 1,
            });
        }
        // Candidate peaks at interval midpoints (geometric, as in Boyd-Balakrishnan, which
        // is safer on log-spread frequencies), plus the crossings themselves when single.
        let mut mids: Vec<f64> = ws.windows(2).map(|w| (w[0] * w[1]).sqrt()).collect();
        if ws.len() == 1 {
            mids.push(ws[0]);
        }
        let prev = glb;
        for w in mids {
            let sv = ev.sigma_max(w)?;
            if sv > glb {
                glb = sv;
                wpk = w;
            }
        }
        if glb <= prev * (1.0 + HINF_TOL) {
            // No progress: the crossings were numerical artefacts of a flat peak.
            return Ok(PeakGain {
                norm: glb,
                peak_rad_s: wpk,
                hamiltonian_checks: iter + 1,
            });
        }
    }
    Err(LtiError::NoConvergence {
        what: "Bruinsma-Steinbuch H-infinity iteration".into(),
        iterations: 60,
    })
}

/// Starting lower bound of the iteration: `sigma_max(D)`, the DC gain, the natural frequency
/// of every resonant pole (damping ratio below 1/sqrt(2); B&S use the most lightly damped
/// pole only), and a 20-point log grid over the pole frequencies whose two best local maxima
/// are refined by parabolic interpolation in log w. A start this close to the peak usually
/// leaves the Hamiltonian test a single check; the iteration after it is unchanged, so a
/// missed peak costs only time, never correctness. The counts are a cost balance measured
/// on the benchmark's problems (n = 20, 4 x 4): one frequency evaluation is 5 us, one
/// Hamiltonian check about 120 us; a 40-point grid with every pole's frequency spent 53
/// evaluations where 33 kept the single check (`cargo bench -p lti -- hinf_norm`).
fn initial_lower_bound(ev: &mut FrequencyEvaluator, pl: &[num_complex::Complex64], sd: f64) -> Result<(f64, f64)> {
    let (mut glb, mut wpk) = (sd, f64::INFINITY);
    let consider = |w: f64, ev: &mut FrequencyEvaluator, glb: &mut f64, wpk: &mut f64| -> Result<f64> {
        let s = ev.sigma_max(w)?;
        if s > *glb {
            *glb = s;
            *wpk = w;
        }
        Ok(s)
    };
    consider(0.0, ev, &mut glb, &mut wpk)?;
    let mags: Vec<f64> = pl
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| z.norm())
        .filter(|&w| w > 0.0)
        .collect();
    let (lo, hi) = mags
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
    if hi > 0.0 {
        let (l0, l1) = ((lo / 10.0).ln(), (hi * 10.0).ln());
        let npts = 20;
        // The log grid and, merged into it, the natural frequencies of the resonant poles
        // (damping ratio below 1/sqrt(2); a section damped more has no peak of its own and
        // the grid covers its broad hump). Merged, a resonance's evaluation is bracketed by
        // its grid neighbours and refined like any local maximum: a narrow peak beside a
        // pole frequency is found here, not by a second Hamiltonian check.
        let mut grid: Vec<f64> = (0..npts)
            .map(|k| l0 + (l1 - l0) * k as f64 / (npts - 1) as f64)
            .chain(
                pl.iter()
                    .filter(|z| z.im >= 0.0 && z.norm() > 0.0 && -z.re < std::f64::consts::FRAC_1_SQRT_2 * z.norm())
                    .map(|z| z.norm().ln()),
            )
            .collect();
        grid.sort_by(f64::total_cmp);
        grid.dedup();
        let npts = grid.len();
        let mut vals = Vec::with_capacity(npts);
        for &g in &grid {
            vals.push(consider(g.exp(), ev, &mut glb, &mut wpk)?);
        }
        let mut idx: Vec<usize> = (1..npts - 1)
            .filter(|&k| vals[k] >= vals[k - 1] && vals[k] >= vals[k + 1])
            .collect();
        idx.sort_by(|&a, &b| vals[b].total_cmp(&vals[a]));
        for &k in idx.iter().take(2) {
            // Successive parabolic interpolation in log w on a bracketing triple (Brent 1973,
            // ch. 5, without the golden fallback: the triple always brackets a maximum).
            let mut t = [
                (grid[k - 1], vals[k - 1]),
                (grid[k], vals[k]),
                (grid[k + 1], vals[k + 1]),
            ];
            for _ in 0..30 {
                let [(a, fa), (b, fb), (c, fc)] = t;
                let den = (b - a) * (fb - fc) - (b - c) * (fb - fa);
                let num = (b - a).powi(2) * (fb - fc) - (b - c).powi(2) * (fb - fa);
                if den == 0.0 {
                    break;
                }
                let mut x = b - 0.5 * num / den;
                if !(x > a && x < c) || (x - b).abs() < 1e-12 * (c - a).abs().max(1e-300) {
                    // Degenerate step: bisect the larger side instead.
                    x = if c - b > b - a {
                        b + 0.381966 * (c - b)
                    } else {
                        b - 0.381966 * (b - a)
                    };
                }
                let fx = consider(x.exp(), ev, &mut glb, &mut wpk)?;
                t = if fx >= fb {
                    if x > b {
                        [(b, fb), (x, fx), (c, fc)]
                    } else {
                        [(a, fa), (x, fx), (b, fb)]
                    }
                } else if x > b {
                    [(a, fa), (b, fb), (x, fx)]
                } else {
                    [(x, fx), (b, fb), (c, fc)]
                };
                // Converged when the bracket is tiny or a step that became the new middle
                // moved the peak value by almost nothing (a quadratic peak: a 1e-13 relative
                // change means the argument is within ~3e-7). A step that only shrank the
                // bracket (fx < fb) says nothing about convergence: stopping there left the
                // start on a pole's frequency beside a narrow peak, and a second Hamiltonian
                // check to find it.
                if (t[2].0 - t[0].0) < 1e-9 || (fx >= fb && fx - fb <= 1e-13 * fb) {
                    break;
                }
            }
        }
    }
    Ok((glb, wpk))
}

/// H2 norm of a stable system (`D` must be zero in continuous time).
pub fn h2_norm(sys: &StateSpace) -> Result<f64> {
    require_stable(sys, "H2 norm")?;
    let bbt = sys.b() * sys.b().transpose();
    match sys.domain() {
        TimeDomain::Continuous => {
            if sys.d().norm_max() != 0.0 {
                return Err(LtiError::invalid(
                    "D for the continuous H2 norm",
                    "nonzero",
                    "D = 0 (otherwise the H2 norm is infinite)",
                ));
            }
            let pg = lyap(sys.a().as_ref(), bbt.as_ref())?;
            let t = (sys.c() * &pg.x * sys.c().transpose()).diagonal().column_vector().sum();
            Ok(t.max(0.0).sqrt())
        }
        TimeDomain::Discrete(_) => {
            let pg = dlyap(sys.a().as_ref(), bbt.as_ref())?;
            let t = (sys.c() * &pg.x * sys.c().transpose() + sys.d() * sys.d().transpose())
                .diagonal()
                .column_vector()
                .sum();
            Ok(t.max(0.0).sqrt())
        }
    }
}
