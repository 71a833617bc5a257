//! A small HTML page builder: sections of paragraphs, tables, figures and preformatted
//! blocks, written as one self-contained `index.html` next to its SVG figures, with a table
//! of contents linking the sections and every figure linking its full-size file.

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// An HTML page under construction.
#[derive(Debug, Default)]
pub struct Page {
    title: String,
    body: String,
    sections: Vec<String>,
}

impl Page {
    /// New page with a title.
    pub fn new(title: &str) -> Self {
        Page {
            title: title.to_string(),
            ..Self::default()
        }
    }
    /// Section heading (listed in the table of contents, anchor `s1`, `s2`, ...).
    pub fn heading(&mut self, text: &str) {
        self.sections.push(text.to_string());
        self.body += &format!("<h2 id=\"s{}\">{}</h2>\n", self.sections.len(), esc(text));
    }
    /// Sub-heading.
    pub fn subheading(&mut self, text: &str) {
        self.body += &format!("<h3>{}</h3>\n", esc(text));
    }
    /// A paragraph of plain text.
    pub fn para(&mut self, text: &str) {
        self.body += &format!("<p>{}</p>\n", esc(text));
    }
    /// A table with a header row.
    pub fn table(&mut self, caption: &str, header: &[&str], rows: &[Vec<String>]) {
        self.body += &format!("<table><caption>{}</caption>\n<tr>", esc(caption));
        for h in header {
            self.body += &format!("<th>{}</th>", esc(h));
        }
        self.body += "</tr>\n";
        for r in rows {
            self.body += "<tr>";
            for c in r {
                self.body += &format!("<td>{}</td>", esc(c));
            }
            self.body += "</tr>\n";
        }
        self.body += "</table>\n";
    }
    /// A figure referencing a file relative to the report folder.
    pub fn figure(&mut self, src: &str, caption: &str) {
        self.body += &format!(
            "<figure><a href=\"{s}\"><img src=\"{s}\" alt=\"{c}\"></a><figcaption>{c}</figcaption></figure>\n",
            s = esc(src),
            c = esc(caption)
        );
    }
    /// Preformatted text.
    pub fn pre(&mut self, text: &str) {
        self.body += &format!("<pre>{}</pre>\n", esc(text));
    }
    /// The finished HTML document.
    pub fn html(&self) -> String {
        let contents: String = self
            .sections
            .iter()
            .enumerate()
            .map(|(k, t)| format!("<li><a href=\"#s{}\">{}</a></li>", k + 1, esc(t)))
            .collect();
        let nav = if contents.is_empty() {
            String::new()
        } else {
            format!("<nav><h2>Contents</h2><ul>{contents}</ul></nav>\n")
        };
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\n<style>\
body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}\
table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}}\
caption{{font-weight:bold;text-align:left;padding:4px 0}}figure{{margin:1em 0}}img{{max-width:100%}}\
pre{{background:#f6f6f6;padding:8px;overflow-x:auto}}</style></head><body>\n<h1>{t}</h1>\n{nav}{b}</body></html>\n",
            t = esc(&self.title),
            b = self.body
        )
    }
}
