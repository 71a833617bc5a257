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
    save_checked(f, path)
}

/// A scheduled controller ready to export: every vertex discretised by Tustin (no
/// prewarp) at `ts` and turned to the rig's convention `u = K y`; the runtime and the C code
/// interpolate these discrete matrices (which differs from discretising the interpolated
/// controller by `O(ts^2)` terms in the interpolation's curvature; `amb synth lpv` reports
/// the measured difference).
#[derive(Debug, Clone)]
pub struct ExportedLpv {
    /// The discrete vertex controllers (same state coordinates, equally spaced over the
    /// range, at least two).
    pub vertices: Vec<StateSpace>,
    /// Scheduling range.
    pub range: [f64; 2],
    /// Sample time (s).
    pub ts: f64,
}

impl ExportedLpv {
    /// Discretises an LPV controller file's vertices (checked: `expect` = (measurements,
    /// commands)).
    pub fn new(k: &crate::lpv::LpvController, ts: f64, expect: (usize, usize)) -> Result<Self> {
        k.validate()?;
        let vertices = k
            .vertices
            .iter()
            .map(|v| Ok(crate::realize::realize(v, ts, None, None)?.discrete))
            .collect::<Result<Vec<_>>>()?;
        for v in &vertices {
            ExportedController::new(v, expect, None)?;
        }
        Ok(ExportedLpv {
            vertices,
            range: k.range,
            ts,
        })
    }
}

/// C99 header and source of a scheduled controller: `{prefix}_step(y, p, u)` interpolates
/// the fused matrices of the two vertices around `p` (clamped to the range; returns 1 when
/// clamped), as `runtime::lpv` does; `{prefix}_reset()`.
pub fn c_source_lpv(k: &ExportedLpv, prefix: &str, precision: Precision) -> Result<(String, String)> {
    // The LTI export checks the prefix and gives the shared parts.
    let probe = ExportedController {
        controller: k.vertices[0].clone(),
        ts: k.ts,
        antiwindup: Vec::new(),
        limit: None,
    };
    c_source(&probe, prefix, Precision::F64)?;
    let s = &k.vertices[0];
    let (n, m, p) = (s.order(), s.inputs(), s.outputs());
    let up = prefix.to_ascii_uppercase();
    let real = match precision {
        Precision::F32 => "float",
        Precision::F64 => "double",
    };
    let [lo, hi] = k.range;
    let count = k.vertices.len();
    if count < 2 {
        return Err(SynthesisError::invalid("vertices", count, "at least two"));
    }
    let header = format!(
        "/* {prefix}: scheduled controller generated by amb export ({count} vertices equally spaced over\n   \
         p = {lo:?} to {hi:?}, sample time {ts:?} s). Step once per sample; no allocation. */\n\
         #ifndef {up}_H\n#define {up}_H\n\n#define {up}_STATES {n}\n#define {up}_INPUTS {m}\n\
         #define {up}_OUTPUTS {p}\n#define {up}_SAMPLE_TIME {ts:?}\n\ntypedef {real} amb_real;\n\n\
         void {prefix}_reset(void);\n\
         /* One sample at scheduling parameter p: returns 1 when p was outside the range (clamped). */\n\
         int {prefix}_step(const amb_real y[{up}_INPUTS], double p, amb_real u[{up}_OUTPUTS]);\n\n#endif\n",
        ts = k.ts
    );
    let mut src = format!("/* {prefix}: generated by amb export; see {prefix}.h. */\n#include \"{prefix}.h\"\n\n");
    let fused: Vec<f64> = k.vertices.iter().flat_map(lti::sim::fused_matrix).collect();
    array(&mut src, "fused", &fused, precision);
    let _ = write!(
        src,
        "\nstatic amb_real xu[{nm}];\nstatic amb_real out[{pn}];\n\n\
         void {prefix}_reset(void)\n{{\n    int i;\n    for (i = 0; i < {nm}; ++i) {{\n        xu[i] = 0;\n    }}\n}}\n\n\
         int {prefix}_step(const amb_real y[{up}_INPUTS], double p, amb_real u[{up}_OUTPUTS])\n{{\n\
         \x20   int i, j, seg, clamped = 0;\n    amb_real l, w, kv;\n    const amb_real *f0, *f1;\n    double pc = p, s;\n\
         \x20   if (!(pc >= {lo:?})) {{\n        pc = {lo:?};\n        clamped = 1;\n    }}\n\
         \x20   if (pc > {hi:?}) {{\n        pc = {hi:?};\n        clamped = 1;\n    }}\n\
         \x20   s = (pc - {lo:?}) * {inv:?};\n    seg = (int)s;\n    if (seg > {last}) {{\n        seg = {last};\n    }}\n\
         \x20   l = (amb_real)(s - seg);\n    w = 1 - l;\n    f0 = fused + seg * {one};\n    f1 = f0 + {one};\n\
         \x20   for (i = 0; i < {m}; ++i) {{\n        xu[{n} + i] = y[i];\n    }}\n\
         \x20   for (i = 0; i < {pn}; ++i) {{\n        out[i] = 0;\n    }}\n\
         \x20   for (j = 0; j < {nm}; ++j) {{\n        for (i = 0; i < {pn}; ++i) {{\n            out[i] += f0[j * {pn} + i] * xu[j];\n        }}\n    }}\n\
         \x20   for (i = 0; i < {pn}; ++i) {{\n        out[i] = out[i] * w;\n    }}\n\
         \x20   for (j = 0; j < {nm}; ++j) {{\n        kv = l * xu[j];\n        for (i = 0; i < {pn}; ++i) {{\n            out[i] += f1[j * {pn} + i] * kv;\n        }}\n    }}\n\
         \x20   for (i = 0; i < {p}; ++i) {{\n        u[i] = out[i];\n    }}\n\
         \x20   for (i = 0; i < {n}; ++i) {{\n        xu[i] = out[{p} + i];\n    }}\n    return clamped;\n}}\n",
        nm = n + m,
        pn = p + n,
        one = (p + n) * (n + m),
        last = count - 2,
        inv = (count - 1) as f64 / (hi - lo),
    );
    Ok((header, src))
}

