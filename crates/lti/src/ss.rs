//! State-space systems `x' = A x + B u, y = C x + D u` in continuous time, or
//! `x[k+1] = A x[k] + B u[k]` in discrete time with a typed sample time.
//!
//! JSON layout (row-major nested lists):
//! `{"a": [[..]], "b": [[..]], "c": [[..]], "d": [[..]], "dt": null | T}`, plus optional
//! `"input_names"`, `"output_names"`, `"state_names"`.

use crate::error::{LtiError, Result};
use crate::matrix::{check_finite, check_shape, check_square, from_rows, to_rows};
use faer::Mat;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Continuous time, or discrete time with sample period `Discrete(ts)` in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeDomain {
    /// `x' = A x + B u`.
    Continuous,
    /// `x[k+1] = A x[k] + B u[k]`, sample time in seconds (> 0).
    Discrete(f64),
}

impl TimeDomain {
    /// Sample time for discrete systems.
    pub fn sample_time(&self) -> Option<f64> {
        match self {
            TimeDomain::Continuous => None,
            TimeDomain::Discrete(t) => Some(*t),
        }
    }
    /// True for continuous time.
    pub fn is_continuous(&self) -> bool {
        matches!(self, TimeDomain::Continuous)
    }
}

impl std::fmt::Display for TimeDomain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TimeDomain::Continuous => write!(f, "continuous"),
            TimeDomain::Discrete(t) => write!(f, "discrete (Ts = {t} s)"),
        }
    }
}

/// Optional signal names of a system.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignalNames {
    /// One name per input, or empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<String>,
    /// One name per output, or empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outputs: Vec<String>,
    /// One name per state, or empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub states: Vec<String>,
}

/// A dimension-checked state-space system.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
    domain: TimeDomain,
    names: SignalNames,
}

