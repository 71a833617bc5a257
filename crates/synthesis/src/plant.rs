//! Generalized plants `P = [A, B1, B2; C1, D11, D12; C2, D21, D22]` with inputs `[w; u]` and
//! outputs `[z; y]`, closed by `u = K y` (the lower LFT, Zhou, Doyle & Glover 1996, Ch. 10),
//! and the JSON file format `{"A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22",
//! "nmeas", "ncon"}` (as `../shared/problems/p1-amb-mixsyn.json`).

use crate::error::{Result, SynthesisError};
use lti::connect::lft_lower;
use lti::matrix::{block, from_rows, to_rows};
use lti::{Mat, StateSpace, TimeDomain};
use serde::{Deserialize, Serialize};

/// The nine blocks of a generalized plant.
#[derive(Debug, Clone)]
pub struct Blocks {
    /// State matrix (n x n).
    pub a: Mat<f64>,
    /// Disturbance input matrix (n x m1).
    pub b1: Mat<f64>,
    /// Control input matrix (n x m2).
    pub b2: Mat<f64>,
    /// Performance output matrix (p1 x n).
    pub c1: Mat<f64>,
    /// Measurement matrix (p2 x n).
    pub c2: Mat<f64>,
    /// w -> z (p1 x m1).
    pub d11: Mat<f64>,
    /// u -> z (p1 x m2).
    pub d12: Mat<f64>,
    /// w -> y (p2 x m1).
    pub d21: Mat<f64>,
    /// u -> y (p2 x m2).
    pub d22: Mat<f64>,
}

impl Blocks {
    /// `(n, m1, m2, p1, p2)`.
    pub fn dims(&self) -> (usize, usize, usize, usize, usize) {
        (
            self.a.nrows(),
            self.b1.ncols(),
            self.b2.ncols(),
            self.c1.nrows(),
            self.c2.nrows(),
        )
    }
}

/// A continuous-time generalized plant with `nmeas` measurements and `ncon` controls (the
/// last outputs and inputs of `sys`).
#[derive(Debug, Clone)]
pub struct GeneralizedPlant {
    sys: StateSpace,
    nmeas: usize,
    ncon: usize,
}

impl GeneralizedPlant {
    /// Wraps a system; the last `nmeas` outputs are measurements, the last `ncon` inputs
    /// controls. At least one performance input and output must remain.
    pub fn new(sys: StateSpace, nmeas: usize, ncon: usize) -> Result<Self> {
        if nmeas == 0 || nmeas >= sys.outputs() {
            return Err(SynthesisError::invalid(
                "nmeas",
                nmeas,
                format!(
                    "1..{} (outputs {} minus at least one performance output)",
                    sys.outputs().saturating_sub(1),
                    sys.outputs()
                ),
            ));
        }
        if ncon == 0 || ncon >= sys.inputs() {
            return Err(SynthesisError::invalid(
                "ncon",
                ncon,
                format!(
                    "1..{} (inputs {} minus at least one disturbance input)",
                    sys.inputs().saturating_sub(1),
                    sys.inputs()
                ),
            ));
        }
        Ok(GeneralizedPlant { sys, nmeas, ncon })
    }

    /// Builds the plant from its nine blocks, checking that the sizes fit.
    pub fn from_blocks(b: Blocks, domain: TimeDomain) -> Result<Self> {
        let (n, m1, m2, p1, p2) = b.dims();
        let checks: [(&str, &Mat<f64>, usize, usize); 9] = [
            ("A", &b.a, n, n),
            ("B1", &b.b1, n, m1),
            ("B2", &b.b2, n, m2),
            ("C1", &b.c1, p1, n),
            ("C2", &b.c2, p2, n),
            ("D11", &b.d11, p1, m1),
            ("D12", &b.d12, p1, m2),
            ("D21", &b.d21, p2, m1),
            ("D22", &b.d22, p2, m2),
        ];
        for (name, m, r, c) in checks {
            if m.nrows() != r || m.ncols() != c {
                return Err(SynthesisError::DimensionMismatch {
                    what: format!("generalized plant block {name}"),
                    expected: format!("{r}x{c}"),
                    found: format!("{}x{}", m.nrows(), m.ncols()),
                });
            }
        }
        let bb = lti::matrix::stack_cols(b.b1.as_ref(), b.b2.as_ref());
        let cc = lti::matrix::stack_rows(b.c1.as_ref(), b.c2.as_ref());
        let dd = block(&[
            vec![Some(b.d11.as_ref()), Some(b.d12.as_ref())],
            vec![Some(b.d21.as_ref()), Some(b.d22.as_ref())],
        ])?;
        GeneralizedPlant::new(StateSpace::new(b.a, bb, cc, dd, domain)?, p2, m2)
    }

