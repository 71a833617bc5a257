//! `synthesis::export` against the `runtime` crate (issue 18): the C99 source compiled by
//! the system gcc with `-std=c99 -Wall -Wextra -Werror -pedantic` and run on a recorded
//! sensor sequence gives the runtime's commands (f64 to 1e-12 relative, f32 to the f32
//! runtime's to 1e-6); the MAT file read back by an independent reader (`matfile`) holds the
//! matrices exactly; bad controllers are typed errors.

use lti::rng::Xorshift64;
use lti::sim::fused_matrix;
use lti::{Mat, StateSpace, TimeDomain};
use runtime::state_space::{Controller, Dims};
use synthesis::export::{c_source, write_mat, ExportedController, Precision};

const DT: f64 = 1e-4;
const LIMIT: f64 = 0.5;
const STEPS: usize = 3000;

fn controller(n: usize) -> StateSpace {
    let mut r = Xorshift64::new(42);
    let mut a = Mat::from_fn(n, n, |_, _| r.normal());
    let f = a.norm_l2();
    a = &a * faer::Scale(0.95 / f);
    let b = Mat::from_fn(n, 4, |_, _| r.normal());
    let c = Mat::from_fn(4, n, |_, _| r.normal());
    let d = Mat::from_fn(4, 4, |_, _| 0.1 * r.normal());
    StateSpace::new(a, b, c, d, TimeDomain::Discrete(DT)).unwrap()
}

fn sensors() -> Vec<f64> {
    let mut r = Xorshift64::new(7);
    (0..STEPS * 4).map(|_| 0.3 * r.normal()).collect()
}

/// The runtime's commands for the exported controller (with its limits and anti-windup).
fn runtime_commands<T: runtime::Real>(e: &ExportedController) -> Vec<T> {
    let k = &e.controller;
    let (n, m, p) = (k.order(), k.inputs(), k.outputs());
    let cast = |v: Vec<f64>| v.into_iter().map(T::from_f64).collect::<Vec<T>>();
    let l = lti::matrix::to_col_major(e.antiwindup_matrix().unwrap().as_ref());
    let lim = e.limit.unwrap();
    let mut rt = Controller::new(
        Dims {
            states: n,
            inputs: m,
            outputs: p,
        },
        cast(fused_matrix(k)),
        Some(cast(l)),
        Some((cast(vec![-lim; p]), cast(vec![lim; p]))),
        vec![T::ZERO; n + m],
        vec![T::ZERO; p + n],
        vec![T::ZERO; p],
    )
    .unwrap();
    let mut out = Vec::new();
    let mut u = vec![T::ZERO; p];
    for y in sensors().chunks_exact(4) {
        let y: Vec<T> = y.iter().map(|&v| T::from_f64(v)).collect();
        rt.step(&y, &mut u);
        out.extend_from_slice(&u);
    }
    out
}

/// Compiles the exported source with a driver that steps it over `sensors()` and prints
/// every command with 17 significant digits.
fn c_commands(e: &ExportedController, precision: Precision) -> Vec<f64> {
    let dir = tempfile::tempdir().unwrap();
    let (h, c) = c_source(e, "kamb", precision).unwrap();
    std::fs::write(dir.path().join("kamb.h"), h).unwrap();
    std::fs::write(dir.path().join("kamb.c"), c).unwrap();
    let data: Vec<String> = sensors().iter().map(|v| format!("{v:?}")).collect();
    let driver = format!(
        "#include <stdio.h>\n#include \"kamb.h\"\nstatic const double ys[{len}] = {{{list}}};\n\
         int main(void)\n{{\n    int k, i, sat = 0;\n    amb_real y[4], u[4];\n    kamb_reset();\n\
         \x20   for (k = 0; k < {STEPS}; ++k) {{\n        for (i = 0; i < 4; ++i) {{\n            y[i] = (amb_real)ys[4 * k + i];\n        }}\n\
         \x20       sat += kamb_step(y, u);\n        for (i = 0; i < 4; ++i) {{\n            printf(\"%.17g\\n\", (double)u[i]);\n        }}\n    }}\n\
         \x20   fprintf(stderr, \"%d\\n\", sat);\n    return 0;\n}}\n",
        len = data.len(),
        list = data.join(",")
    );
    std::fs::write(dir.path().join("main.c"), driver).unwrap();
    let exe = dir.path().join("prog");
    let out = std::process::Command::new("gcc")
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-O2",
            "main.c",
            "kamb.c",
            "-o",
        ])
        .arg(&exe)
        .current_dir(dir.path())
        .output()
        .expect("the system gcc (issue 18's C export test needs it)");
    assert!(
        out.status.success(),
        "gcc -std=c99 -Wall -Wextra -Werror -pedantic failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = std::process::Command::new(&exe).output().unwrap();
    assert!(run.status.success());
    let saturated: usize = String::from_utf8_lossy(&run.stderr).trim().parse().unwrap();
    assert!(
        saturated > 0,
        "the sequence must exercise the saturation and anti-windup"
    );
    String::from_utf8_lossy(&run.stdout)
        .lines()
        .map(|l| l.parse().unwrap())
        .collect()
}

