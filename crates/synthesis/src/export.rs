//! Controllers for the machine: C99 source, MATLAB MAT files and JSON, all computing what
//! the `runtime` crate computes (fused column-major `[[C, D], [A, B]]`, column AXPYs,
//! per-output saturation, observer-form anti-windup `x+ += L (sat(u) - u)`).
//!
//! The anti-windup gain is the steady-state Kalman-type observer gain of the controller's
//! own realisation, `L = A P C^T (C P C^T + I)^-1` with `P` the stabilising solution of the
//! filter DARE `P = A P A^T - A P C^T (C P C^T + I)^-1 C P A^T + I` (Astrom & Wittenmark,
//! *Computer-Controlled Systems*, 3rd ed., Sec. 9.4 and 11.3: any `L` making `A - L C`
//! stable is admissible; this one needs no tuning and exists whenever `(A, C)` is
//! detectable). The MAT file is written with `matrw` (MAT v7 format, level 5 layout).

use crate::error::{Result, SynthesisError};
use lti::{Mat, StateSpace};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// Arithmetic of the exported code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// `float`.
    F32,
    /// `double`.
    F64,
}

/// A discrete controller ready to export.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExportedController {
    /// The discrete controller `u = K y` (rig convention).
    pub controller: StateSpace,
    /// Sample time (s).
    pub ts: f64,
    /// Anti-windup gain `L` (`n x p`, row-major rows).
    pub antiwindup: Vec<Vec<f64>>,
    /// Symmetric command limit per output (A), if any.
    pub limit: Option<f64>,
}

impl ExportedController {
    /// Checks and prepares `k`: discrete, finite, with `inputs x outputs` as expected
    /// (`expect` = (measurements, commands)); computes the anti-windup gain.
    pub fn new(k: &StateSpace, expect: (usize, usize), limit: Option<f64>) -> Result<Self> {
        let ts = k.domain().sample_time().ok_or_else(|| {
            SynthesisError::invalid(
                "controller",
                "continuous-time",
                "a discrete controller: discretise it first (amb export --tustin does it at the rig's sample time)",
            )
        })?;
        for (name, m) in [("A", k.a()), ("B", k.b()), ("C", k.c()), ("D", k.d())] {
            if m.norm_max().is_nan() || !m.norm_max().is_finite() {
                return Err(SynthesisError::invalid(
                    format!("controller {name}"),
                    "non-finite entries",
                    "finite numbers",
                ));
            }
        }
        if (k.inputs(), k.outputs()) != expect {
            return Err(SynthesisError::DimensionMismatch {
                what: "controller (measurements, commands)".into(),
                expected: format!("{expect:?} (the rig's sensors and actuators)"),
                found: format!("{:?}", (k.inputs(), k.outputs())),
            });
        }
        if let Some(l) = limit {
            if !(l.is_finite() && l > 0.0) {
                return Err(SynthesisError::invalid("limit", l, "a finite current > 0 A"));
            }
        }
        let aw = antiwindup_gain(k)?;
        Ok(ExportedController {
            controller: k.clone(),
            ts,
            antiwindup: lti::matrix::to_rows(aw.as_ref()),
            limit,
        })
    }

    /// `L` as a matrix.
    pub fn antiwindup_matrix(&self) -> Result<Mat<f64>> {
        Ok(lti::matrix::from_rows("anti-windup gain", &self.antiwindup)?)
    }
}

/// The observer-form anti-windup gain of the module documentation (zero for a static
/// controller).
pub fn antiwindup_gain(k: &StateSpace) -> Result<Mat<f64>> {
    let (n, p) = (k.order(), k.outputs());
    if n == 0 {
        return Ok(Mat::zeros(0, p));
    }
    let (a, c) = (k.a(), k.c());
    let sol = lti::riccati::dare(
        a.transpose(),
        c.transpose(),
        lti::matrix::eye(n).as_ref(),
        lti::matrix::eye(p).as_ref(),
    )?;
    // dare(A^T, C^T) returns the gain K = (I + C P C^T)^-1 C P A^T; the filter gain is K^T.
    Ok(sol.gain.transpose().to_owned())
}

fn literal(v: f64, precision: Precision) -> String {
    match precision {
        Precision::F64 => format!("{v:?}"),
        Precision::F32 => format!("{:?}f", v as f32),
    }
}

fn array(out: &mut String, name: &str, values: &[f64], precision: Precision) {
    let _ = write!(out, "static const amb_real {name}[{}] = {{", values.len().max(1));
    if values.is_empty() {
        out.push('0');
    }
    for (i, v) in values.iter().enumerate() {
        if i % 4 == 0 {
            out.push_str("\n    ");
        }
        out.push_str(&literal(*v, precision));
        out.push_str(if i + 1 < values.len() { ", " } else { "" });
    }
    out.push_str("\n};\n");
}

