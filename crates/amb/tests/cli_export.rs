//! `amb export` and MAT logs end to end (issue 18): files written, replaced only when amb
//! wrote them, bad controllers and logs as one-line errors naming the flag or variable.

mod common;
use common::amb;

/// A 2-state discrete 4 x 4 controller in the rig's convention, as lti serialises it.
fn controller_json(dt: Option<f64>, outputs: usize) -> String {
    let row = |k: usize| format!("[{}]", vec!["0.01"; k].join(","));
    let rows = |r: usize, k: usize| format!("[{}]", vec![row(k); r].join(","));
    format!(
        "{{\"a\":[[0.5,0.1],[0.0,0.3]],\"b\":{},\"c\":{},\"d\":{},\"dt\":{}}}",
        rows(2, 4),
        rows(outputs, 2),
        rows(outputs, 4),
        dt.map_or("null".into(), |v| format!("{v:?}"))
    )
}

#[test]
fn export_writes_c_mat_and_json_and_replaces_only_its_own_files() {
    let dir = tempfile::tempdir().unwrap();
    let k = dir.path().join("k.json");
    std::fs::write(&k, controller_json(Some(1e-4), 4)).unwrap();
    let out = dir.path().join("out");
    let (ks, os) = (k.to_str().unwrap(), out.to_str().unwrap());
    for format in ["c", "mat", "json"] {
        let (code, stdout, err) = amb(&[
            "export",
            "--controller",
            ks,
            "--format",
            format,
            "--precision",
            "f32",
            "--limit-a",
            "2",
            "--out",
            os,
            "--json",
        ]);
        assert_eq!(code, 0, "{format}: {err}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(v["states"], 2, "{v}");
        for f in v["files"].as_array().unwrap() {
            assert!(std::path::Path::new(f.as_str().unwrap()).exists(), "{f}");
        }
    }
    let h = std::fs::read_to_string(out.join("amb_controller.h")).unwrap();
    assert!(
        h.contains("typedef float amb_real;") && h.contains("amb_controller_step"),
        "{h}"
    );
    // Exporting again replaces amb's own text files; a MAT file is never replaced.
    let (code, _, err) = amb(&["export", "--controller", ks, "--format", "c", "--out", os]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = amb(&["export", "--controller", ks, "--format", "mat", "--out", os]);
    assert_eq!(code, 2);
    assert!(err.contains("amb_controller.mat exists"), "{err}");
    // A file of the user's with the same name is not touched.
    std::fs::write(out.join("mine.c"), "int mine;\n").unwrap();
    let (code, _, err) = amb(&[
        "export",
        "--controller",
        ks,
        "--format",
        "c",
        "--name",
        "mine",
        "--out",
        os,
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("not written by amb export"), "{err}");
    assert_eq!(std::fs::read_to_string(out.join("mine.c")).unwrap(), "int mine;\n");
    assert!(!out.join("mine.h").exists());
}

#[test]
fn bad_controllers_and_mat_logs_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let os = out.to_str().unwrap();
    for (name, json, want) in [
        ("continuous", controller_json(None, 4), "--tustin"),
        ("two_outputs", controller_json(Some(1e-4), 2), "(4, 4)"),
        ("slow", controller_json(Some(1e-3), 4), "sample time"),
    ] {
        let k = dir.path().join(format!("{name}.json"));
        std::fs::write(&k, json).unwrap();
        let (code, _, err) = amb(&[
            "export",
            "--controller",
            k.to_str().unwrap(),
            "--format",
            "c",
            "--out",
            os,
        ]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(want), "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
    }
    // A MAT log without y: the error names the file and the variable.
    let log = dir.path().join("log.mat");
    let mut f = matrw::MatFile::new();
    let col = |v: Vec<f64>| {
        let n = v.len();
        matrw::MatVariable::NumericArray(matrw::NumericArray::new(vec![n, 1], matrw::MatlabType::F64(v), None).unwrap())
    };
    f.insert("t", col((0..100).map(|k| k as f64 * 1e-4).collect()));
    f.insert("u", col(vec![0.0; 100]));
    matrw::save_matfile_v7(log.to_str().unwrap(), f, false).unwrap();
    let (code, _, err) = amb(&["identify", "--data", log.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("log.mat") && err.contains("variable y"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn an_lpv_controller_file_exports_its_vertex_set() {
    let dir = tempfile::tempdir().unwrap();
    let k = controller_json(None, 4).replace("0.5,0.1],[0.0,0.3", "-200.0,10.0],[0.0,-300.0");
    let file = dir.path().join("k_lpv.json");
    std::fs::write(
        &file,
        format!(
            "{{\"scheduling\":\"rotor speed (rad/s)\",\"range\":[0.0,1047.0],\"vertices\":[{k},{k}],\
             \"gamma\":1.5,\"gamma_opt\":1.4,\"rate_bound\":null}}"
        ),
    )
    .unwrap();
    let out = dir.path().join("fw");
    for format in ["c", "mat"] {
        let (code, stdout, err) = amb(&[
            "export",
            "--controller",
            file.to_str().unwrap(),
            "--format",
            format,
            "--out",
            out.to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(code, 0, "{format}: {err}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(v["states"], 2);
    }
    // Both vertices' fused matrices in one table (2 x 6 x 6 entries), named in the header;
    // a file without `method` (written before there were grids) reads as polytopic.
    let c = std::fs::read_to_string(out.join("amb_controller.c")).unwrap();
    let h = std::fs::read_to_string(out.join("amb_controller.h")).unwrap();
    assert!(c.contains("fused[72]"), "vertex matrices in the C source:\n{c}");
    assert!(h.contains("2 vertices"), "{h}");
    assert!(out.join("amb_controller.mat").exists());
}