impl StateSpace {
    /// Builds a system, checking shapes (`A` n x n, `B` n x m, `C` p x n, `D` p x m),
    /// finiteness, and a positive finite sample time.
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>, domain: TimeDomain) -> Result<Self> {
        check_square("A", a.as_ref())?;
        let n = a.nrows();
        if b.nrows() != n {
            return Err(LtiError::dims("B rows (must equal the order of A)", n, b.nrows()));
        }
        if c.ncols() != n {
            return Err(LtiError::dims("C columns (must equal the order of A)", n, c.ncols()));
        }
        check_shape("D (outputs of C x inputs of B)", d.as_ref(), c.nrows(), b.ncols())?;
        for (name, m) in [("A", &a), ("B", &b), ("C", &c), ("D", &d)] {
            check_finite(name, m.as_ref())?;
        }
        if let TimeDomain::Discrete(t) = domain {
            if !(t.is_finite() && t > 0.0) {
                return Err(LtiError::invalid("sample time dt", t, "a finite number > 0 s"));
            }
        }
        Ok(StateSpace {
            a,
            b,
            c,
            d,
            domain,
            names: SignalNames::default(),
        })
    }

    /// Continuous-time system.
    pub fn continuous(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Result<Self> {
        Self::new(a, b, c, d, TimeDomain::Continuous)
    }

    /// Static gain `y = D u` (no states).
    pub fn gain(d: Mat<f64>, domain: TimeDomain) -> Result<Self> {
        let (p, m) = (d.nrows(), d.ncols());
        Self::new(Mat::zeros(0, 0), Mat::zeros(0, m), Mat::zeros(p, 0), d, domain)
    }

    /// Attaches signal names; each list must be empty or match the dimension.
    pub fn with_names(mut self, names: SignalNames) -> Result<Self> {
        for (what, len, want) in [
            ("input names", names.inputs.len(), self.inputs()),
            ("output names", names.outputs.len(), self.outputs()),
            ("state names", names.states.len(), self.order()),
        ] {
            if len != 0 && len != want {
                return Err(LtiError::dims(what, want, len));
            }
        }
        self.names = names;
        Ok(self)
    }

    /// `A`.
    pub fn a(&self) -> &Mat<f64> {
        &self.a
    }
    /// `B`.
    pub fn b(&self) -> &Mat<f64> {
        &self.b
    }
    /// `C`.
    pub fn c(&self) -> &Mat<f64> {
        &self.c
    }
    /// `D`.
    pub fn d(&self) -> &Mat<f64> {
        &self.d
    }
    /// Time domain.
    pub fn domain(&self) -> TimeDomain {
        self.domain
    }
    /// Signal names.
    pub fn names(&self) -> &SignalNames {
        &self.names
    }
    /// Number of states.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.c.nrows()
    }
    /// Consumes the system into `(A, B, C, D)`.
    pub fn into_parts(self) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
        (self.a, self.b, self.c, self.d)
    }

    /// The system with its output negated, `-G` (`C, D` negated; same states).
    pub fn negated(&self) -> StateSpace {
        StateSpace {
            c: -&self.c,
            d: -&self.d,
            ..self.clone()
        }
    }

    /// Errors unless both systems share a time domain (and sample time).
    pub fn check_same_domain(&self, other: &StateSpace, what: &str) -> Result<()> {
        let same = match (self.domain, other.domain) {
            (TimeDomain::Continuous, TimeDomain::Continuous) => true,
            (TimeDomain::Discrete(a), TimeDomain::Discrete(b)) => (a - b).abs() <= 1e-12 * a.abs().max(b.abs()),
            _ => false,
        };
        if !same {
            return Err(LtiError::SampleTimeMismatch {
                what: what.to_string(),
                left: self.domain.to_string(),
                right: other.domain.to_string(),
            });
        }
        Ok(())
    }

    /// Diagonal state scaling `x = diag(d) z` (powers of two, so exact) that balances the row
    /// and column norms of `[A, B; C, 0]` over the states, as SLICOT `TB01ID` does: Parlett &
    /// Reinsch's iteration (Numer. Math. 13, 1969) restricted to the state indices. Returns the
    /// scaled system and `d`. Transfer function and eigenvalues are unchanged; Riccati and
    /// LMI solvers see entries of comparable size.
    pub fn balance_states(&self) -> Result<(StateSpace, Vec<f64>)> {
        let n = self.order();
        let (mut a, mut b, mut c) = (self.a.clone(), self.b.clone(), self.c.clone());
        let mut d = vec![1.0; n];
        for _sweep in 0..100 {
            let mut changed = false;
            for i in 0..n {
                let mut col = 0.0;
                let mut row = 0.0;
                for j in 0..n {
                    if j != i {
                        col += a[(j, i)].abs();
                        row += a[(i, j)].abs();
                    }
                }
                for j in 0..c.nrows() {
                    col += c[(j, i)].abs();
                }
                for j in 0..b.ncols() {
                    row += b[(i, j)].abs();
                }
                if col == 0.0 || row == 0.0 {
                    continue;
                }
                // f = 2^k closest to sqrt(row / col): column i times f, row i divided by f.
                let k = (0.5 * (row / col).log2()).round();
                if k.abs() < 1.0 {
                    continue;
                }
                let f = 2f64.powi(k as i32);
                // Only accept steps that reduce row + col noticeably (Parlett-Reinsch 0.95 rule).
                if col * f + row / f >= 0.95 * (col + row) {
                    continue;
                }
                changed = true;
                d[i] *= f;
                for j in 0..n {
                    a[(j, i)] *= f;
                    a[(i, j)] /= f;
                }
                for j in 0..c.nrows() {
                    c[(j, i)] *= f;
                }
                for j in 0..b.ncols() {
                    b[(i, j)] /= f;
                }
            }
            if !changed {
                break;
            }
        }
        let mut sys = Self::new(a, b, c, self.d.clone(), self.domain)?;
        sys.names = self.names.clone();
        Ok((sys, d))
    }

    /// State transformation `x = T z`: `(T^-1 A T, T^-1 B, C T, D)`.
    pub fn transform(&self, t: &Mat<f64>) -> Result<StateSpace> {
        check_shape("state transformation T", t.as_ref(), self.order(), self.order())?;
        let ti = crate::matrix::inverse("state transformation T", t.as_ref())?;
        Self::new(
            &ti * &self.a * t,
            &ti * &self.b,
            &self.c * t,
            self.d.clone(),
            self.domain,
        )
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StateSpaceJson {
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    d: Vec<Vec<f64>>,
    dt: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    input_names: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    output_names: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    state_names: Option<Vec<String>>,
}

impl Serialize for StateSpace {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let opt = |v: &Vec<String>| if v.is_empty() { None } else { Some(v.clone()) };
        StateSpaceJson {
            a: to_rows(self.a.as_ref()),
            b: to_rows(self.b.as_ref()),
            c: to_rows(self.c.as_ref()),
            d: to_rows(self.d.as_ref()),
            dt: self.domain.sample_time(),
            input_names: opt(&self.names.inputs),
            output_names: opt(&self.names.outputs),
            state_names: opt(&self.names.states),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for StateSpace {
    fn deserialize<D: Deserializer<'de>>(de: D) -> std::result::Result<Self, D::Error> {
        let j = StateSpaceJson::deserialize(de)?;
        StateSpace::try_from(j).map_err(serde::de::Error::custom)
    }
}

impl TryFrom<StateSpaceJson> for StateSpace {
    type Error = LtiError;
    fn try_from(j: StateSpaceJson) -> Result<Self> {
        let a = from_rows("a", &j.a)?;
        let n = a.nrows();
        let d = from_rows("d", &j.d)?;
        // Empty nested lists lose a dimension; recover it from the other matrices.
        let mut b = from_rows("b", &j.b)?;
        if n == 0 && b.nrows() == 0 {
            b = Mat::zeros(0, d.ncols());
        }
        let mut c = from_rows("c", &j.c)?;
        if n == 0 && c.ncols() == 0 {
            c = Mat::zeros(d.nrows().max(c.nrows()), 0);
        }
        let d = if d.nrows() == 0 && d.ncols() == 0 {
            Mat::zeros(c.nrows(), b.ncols())
        } else {
            d
        };
        let domain = match j.dt {
            None => TimeDomain::Continuous,
            Some(t) => TimeDomain::Discrete(t),
        };
        // A file's data must lie in the range the computations are done in.
        for (name, m) in [("a", &a), ("b", &b), ("c", &c), ("d", &d)] {
            crate::range::check_entries(name, m.as_ref())?;
        }
        if let Some(t) = j.dt {
            crate::range::check_value("dt", t)?;
        }
        StateSpace::new(a, b, c, d, domain)?.with_names(SignalNames {
            inputs: j.input_names.unwrap_or_default(),
            outputs: j.output_names.unwrap_or_default(),
            states: j.state_names.unwrap_or_default(),
        })
    }
}
