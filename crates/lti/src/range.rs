//! The range of numbers amb computes with. Input data (files, flags) are checked against it
//! on load, so that data beyond it get an error saying so rather than a wrong diagnosis from
//! deep inside a computation (a pole at -1e308 reported "on the imaginary axis", an SVD that
//! "failed to converge" on overflowed entries).
//!
//! Why 1e±100: the computations square entries (Hamiltonians, Gramians, `A^T A` in the
//! singular values) and multiply up to three of them (H-infinity norm, Riccati residuals), so
//! magnitudes up to 1e100 keep every intermediate below f64's 1.8e308, and non-zero magnitudes
//! above 1e-100 keep them above its 2.2e-308 (normal) range. Engineering data in SI units lie
//! far inside (AMB stiffnesses ~1e6 N/m, currents ~1 A, sample times ~1e-4 s).

use crate::error::{LtiError, Result};
use faer::MatRef;

/// Largest magnitude accepted in input data.
pub const MAX_MAGNITUDE: f64 = 1e100;
/// Smallest non-zero magnitude accepted in input data.
pub const MIN_MAGNITUDE: f64 = 1e-100;

/// Whether `v` is zero or a finite number with magnitude in
/// [`MIN_MAGNITUDE`, `MAX_MAGNITUDE`].
pub fn representable(v: f64) -> bool {
    v == 0.0 || (v.is_finite() && (MIN_MAGNITUDE..=MAX_MAGNITUDE).contains(&v.abs()))
}

/// Checks one number given as input (`what` names it in the error).
pub fn check_value(what: &str, v: f64) -> Result<()> {
    if representable(v) {
        Ok(())
    } else {
        Err(out_of_range(what.to_string(), v))
    }
}

/// Checks every entry of a matrix given as input; the error names the first bad entry.
pub fn check_entries(what: &str, m: MatRef<'_, f64>) -> Result<()> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let v = m[(i, j)];
            if !representable(v) {
                return Err(out_of_range(format!("{what} entry ({}, {})", i + 1, j + 1), v));
            }
        }
    }
    Ok(())
}

/// Checks a list of numbers given as input (coefficients); the error names the position.
pub fn check_slice(what: &str, v: &[f64]) -> Result<()> {
    match v.iter().position(|x| !representable(*x)) {
        Some(k) => Err(out_of_range(format!("{what}[{k}]"), v[k])),
        None => Ok(()),
    }
}

/// `m` with every non-zero entry below [`MIN_MAGNITUDE`] set to zero: for results amb writes
/// to files, so that they read back through [`check_entries`]. Such an entry is rounding
/// residue whenever the matrix has an entry above `MIN_MAGNITUDE / eps` (about 4.5e-85), as
/// every controller and plant amb computes does (measured: `1e-136` in a gain-scheduled
/// controller whose largest entry is `1e10`).
pub fn flush_below_range(m: &faer::Mat<f64>) -> faer::Mat<f64> {
    faer::Mat::from_fn(m.nrows(), m.ncols(), |i, j| {
        let v = m[(i, j)];
        if v.abs() < MIN_MAGNITUDE {
            0.0
        } else {
            v
        }
    })
}

fn out_of_range(what: String, value: f64) -> LtiError {
    if value.is_finite() {
        LtiError::OutOfRange { what, value }
    } else {
        LtiError::invalid(what, value, "a finite number")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_below_the_range_are_flushed_to_zero_and_the_rest_kept() {
        let m = faer::Mat::from_fn(2, 2, |i, j| [[1e10, 2e-136], [-3e-101, -4.5e-84]][i][j]);
        let f = flush_below_range(&m);
        assert_eq!((f[(0, 0)], f[(0, 1)], f[(1, 0)], f[(1, 1)]), (1e10, 0.0, 0.0, -4.5e-84));
        assert!(check_entries("flushed", f.as_ref()).is_ok());
    }

    #[test]
    fn the_range_takes_zero_and_engineering_magnitudes_and_names_the_entry_beyond() {
        for v in [0.0, -0.0, 1e-100, -1e100, 1e6, -3.5e-4] {
            assert!(representable(v), "{v}");
        }
        for v in [1e-101, -1e101, 1e308, -1e-300, f64::NAN, f64::INFINITY] {
            assert!(!representable(v), "{v}");
        }
        let m = faer::Mat::from_fn(2, 2, |i, j| if (i, j) == (1, 0) { -1e308 } else { 1.0 });
        let e = check_entries("A", m.as_ref()).unwrap_err().to_string();
        assert!(
            e.contains("A entry (2, 1)") && e.contains("-1e308") && e.contains("range"),
            "{e}"
        );
        let e = check_slice("den", &[1.0, 1e-300]).unwrap_err().to_string();
        assert!(e.contains("den[1]") && e.contains("1e-300"), "{e}");
        assert!(check_value("dt", f64::NAN).unwrap_err().to_string().contains("finite"));
    }
}
