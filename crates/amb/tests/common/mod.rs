//! Shared helpers of the CLI tests.

use std::process::Command;

/// Runs the `amb` binary: `(exit code, stdout, stderr)`.
pub fn amb(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_amb"))
        .args(args)
        .output()
        .expect("run amb");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// Parses a `--json` output or a written file; panics with the text when it is not JSON.
#[allow(dead_code)] // not every test binary reads JSON
pub fn json(out: &str) -> serde_json::Value {
    serde_json::from_str(out).unwrap_or_else(|e| panic!("not JSON ({e}): {out}"))
}