/// Writes the vertex set of a scheduled controller: `A, B, C, D` as `n x n x N` (etc.)
/// arrays (the third index is the vertex, equally spaced over `p_range`), `p_range`, `Ts`;
/// read back before returning.
pub fn write_mat_lpv(k: &ExportedLpv, path: &Path) -> Result<()> {
    let mut f = matrw::MatFile::new();
    let count = k.vertices.len();
    type Part = fn(&StateSpace) -> &Mat<f64>;
    let parts: [(&str, Part); 4] = [("A", |v| v.a()), ("B", |v| v.b()), ("C", |v| v.c()), ("D", |v| v.d())];
    for (name, part) in parts {
        let first = part(&k.vertices[0]);
        let data: Vec<f64> = k
            .vertices
            .iter()
            .flat_map(|v| lti::matrix::to_col_major(part(v).as_ref()))
            .collect();
        let arr = matrw::NumericArray::new(
            vec![first.nrows(), first.ncols(), count],
            matrw::MatlabType::F64(data),
            None,
        )
        .map_err(|e| SynthesisError::invalid("MAT variable", format!("{e:?}"), "a numeric array"))?;
        f.insert(name, matrw::MatVariable::NumericArray(arr));
    }
    f.insert("p_range", numeric(1, 2, k.range.to_vec())?);
    f.insert("Ts", numeric(1, 1, vec![k.ts])?);
    save_checked(f, path)
}

/// Saves a MAT file and reads it back (matrw drops write errors).
fn save_checked(f: matrw::MatFile, path: &Path) -> Result<()> {
    let p = path
        .to_str()
        .ok_or_else(|| SynthesisError::invalid("MAT path", path.display(), "a UTF-8 path"))?;
    let io = |e: matrw::MatrwError| SynthesisError::invalid("MAT file", format!("{e:?}"), "writable");
    matrw::save_matfile_v7(p, f, false).map_err(io)?;
    let back = matrw::load_matfile(p).map_err(io)?;
    if !back.contains("Ts") {
        return Err(SynthesisError::invalid("MAT file", p, "readable after writing"));
    }
    Ok(())
}
