//! Rig logs from MATLAB MAT files (v5 layout, as `save -v7` writes; read with `matrw`):
//! variables `t` (N samples, uniform), `u` (N x inputs), `y` (N x outputs) and optionally
//! `r` (the excitation, N x inputs). A matrix stored the other way round (channels x N, as
//! some loggers write) is accepted when its other dimension is not N. Errors name the
//! variable.

use crate::data::IoData;
use crate::error::{IdentError, Result};
use std::path::Path;

fn bad(variable: &str, reason: impl Into<String>) -> IdentError {
    IdentError::MatLog {
        variable: variable.into(),
        reason: reason.into(),
    }
}

/// A real numeric variable as `(rows, cols, column-major values)`.
fn numeric(f: &matrw::MatFile, name: &str) -> Result<Option<(usize, usize, Vec<f64>)>> {
    if !f.contains(name) {
        return Ok(None);
    }
    let v = &f[name];
    let dim = v.dim();
    if dim.len() != 2 {
        return Err(bad(
            name,
            format!("{} dimensions, expected a vector or matrix", dim.len()),
        ));
    }
    let values = v.to_vec_f64().ok_or_else(|| bad(name, "not a real double array"))?;
    if values.iter().any(|x| !x.is_finite()) {
        return Err(bad(name, "non-finite values"));
    }
    Ok(Some((dim[0], dim[1], values)))
}

/// `values` (`rows x cols`, column-major) as sample-major rows of `channels`, given `n`
/// samples: N x c as stored, or c x N transposed.
fn samples(name: &str, (rows, cols, values): (usize, usize, Vec<f64>), n: usize) -> Result<(usize, Vec<f64>)> {
    if rows == n {
        Ok((
            cols,
            (0..n)
                .flat_map(|k| (0..cols).map(move |c| (k, c)))
                .map(|(k, c)| values[c * rows + k])
                .collect(),
        ))
    } else if cols == n {
        Ok((rows, values))
    } else {
        Err(bad(name, format!("size {rows} x {cols}, but t has {n} samples")))
    }
}

/// `matrw::load_matfile`, with its panics on malformed files (`unimplemented!` for some
/// element types, found by fuzzing) turned into an error; the default panic message is
/// suppressed meanwhile so the user sees one line.
fn load(p: &str) -> Result<matrw::MatFile> {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let r = std::panic::catch_unwind(|| matrw::load_matfile(p));
    std::panic::set_hook(hook);
    match r {
        Ok(Ok(f)) => Ok(f),
        Ok(Err(e)) => Err(bad("file", e.to_string())),
        Err(_) => Err(bad("file", "malformed MAT file (the MAT reader could not parse it)")),
    }
}

/// Reads a MAT log into [`IoData`].
pub fn read_mat_log(path: &Path) -> Result<IoData> {
    let p = path.to_str().ok_or_else(|| bad("file", "not a UTF-8 path"))?;
    let f = load(p)?;
    let (tr, tc, t) = numeric(&f, "t")?.ok_or_else(|| bad("t", "missing (need t, u, y)"))?;
    if tr != 1 && tc != 1 {
        return Err(bad("t", format!("size {tr} x {tc}, expected a vector")));
    }
    let n = t.len();
    if n < 2 {
        return Err(IdentError::NotEnoughData {
            what: "MAT log samples".into(),
            needed: 2,
            have: n,
        });
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    for (k, w) in t.windows(2).enumerate() {
        // 0.1 %: as for CSV logs (printed or single-precision times carry rounding).
        if ((w[1] - w[0]) - dt).abs() > 1e-3 * dt.abs() {
            return Err(bad(
                "t",
                format!(
                    "non-uniform sample time at sample {}: step {:e} s, mean {dt:e} s",
                    k + 1,
                    w[1] - w[0]
                ),
            ));
        }
    }
    let u = numeric(&f, "u")?.ok_or_else(|| bad("u", "missing (need t, u, y)"))?;
    let y = numeric(&f, "y")?.ok_or_else(|| bad("y", "missing (need t, u, y)"))?;
    let (nu, u) = samples("u", u, n)?;
    let (ny, y) = samples("y", y, n)?;
    let d = IoData::new(dt, nu, ny, u, y)?;
    match numeric(&f, "r")? {
        None => Ok(d),
        Some(r) => {
            let (nr, r) = samples("r", r, n)?;
            if nr != nu {
                return Err(bad("r", format!("{nr} channels, u has {nu}")));
            }
            d.with_excitation(r)
        }
    }
}