    /// The whole plant as one system, inputs `[w; u]`, outputs `[z; y]`.
    pub fn system(&self) -> &StateSpace {
        &self.sys
    }

    /// Number of measurements `p2`.
    pub fn nmeas(&self) -> usize {
        self.nmeas
    }

    /// Number of controls `m2`.
    pub fn ncon(&self) -> usize {
        self.ncon
    }

    /// `(n, m1, m2, p1, p2)`.
    pub fn dims(&self) -> (usize, usize, usize, usize, usize) {
        let s = &self.sys;
        (
            s.order(),
            s.inputs() - self.ncon,
            self.ncon,
            s.outputs() - self.nmeas,
            self.nmeas,
        )
    }

    /// The nine blocks (copies).
    pub fn blocks(&self) -> Blocks {
        let (n, m1, m2, p1, p2) = self.dims();
        let (b, c, d) = (self.sys.b().as_ref(), self.sys.c().as_ref(), self.sys.d().as_ref());
        Blocks {
            a: self.sys.a().clone(),
            b1: b.submatrix(0, 0, n, m1).to_owned(),
            b2: b.submatrix(0, m1, n, m2).to_owned(),
            c1: c.submatrix(0, 0, p1, n).to_owned(),
            c2: c.submatrix(p1, 0, p2, n).to_owned(),
            d11: d.submatrix(0, 0, p1, m1).to_owned(),
            d12: d.submatrix(0, m1, p1, m2).to_owned(),
            d21: d.submatrix(p1, 0, p2, m1).to_owned(),
            d22: d.submatrix(p1, m1, p2, m2).to_owned(),
        }
    }

    /// The closed loop `F_l(P, K)` from `w` to `z` (`K` maps `p2` measurements to `m2`
    /// controls, `u = K y`).
    pub fn closed_loop(&self, k: &StateSpace) -> Result<StateSpace> {
        if k.inputs() != self.nmeas || k.outputs() != self.ncon {
            return Err(SynthesisError::DimensionMismatch {
                what: "controller size (outputs x inputs)".into(),
                expected: format!("{}x{}", self.ncon, self.nmeas),
                found: format!("{}x{}", k.outputs(), k.inputs()),
            });
        }
        Ok(lft_lower(&self.sys, k)?)
    }

    /// The file form of the plant.
    pub fn to_file(&self) -> PlantFile {
        let b = self.blocks();
        let (n, m1, m2, p1, p2) = self.dims();
        let r = |m: &Mat<f64>| to_rows(m.as_ref());
        PlantFile {
            a: r(&b.a),
            b1: r(&b.b1),
            b2: r(&b.b2),
            c1: r(&b.c1),
            c2: r(&b.c2),
            d11: r(&b.d11),
            d12: r(&b.d12),
            d21: r(&b.d21),
            d22: r(&b.d22),
            nmeas: p2,
            ncon: m2,
            n: Some(n),
            nw: Some(m1),
            nz: Some(p1),
        }
    }
}

/// A generalized plant as stored in JSON. Fields other than these (descriptions, the
/// plant's provenance) are ignored, so annotated problem files load as they are.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct PlantFile {
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "B1")]
    pub b1: Vec<Vec<f64>>,
    #[serde(rename = "B2")]
    pub b2: Vec<Vec<f64>>,
    #[serde(rename = "C1")]
    pub c1: Vec<Vec<f64>>,
    #[serde(rename = "C2")]
    pub c2: Vec<Vec<f64>>,
    #[serde(rename = "D11")]
    pub d11: Vec<Vec<f64>>,
    #[serde(rename = "D12")]
    pub d12: Vec<Vec<f64>>,
    #[serde(rename = "D21")]
    pub d21: Vec<Vec<f64>>,
    #[serde(rename = "D22")]
    pub d22: Vec<Vec<f64>>,
    /// Number of measurements.
    pub nmeas: usize,
    /// Number of controls.
    pub ncon: usize,
    /// State count (optional, checked when present).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n: Option<usize>,
    /// Disturbance input count (optional, checked when present).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nw: Option<usize>,
    /// Performance output count (optional, checked when present).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nz: Option<usize>,
}

