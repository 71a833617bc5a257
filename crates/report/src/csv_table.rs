//! CSV tables (the report's data files and the CLI's `--csv` outputs) written with the `csv`
//! crate: a header row, fields quoted where they need it, and `#` comment lines before the
//! header, which amb's readers (and pandas' `comment="#"`) skip.

use crate::error::{ReportError, Result};

/// A table being built: comment lines, a header, rows of text fields of the header's width.
#[derive(Debug, Clone, Default)]
pub struct CsvTable {
    what: String,
    comments: Vec<String>,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl CsvTable {
    /// An empty table with `header`; `what` names it in errors.
    pub fn new(what: &str, header: Vec<String>) -> Self {
        CsvTable {
            what: what.to_string(),
            header,
            ..Self::default()
        }
    }

    /// Adds a `# ` comment line (a newline in `text` starts another comment line).
    pub fn comment(&mut self, text: &str) {
        self.comments.extend(text.lines().map(str::to_string));
    }

    /// Adds a row; the writer refuses rows of another width than the header.
    pub fn row(&mut self, fields: Vec<String>) {
        self.rows.push(fields);
    }

    /// The CSV bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        for c in &self.comments {
            out.extend_from_slice(format!("# {c}\n").as_bytes());
        }
        let err = |source| ReportError::Csv {
            what: self.what.clone(),
            source,
        };
        {
            let mut w = csv::Writer::from_writer(&mut out);
            w.write_record(&self.header).map_err(err)?;
            for r in &self.rows {
                w.write_record(r).map_err(err)?;
            }
            w.flush().map_err(|e| err(e.into()))?;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_quote_what_needs_it_and_read_back_with_the_csv_crate() {
        let mut t = CsvTable::new("test", vec!["name".into(), "value".into()]);
        t.comment("units: m\nsecond line");
        t.row(vec!["a, b".into(), "1.5".into()]);
        t.row(vec!["say \"hi\"".into(), "-2e-3".into()]);
        let bytes = t.to_bytes().unwrap();
        let text = String::from_utf8(bytes.clone()).unwrap();
        assert!(text.starts_with("# units: m\n# second line\nname,value\n"), "{text}");
        let mut rd = csv::ReaderBuilder::new().comment(Some(b'#')).from_reader(&bytes[..]);
        let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
        assert_eq!(&rows[0][0], "a, b");
        assert_eq!(&rows[1][0], "say \"hi\"");
        assert_eq!(rows[1][1].parse::<f64>().unwrap(), -2e-3);
        // A row of the wrong width is an error naming the table, not a malformed file.
        t.row(vec!["only one".into()]);
        let e = t.to_bytes().unwrap_err().to_string();
        assert!(e.contains("CSV table test"), "{e}");
    }
}
