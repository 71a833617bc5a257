//! The gamma iteration of the Riccati method and the certified central controller.
//!
//! Gamma iteration (bisection in log gamma, as in ZDG 1996 Sec. 16.9, with a bracket that is
//! sound at both ends): the lower end is the `D11` bound (condition i of ZDG Thm 17.1), or,
//! when that is zero, found by decades below the upper end; the upper end is the closed-loop
//! norm achieved by the H2 (LQG) controller, a gamma some controller provably reaches. Each
//! step solves the two Riccati equations at the geometric midpoint. The controller is then
//! built at `gamma_opt (1 + suboptimality)` (default 1 %), where `Z = (I - gamma^-2 Y X)^-1`
//! is well conditioned, and certified on the original plant.

use super::{central_controller, d11_bound, h2_controller, test_gamma, GammaTest, RiccatiPair};
use crate::certificate::certify;
use crate::error::{Result, SynthesisError};
use crate::normalize::{normalize, Normalized};
use crate::options::{HinfOptions, HinfSynthesis, Method, CERTIFICATE_RETRIES};
use crate::plant::GeneralizedPlant;
use lti::connect::{feedback, FeedbackSign};
use lti::norms::hinf_norm;
use lti::StateSpace;

/// A bracket `[lower, upper]` of the optimal gamma with the feasible pair at `upper`.
struct Bracket {
    lower: f64,
    upper: f64,
    at_upper: Option<RiccatiPair>,
    tests: usize,
}

fn bisect(nz: &Normalized, tol: f64) -> Result<Bracket> {
    let b = &nz.blocks;
    let d11 = d11_bound(b)?;
    let mut tests = 0;
    // Upper end: the closed-loop norm of the H2 controller (any stabilising controller
    // bounds the optimum from above).
    // If the H2 design fails numerically (it needs the same assumptions, already checked),
    // start from max(10 D11 bound, 1) and double.
    let h2_bound = h2_controller(b).and_then(|k2| {
        let cl2 = lti::connect::lft_lower(&normalized_system(nz)?, &k2)?;
        Ok(hinf_norm(&cl2)?.norm)
    });
    let mut upper = match h2_bound {
        Ok(g) => g.max(d11) * (1.0 + 1e-6) + f64::MIN_POSITIVE,
        Err(_) => (10.0 * d11).max(1.0),
    };
    let mut at_upper = None;
    for _ in 0..60 {
        tests += 1;
        let (t, pair) = test_gamma(b, upper, d11)?;
        if t == GammaTest::Feasible {
            at_upper = pair;
            break;
        }
        upper *= 2.0;
    }
    if at_upper.is_none() {
        return Err(SynthesisError::InfeasibleGamma {
            requested: upper,
            lower: 0.0,
            upper: f64::INFINITY,
        });
    }
    let mut lower = d11;
    if lower == 0.0 {
        // Decades below the upper end until a test fails.
        let mut g = upper / 10.0;
        loop {
            tests += 1;
            let (t, pair) = test_gamma(b, g, d11)?;
            if t != GammaTest::Feasible || g < 1e-12 * upper {
                lower = if t == GammaTest::Feasible { 0.0 } else { g };
                if t == GammaTest::Feasible {
                    upper = g;
                    at_upper = pair;
                }
                break;
            }
            upper = g;
            at_upper = pair;
            g /= 10.0;
        }
    }
    // Safeguarded regula falsi (Illinois variant, Dowell & Jarratt 1971) on the coupling
    // condition f(gamma) = rho(X Y) / gamma^2 - 1, which is smooth near the optimum when (iv)
    // is the active condition (the usual case: p1, mixed sensitivity); geometric bisection
    // whenever an end failed on (i)-(iii) and so has no value of f.
    let mut f_hi = at_upper.as_ref().map(|p| p.coupling - 1.0);
    let mut f_lo: Option<f64> = None;
    let mut side = 0i8;
    while upper > lower * (1.0 + tol) && lower > 0.0 {
        let geo = (upper * lower).sqrt();
        let mid = match (f_lo, f_hi) {
            (Some(fl), Some(fh)) if fl > 0.0 && fh < 0.0 => {
                let g = (lower * fh - upper * fl) / (fh - fl);
                // Keep the step inside the bracket by a quarter of the tolerance.
                let margin = 0.25 * tol * lower;
                g.clamp(lower + margin, upper - margin)
            }
            _ => geo,
        };
        tests += 1;
        let (t, pair) = test_gamma(b, mid, d11)?;
        match (t, pair) {
            (GammaTest::Feasible, Some(p)) => {
                upper = mid;
                f_hi = Some(p.coupling - 1.0);
                at_upper = Some(p);
                if side == 1 {
                    f_lo = f_lo.map(|v| 0.5 * v);
                }
                side = 1;
            }
            (GammaTest::Coupling(r), _) => {
                lower = mid;
                f_lo = Some(r - 1.0);
                if side == -1 {
                    f_hi = f_hi.map(|v| 0.5 * v);
                }
                side = -1;
            }
            _ => {
                lower = mid;
                f_lo = None;
                side = 0;
            }
        }
    }
    Ok(Bracket {
        lower,
        upper,
        at_upper,
        tests,
    })
}

/// The normalised plant as one system (for the H2 controller's norm).
fn normalized_system(nz: &Normalized) -> Result<StateSpace> {
    let b = nz.blocks.clone();
    Ok(GeneralizedPlant::from_blocks(b, lti::TimeDomain::Continuous)?
        .system()
        .clone())
}