fn exported() -> ExportedController {
    ExportedController::new(&controller(30), (4, 4), Some(LIMIT)).unwrap()
}

#[test]
fn c99_export_equals_the_runtime_in_f64_and_f32() {
    let e = exported();
    let c64 = c_commands(&e, Precision::F64);
    let r64: Vec<f64> = runtime_commands(&e);
    assert_eq!(c64.len(), r64.len());
    let scale = r64.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for (i, (a, b)) in c64.iter().zip(&r64).enumerate() {
        // Issue 18: 1e-12 relative (same products in the same order; %.17g round-trips).
        assert!((a - b).abs() <= 1e-12 * scale, "C f64 vs runtime at {i}: {a} vs {b}");
    }
    let c32 = c_commands(&e, Precision::F32);
    let r32: Vec<f32> = runtime_commands(&e);
    for (i, (a, b)) in c32.iter().zip(&r32).enumerate() {
        // Same f32 arithmetic in the same order (C evaluates float in float on x86-64 SSE,
        // FLT_EVAL_METHOD 0): equal to f32 rounding of the sum, 1e-6 of the scale.
        assert!(
            (a - *b as f64).abs() <= 1e-6 * scale,
            "C f32 vs runtime f32 at {i}: {a} vs {b}"
        );
        // And f32 against f64: the bound stated in the note, 1e-4 of the largest command.
        assert!(
            (a - r64[i]).abs() <= 1e-4 * scale,
            "C f32 vs f64 at {i}: {a} vs {}",
            r64[i]
        );
    }
}

#[test]
fn mat_file_round_trip_with_an_independent_reader() {
    let e = exported();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("k.mat");
    write_mat(&e, &path).unwrap();
    let f = matfile::MatFile::parse(std::fs::File::open(&path).unwrap()).unwrap();
    let k = &e.controller;
    let l = e.antiwindup_matrix().unwrap();
    for (name, m) in [("A", k.a()), ("B", k.b()), ("C", k.c()), ("D", k.d()), ("L", &l)] {
        let arr = f
            .find_by_name(name)
            .unwrap_or_else(|| panic!("variable {name} missing"));
        assert_eq!(arr.size(), &vec![m.nrows(), m.ncols()], "{name} size");
        match arr.data() {
            matfile::NumericData::Double { real, imag: None } => {
                assert_eq!(real, &lti::matrix::to_col_major(m.as_ref()), "{name} values");
            }
            other => panic!("{name}: not a real double array: {other:?}"),
        }
    }
    match f.find_by_name("Ts").map(|a| a.data()) {
        Some(matfile::NumericData::Double { real, .. }) => assert_eq!(real, &vec![DT]),
        other => panic!("Ts: {other:?}"),
    }
}

#[test]
fn bad_controllers_are_typed_errors() {
    let k = controller(6);
    let cont = StateSpace::continuous(k.a().clone(), k.b().clone(), k.c().clone(), k.d().clone()).unwrap();
    let e = ExportedController::new(&cont, (4, 4), None).unwrap_err().to_string();
    assert!(e.contains("continuous") && e.contains("--tustin"), "{e}");
    let e = ExportedController::new(&k, (4, 2), None).unwrap_err().to_string();
    assert!(e.contains("(4, 2)") && e.contains("(4, 4)"), "{e}");
    let e = ExportedController::new(&k, (4, 4), Some(f64::INFINITY))
        .unwrap_err()
        .to_string();
    assert!(e.contains("limit"), "{e}");
    let e = c_source(&exported(), "1bad", Precision::F64).unwrap_err().to_string();
    assert!(e.contains("prefix"), "{e}");
}
