//! Input/output records and their CSV form.
//!
//! The rig's log format (`crates/rig/src/log.rs`): `#` comment lines, then a header
//! `t,u1..,y1..[,r1..]` and one row per sample. Any CSV with a header of named columns
//! works: the caller names the input and output columns (default: every `u<k>` and `y<k>`).
//! Problems are typed errors naming the line and the column: missing columns, cells that are
//! not numbers, NaN or infinite values, and a sample time that is not uniform.

use crate::error::{IdentError, Result};

/// Sampled input/output data, sample-major (`u[k * nu + i]`).
#[derive(Debug, Clone, PartialEq)]
pub struct IoData {
    /// Sample time (s).
    pub dt: f64,
    /// Number of inputs.
    pub nu: usize,
    /// Number of outputs.
    pub ny: usize,
    /// Inputs.
    pub u: Vec<f64>,
    /// Outputs.
    pub y: Vec<f64>,
    /// The injected excitation, one value per input per sample (empty if not logged); the
    /// instruments of [`crate::arx::Method::InstrumentalVariables`].
    pub r: Vec<f64>,
}

impl IoData {
    /// Checks the shapes.
    pub fn new(dt: f64, nu: usize, ny: usize, u: Vec<f64>, y: Vec<f64>) -> Result<Self> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(IdentError::InvalidParameter {
                field: "sample time".into(),
                value: dt.to_string(),
                allowed: "> 0 s".into(),
            });
        }
        if nu == 0 || ny == 0 {
            return Err(IdentError::InvalidParameter {
                field: "signals".into(),
                value: format!("{nu} inputs, {ny} outputs"),
                allowed: "at least one of each".into(),
            });
        }
        let n = y.len() / ny;
        if y.len() != n * ny || u.len() != n * nu {
            return Err(IdentError::DimensionMismatch {
                what: "input samples vs output samples".into(),
                expected: n * nu,
                found: u.len(),
            });
        }
        Ok(IoData {
            dt,
            nu,
            ny,
            u,
            y,
            r: Vec::new(),
        })
    }

    /// Adds the logged excitation (same layout as `u`).
    pub fn with_excitation(mut self, r: Vec<f64>) -> Result<Self> {
        if r.len() != self.u.len() {
            return Err(IdentError::DimensionMismatch {
                what: "excitation samples vs input samples".into(),
                expected: self.u.len(),
                found: r.len(),
            });
        }
        self.r = r;
        Ok(self)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.y.len() / self.ny
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    /// Samples `from..to` as a new record.
    pub fn slice(&self, from: usize, to: usize) -> IoData {
        let to = to.min(self.len());
        let from = from.min(to);
        let r = if self.r.is_empty() {
            Vec::new()
        } else {
            self.r[from * self.nu..to * self.nu].to_vec()
        };
        IoData {
            dt: self.dt,
            nu: self.nu,
            ny: self.ny,
            u: self.u[from * self.nu..to * self.nu].to_vec(),
            y: self.y[from * self.ny..to * self.ny].to_vec(),
            r,
        }
    }
}

/// Which columns to read; empty lists mean "every `u<k>`" and "every `y<k>`", in k order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    /// Input column names.
    pub inputs: Vec<String>,
    /// Output column names.
    pub outputs: Vec<String>,
    /// Time column name (default `t`).
    pub time: Option<String>,
    /// Excitation column names (default: every `r<k>` if there are as many as inputs).
    pub excitation: Vec<String>,
}

fn numbered(header: &[String], prefix: char) -> Vec<String> {
    let mut v: Vec<(usize, String)> = header
        .iter()
        .filter_map(|h| {
            h.strip_prefix(prefix)
                .and_then(|k| k.parse::<usize>().ok())
                .map(|k| (k, h.clone()))
        })
        .collect();
    v.sort();
    v.into_iter().map(|x| x.1).collect()
}

/// Header line number, column names, and the numbered data records.
type HeaderAndLines = (usize, Vec<String>, Vec<(usize, csv::StringRecord)>);

/// The header (line number, names) and the data records of a CSV text, read by the `csv`
/// crate (quoting, a UTF-8 byte-order mark, `#` comment lines and blank lines handled;
/// cells trimmed); duplicate column names are an error naming both columns.
fn header_and_lines(text: &str) -> Result<HeaderAndLines> {
    let csv_err = |line: usize, e: csv::Error| IdentError::Csv {
        line,
        column: "-".into(),
        reason: e.to_string(),
    };
    let mut rd = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    // Line numbers from byte offsets (the reader's own line count leaves out comment lines):
    // the number of line breaks before the offset, found by bisection in the breaks' offsets
    // (counting them from the start for every record made a long log quadratic to read).
    let breaks: Vec<usize> = line_breaks(text.as_bytes());
    let line_at = |p: Option<&csv::Position>| {
        p.map_or(0, |p| {
            let b = (p.byte() as usize).min(text.len());
            breaks.partition_point(|&i| i < b) + 1
        })
    };
    let header = rd.headers().map_err(|e| csv_err(1, e))?.clone();
    // The header is the first line that is neither blank nor a comment.
    let hline = text
        .lines()
        .position(|l| {
            let l = l.trim_start_matches('\u{feff}').trim();
            !l.is_empty() && !l.starts_with('#')
        })
        .map_or(1, |i| i + 1);
    if header.is_empty() || header.iter().all(str::is_empty) {
        return Err(IdentError::Csv {
            line: hline,
            column: "-".into(),
            reason: "no header line".into(),
        });
    }
    let names: Vec<String> = header.iter().map(str::to_string).collect();
    for (j, n) in names.iter().enumerate() {
        if let Some(k) = names[..j].iter().position(|m| m == n) {
            return Err(IdentError::Csv {
                line: hline,
                column: n.clone(),
                reason: format!("duplicate column name (columns {} and {})", k + 1, j + 1),
            });
        }
    }
    let mut records = Vec::new();
    for r in rd.records() {
        let r = r.map_err(|e| csv_err(line_at(e.position()), e))?;
        // A line of empty cells (e.g. only commas) carries no sample.
        if r.iter().all(str::is_empty) {
            continue;
        }
        records.push((line_at(r.position()), r));
    }
    Ok((hline, names, records))
}

