//! The reference plant shared by the synthesis tests (each test file includes this module).

use lti::connect::augw;
use lti::weights::tf;
use lti::TimeDomain;
use synthesis::GeneralizedPlant;

/// Skogestad & Postlethwaite, *Multivariable Feedback Control* (2nd ed., 2005), Example 2.11:
/// the mixed-sensitivity S/KS plant (python-control 0.10.2 / slycot SB10AD: gamma 1.365925).
pub fn sp_example_2_11() -> GeneralizedPlant {
    let c = TimeDomain::Continuous;
    // G(s) = 200 / ((10 s + 1)(0.05 s + 1)^2)
    let den = [10.0 * 0.0025, 10.0 * 0.1 + 0.0025, 10.0 + 0.1, 1.0];
    let g = tf(&[200.0], &den, c).unwrap();
    // W_P = (s / M + w_B) / (s + w_B A), M = 1.5, w_B = 10, A = 1e-4; W_u = 1.
    let wp = tf(&[1.0 / 1.5, 10.0], &[1.0, 1e-3], c).unwrap();
    let wu = tf(&[1.0], &[1.0], c).unwrap();
    GeneralizedPlant::new(augw(&g, Some(&wp), Some(&wu), None).unwrap(), 1, 1).unwrap()
}
