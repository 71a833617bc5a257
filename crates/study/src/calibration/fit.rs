//! The calibration fit: Nelder-Mead on the rig's exact linearisation (Nelder & Mead,
//! "A simplex method for function minimization", Computer Journal 7, 1965; the adaptive
//! coefficients of Gao & Han, Comput. Optim. Appl. 51, 2012), from the config's parameters.

use super::targets::{rig_checks, rig_values, signature_checks, Check, SEED_BENDING_RAD_S, SEED_SYSID_ACTUATOR_HZ};
use super::Parameters;
use crate::config::RigConfig;
use crate::error::Result;
use std::f64::consts::PI;

/// Parameters as a vector for the search: `[g, za, zb, dj, z1, d1, z2, d2, log10 kc]`.
fn to_vec(p: &Parameters) -> Vec<f64> {
    vec![
        p.air_gap_factor,
        p.actuator_a_m,
        p.actuator_b_m,
        p.journal_od_m,
        p.disk1.0,
        p.disk1.1,
        p.disk2.0,
        p.disk2.1,
        p.coupling_n_per_m.log10(),
    ]
}

fn from_vec(x: &[f64], damping: f64) -> Parameters {
    Parameters {
        air_gap_factor: x[0],
        actuator_a_m: x[1],
        actuator_b_m: x[2],
        journal_od_m: x[3],
        disk1: (x[4], x[5]),
        disk2: (x[6], x[7]),
        coupling_n_per_m: 10f64.powf(x[8]),
        bending_damping: damping,
    }
}

/// The fit's cost of a config: squared relative errors to the centres of the targets (the
/// lowest unstable pole at 52.8 Hz, the highest at 340 rad/s, the bending pair at 670
/// rad/s, the impact test, the mass).
fn cost(cfg: &RigConfig) -> f64 {
    let Ok(r) = rig_values(cfg) else { return 1e9 };
    let e = |a: f64, b: f64| (a - b) / b;
    let (Some(lo), Some(hi)) = (r.truth.unstable_rad_s.first(), r.truth.unstable_rad_s.last()) else {
        return 1e9;
    };
    let bend = r.truth.bending().map_or(0.0, |p| p.magnitude_rad_s);
    let ff = |k: usize| r.free_free_hz.get(k).copied().unwrap_or(0.0);
    let terms = [
        e(*lo, 2.0 * PI * SEED_SYSID_ACTUATOR_HZ),
        e(*hi, 345.0),
        e(bend, SEED_BENDING_RAD_S),
        e(ff(0), 107.5),
        0.5 * e(ff(1), 293.0),
        0.3 * e(ff(2), 527.5),
        0.5 * e(r.mass_kg, 1.54),
    ];
    terms.iter().map(|t| t * t).sum()
}

/// The result of a fit.
#[derive(Debug, Clone)]
pub struct Fit {
    /// The parameters found.
    pub parameters: Parameters,
    /// The calibrated config.
    pub config: RigConfig,
    /// Its cost.
    pub cost: f64,
    /// Targets on the rig's exact linearisation, the impact test and the mass.
    pub checks: Vec<Check>,
    /// Cost evaluations.
    pub evaluations: usize,
}

/// Fits the parameters of `cfg` (Nelder-Mead from its current values, at most `evals` cost
/// evaluations); `progress(evaluations, best cost)` after each iteration.
pub fn fit(cfg: &RigConfig, evals: usize, progress: &dyn Fn(usize, f64)) -> Result<Fit> {
    let start = Parameters::of(cfg)?;
    let damping = start.bending_damping;
    let eval = |x: &[f64]| -> f64 {
        match from_vec(x, damping).apply(cfg) {
            Ok(c) => cost(&c),
            Err(_) => 1e9,
        }
    };
    let x0 = to_vec(&start);
    let n = x0.len();
    let steps = [0.03, 0.01, 0.01, 0.003, 0.01, 0.003, 0.01, 0.003, 0.2];
    let mut simplex: Vec<Vec<f64>> = vec![x0.clone()];
    for (j, s) in steps.iter().enumerate() {
        let mut v = x0.clone();
        v[j] += s;
        simplex.push(v);
    }
    let mut f: Vec<f64> = simplex.iter().map(|x| eval(x)).collect();
    let mut count = f.len();
    // Gao & Han 2012 adaptive coefficients for dimension n.
    let nf = n as f64;
    let (alpha, beta, gamma, delta) = (1.0, 1.0 + 2.0 / nf, 0.75 - 1.0 / (2.0 * nf), 1.0 - 1.0 / nf);
    while count < evals {
        let mut idx: Vec<usize> = (0..=n).collect();
        idx.sort_by(|&a, &b| f[a].total_cmp(&f[b]));
        simplex = idx.iter().map(|&i| simplex[i].clone()).collect();
        f = idx.iter().map(|&i| f[i]).collect();
        progress(count, f[0]);
        if f[n] - f[0] <= 1e-12 * (1.0 + f[0]) {
            break;
        }
        let c: Vec<f64> = (0..n)
            .map(|j| simplex[..n].iter().map(|p| p[j]).sum::<f64>() / nf)
            .collect();
        let at = |t: f64| -> Vec<f64> { (0..n).map(|j| c[j] + t * (simplex[n][j] - c[j])).collect() };
        let xr = at(-alpha);
        let fr = eval(&xr);
        count += 1;
        if fr < f[0] {
            let xe = at(-beta);
            let fe = eval(&xe);
            count += 1;
            (simplex[n], f[n]) = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < f[n - 1] {
            (simplex[n], f[n]) = (xr, fr);
        } else {
            let (xc, fc) = if fr < f[n] { (at(-gamma), 0.0) } else { (at(gamma), 0.0) };
            let fc = if fc == 0.0 { eval(&xc) } else { fc };
            count += 1;
            if fc < f[n].min(fr) {
                (simplex[n], f[n]) = (xc, fc);
            } else {
                for i in 1..=n {
                    simplex[i] = (0..n)
                        .map(|j| simplex[0][j] + delta * (simplex[i][j] - simplex[0][j]))
                        .collect();
                    f[i] = eval(&simplex[i]);
                    count += 1;
                }
            }
        }
    }
    let best = (0..=n).min_by(|&a, &b| f[a].total_cmp(&f[b])).unwrap_or(0);
    let parameters = from_vec(&simplex[best], damping);
    let config = parameters.apply(cfg)?;
    let r = rig_values(&config)?;
    let mut checks = signature_checks("rig (exact linearisation)", &r.truth, false);
    checks.extend(rig_checks(&r));
    Ok(Fit {
        parameters,
        config,
        cost: f[best],
        checks,
        evaluations: count,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::DRAWING;

    /// The reproducible fit: from the drawing (the reconstruction fitted to the analytic
    /// model and the impact test only) to a rig that meets every target. About 3 minutes in
    /// release (`cargo test --release -p study -- --ignored fit_from_the_drawing`).
    #[test]
    #[ignore]
    fn fit_from_the_drawing_meets_every_target() {
        let drawing = DRAWING.apply(&RigConfig::load(None).unwrap()).unwrap();
        let f = fit(&drawing, 3000, &|_, _| {}).unwrap();
        let missed: Vec<&Check> = f.checks.iter().filter(|c| !c.pass()).collect();
        assert!(missed.is_empty(), "calibration from the drawing missed: {missed:#?}");
    }
}
