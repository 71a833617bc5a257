//! The rig's data-log format: CSV with one row per control sample,
//! `t,u1..u<m>,y1..y<p>` (s, A, m), preceded by `#` comment lines giving the units, the
//! speed and the hash of the rig config the data came from. Identification (`amb identify`)
//! reads the same format, so logs of a real rig in this layout replace the virtual one.

use crate::error::Result;
use crate::sim::RunResult;
use std::fmt::Write;

/// FNV-1a 64-bit hash of a config text (identifies the rig a log came from).
pub fn config_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// The CSV text of a run; `comment` lines are written after the header comment, each
/// prefixed with `# `. Columns: `t` (s), `u1..` (A), `y1..` (m), then `r1..` (A, the injected
/// excitation) if the run had one. Written with the `csv` crate (the readers in `ident` and
/// `study` use it too); numbers in fixed formats (t to 0.1 us, signals to 10 digits).
pub fn to_csv(run: &RunResult, config_hash: &str, comment: &[String]) -> Result<String> {
    let samples = run.samples();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# amb virtual rig log: t in s, u = control currents in A, y = sensor displacements in m, r \
        = injected excitation in A; rig config hash {config_hash}"
    );
    for c in comment {
        // One comment line per line of text: a newline inside would end the comment.
        for line in c.lines() {
            let _ = writeln!(s, "# {line}");
        }
    }
    let excited = !run.excitation.is_empty();
    let mut header = vec!["t".to_string()];
    header.extend((1..=run.actuators).map(|i| format!("u{i}")));
    header.extend((1..=run.sensors).map(|i| format!("y{i}")));
    if excited {
        header.extend((1..=run.actuators).map(|i| format!("r{i}")));
    }
    let csv_err = |e: csv::Error| crate::RigError::Csv(e.to_string());
    let mut bytes = s.into_bytes();
    bytes.reserve(samples * 16 * header.len());
    {
        let mut w = csv::Writer::from_writer(&mut bytes);
        w.write_record(&header).map_err(csv_err)?;
        // One field buffer for the whole log: no allocation per number.
        let mut field = String::with_capacity(32);
        let mut put = |w: &mut csv::Writer<&mut Vec<u8>>, v: std::fmt::Arguments<'_>| -> Result<()> {
            field.clear();
            let _ = field.write_fmt(v);
            w.write_field(&field).map_err(csv_err)
        };
        for k in 0..samples {
            put(&mut w, format_args!("{:.7}", k as f64 * run.dt))?;
            for v in &run.u[k * run.actuators..(k + 1) * run.actuators] {
                put(&mut w, format_args!("{v:.9e}"))?;
            }
            for v in &run.y[k * run.sensors..(k + 1) * run.sensors] {
                put(&mut w, format_args!("{v:.9e}"))?;
            }
            if excited {
                for v in &run.excitation[k * run.actuators..(k + 1) * run.actuators] {
                    put(&mut w, format_args!("{v:.9e}"))?;
                }
            }
            w.write_record(None::<&[u8]>).map_err(csv_err)?;
        }
        w.flush().map_err(|e| csv_err(e.into()))?;
    }
    // Every byte written is ASCII or the caller's UTF-8 comment text.
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}