impl PlantFile {
    /// Converts to a continuous-time generalized plant, with shape errors naming the block.
    pub fn to_plant(&self) -> Result<GeneralizedPlant> {
        let n = self.a.len();
        let m1 = self.b1.first().map(Vec::len).or(self.nw).unwrap_or(0);
        let (m2, p2) = (self.ncon, self.nmeas);
        let p1 = self.c1.len();
        let mat = |name: &str, rows: &Vec<Vec<f64>>, r: usize, c: usize| -> Result<Mat<f64>> {
            if rows.is_empty() && (r == 0 || c == 0) {
                return Ok(Mat::zeros(r, c));
            }
            if rows.len() != r || rows.iter().any(|row| row.len() != c) {
                let found_c = rows.first().map(Vec::len).unwrap_or(0);
                return Err(SynthesisError::DimensionMismatch {
                    what: format!("plant file block {name}"),
                    expected: format!("{r}x{c}"),
                    found: format!("{}x{found_c} (or ragged rows)", rows.len()),
                });
            }
            let m = from_rows(name, rows)?;
            // A file's data must lie in the range the computations are done in.
            lti::range::check_entries(&format!("plant file block {name}"), m.as_ref())?;
            Ok(m)
        };
        for (name, want, got) in [("n", self.n, n), ("nw", self.nw, m1), ("nz", self.nz, p1)] {
            if let Some(w) = want {
                if w != got {
                    return Err(SynthesisError::DimensionMismatch {
                        what: format!("plant file field {name}"),
                        expected: w.to_string(),
                        found: got.to_string(),
                    });
                }
            }
        }
        let b = Blocks {
            a: mat("A", &self.a, n, n)?,
            b1: mat("B1", &self.b1, n, m1)?,
            b2: mat("B2", &self.b2, n, m2)?,
            c1: mat("C1", &self.c1, p1, n)?,
            c2: mat("C2", &self.c2, p2, n)?,
            d11: mat("D11", &self.d11, p1, m1)?,
            d12: mat("D12", &self.d12, p1, m2)?,
            d21: mat("D21", &self.d21, p2, m1)?,
            d22: mat("D22", &self.d22, p2, m2)?,
        };
        GeneralizedPlant::from_blocks(b, TimeDomain::Continuous)
    }
}

/// A seeded random test plant with `n` states and `(m1, m2, p1, p2) = (3, 2, 3, 2)`, shaped
/// like a flexible structure: `A` block diagonal in real modal form, modes
/// `[[s, w], [-w, s]]` with `w` log-uniform in 1..1000 rad/s and damping `zeta = -s / w`
/// uniform in -0.05..0.3 (about one mode in seven unstable; a real pole when `n` is odd);
/// `B`, `C` uniform in +-1; `D12 = [0; R12]`, `D21 = [0, R21]` with `R = 2 I + U(-1, 1)`
/// (invertible); `D11`, `D22` uniform in +-0.3. All assumptions hold generically. For property
/// tests and benchmarks.
pub fn random_plant(seed: u64, n: usize) -> Result<GeneralizedPlant> {
    let mut r = lti::rng::Xorshift64::new(seed);
    let mut u = move || r.uniform();
    let g = |rows: usize, cols: usize, s: f64, u: &mut dyn FnMut() -> f64| {
        Mat::from_fn(rows, cols, |_, _| s * (u() - 0.5) * 2.0)
    };
    let (m1, m2, p1, p2) = (3, 2, 3, 2);
    let mut a = Mat::<f64>::zeros(n, n);
    let mut k = 0;
    while k < n {
        let w = 10f64.powf(3.0 * u());
        let zeta = -0.05 + 0.35 * u();
        if k + 1 < n {
            a[(k, k)] = -zeta * w;
            a[(k + 1, k + 1)] = -zeta * w;
            a[(k, k + 1)] = w;
            a[(k + 1, k)] = -w;
            k += 2;
        } else {
            a[(k, k)] = -zeta * w;
            k += 1;
        }
    }
    let r12 = g(m2, m2, 1.0, &mut u) + lti::matrix::eye(m2) * faer::Scale(2.0);
    let r21 = g(p2, p2, 1.0, &mut u) + lti::matrix::eye(p2) * faer::Scale(2.0);
    let d12 = block(&[
        vec![Some(Mat::<f64>::zeros(p1 - m2, m2).as_ref())],
        vec![Some(r12.as_ref())],
    ])?;
    let d21 = block(&[vec![Some(Mat::<f64>::zeros(p2, m1 - p2).as_ref()), Some(r21.as_ref())]])?;
    let b = Blocks {
        a,
        b1: g(n, m1, 1.0, &mut u),
        b2: g(n, m2, 1.0, &mut u),
        c1: g(p1, n, 1.0, &mut u),
        c2: g(p2, n, 1.0, &mut u),
        d11: g(p1, m1, 0.3, &mut u),
        d12,
        d21,
        d22: g(p2, m2, 0.3, &mut u),
    };
    GeneralizedPlant::from_blocks(b, TimeDomain::Continuous)
}
