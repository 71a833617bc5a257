//! CSV input (issue 5): the rig's log format and named columns parse; missing columns,
//! non-numeric cells, non-finite values, ragged rows and a non-uniform sample time are typed
//! errors naming the line and the column.

use ident::data::{parse_csv, Columns};
use ident::IdentError;

const LOG: &str = "# amb virtual rig log: ...\n# speed 6000 \
    rpm\nt,u1,u2,y1,y2,r1,r2\n0.0000000,1,2,3,4,0.1,0.2\n0.0001000,5,6,7,8,0.3,0.4\n0.0002000,9,10,11,12,0.5,0.6\n";

#[test]
fn rig_log_and_named_columns() {
    let d = parse_csv(LOG, &Columns::default()).unwrap();
    assert_eq!((d.nu, d.ny, d.len()), (2, 2, 3));
    assert!((d.dt - 1e-4).abs() < 1e-12);
    assert_eq!(d.u, vec![1.0, 2.0, 5.0, 6.0, 9.0, 10.0]);
    assert_eq!(d.r, vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
    let cols = Columns {
        inputs: vec!["u2".into()],
        outputs: vec!["y1".into(), "y2".into()],
        ..Columns::default()
    };
    let d = parse_csv(LOG, &cols).unwrap();
    assert_eq!((d.nu, d.ny), (1, 2));
    assert_eq!(d.u, vec![2.0, 6.0, 10.0]);
}

fn csv_err(text: &str) -> (usize, String, String) {
    match parse_csv(text, &Columns::default()) {
        Err(IdentError::Csv { line, column, reason }) => (line, column, reason),
        other => panic!("expected a CSV error, got {other:?}"),
    }
}

#[test]
fn errors_name_line_and_column() {
    let missing = parse_csv(
        "t,u1,y1\n0,1,2\n0.1,1,2\n",
        &Columns {
            inputs: vec!["u7".into()],
            ..Columns::default()
        },
    );
    assert!(
        matches!(missing, Err(IdentError::Csv { line: 1, ref column, .. }) if column == "u7"),
        "{missing:?}"
    );
    let (line, col, _) = csv_err("t,u1,y1\n0,1,2\n0.1,abc,2\n");
    assert_eq!((line, col.as_str()), (3, "u1"));
    let (line, col, reason) = csv_err("t,u1,y1\n0,1,2\n0.1,1,NaN\n");
    assert_eq!((line, col.as_str()), (3, "y1"));
    assert!(reason.contains("non-finite"));
    let (line, _, reason) = csv_err("t,u1,y1\n0,1,2\n0.1,1\n");
    assert_eq!(line, 3);
    assert!(reason.contains("cells"));
    let (line, col, reason) = csv_err("t,u1,y1\n0,1,2\n0.1,1,2\n0.25,1,2\n0.3,1,2\n");
    assert_eq!(col, "t");
    assert!(reason.contains("non-uniform") && line >= 3, "{line} {reason}");
}

/// Issue 19: the `csv` crate reads what the hand-written splitter did not: a UTF-8
/// byte-order mark, quoted cells, blank lines; duplicate column names are an error naming the
/// column, and line numbers count the comment lines.
#[test]
fn byte_order_mark_quotes_and_duplicate_columns() {
    let text = "\u{feff}# log\n\"t\",\"u1\",y1\n0,\"1\",2\n\n0.1,1,3\n";
    let d = parse_csv(text, &Columns::default()).unwrap();
    assert_eq!((d.nu, d.ny, d.len()), (1, 1, 2));
    assert_eq!(d.y, vec![2.0, 3.0]);
    let (line, col, reason) = csv_err("# a comment\nt,u1,u1,y1\n0,1,2,3\n");
    assert_eq!((line, col.as_str()), (2, "u1"));
    assert!(reason.contains("duplicate"), "{reason}");
    let (line, col, _) = csv_err("# a comment\n# another\nt,u1,y1\n0,1,2\n0.1,x,2\n");
    assert_eq!((line, col.as_str()), (5, "u1"));
}
