//! The rig's data-log format: CSV with one row per control sample,
//! `t,u1..u<m>,y1..y<p>` (s, A, m), preceded by `#` comment lines giving the units, the
//! speed and the hash of the rig config the data came from. Identification (`amb identify`)
//! reads the same format, so logs of a real rig in this layout replace the virtual one.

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
/// excitation) if the run had one.
pub fn to_csv(run: &RunResult, config_hash: &str, comment: &[String]) -> String {
    let samples = run.samples();
    let mut s = String::with_capacity(samples * 16 * (1 + run.actuators + run.sensors));
    let _ = writeln!(
        s,
        "# amb virtual rig log: t in s, u = control currents in A, y = sensor displacements in m, r \
        = injected excitation in A; rig config hash {config_hash}"
    );
    for c in comment {
        let _ = writeln!(s, "# {c}");
    }
    s.push('t');
    for i in 0..run.actuators {
        let _ = write!(s, ",u{}", i + 1);
    }
    for i in 0..run.sensors {
        let _ = write!(s, ",y{}", i + 1);
    }
    let excited = !run.excitation.is_empty();
    if excited {
        for i in 0..run.actuators {
            let _ = write!(s, ",r{}", i + 1);
        }
    }
    s.push('\n');
    for k in 0..samples {
        let _ = write!(s, "{:.7}", k as f64 * run.dt);
        for v in &run.u[k * run.actuators..(k + 1) * run.actuators] {
            let _ = write!(s, ",{v:.9e}");
        }
        for v in &run.y[k * run.sensors..(k + 1) * run.sensors] {
            let _ = write!(s, ",{v:.9e}");
        }
        if excited {
            for v in &run.excitation[k * run.actuators..(k + 1) * run.actuators] {
                let _ = write!(s, ",{v:.9e}");
            }
        }
        s.push('\n');
    }
    s
}
