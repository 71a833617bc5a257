//! The exported scheduled (LPV) controller against the `runtime` crate's LPV step (issue
//! 18): C99 compiled by the system gcc with `-std=c99 -Wall -Wextra -Werror -pedantic`, run
//! with the scheduling parameter swept across and beyond the range (f64 to 1e-12 relative),
//! and the vertex set as a MAT file read back by the independent `matfile` reader.

use lti::rng::Xorshift64;
use lti::sim::fused_matrix;
use lti::{Mat, StateSpace};
use runtime::lpv::LpvController as RuntimeLpv;
use runtime::state_space::Dims;
use synthesis::export::{c_source_lpv, write_mat_lpv, ExportedLpv, Precision};
use synthesis::lpv::{LpvController, ScheduleMethod};

const STEPS: usize = 2000;

/// A continuous, stable vertex controller (seeded), `u = K (r - y)` as the synthesis gives.
fn vertex(seed: u64, n: usize) -> StateSpace {
    let mut r = Xorshift64::new(seed);
    let a = Mat::from_fn(n, n, |i, j| {
        if i == j {
            -200.0 - 50.0 * i as f64
        } else {
            20.0 * r.normal()
        }
    });
    let b = Mat::from_fn(n, 4, |_, _| 100.0 * r.normal());
    let c = Mat::from_fn(4, n, |_, _| r.normal());
    let d = Mat::from_fn(4, 4, |_, _| 0.1 * r.normal());
    StateSpace::continuous(a, b, c, d).unwrap()
}

fn lpv() -> ExportedLpv {
    let k = LpvController {
        scheduling: "rotor speed (rad/s)".into(),
        range: [0.0, 1047.0],
        // Three vertices: the grid case (two segments) as well as the polytopic one.
        vertices: vec![vertex(1, 8), vertex(2, 8), vertex(3, 8)],
        method: ScheduleMethod::Interpolated,
        gamma: 1.0,
        gamma_opt: 1.0,
        rate_bound: None,
    };
    ExportedLpv::new(&k, 1e-4, (4, 4)).unwrap()
}

/// `(y, p)` per step: random sensors, the speed ramping from -100 to 1200 rad/s.
fn inputs() -> Vec<([f64; 4], f64)> {
    let mut r = Xorshift64::new(9);
    (0..STEPS)
        .map(|k| {
            let y = [r.normal(), r.normal(), r.normal(), r.normal()].map(|v| 1e-5 * v);
            (y, -100.0 + 1300.0 * k as f64 / STEPS as f64)
        })
        .collect()
}

#[test]
fn c99_lpv_export_equals_the_runtime() {
    let e = lpv();
    let (n, m, p) = (8, 4, 4);
    let mut rt = RuntimeLpv::new(
        Dims {
            states: n,
            inputs: m,
            outputs: p,
        },
        e.vertices.iter().flat_map(fused_matrix).collect::<Vec<f64>>(),
        (e.range[0], e.range[1]),
        vec![0.0; n + m],
        vec![0.0; p + n],
    )
    .unwrap();
    let mut want = Vec::new();
    let mut clamped = 0;
    let mut u = [0.0; 4];
    for (y, sp) in inputs() {
        clamped += rt.step(&y, sp, &mut u).schedule_clamped as usize;
        want.extend_from_slice(&u);
    }
    assert!(clamped > 0, "the ramp must leave the range at both ends");
    let dir = tempfile::tempdir().unwrap();
    let (h, c) = c_source_lpv(&e, "klpv", Precision::F64).unwrap();
    std::fs::write(dir.path().join("klpv.h"), h).unwrap();
    std::fs::write(dir.path().join("klpv.c"), c).unwrap();
    let data: Vec<String> = inputs()
        .iter()
        .flat_map(|(y, sp)| {
            y.iter()
                .chain(std::iter::once(sp))
                .map(|v| format!("{v:?}"))
                .collect::<Vec<_>>()
        })
        .collect();
    let driver = format!(
        "#include <stdio.h>\n#include \"klpv.h\"\nstatic const double in[{len}] = {{{list}}};\n\
         int main(void)\n{{\n    int k, i, clamped = 0;\n    amb_real y[4], u[4];\n    klpv_reset();\n\
         \x20   for (k = 0; k < {STEPS}; ++k) {{\n        for (i = 0; i < 4; ++i) {{\n            y[i] = in[5 * k + i];\n        }}\n\
         \x20       clamped += klpv_step(y, in[5 * k + 4], u);\n        for (i = 0; i < 4; ++i) {{\n            printf(\"%.17g\\n\", (double)u[i]);\n        }}\n    }}\n\
         \x20   fprintf(stderr, \"%d\\n\", clamped);\n    return 0;\n}}\n",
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
            "klpv.c",
            "-o",
        ])
        .arg(&exe)
        .current_dir(dir.path())
        .output()
        .expect("the system gcc");
    assert!(
        out.status.success(),
        "gcc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = std::process::Command::new(&exe).output().unwrap();
    let c_clamped: usize = String::from_utf8_lossy(&run.stderr).trim().parse().unwrap();
    assert_eq!(c_clamped, clamped, "clamped steps, C vs runtime");
    let got: Vec<f64> = String::from_utf8_lossy(&run.stdout)
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    let scale = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert_eq!(got.len(), want.len());
    for (i, (a, b)) in got.iter().zip(&want).enumerate() {
        assert!((a - b).abs() <= 1e-12 * scale, "C LPV vs runtime at {i}: {a} vs {b}");
    }
}

#[test]
fn lpv_vertex_set_as_a_mat_file() {
    let e = lpv();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("k.mat");
    write_mat_lpv(&e, &path).unwrap();
    let f = matfile::MatFile::parse(std::fs::File::open(&path).unwrap()).unwrap();
    let a = f.find_by_name("A").unwrap();
    assert_eq!(a.size(), &vec![8, 8, 3]);
    match a.data() {
        matfile::NumericData::Double { real, .. } => {
            let want: Vec<f64> = e
                .vertices
                .iter()
                .flat_map(|v| lti::matrix::to_col_major(v.a().as_ref()))
                .collect();
            assert_eq!(real, &want);
        }
        other => panic!("A: {other:?}"),
    }
    match f.find_by_name("p_range").map(|a| a.data()) {
        Some(matfile::NumericData::Double { real, .. }) => assert_eq!(real, &vec![0.0, 1047.0]),
        other => panic!("p_range: {other:?}"),
    }
}
