//! Monte Carlo samples as CSV (`docs/output.md`, "Samples CSV"), through
//! the one CSV writer, [`CsvOut`](crate::report::csv::CsvOut) (re-exported
//! here from the crate's `csv_out`, which the protocol's outputs share).

use std::io::{self, Write};

pub use crate::csv_out::{CsvOut, line, number};
use crate::estimation::montecarlo::{COLUMNS, MonteCarlo};
use crate::units;

/// Writes the samples to `w`: `sample,ok,chi2,` then [`COLUMNS`] (headings
/// in degrees), one row per sample, empty fields where a value is not defined.
pub fn write_samples<W: Write>(mc: &MonteCarlo, w: W) -> io::Result<W> {
    let mut out = CsvOut::new(w);
    out.record(["sample", "ok", "chi2"].into_iter().chain(COLUMNS))?;
    for s in &mc.samples {
        let mut row = vec![s.index.to_string(), s.ok.to_string(), number(Some(s.chi2))];
        row.extend(s.values.iter().enumerate().map(|(c, v)| {
            let v = if c == 2 || c == 3 { units::deg(*v) } else { *v };
            number(Some(v))
        }));
        out.record(&row)?;
    }
    out.into_inner()
}

/// The samples CSV as text ([`write_samples`] into memory).
pub fn samples(mc: &MonteCarlo) -> String {
    let bytes = write_samples(mc, Vec::new()).expect("writing to memory");
    String::from_utf8(bytes).expect("the fields are UTF-8")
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
    fn the_samples_csv_reads_back_with_its_header_and_values() {
        use crate::estimation::montecarlo::Sample;
        let values = [10.0, 20.5, 0.5, -3.0, 1e4, 2e4, 0.0, f64::NAN];
        let mc = MonteCarlo {
            n: 2,
            seed: 7,
            failed: 1,
            samples: vec![
                Sample {
                    index: 0,
                    ok: true,
                    chi2: 1.25,
                    values,
                },
                Sample {
                    index: 1,
                    ok: false,
                    chi2: f64::INFINITY,
                    values,
                },
            ],
            percentiles: [None; 8],
            speed_correlation: None,
        };
        let text = samples(&mc);
        let rows = records(&text);
        let mut header = vec!["sample".to_string(), "ok".into(), "chi2".into()];
        header.extend(COLUMNS.iter().map(|c| c.to_string()));
        assert_eq!(rows[0], header);
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[1][..3], ["0", "true", "1.25"]);
        assert_eq!(rows[2][..3], ["1", "false", ""]);
        for row in &rows[1..] {
            assert_eq!(row.len(), header.len());
            let v: Vec<Option<f64>> = row[3..].iter().map(|f| f.parse().ok()).collect();
            // Headings (columns 2 and 3) in degrees: 0.5 rad = 28.6479 °.
            assert_eq!(v[0], Some(10.0));
            assert!((v[2].unwrap() - 28.647_889_756_541_16).abs() < 1e-12);
            assert!((v[3].unwrap() + 171.887_338_539_246_97).abs() < 1e-12);
            assert_eq!(v[5], Some(2e4));
            assert_eq!(v[7], None, "NaN is an empty field");
        }
        // The same bytes through any writer.
        assert_eq!(write_samples(&mc, Vec::new()).unwrap(), text.as_bytes());
    }
}