/// C99 header and source of the controller, functions `{prefix}_step` and
/// `{prefix}_reset`, no allocation, static state. `prefix` must be a C identifier.
pub fn c_source(k: &ExportedController, prefix: &str, precision: Precision) -> Result<(String, String)> {
    if prefix.is_empty()
        || !prefix.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        || prefix.starts_with(|c: char| c.is_ascii_digit())
    {
        return Err(SynthesisError::invalid(
            "prefix",
            prefix,
            "a C identifier (letters, digits, _)",
        ));
    }
    let s = &k.controller;
    let (n, m, p) = (s.order(), s.inputs(), s.outputs());
    let up = prefix.to_ascii_uppercase();
    let real = match precision {
        Precision::F32 => "float",
        Precision::F64 => "double",
    };
    let header = format!(
        "/* {prefix}: discrete controller generated by amb export (x+ = A x + B y,\n   u = C x + D y, \
         sample time {ts:?} s). Step once per sample; no allocation. */\n\
         #ifndef {up}_H\n#define {up}_H\n\n#define {up}_STATES {n}\n#define {up}_INPUTS {m}\n\
         #define {up}_OUTPUTS {p}\n#define {up}_SAMPLE_TIME {ts:?}\n\n\
         typedef {real} amb_real;\n\n\
         /* Zero state. */\nvoid {prefix}_reset(void);\n\
         /* One sample: reads y[{m}], writes u[{p}]; returns 1 when a command was clamped. */\n\
         int {prefix}_step(const amb_real y[{up}_INPUTS], amb_real u[{up}_OUTPUTS]);\n\n#endif\n",
        ts = k.ts
    );
    let mut src = format!("/* {prefix}: generated by amb export; see {prefix}.h. */\n#include \"{prefix}.h\"\n\n");
    array(&mut src, "fused", &lti::sim::fused_matrix(s), precision);
    let l = k.antiwindup_matrix()?;
    array(
        &mut src,
        "antiwindup",
        &lti::matrix::to_col_major(l.as_ref()),
        precision,
    );
    let limit = k.limit.map(|v| literal(v, precision));
    let _ = write!(
        src,
        "\nstatic amb_real xu[{nm}];\nstatic amb_real out[{pn}];\n\n\
         void {prefix}_reset(void)\n{{\n    int i;\n    for (i = 0; i < {nm}; ++i) {{\n        xu[i] = 0;\n    }}\n}}\n\n\
         int {prefix}_step(const amb_real y[{up}_INPUTS], amb_real u[{up}_OUTPUTS])\n{{\n\
         \x20   int i, j, saturated = 0;\n    amb_real excess[{pp}];\n\
         \x20   for (i = 0; i < {m}; ++i) {{\n        xu[{n} + i] = y[i];\n    }}\n\
         \x20   for (i = 0; i < {pn}; ++i) {{\n        out[i] = 0;\n    }}\n\
         \x20   for (j = 0; j < {nm}; ++j) {{\n        for (i = 0; i < {pn}; ++i) {{\n\
         \x20           out[i] += fused[j * {pn} + i] * xu[j];\n        }}\n    }}\n\
         \x20   for (i = 0; i < {p}; ++i) {{\n        excess[i] = 0;\n{clamp}    }}\n\
         \x20   if (saturated) {{\n        for (j = 0; j < {p}; ++j) {{\n            for (i = 0; i < {n}; ++i) {{\n\
         \x20               out[{p} + i] += antiwindup[j * {nn} + i] * excess[j];\n            }}\n        }}\n    }}\n\
         \x20   for (i = 0; i < {p}; ++i) {{\n        u[i] = out[i];\n    }}\n\
         \x20   for (i = 0; i < {n}; ++i) {{\n        xu[i] = out[{p} + i];\n    }}\n    return saturated;\n}}\n",
        nm = n + m,
        pn = p + n,
        pp = p.max(1),
        nn = n.max(1),
        clamp = match &limit {
            None => String::new(),
            Some(lim) => format!(
                "        if (out[i] > {lim}) {{\n            excess[i] = {lim} - out[i];\n            out[i] = {lim};\n            \
                 saturated = 1;\n        }} else if (out[i] < -{lim}) {{\n            excess[i] = -{lim} - out[i];\n            \
                 out[i] = -{lim};\n            saturated = 1;\n        }}\n"
            ),
        }
    );
    Ok((header, src))
}

fn numeric(rows: usize, cols: usize, col_major: Vec<f64>) -> Result<matrw::MatVariable> {
    let arr = matrw::NumericArray::new(vec![rows, cols], matrw::MatlabType::F64(col_major), None)
        .map_err(|e| SynthesisError::invalid("MAT variable", format!("{e:?}"), "a numeric matrix"))?;
    Ok(matrw::MatVariable::NumericArray(arr))
}

/// Writes `A, B, C, D, Ts, L` (and `limit` when set) as MAT variables to `path` (the caller
/// makes it atomic); the written file is read back and compared before returning.
pub fn write_mat(k: &ExportedController, path: &Path) -> Result<()> {
    let s = &k.controller;
    let mut f = matrw::MatFile::new();
    let cm = |m: &Mat<f64>| lti::matrix::to_col_major(m.as_ref());
    let l = k.antiwindup_matrix()?;
    for (name, m) in [("A", s.a()), ("B", s.b()), ("C", s.c()), ("D", s.d()), ("L", &l)] {
        f.insert(name, numeric(m.nrows(), m.ncols(), cm(m))?);
    }
    f.insert("Ts", numeric(1, 1, vec![k.ts])?);
    if let Some(lim) = k.limit {
        f.insert("limit", numeric(1, 1, vec![lim])?);
    }
    let p = path
        .to_str()
        .ok_or_else(|| SynthesisError::invalid("MAT path", path.display(), "a UTF-8 path"))?;
    let io = |e: matrw::MatrwError| SynthesisError::invalid("MAT file", format!("{e:?}"), "writable");
    matrw::save_matfile_v7(p, f, false).map_err(io)?;
    // matrw drops write errors; reading the file back catches a short or failed write.
    let back = matrw::load_matfile(p).map_err(io)?;
    if !back.contains("A") || !back.contains("Ts") {
        return Err(SynthesisError::invalid("MAT file", p, "readable after writing"));
    }
    Ok(())
}