/// Undoes the normalisation: the loop shift for `D22` (`K = K0 (I + D22 K0)^-1`, `K0` with
/// `D22` in negative feedback) and the control / measurement scalings.
fn denormalize(nz: &Normalized, k0: &StateSpace) -> Result<StateSpace> {
    let k_shift = if nz.d22.norm_max() == 0.0 {
        k0.clone()
    } else {
        // K = K0 (I + D22 K0)^-1: K0 in the forward path, D22 fed back negatively.
        let d22 = StateSpace::gain(nz.d22.clone(), k0.domain())?;
        feedback(k0, &d22, FeedbackSign::Negative)?
    };
    let (a, b, c, d) = k_shift.into_parts();
    Ok(StateSpace::continuous(
        a,
        &b * &nz.y_map,
        &nz.u_map * &c,
        &nz.u_map * &d * &nz.y_map,
    )?)
}

/// Riccati synthesis: the gamma bracket, then the certified central controller.
pub(crate) fn riccati_synthesis(plant: &GeneralizedPlant, opts: &HinfOptions) -> Result<HinfSynthesis> {
    let nz = normalize(plant)?;
    let d11 = d11_bound(&nz.blocks)?;
    let finish = |design: &RiccatiPair, lower: f64, upper: f64, tests: usize| -> Result<HinfSynthesis> {
        let k0 = central_controller(&nz.blocks, design)?;
        let k = denormalize(&nz, &k0)?;
        let certificate = certify(plant, &k, design.gamma, opts.certificate_tol)?;
        Ok(HinfSynthesis {
            controller: k,
            gamma_opt: upper,
            gamma_lower: lower,
            gamma: design.gamma,
            certificate,
            iterations: tests,
            method: Method::Riccati,
        })
    };
    if let Some(g) = opts.target_gamma {
        let (t, pair) = test_gamma(&nz.blocks, g, d11)?;
        return match pair {
            Some(p) if t == GammaTest::Feasible => finish(&p, 0.0, g, 1),
            _ => {
                let br = bisect(&nz, opts.gamma_tol)?;
                Err(SynthesisError::InfeasibleGamma {
                    requested: g,
                    lower: br.lower,
                    upper: br.upper,
                })
            }
        };
    }
    let br = bisect(&nz, opts.gamma_tol)?;
    let mut tests = br.tests;
    with_certificate_retries(opts.suboptimality, CERTIFICATE_RETRIES, |sub| {
        let pair = if sub == 0.0 {
            br.at_upper.clone().ok_or_else(no_pair)?
        } else {
            tests += 1;
            match test_gamma(&nz.blocks, br.upper * (1.0 + sub), d11)? {
                (GammaTest::Feasible, Some(p)) => p,
                // Feasibility is monotone in gamma; a failure above a feasible gamma is
                // numerical. Fall back to the pair at the bracket's upper end.
                _ => br.at_upper.clone().ok_or_else(no_pair)?,
            }
        };
        finish(&pair, br.lower, br.upper, tests)
    })
}

/// The bracket's feasible end lost its Riccati pair (cannot happen after a successful
/// bisection; reported instead of panicking).
fn no_pair() -> SynthesisError {
    SynthesisError::Solver {
        what: "H-infinity gamma iteration".into(),
        status: "no feasible Riccati pair at the bracket's upper end".into(),
    }
}

/// Runs `attempt(suboptimality)`, and while it fails its certificate redesigns at twice the
/// suboptimality, at most `retries` times (none when the suboptimality is zero). Any other
/// error, or success, ends the loop.
pub(crate) fn with_certificate_retries<T>(
    suboptimality: f64,
    retries: usize,
    mut attempt: impl FnMut(f64) -> Result<T>,
) -> Result<T> {
    let mut sub = suboptimality;
    let mut done = 0;
    loop {
        match attempt(sub) {
            Err(SynthesisError::CertificateFailed { .. }) if sub > 0.0 && done < retries => {
                done += 1;
                sub *= 2.0;
            }
            other => return other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn failed() -> SynthesisError {
        SynthesisError::CertificateFailed {
            reason: "norm 1.01 above gamma 1".into(),
        }
    }

    #[test]
    fn a_missed_certificate_is_redesigned_at_doubled_suboptimality() {
        // Fails twice, then certifies: tried at 1 %, 2 %, 4 %.
        let mut tried = Vec::new();
        let r = with_certificate_retries(0.01, CERTIFICATE_RETRIES, |sub| {
            tried.push(sub);
            if tried.len() < 3 {
                Err(failed())
            } else {
                Ok(sub)
            }
        });
        assert_eq!(r.unwrap(), 0.04);
        assert_eq!(tried, vec![0.01, 0.02, 0.04]);
    }

    #[test]
    fn retries_stop_at_the_limit_and_never_at_zero_suboptimality() {
        let mut calls = 0;
        let r: Result<()> = with_certificate_retries(0.01, 3, |_| {
            calls += 1;
            Err(failed())
        });
        assert!(matches!(r, Err(SynthesisError::CertificateFailed { .. })));
        assert_eq!(calls, 4, "one attempt and three retries");
        let mut calls = 0;
        let r: Result<()> = with_certificate_retries(0.0, 3, |_| {
            calls += 1;
            Err(failed())
        });
        assert!(r.is_err());
        assert_eq!(calls, 1, "at the optimum there is no larger gamma to retry at");
        // Other errors are not retried.
        let mut calls = 0;
        let r: Result<()> = with_certificate_retries(0.01, 3, |_| {
            calls += 1;
            Err(SynthesisError::invalid("x", 1.0, "y"))
        });
        assert!(r.is_err());
        assert_eq!(calls, 1);
    }
}
