//! The analytic rigid-rotor model (seed Sec. 2.1, Eq. 2.1-2.4): its eigenvalues at the
//! seed's 6.0 krpm against the printed Eq. (2.4), and its poles over speed.

use crate::context::Study;
use crate::error::Result;
use lti::{Complex64, StateSpace};
use rotor::{rpm_to_rad_s, AnalyticModel};

/// The seed's rounded eigenvalues, Eq. (2.4), at Omega = 627 rad/s.
pub const SEED_EQ_2_4: [(f64, f64); 8] = [
    (-471.0, -3.6),
    (-471.0, 3.6),
    (-351.0, -0.006),
    (-351.0, 0.006),
    (351.0, -0.006),
    (351.0, 0.006),
    (471.0, -3.6),
    (471.0, 3.6),
];
/// The seed's value of "6.0 krpm" in rad/s (Sec. 2.1).
pub const SEED_OMEGA: f64 = 627.0;
/// Speeds of the poles-versus-speed table (0 to the top speed).
pub const POLE_SPEEDS: usize = 41;

/// One eigenvalue against the seed's printed one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EigenvalueRow {
    /// amb's eigenvalue.
    pub amb: Complex64,
    /// The seed's (re, im).
    pub seed: (f64, f64),
    /// `|Re amb - Re seed| / |Re seed|`.
    pub relative_real_error: f64,
}

/// The analytic model's results.
#[derive(Debug, Clone)]
pub struct AnalyticStudy {
    /// Eigenvalues at [`SEED_OMEGA`] against Eq. (2.4), in the same order.
    pub eigenvalues: Vec<EigenvalueRow>,
    /// Largest relative real-part deviation.
    pub worst_real_error: f64,
    /// The model at [`SEED_OMEGA`] (compare Eq. 2.3).
    pub at_seed_speed: StateSpace,
    /// The model at the design speed.
    pub at_design_speed: StateSpace,
    /// Speeds (rpm) and the sorted poles at each.
    pub poles_vs_speed: Vec<(f64, Vec<Complex64>)>,
}

/// Poles sorted by real then imaginary part.
pub fn sorted_poles(model: &AnalyticModel, w: f64) -> Result<Vec<Complex64>> {
    let mut p = lti::analysis::poles(&model.state_space(w)?)?;
    p.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Ok(p)
}

/// Runs the analytic study.
pub fn run(study: &Study) -> Result<AnalyticStudy> {
    let cfg = study.config();
    let model = AnalyticModel::new(&cfg.analytic)?;
    let p = sorted_poles(&model, SEED_OMEGA)?;
    let eigenvalues: Vec<EigenvalueRow> = p
        .iter()
        .zip(SEED_EQ_2_4)
        .map(|(z, (sr, si))| EigenvalueRow {
            amb: *z,
            seed: (sr, si),
            relative_real_error: (z.re - sr).abs() / sr.abs(),
        })
        .collect();
    let worst_real_error = eigenvalues.iter().map(|r| r.relative_real_error).fold(0.0, f64::max);
    let poles_vs_speed = (0..POLE_SPEEDS)
        .map(|k| cfg.rig.max_speed_rpm * k as f64 / (POLE_SPEEDS - 1) as f64)
        .map(|rpm| Ok((rpm, sorted_poles(&model, rpm_to_rad_s(rpm))?)))
        .collect::<Result<_>>()?;
    Ok(AnalyticStudy {
        eigenvalues,
        worst_real_error,
        at_seed_speed: model.state_space(SEED_OMEGA)?,
        at_design_speed: model.state_space(cfg.design_speed_rad_s())?,
        poles_vs_speed,
    })
}

/// The analytic model at `rpm` with its sorted eigenvalues (`amb model analytic`).
pub fn model_at(study: &Study, rpm: f64) -> Result<(StateSpace, Vec<Complex64>)> {
    let cfg = study.config();
    cfg.check_speed("speed_rpm", rpm)?;
    let model = AnalyticModel::new(&cfg.analytic)?;
    Ok((
        model.state_space(rpm_to_rad_s(rpm))?,
        sorted_poles(&model, rpm_to_rad_s(rpm))?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::RigConfig;

    #[test]
    fn real_parts_match_the_seed_to_two_percent() {
        let s = run(&Study::new(RigConfig::load(None).unwrap())).unwrap();
        assert_eq!(s.eigenvalues.len(), 8);
        assert!(
            s.worst_real_error < 0.02,
            "seed Eq. (2.4): worst {}",
            s.worst_real_error
        );
        assert_eq!(s.poles_vs_speed.len(), POLE_SPEEDS);
        // Gyroscopics split the pairs with speed; at standstill the imaginary parts vanish.
        assert!(s.poles_vs_speed[0]
            .1
            .iter()
            .all(|z| z.im.abs() < 1e-6 * z.norm().max(1.0)));
    }
}