/// The byte offsets of every line break (`\n`) in `bytes`, in increasing order.
fn line_breaks(bytes: &[u8]) -> Vec<usize> {
    bytes
        .iter()
        .enumerate()
        .filter_map(|(i, c)| (*c == b'\n').then_some(i))
        .collect()
}

/// The index of column `name`, or a typed error naming it.
fn find(header: &[String], hline: usize, name: &str) -> Result<usize> {
    header.iter().position(|h| h == name).ok_or_else(|| IdentError::Csv {
        line: hline,
        column: name.into(),
        reason: format!("missing column (header has {})", header.join(",")),
    })
}

/// The values of columns `idx` of every data record (one vector per index) and the records'
/// line numbers; ragged rows, non-numbers and non-finite values are errors naming line and
/// column.
fn read_rows(
    header: &[String],
    lines: &[(usize, csv::StringRecord)],
    idx: &[usize],
) -> Result<(Vec<usize>, Vec<Vec<f64>>)> {
    let mut cols = vec![Vec::with_capacity(lines.len()); idx.len()];
    let mut numbers = Vec::with_capacity(lines.len());
    for (ln, cells) in lines {
        let ln = *ln;
        if cells.len() != header.len() {
            return Err(IdentError::Csv {
                line: ln,
                column: "-".into(),
                reason: format!("{} cells, the header has {}", cells.len(), header.len()),
            });
        }
        for (c, &j) in idx.iter().enumerate() {
            let v: f64 = cells[j].parse().map_err(|_| IdentError::Csv {
                line: ln,
                column: header[j].clone(),
                reason: format!("not a number: {:?}", &cells[j]),
            })?;
            if !v.is_finite() {
                return Err(IdentError::Csv {
                    line: ln,
                    column: header[j].clone(),
                    reason: format!("non-finite value {v}"),
                });
            }
            cols[c].push(v);
        }
        numbers.push(ln);
    }
    Ok((numbers, cols))
}

/// Interleaves columns into sample-major order.
fn interleave(cols: &[Vec<f64>]) -> Vec<f64> {
    let n = cols.first().map_or(0, |c| c.len());
    (0..n).flat_map(|k| cols.iter().map(move |c| c[k])).collect()
}

/// Parses CSV text into [`IoData`].
pub fn parse_csv(text: &str, cols: &Columns) -> Result<IoData> {
    let (hline, header, lines) = header_and_lines(text)?;
    let inputs = if cols.inputs.is_empty() {
        numbered(&header, 'u')
    } else {
        cols.inputs.clone()
    };
    let outputs = if cols.outputs.is_empty() {
        numbered(&header, 'y')
    } else {
        cols.outputs.clone()
    };
    if inputs.is_empty() || outputs.is_empty() {
        return Err(IdentError::Csv {
            line: hline,
            column: "u1 / y1".into(),
            reason: "no input or output columns (name them, or use u1.., y1..)".into(),
        });
    }
    let exc = if cols.excitation.is_empty() {
        numbered(&header, 'r')
    } else {
        cols.excitation.clone()
    };
    let exc = if exc.len() == inputs.len() { exc } else { Vec::new() };
    let mut idx = vec![find(&header, hline, cols.time.as_deref().unwrap_or("t"))?];
    for name in inputs.iter().chain(&outputs).chain(&exc) {
        idx.push(find(&header, hline, name)?);
    }
    let (numbers, values) = read_rows(&header, &lines, &idx)?;
    let (nu, ny) = (inputs.len(), outputs.len());
    let t: Vec<(usize, f64)> = numbers.into_iter().zip(values[0].iter().copied()).collect();
    let u = interleave(&values[1..1 + nu]);
    let y = interleave(&values[1 + nu..1 + nu + ny]);
    let r = interleave(&values[1 + nu + ny..]);
    if t.len() < 2 {
        return Err(IdentError::NotEnoughData {
            what: "CSV data rows".into(),
            needed: 2,
            have: t.len(),
        });
    }
    // Mean step, snapped to a multiple of 1e-12 s (printed times carry rounding).
    let dt = ((t[t.len() - 1].1 - t[0].1) / (t.len() - 1) as f64 * 1e12).round() / 1e12;
    for w in t.windows(2) {
        let step = w[1].1 - w[0].1;
        if (step - dt).abs() > 1e-3 * dt.abs() {
            // 0.1%: logs print t with a few digits (the rig: 7 decimals, 5e-8 s of rounding).
            return Err(IdentError::Csv {
                line: w[1].0,
                column: header[idx[0]].clone(),
                reason: format!("non-uniform sample time: step {step:e} s, mean {dt:e} s"),
            });
        }
    }
    let d = IoData::new(dt, nu, ny, u, y)?;
    if exc.is_empty() {
        Ok(d)
    } else {
        d.with_excitation(r)
    }
}

/// Reads the named columns of a CSV text with a header (`#` comment lines skipped) into one
/// vector per name. Errors name the line and the column.
pub fn read_columns(text: &str, names: &[String]) -> Result<Vec<Vec<f64>>> {
    let (hline, header, lines) = header_and_lines(text)?;
    let idx: Vec<usize> = names.iter().map(|n| find(&header, hline, n)).collect::<Result<_>>()?;
    Ok(read_rows(&header, &lines, &idx)?.1)
}
