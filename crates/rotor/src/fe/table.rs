//! Bearing and seal coefficients that depend on the rotor speed: tables over speed (rad/s),
//! interpolated as ROSS 2.3 does (`BearingElement._process_coefficient`): a constant for one
//! value, the straight line through two points, the parabola through three, and for four or
//! more scipy's `UnivariateSpline` with its default smoothing `s = m` (FITPACK's smoothing
//! cubic spline, [`super::smoothing`]), which passes within about 1 N/m (N s/m) of each
//! table point and chooses its own knots.
//!
//! Outside a table's range the speed is clamped to the range by default (a cubic extrapolated
//! hundreds of rad/s beyond its data can change sign); [`TableRange::Extrapolate`] continues
//! the end pieces as ROSS does, and [`TableRange::Refuse`] makes it an error naming the
//! bearing.

use crate::error::{Result, RotorError};
use serde::{Deserialize, Serialize};

/// What a speed outside a coefficient table's range does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TableRange {
    /// The coefficient at the nearest end of the table.
    #[default]
    Clamp,
    /// The end polynomial pieces continued (ROSS's behaviour).
    Extrapolate,
    /// An error naming the bearing and its range.
    Refuse,
}

/// One coefficient over speed.
#[derive(Debug, Clone, PartialEq)]
pub enum Coefficient {
    /// The same at every speed.
    Constant(f64),
    /// FITPACK's smoothing spline through four or more points.
    Spline {
        /// Speeds (rad/s), strictly increasing.
        x: Vec<f64>,
        /// The spline.
        spline: super::smoothing::CubicSpline,
    },
    /// Piecewise polynomial through two or three points `(x, y)`: `pieces[i]` are the
    /// coefficients of `y(x) = p0 + p1 t + p2 t^2 + p3 t^3`, `t = x - x[i]`, on
    /// `[x[i], x[i + 1]]`.
    Table {
        /// Speeds (rad/s), strictly increasing.
        x: Vec<f64>,
        /// Values at the speeds.
        y: Vec<f64>,
        /// Polynomial pieces.
        pieces: Vec<[f64; 4]>,
    },
}

impl Coefficient {
    /// `y` over `x` (same lengths; `x` strictly increasing and finite, `y` finite); one
    /// point is a constant. `what` names the coefficient in errors.
    pub fn table(what: &str, x: &[f64], y: &[f64]) -> Result<Self> {
        let bad = |reason: String| {
            Err(RotorError::InvalidParameter {
                field: what.to_string(),
                value: format!("{} values over {} speeds", y.len(), x.len()),
                allowed: reason,
            })
        };
        if y.iter().any(|v| !v.is_finite()) || x.iter().any(|v| !v.is_finite()) {
            return bad("finite numbers".into());
        }
        if y.len() == 1 {
            return Ok(Coefficient::Constant(y[0]));
        }
        if x.len() != y.len() || y.is_empty() {
            return bad("one value per table speed (frequency)".into());
        }
        if let Some(i) = (1..x.len()).find(|&i| x[i] <= x[i - 1]) {
            return bad(format!(
                "speeds strictly increasing (entry {i}: {} after {})",
                x[i],
                x[i - 1]
            ));
        }
        let pieces = match x.len() {
            2 => vec![[y[0], (y[1] - y[0]) / (x[1] - x[0]), 0.0, 0.0]],
            3 => parabola(x, y),
            m => {
                return Ok(Coefficient::Spline {
                    x: x.to_vec(),
                    // scipy's default smoothing factor for unit weights: s = m.
                    spline: super::smoothing::smoothing_spline(x, y, m as f64)?,
                });
            }
        };
        Ok(Coefficient::Table {
            x: x.to_vec(),
            y: y.to_vec(),
            pieces,
        })
    }

    /// The range of a table (`None` for a constant).
    pub fn range(&self) -> Option<(f64, f64)> {
        match self {
            Coefficient::Constant(_) => None,
            Coefficient::Table { x, .. } | Coefficient::Spline { x, .. } => Some((x[0], x[x.len() - 1])),
        }
    }

    /// The value at `w` (rad/s) with `w` already inside the range or to be extrapolated.
    pub fn at(&self, w: f64) -> f64 {
        match self {
            Coefficient::Constant(v) => *v,
            Coefficient::Spline { spline, .. } => spline.at(w),
            Coefficient::Table { x, pieces, .. } => {
                let i = x.partition_point(|&xi| xi <= w).clamp(1, x.len() - 1) - 1;
                let p = &pieces[i.min(pieces.len() - 1)];
                let t = w - x[i];
                p[0] + t * (p[1] + t * (p[2] + t * p[3]))
            }
        }
    }
}

/// The parabola through three points, as one piece per interval.
fn parabola(x: &[f64], y: &[f64]) -> Vec<[f64; 4]> {
    // Newton form: y0 + d1 (x - x0) + d2 (x - x0)(x - x1).
    let d01 = (y[1] - y[0]) / (x[1] - x[0]);
    let d12 = (y[2] - y[1]) / (x[2] - x[1]);
    let d2 = (d12 - d01) / (x[2] - x[0]);
    let piece = |x0: f64| {
        // Re-expand about x0: y(x0 + t) = y(x0) + y'(x0) t + d2 t^2.
        let v = y[0] + d01 * (x0 - x[0]) + d2 * (x0 - x[0]) * (x0 - x[1]);
        let s = d01 + d2 * (2.0 * x0 - x[0] - x[1]);
        [v, s, d2, 0.0]
    };
    vec![piece(x[0]), piece(x[1])]
}

