//! Rig logs from MAT files read as the same data as the CSV log, and bad MAT logs as typed
//! errors naming the variable (issue 18, item 3). The files are written with `matrw` as
//! MATLAB's `save` lays them out: samples in rows.

use ident::data::{parse_csv, Columns};
use ident::error::IdentError;
use ident::mat::read_mat_log;

const N: usize = 50;
const DT: f64 = 1e-4;

fn matrix(rows: usize, cols: usize, f: impl Fn(usize, usize) -> f64) -> matrw::MatVariable {
    let v: Vec<f64> = (0..cols)
        .flat_map(|c| (0..rows).map(move |r| (r, c)))
        .map(|(r, c)| f(r, c))
        .collect();
    matrw::MatVariable::NumericArray(
        matrw::NumericArray::new(vec![rows, cols], matrw::MatlabType::F64(v), None).unwrap(),
    )
}

fn u(k: usize, c: usize) -> f64 {
    ((k * 7 + c * 3) as f64 * 0.37).sin()
}

fn y(k: usize, c: usize) -> f64 {
    1e-5 * ((k * 5 + c) as f64 * 0.11).cos()
}

fn write(path: &std::path::Path, vars: Vec<(&str, matrw::MatVariable)>) {
    let mut f = matrw::MatFile::new();
    for (name, v) in vars {
        f.insert(name, v);
    }
    matrw::save_matfile_v7(path.to_str().unwrap(), f, false).unwrap();
}

#[test]
fn mat_log_reads_as_the_csv_log() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("t,u1,u2,y1,y2,y3\n");
    for k in 0..N {
        csv += &format!(
            "{:?},{:?},{:?},{:?},{:?},{:?}\n",
            k as f64 * DT,
            u(k, 0),
            u(k, 1),
            y(k, 0),
            y(k, 1),
            y(k, 2)
        );
    }
    let from_csv = parse_csv(&csv, &Columns::default()).unwrap();
    let path = dir.path().join("log.mat");
    write(
        &path,
        vec![
            ("t", matrix(N, 1, |k, _| k as f64 * DT)),
            ("u", matrix(N, 2, u)),
            // Channels x samples, as some loggers store it: transposed on reading.
            ("y", matrix(3, N, |c, k| y(k, c))),
        ],
    );
    let from_mat = read_mat_log(&path).unwrap();
    assert_eq!((from_mat.nu, from_mat.ny, from_mat.len()), (2, 3, N));
    assert_eq!(from_mat.u, from_csv.u, "u");
    assert_eq!(from_mat.y, from_csv.y, "y");
    assert!(
        (from_mat.dt - from_csv.dt).abs() <= 1e-15,
        "dt {} vs {}",
        from_mat.dt,
        from_csv.dt
    );
}

/// Named variables of one MAT file.
type Vars = Vec<(&'static str, matrw::MatVariable)>;

#[test]
fn bad_mat_logs_name_the_variable() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, Vars, &str)> = vec![
        ("no_t", vec![("u", matrix(N, 2, u)), ("y", matrix(N, 3, y))], "t"),
        (
            "no_y",
            vec![("t", matrix(N, 1, |k, _| k as f64 * DT)), ("u", matrix(N, 2, u))],
            "y",
        ),
        (
            "short_u",
            vec![
                ("t", matrix(N, 1, |k, _| k as f64 * DT)),
                ("u", matrix(N - 1, 2, u)),
                ("y", matrix(N, 3, y)),
            ],
            "u",
        ),
        (
            "jitter",
            vec![
                (
                    "t",
                    matrix(N, 1, |k, _| k as f64 * DT + if k == 10 { 5e-5 } else { 0.0 }),
                ),
                ("u", matrix(N, 2, u)),
                ("y", matrix(N, 3, y)),
            ],
            "t",
        ),
    ];
    for (name, vars, variable) in cases {
        let path = dir.path().join(format!("{name}.mat"));
        write(&path, vars);
        match read_mat_log(&path) {
            Err(IdentError::MatLog { variable: v, reason }) => {
                assert_eq!(v, variable, "{name}: {reason}");
            }
            other => panic!("{name}: expected a MatLog error naming {variable}, got {other:?}"),
        }
    }
    let junk = dir.path().join("junk.mat");
    std::fs::write(&junk, b"not a MAT file").unwrap();
    assert!(matches!(read_mat_log(&junk), Err(IdentError::MatLog { .. })));
}
