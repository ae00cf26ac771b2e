//! The document being written: raw markup, escaped text, paragraphs, tables
//! and figures.

use std::fmt::Write;

use crate::report::figure::FigureError;
use crate::report::markup::escape;

/// The HTML written so far.
pub(super) struct Doc {
    pub(super) o: String,
}

impl Doc {
    pub(super) fn raw(&mut self, s: &str) {
        self.o.push_str(s);
    }

    pub(super) fn text(&mut self, s: &str) {
        self.o.push_str(&escape(s));
    }

    pub(super) fn p(&mut self, class: &str, s: &str) {
        if class.is_empty() {
            let _ = writeln!(self.o, "<p>{}</p>", escape(s));
        } else {
            let _ = writeln!(self.o, "<p class=\"{class}\">{}</p>", escape(s));
        }
    }

    /// A table with a header row; cells are escaped; a cell starting with
    /// `#` is right-aligned (a number), with `!` flagged.
    pub(super) fn table(&mut self, class: &str, head: &[&str], rows: &[Vec<String>]) {
        let _ = writeln!(self.o, "<table class=\"{class}\"><thead><tr>");
        for h in head {
            let (cls, h) = match h.strip_prefix('#') {
                Some(h) => (" class=\"num\"", h),
                None => ("", *h),
            };
            let _ = write!(self.o, "<th{cls}>{}</th>", escape(h));
        }
        self.raw("</tr></thead><tbody>\n");
        for r in rows {
            self.raw("<tr>");
            for c in r {
                let (cls, c) = if let Some(c) = c.strip_prefix('#') {
                    (" class=\"num\"", c)
                } else if let Some(c) = c.strip_prefix('!') {
                    (" class=\"flag\"", c)
                } else {
                    ("", c.as_str())
                };
                let _ = write!(self.o, "<td{cls}>{}</td>", escape(c));
            }
            self.raw("</tr>\n");
        }
        self.raw("</tbody></table>\n");
    }

    pub(super) fn figure(&mut self, svg: Result<String, FigureError>, caption: &str) {
        self.raw("<figure>\n");
        match svg {
            Ok(s) => self.raw(&s),
            Err(e) => {
                let _ = write!(self.o, "<p class=\"error\">{}</p>", escape(&e.to_string()));
            }
        }
        let _ = writeln!(
            self.o,
            "<figcaption>{}</figcaption></figure>",
            escape(caption)
        );
    }

    pub(super) fn h2(&mut self, id: &str, title: &str) {
        let _ = writeln!(self.o, "<h2 id=\"{id}\">{}</h2>", escape(title));
    }

    pub(super) fn h3(&mut self, title: &str) {
        let _ = writeln!(self.o, "<h3>{}</h3>", escape(title));
    }

    pub(super) fn absent(&mut self, s: &str) {
        let _ = writeln!(self.o, "<p class=\"absent\">{}</p>", escape(s));
    }
}