/// A bearing (or seal) whose coefficients depend on speed: `f = -K q - C q' - M q''` on the
/// node's `(x, y)`; each matrix is `[xx, xy, yx, yy]`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedBearing {
    /// Name (for errors).
    pub name: String,
    /// Node index.
    pub node: usize,
    /// Stiffness `[kxx, kxy, kyx, kyy]` (N/m).
    pub k: [Coefficient; 4],
    /// Damping `[cxx, cxy, cyx, cyy]` (N s/m).
    pub c: [Coefficient; 4],
    /// Mass `[mxx, mxy, myx, myy]` (kg).
    pub m: [Coefficient; 4],
}

/// Coefficient matrices `[xx, xy, yx, yy]` at one speed.
pub type Coefficients = [f64; 4];

impl SpeedBearing {
    /// The range every table of the bearing covers (`None` when all are constant).
    pub fn range(&self) -> Option<(f64, f64)> {
        self.k
            .iter()
            .chain(&self.c)
            .chain(&self.m)
            .filter_map(Coefficient::range)
            .reduce(|a, b| (a.0.max(b.0), a.1.min(b.1)))
    }

    /// `(K, C, M)` at `omega` (rad/s) under `policy`.
    pub fn at(&self, omega: f64, policy: TableRange) -> Result<(Coefficients, Coefficients, Coefficients)> {
        let w = match (self.range(), policy) {
            (Some((lo, hi)), TableRange::Clamp) => omega.clamp(lo, hi),
            (Some((lo, hi)), TableRange::Refuse) if !(lo..=hi).contains(&omega) => {
                return Err(RotorError::InvalidParameter {
                    field: format!("speed for bearing \"{}\"", self.name),
                    value: format!("{omega} rad/s"),
                    allowed: format!("its coefficient tables' range {lo}..={hi} rad/s (or clamp / extrapolate)"),
                });
            }
            _ => omega,
        };
        let ev = |c: &[Coefficient; 4]| [c[0].at(w), c[1].at(w), c[2].at(w), c[3].at(w)];
        Ok((ev(&self.k), ev(&self.c), ev(&self.m)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_reproduce_the_polynomials_they_can_hold() {
        // A cubic through 6 points: the not-a-knot spline is the cubic itself.
        let f = |x: f64| 2.0 - 0.5 * x + 0.03 * x * x - 1e-3 * x * x * x;
        let x = [0.0, 1.5, 2.0, 4.0, 7.0, 9.0];
        let y: Vec<f64> = x.iter().map(|&v| f(v)).collect();
        let c = Coefficient::table("k", &x, &y).unwrap();
        for w in [-2.0, 0.3, 1.7, 5.5, 8.9, 12.0] {
            assert!((c.at(w) - f(w)).abs() <= 1e-12 * f(w).abs().max(1.0), "cubic at {w}");
        }
        // Three points: the parabola; two: the line; one: a constant.
        let p = |x: f64| 1.0 + x - 0.25 * x * x;
        let c = Coefficient::table("k", &[1.0, 2.0, 4.0], &[p(1.0), p(2.0), p(4.0)]).unwrap();
        for w in [0.0, 1.5, 3.0, 5.0] {
            assert!((c.at(w) - p(w)).abs() < 1e-12, "parabola at {w}");
        }
        let c = Coefficient::table("k", &[1.0, 3.0], &[2.0, 6.0]).unwrap();
        assert!((c.at(2.0) - 4.0).abs() < 1e-12 && (c.at(5.0) - 10.0).abs() < 1e-12);
        assert_eq!(
            Coefficient::table("k", &[], &[7.0]).unwrap(),
            Coefficient::Constant(7.0)
        );
    }

    #[test]
    fn bad_tables_and_out_of_range_speeds_are_errors_or_clamped_as_asked() {
        let e = Coefficient::table("\"Seal 1\".kxx", &[1.0, 3.0, 2.0], &[1.0, 2.0, 3.0]).unwrap_err();
        assert!(
            e.to_string().contains("Seal 1") && e.to_string().contains("increasing"),
            "{e}"
        );
        let e = Coefficient::table("kxx", &[1.0, 2.0], &[1.0, 2.0, 3.0]).unwrap_err();
        assert!(e.to_string().contains("one value per"), "{e}");
        let line = || Coefficient::table("k", &[10.0, 20.0], &[1.0, 2.0]).unwrap();
        let zero = || Coefficient::Constant(0.0);
        let b = SpeedBearing {
            name: "B".into(),
            node: 0,
            k: [line(), zero(), zero(), line()],
            c: [zero(), zero(), zero(), zero()],
            m: [zero(), zero(), zero(), zero()],
        };
        assert_eq!(b.at(0.0, TableRange::Clamp).unwrap().0[0], 1.0);
        assert!((b.at(0.0, TableRange::Extrapolate).unwrap().0[0] - 0.0).abs() < 1e-12);
        let e = b.at(30.0, TableRange::Refuse).unwrap_err().to_string();
        assert!(e.contains("\"B\"") && e.contains("10..=20"), "{e}");
        assert_eq!(b.at(15.0, TableRange::Refuse).unwrap().0[3], 1.5);
    }
}
