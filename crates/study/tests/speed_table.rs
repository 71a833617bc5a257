//! `amb rig run --speed-table FILE` (study::experiments::read_speed_table), read by the csv
//! crate: a byte-order mark, a header, quoted cells, comments and blank lines; a bad line is
//! an error naming its line (comments counted).

use study::experiments::read_speed_table;

fn write(text: &str) -> tempfile::NamedTempFile {
    let f = tempfile::NamedTempFile::new().unwrap();
    std::fs::write(f.path(), text).unwrap();
    f
}

#[test]
fn speed_tables_parse_and_bad_lines_are_named() {
    let f = write("\u{feff}# ramp\nt_s,rpm\n0,1000\n\n\"0.5\",\"3000\"\n1.0,3000\n");
    let p = read_speed_table(f.path()).unwrap();
    let s = format!("{p:?}");
    assert!(s.contains("3000") && s.contains("0.5"), "{s}");
    let f = write("# ramp\nt_s,rpm\n0,1000\n0.5,fast\n");
    let e = read_speed_table(f.path()).unwrap_err().to_string();
    assert!(e.contains("line 4") && e.contains("fast"), "{e}");
}
