//! Every CSV precrash writes goes through [`CsvOut`] (the `csv` crate):
//! RFC 4180 quoting where a field needs it (a comma, a quote, a line break,
//! or a leading `#`, which the readers take for a comment line), `\n` line
//! ends, numbers in Rust's shortest round-trip form and an empty field where
//! a value is not defined. Writers take any [`std::io::Write`]; opening files
//! is the caller's business. Shared by the reports (Monte Carlo samples,
//! [`crate::report::csv`]) and the protocol's outputs (`fit-theta --csv`,
//! the runs format), so that neither depends on the other for it.

use std::io::{self, Write};

/// A CSV being written to `W`, one record at a time.
pub struct CsvOut<W: Write> {
    w: csv::Writer<W>,
}

impl<W: Write> CsvOut<W> {
    /// A CSV written to `w` (buffered inside; [`CsvOut::flush`] or
    /// [`CsvOut::into_inner`] at the end).
    pub fn new(w: W) -> Self {
        Self {
            w: csv::WriterBuilder::new()
                .terminator(csv::Terminator::Any(b'\n'))
                .quote_style(csv::QuoteStyle::Necessary)
                .comment(Some(b'#'))
                // Rows of one file may differ in length only if the caller
                // says so; every writer here writes the header's length.
                .flexible(false)
                .from_writer(w),
        }
    }

    /// Writes one record.
    pub fn record<I, T>(&mut self, fields: I) -> io::Result<()>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        self.w.write_record(fields).map_err(io_error)
    }

    /// Flushes what is buffered to the writer.
    pub fn flush(&mut self) -> io::Result<()> {
        self.w.flush()
    }

    /// Flushes and returns the writer.
    pub fn into_inner(self) -> io::Result<W> {
        self.w.into_inner().map_err(|e| e.into_error())
    }
}

/// A `csv` error as an I/O error (writing fails only in the writer, or on
/// a record whose length differs from the first, a bug here).
fn io_error(e: csv::Error) -> io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => io::Error::other(format!("CSV: {other:?}")),
    }
}

/// One record as a line of text, with its `\n` (for rows rendered in
/// parallel and written in order by the caller).
pub fn line<I, T>(fields: I) -> String
where
    I: IntoIterator<Item = T>,
    T: AsRef<str>,
{
    let mut out = CsvOut::new(Vec::with_capacity(256));
    // Writing to memory fails only on a length mismatch, which a fresh
    // writer with one record cannot have.
    out.record(fields.into_iter().map(|f| f.as_ref().as_bytes().to_vec()))
        .expect("a record written to memory");
    let bytes = out.into_inner().expect("a record written to memory");
    String::from_utf8(bytes).expect("the fields are UTF-8")
}

/// A number field at full precision (Rust's shortest round-trip form), in
/// exponent form where plain digits would run long (|x| < 10⁻⁴ or ≥ 10¹⁶:
/// a χ² of 10⁻³⁰⁰ is `1e-300`, not 300 digits); empty where `x` is absent
/// or not finite.
pub fn number(x: Option<f64>) -> String {
    match x {
        Some(x) if x.is_finite() && x != 0.0 && !(1e-4..1e16).contains(&x.abs()) => {
            format!("{x:e}")
        }
        Some(x) if x.is_finite() => format!("{x}"),
        _ => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reads `text` back with the `csv` crate (headers off).
    fn records(text: &str) -> Vec<Vec<String>> {
        csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(text.as_bytes())
            .records()
            .map(|r| r.unwrap().iter().map(str::to_string).collect())
            .collect()
    }

    #[test]
    fn fields_that_need_it_are_quoted_and_read_back() {
        let fields = [
            "plain",
            "a, comma",
            "say \"hi\"",
            "two\nlines",
            "cr\r\nlf",
            "#7",
            "",
            "é ü",
        ];
        let text = line(fields);
        assert_eq!(
            text,
            "plain,\"a, comma\",\"say \"\"hi\"\"\",\"two\nlines\",\"cr\r\nlf\",\"#7\",,é ü\n"
        );
        assert_eq!(records(&text), [fields.map(str::to_string).to_vec()]);
    }

    #[test]
    fn numbers_round_trip_and_non_finite_is_empty() {
        for x in [0.1, -1.0 / 3.0, 6.02214076e23, 5e-324, 1e300] {
            assert_eq!(number(Some(x)).parse::<f64>().unwrap(), x);
        }
        assert_eq!(number(Some(f64::NAN)), "");
        assert_eq!(number(Some(f64::INFINITY)), "");
        assert_eq!(number(None), "");
    }

    #[test]
    fn a_writer_takes_any_write_and_refuses_a_ragged_record() {
        let mut out = CsvOut::new(Vec::new());
        out.record(["a", "b"]).unwrap();
        out.record(["1", "2"]).unwrap();
        // Found at the record's end, after its fields went out (a bug in
        // the caller, reported rather than written silently ragged).
        let e = out.record(["3"]).unwrap_err();
        assert!(e.to_string().contains("UnequalLengths"), "{e}");
        assert!(out.into_inner().unwrap().starts_with(b"a,b\n1,2\n"));
    }
}
