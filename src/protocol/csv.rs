//! A CSV of protocol runs, one per row (`docs/fit-theta.md`, "CSV input"),
//! read as a stream: [`CsvRuns::next_chunk`] returns at most a given number
//! of raw rows, so a file of any length is read, processed and written in
//! bounded chunks; [`parse_row`] turns one row into a [`Run`].
//!
//! The format is comma-separated text read by the `csv` crate (RFC 4180):
//! a header row of column names, then one run per row. Fields may be quoted
//! (`"a, b"`, `""` for a quote inside) and span lines; line ends may be LF
//! or CRLF; a UTF-8 byte-order mark before the header is skipped. Fields are
//! trimmed; blank lines and lines whose first character is `#` are skipped
//! (a field starting with `#` is written quoted, so it is data). Velocities
//! are body-frame (ISO 8855) and SI, headings in degrees. Every error names
//! the file, the line and the column. Columns are resolved once, from the
//! header.

use std::collections::HashMap;
use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufRead, BufReader, Read};

use csv::{ByteRecord, ReaderBuilder, StringRecord, Trim};
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use super::{PostMeasurement, Run, RunVehicle, StatedRestitution};
use crate::case::{Measured, VelocityFrame};
use crate::physics::{Motion, RigidBody, frame};
use crate::units;

/// A CSV that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CsvError {
    /// The file could not be read.
    #[error("{}: cannot read the file: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The header row is unusable.
    #[error("{}: line 1 (header): {message}", file.display())]
    Header {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A data row is unusable.
    #[error("{}: {error}", file.display())]
    Row {
        /// The file.
        file: PathBuf,
        /// The row's error.
        error: RowError,
    },
}

/// What is wrong with one data row.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}{}: {message}", column.as_ref().map(|c| format!(", column `{c}`")).unwrap_or_default())]
pub struct RowError {
    /// Line number in the file (the header is line 1).
    pub line: usize,
    /// The column, where one is at fault.
    pub column: Option<String>,
    /// What was expected and found.
    pub message: String,
}

/// Run-level columns, the required ones first.
const RUN_COLUMNS: [&str; 9] = [
    "run",
    "v_sigma",
    "w_sigma",
    "normal_deg",
    "impulse",
    "impulse_sigma",
    "restitution",
    "theta_true",
    "theta_b_true",
];
const RUN_REQUIRED: usize = 2;
/// Per-vehicle columns (`{i}` is 1 or 2), the required ones first.
const VEHICLE_COLUMNS: [&str; 22] = [
    "m{i}",
    "ixx{i}",
    "iyy{i}",
    "izz{i}",
    "heading{i}_deg",
    "vx{i}_before",
    "vy{i}_before",
    "vx{i}_after",
    "vy{i}_after",
    "label{i}",
    "vz{i}_before",
    "wx{i}_before",
    "wy{i}_before",
    "wz{i}_before",
    "vz{i}_after",
    "wx{i}_after",
    "wy{i}_after",
    "wz{i}_after",
    "cx{i}",
    "cy{i}",
    "cz{i}",
    "kind{i}",
];
const VEHICLE_REQUIRED: usize = 9;

/// Positions in [`RUN_COLUMNS`] and [`VEHICLE_COLUMNS`].
mod col {
    pub const RUN: usize = 0;
    pub const V_SIGMA: usize = 1;
    pub const W_SIGMA: usize = 2;
    pub const NORMAL: usize = 3;
    pub const IMPULSE: usize = 4;
    pub const IMPULSE_SIGMA: usize = 5;
    pub const RESTITUTION: usize = 6;
    pub const THETA_TRUE: usize = 7;
    pub const THETA_B_TRUE: usize = 8;

    pub const M: usize = 0;
    pub const INERTIA: [usize; 3] = [1, 2, 3];
    pub const HEADING: usize = 4;
    pub const V_BEFORE: [usize; 3] = [5, 6, 10];
    pub const V_AFTER: [usize; 3] = [7, 8, 14];
    pub const LABEL: usize = 9;
    pub const W_BEFORE: [usize; 3] = [11, 12, 13];
    pub const W_AFTER: [usize; 3] = [15, 16, 17];
    pub const CONTACT: [usize; 3] = [18, 19, 20];
    pub const KIND: usize = 21;
}

/// A per-vehicle column's name for vehicle `i` (1 or 2).
fn vehicle_column(template: &str, i: usize) -> String {
    template.replace("{i}", &i.to_string())
}

/// Every column name the format defines: (required, optional).
pub fn known_columns() -> (Vec<String>, Vec<String>) {
    let per = |names: &[&str]| -> Vec<String> {
        (1..=2)
            .flat_map(|i| names.iter().map(move |n| vehicle_column(n, i)))
            .collect()
    };
    let mut required: Vec<String> = RUN_COLUMNS[..RUN_REQUIRED]
        .iter()
        .map(|s| s.to_string())
        .collect();
    required.extend(per(&VEHICLE_COLUMNS[..VEHICLE_REQUIRED]));
    let mut optional: Vec<String> = RUN_COLUMNS[RUN_REQUIRED..]
        .iter()
        .map(|s| s.to_string())
        .collect();
    optional.extend(per(&VEHICLE_COLUMNS[VEHICLE_REQUIRED..]));
    (required, optional)
}

/// The header: where each column is, and which ones are labels (not in the format).
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    columns: Vec<String>,
    index: HashMap<String, usize>,
    labels: Vec<String>,
    /// Positions of [`RUN_COLUMNS`], resolved once.
    run: [Option<usize>; RUN_COLUMNS.len()],
    /// Positions of [`VEHICLE_COLUMNS`] for vehicles 1 and 2.
    vehicle: [[Option<usize>; VEHICLE_COLUMNS.len()]; 2],
}

impl Header {
    /// Reads a header row given as text (one CSV record).
    pub fn parse(line: &str) -> Result<Self, String> {
        Self::from_record(&one_record(line)?)
    }

    /// The header from its record.
    pub fn from_record(record: &StringRecord) -> Result<Self, String> {
        let columns: Vec<String> = record.iter().map(|c| c.trim().to_string()).collect();
        let mut index = HashMap::new();
        for (k, c) in columns.iter().enumerate() {
            if c.is_empty() {
                return Err(format!("column {} has no name", k + 1));
            }
            if index.insert(c.clone(), k).is_some() {
                return Err(format!("column `{c}` appears twice"));
            }
        }
        let (required, optional) = known_columns();
        if let Some(missing) = required.iter().find(|c| !index.contains_key(*c)) {
            return Err(format!(
                "missing the required column `{missing}` (docs/fit-theta.md lists the columns)"
            ));
        }
        let labels = columns
            .iter()
            .filter(|c| !required.contains(c) && !optional.contains(c))
            .cloned()
            .collect();
        let run = RUN_COLUMNS.map(|c| index.get(c).copied());
        let vehicle =
            [1, 2].map(|i| VEHICLE_COLUMNS.map(|c| index.get(&vehicle_column(c, i)).copied()));
        Ok(Self {
            columns,
            index,
            labels,
            run,
            vehicle,
        })
    }

    /// A header of no columns (a placeholder while a file is read).
    fn empty() -> Self {
        Self {
            columns: Vec::new(),
            index: HashMap::new(),
            labels: Vec::new(),
            run: [None; RUN_COLUMNS.len()],
            vehicle: [[None; VEHICLE_COLUMNS.len()]; 2],
        }
    }

    /// Columns not in the format, kept as labels (for `--group-by`).
    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// The position of a column.
    pub fn position(&self, column: &str) -> Option<usize> {
        self.index.get(column).copied()
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// Whether the header has no columns (never, once parsed).
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }
}

/// The reader's settings, one place for the stream and for single rows.
/// Fields are trimmed after the record's lines are counted (trimming could
/// drop a line break at the end of a quoted field).
fn builder() -> ReaderBuilder {
    let mut b = ReaderBuilder::new();
    b.has_headers(false)
        .flexible(true)
        .trim(Trim::None)
        .comment(Some(b'#'))
        .buffer_capacity(1 << 16);
    b
}

/// One record of `text`, trimmed (empty if `text` holds none).
fn one_record(text: &str) -> Result<StringRecord, String> {
    let mut record = StringRecord::new();
    builder()
        .from_reader(text.as_bytes())
        .read_record(&mut record)
        .map_err(|e| e.to_string())?;
    record.trim();
    Ok(record)
}

/// A blank line (one empty field once trimmed).
fn blank(record: &StringRecord) -> bool {
    record.len() == 1 && record[0].is_empty()
}

/// The input as the `csv` reader sees it, noting where each line ends, so
/// that a record's first line is known: the `csv` crate's own record
/// position is where the previous record ended, before any comment or blank
/// lines it skipped.
struct Lines<R> {
    inner: R,
    /// Bytes passed to the reader.
    offset: u64,
    /// Offsets of the `\n` not yet behind a queried position.
    newlines: VecDeque<u64>,
    /// 1 + the `\n` before the last queried position.
    line: usize,
}

impl<R: Read> Read for Lines<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        let start = self.offset;
        self.newlines.extend(
            buf[..n]
                .iter()
                .enumerate()
                .filter(|(_, b)| **b == b'\n')
                .map(|(i, _)| start + i as u64),
        );
        self.offset += n as u64;
        Ok(n)
    }
}

impl<R> Lines<R> {
    /// The line holding byte `at` (never before an earlier query).
    fn line_at(&mut self, at: u64) -> usize {
        while self.newlines.front().is_some_and(|&o| o < at) {
            self.newlines.pop_front();
            self.line += 1;
        }
        self.line
    }
}

/// The UTF-8 byte-order mark, which some editors put before the header.
const BOM: &[u8] = b"\xEF\xBB\xBF";

/// One data row as read, not yet parsed.
#[derive(Debug, Clone, PartialEq)]
pub struct RawRow {
    /// Line number where the row starts (the first line of the file is 1).
    pub line: usize,
    /// The row's fields, unquoted and trimmed.
    pub fields: StringRecord,
}

impl RawRow {
    /// A row given as text (one CSV record, as in a file), starting on `line`.
    pub fn parse(line: usize, text: &str) -> Result<Self, RowError> {
        let fields = one_record(text).map_err(|message| RowError {
            line,
            column: None,
            message,
        })?;
        Ok(Self { line, fields })
    }
}

/// A CSV of runs being read.
pub struct CsvRuns<R> {
    file: PathBuf,
    reader: csv::Reader<Lines<R>>,
    header: Header,
    /// Bytes before the reader (a byte-order mark).
    skipped_bytes: u64,
}

impl CsvRuns<BufReader<File>> {
    /// Opens `path` and reads its header.
    pub fn open(path: &Path) -> Result<Self, CsvError> {
        let f = File::open(path).map_err(|source| CsvError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::from_reader(BufReader::with_capacity(1 << 16, f), path)
    }
}

impl<R: BufRead> CsvRuns<R> {
    /// Reads the header from `reader`; `file` names it in messages.
    pub fn from_reader(mut reader: R, file: &Path) -> Result<Self, CsvError> {
        let io = |source| CsvError::Io {
            file: file.to_path_buf(),
            source,
        };
        let bom = reader.fill_buf().map_err(io)?.starts_with(BOM);
        if bom {
            reader.consume(BOM.len());
        }
        let mut csv = Self {
            file: file.to_path_buf(),
            reader: builder().from_reader(Lines {
                inner: reader,
                offset: 0,
                newlines: VecDeque::new(),
                line: 1,
            }),
            // Replaced below: the header is read with the same code as the rows.
            header: Header::empty(),
            skipped_bytes: if bom { BOM.len() as u64 } else { 0 },
        };
        let (line, record) = match csv.next_record()? {
            Some(r) => r,
            None => {
                return Err(CsvError::Header {
                    file: file.to_path_buf(),
                    message: "the file is empty; expected a header row of column names".into(),
                });
            }
        };
        csv.header = Header::from_record(&record).map_err(|message| CsvError::Header {
            file: file.to_path_buf(),
            message: if line == 1 {
                message
            } else {
                format!("(the header is on line {line}) {message}")
            },
        })?;
        Ok(csv)
    }

    /// The header.
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// The file.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// Bytes read so far (for progress).
    pub fn bytes_read(&self) -> u64 {
        self.skipped_bytes + self.reader.position().byte()
    }

    /// The next record that is not blank, trimmed, with the line it starts
    /// on (the header's, while the header is the empty placeholder).
    fn next_record(&mut self) -> Result<Option<(usize, StringRecord)>, CsvError> {
        loop {
            let mut bytes = ByteRecord::new();
            let more = self
                .reader
                .read_byte_record(&mut bytes)
                .map_err(|e| read_error(e, &self.file))?;
            if !more {
                return Ok(None);
            }
            // The record's last byte (its line end, or the file's last byte)
            // is on its last line; the line breaks inside quoted fields come
            // before.
            let end = self.reader.position().byte();
            let last = self.reader.get_mut().line_at(end.saturating_sub(1));
            let inner: usize = bytes
                .iter()
                .map(|f| f.iter().filter(|b| **b == b'\n').count())
                .sum();
            let line = last.saturating_sub(inner).max(1);
            let mut record = match StringRecord::from_byte_record(bytes) {
                Ok(r) => r,
                Err(e) => {
                    let k = e.utf8_error().field();
                    let message = format!(
                        "expected UTF-8 text, found an invalid byte after {} valid bytes of field {}",
                        e.utf8_error().valid_up_to(),
                        k + 1
                    );
                    let file = self.file.clone();
                    return Err(if self.header.is_empty() {
                        CsvError::Header {
                            file,
                            message: format!("(line {line}) {message}"),
                        }
                    } else {
                        CsvError::Row {
                            file,
                            error: RowError {
                                line,
                                column: self.header.columns.get(k).cloned(),
                                message,
                            },
                        }
                    });
                }
            };
            record.trim();
            if !blank(&record) {
                return Ok(Some((line, record)));
            }
        }
    }

    /// Up to `max_rows` further data rows; empty at the end of the file.
    pub fn next_chunk(&mut self, max_rows: usize) -> Result<Vec<RawRow>, CsvError> {
        let mut rows = Vec::with_capacity(max_rows.min(1 << 16));
        while rows.len() < max_rows {
            match self.next_record()? {
                Some((line, fields)) => rows.push(RawRow { line, fields }),
                None => break,
            }
        }
        Ok(rows)
    }
}

/// A reading error of the `csv` crate: the reader's input failed, or (not
/// expected with flexible records read as bytes) something else.
fn read_error(e: csv::Error, file: &Path) -> CsvError {
    let file = file.to_path_buf();
    match e.into_kind() {
        csv::ErrorKind::Io(source) => CsvError::Io { file, source },
        other => CsvError::Header {
            file,
            message: format!("unreadable CSV: {other:?}"),
        },
    }
}

/// The fields of one row, with the header, for typed access by column position.
struct Fields<'a> {
    header: &'a Header,
    fields: Vec<&'a str>,
    line: usize,
}

impl Fields<'_> {
    /// An error about column `k` (`None`: a required column the header lacks,
    /// which the header check rules out).
    fn err(&self, k: Option<usize>, message: impl Into<String>) -> RowError {
        RowError {
            line: self.line,
            column: k.map(|k| self.header.columns[k].clone()),
            message: message.into(),
        }
    }

    /// The text of column `k`, `None` where the column is absent.
    fn text(&self, k: Option<usize>) -> Option<&str> {
        k.map(|k| self.fields[k])
    }

    /// A finite number; `None` where the column is absent or (if `empty_ok`) the field empty.
    fn number(
        &self,
        k: Option<usize>,
        what: &str,
        empty_ok: bool,
    ) -> Result<Option<f64>, RowError> {
        let Some(t) = self.text(k) else {
            return Ok(None);
        };
        if t.is_empty() {
            return if empty_ok {
                Ok(None)
            } else {
                Err(self.err(k, format!("expected {what}, found an empty field")))
            };
        }
        match t.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(self.err(k, format!("expected {what}, found {t:?}"))),
        }
    }

    /// A number that must be present.
    fn required(&self, k: Option<usize>, what: &str) -> Result<f64, RowError> {
        self.number(k, what, false)?
            .ok_or_else(|| self.err(k, format!("missing; expected {what}")))
    }

    /// A number that must be > 0.
    fn positive(&self, k: Option<usize>, what: &str) -> Result<f64, RowError> {
        let x = self.required(k, what)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(k, format!("expected {what} (> 0), found {x}")))
        }
    }
}

/// The columns [`run_row`] writes, in order.
pub fn run_columns() -> Vec<String> {
    let mut c: Vec<String> = [
        "run",
        "v_sigma",
        "w_sigma",
        "normal_deg",
        "impulse",
        "impulse_sigma",
        "theta_true",
        "theta_b_true",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for i in 1..=2 {
        for n in [
            "label{i}",
            "m{i}",
            "ixx{i}",
            "iyy{i}",
            "izz{i}",
            "heading{i}_deg",
            "vx{i}_before",
            "vy{i}_before",
            "vz{i}_before",
            "wx{i}_before",
            "wy{i}_before",
            "wz{i}_before",
            "vx{i}_after",
            "vy{i}_after",
            "vz{i}_after",
            "wx{i}_after",
            "wy{i}_after",
            "wz{i}_after",
            "cx{i}",
            "cy{i}",
            "cz{i}",
        ] {
            c.push(n.replace("{i}", &i.to_string()));
        }
    }
    c
}

/// A run as a CSV line of [`run_columns`], with its `\n` (numbers in Rust's
/// shortest round-trip form, text quoted where it needs to be), or why it
/// cannot be one: the format has body-frame velocities with
/// one σ for all velocity components and one for all angular velocities,
/// and no restitution at O.
pub fn run_row(run: &Run) -> Result<String, String> {
    if let Some(k) = run.fixed() {
        return Err(format!(
            "{}: vehicle {} is a fixed object, and these columns have no `kind{}` (docs/fit-theta.md, \"Fixed objects\")",
            run.name,
            k + 1,
            k + 1
        ));
    }
    let mut v_sigma = Vec::new();
    let mut w_sigma = Vec::new();
    for v in &run.vehicles {
        if v.after.frame != VelocityFrame::Body {
            return Err(format!("{}: ground-frame velocities", run.name));
        }
        v_sigma.extend(v.after.velocity.iter().flatten().map(|m| m.sigma));
        w_sigma.extend(v.after.angular_velocity.iter().flatten().map(|m| m.sigma));
    }
    let one = |s: &[f64], what: &str| -> Result<Option<f64>, String> {
        match s.first() {
            Some(&x) if s.iter().all(|y| *y == x) => Ok(Some(x)),
            Some(_) => Err(format!("{}: the {what} σ differ", run.name)),
            None => Ok(None),
        }
    };
    let (v_sigma, w_sigma) = (
        one(&v_sigma, "velocity")?,
        one(&w_sigma, "angular velocity")?,
    );
    if matches!(run.restitution, Some(StatedRestitution::AtContact(_))) {
        return Err(format!("{}: a restitution at O", run.name));
    }
    let x = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
    let mut f = vec![
        run.name.clone(),
        x(v_sigma),
        x(w_sigma),
        x(run.normal.map(units::deg)),
        x(run.impulse.map(|s| s.value)),
        x(run.impulse.map(|s| s.sigma).filter(|s| *s > 0.0)),
        x(run.truth.map(|t| t.0)),
        x(run.truth.map(|t| t.1)),
    ];
    for v in &run.vehicles {
        let vb = frame::to_body(v.before.heading, &v.before.velocity);
        let wb = v.before.angular_velocity.unwrap_or_default();
        f.push(v.label.clone());
        f.push(x(Some(v.body.mass)));
        f.extend(v.body.inertia.iter().map(|i| x(Some(*i))));
        f.push(x(Some(units::deg(v.before.heading))));
        f.extend(vb.iter().map(|c| x(Some(*c))));
        f.extend(wb.iter().map(|c| x(Some(*c))));
        f.extend(v.after.velocity.iter().map(|m| x(m.map(|m| m.value))));
        f.extend(
            v.after
                .angular_velocity
                .iter()
                .map(|m| x(m.map(|m| m.value))),
        );
        match v.body.contact {
            Some(c) => f.extend(c.iter().map(|c| x(Some(*c)))),
            None => f.extend([String::new(), String::new(), String::new()]),
        }
    }
    Ok(crate::csv_out::line(f))
}

/// A fixed object's columns (`kind{i} = fixed`, `docs/fit-theta.md`): only
/// the label may be given, and velocities as 0 (it is at rest); mass,
/// inertia, heading, angular velocities' σ and the contact point are empty.
/// `normal_deg` is required; the object's heading is its face's outward
/// normal (`−n` for vehicle 2, `+n` for vehicle 1), as in a case file.
fn fixed_object(f: &Fields, i: usize, normal: Option<f64>) -> Result<RunVehicle, RowError> {
    let c = |k: usize| f.header.vehicle[i][k];
    let Some(normal) = normal else {
        return Err(f.err(
            f.header.run[col::NORMAL],
            format!(
                "missing; expected the heading of n in degrees with a fixed object (kind{} = fixed): the normal of its face, from vehicle 1 into vehicle 2",
                i + 1
            ),
        ));
    };
    let empty: Vec<usize> = std::iter::once(col::M)
        .chain(col::INERTIA)
        .chain([col::HEADING])
        .chain(col::CONTACT)
        .collect();
    for k in empty {
        if f.text(c(k)).is_some_and(|t| !t.is_empty()) {
            let why = match k {
                col::HEADING => "its orientation is its face's normal, `normal_deg`",
                k if col::CONTACT.contains(&k) => "the contact point is given on the vehicle only",
                _ => "it is immovable: it has no mass or inertia",
            };
            return Err(f.err(
                c(k),
                format!("expected an empty field with kind{} = fixed: {why}", i + 1),
            ));
        }
    }
    let at_rest = col::V_BEFORE
        .iter()
        .chain(&col::V_AFTER)
        .chain(&col::W_BEFORE)
        .chain(&col::W_AFTER);
    for &k in at_rest {
        if let Some(x) = f.number(c(k), "a velocity of 0 (or an empty field)", true)?
            && x != 0.0
        {
            return Err(f.err(
                c(k),
                format!(
                    "expected 0 or an empty field with kind{} = fixed: a fixed object is at rest, found {x}",
                    i + 1
                ),
            ));
        }
    }
    let outward = if i == 1 {
        normal + std::f64::consts::PI
    } else {
        normal
    };
    Ok(RunVehicle {
        label: f
            .text(c(col::LABEL))
            .filter(|l| !l.is_empty())
            .unwrap_or(if i == 0 { "1" } else { "2" })
            .to_string(),
        body: RigidBody::fixed(),
        before: Motion::at_rest(units::rad(units::normalize_deg(units::deg(outward)))),
        after: PostMeasurement::at_rest(),
        outline: None,
    })
}

/// One row as a run; `group` is the position of the `--group-by` column,
/// whose text is returned beside the run.
pub fn parse_row(
    header: &Header,
    row: &RawRow,
    group: Option<usize>,
) -> Result<(Run, Option<String>), RowError> {
    let fields: Vec<&str> = row.fields.iter().collect();
    if fields.len() != header.len() {
        return Err(RowError {
            line: row.line,
            column: None,
            message: format!(
                "expected {} fields as in the header, found {}",
                header.len(),
                fields.len()
            ),
        });
    }
    let f = Fields {
        header,
        fields,
        line: row.line,
    };
    let r = |k: usize| header.run[k];
    let name = f.text(r(col::RUN)).unwrap_or_default().to_string();
    if name.is_empty() {
        return Err(f.err(r(col::RUN), "expected the run's id, found an empty field"));
    }
    let v_sigma = f.positive(r(col::V_SIGMA), "the velocity σ in m/s")?;
    let w_sigma = f.number(r(col::W_SIGMA), "the angular velocity σ in rad/s", true)?;
    if let Some(s) = w_sigma
        && s <= 0.0
    {
        return Err(f.err(
            r(col::W_SIGMA),
            format!("expected the angular velocity σ in rad/s (> 0), found {s}"),
        ));
    }
    let normal = f
        .number(r(col::NORMAL), "the heading of n in degrees", true)?
        .map(units::rad);
    let vehicle = |i: usize| -> Result<RunVehicle, RowError> {
        let c = |k: usize| header.vehicle[i][k];
        match f.text(c(col::KIND)) {
            None | Some("") | Some("vehicle") => {}
            Some("fixed") => return fixed_object(&f, i, normal),
            Some(other) => {
                return Err(f.err(
                    c(col::KIND),
                    format!("expected `vehicle`, `fixed` or an empty field, found {other:?}"),
                ));
            }
        }
        let mass = f.positive(c(col::M), "the mass in kg")?;
        let what = [
            "the roll inertia in kg·m²",
            "the pitch inertia in kg·m²",
            "the yaw inertia in kg·m²",
        ];
        let mut inertia = Vector3::zeros();
        for k in 0..3 {
            inertia[k] = f.positive(c(col::INERTIA[k]), what[k])?;
        }
        let heading = units::rad(f.required(c(col::HEADING), "the heading in degrees")?);
        // Pre-impact: known. vx, vy are required; a vz or ω column that is
        // absent is 0 (docs/fit-theta.md: the case format's pre-impact
        // motion), one that is present must be filled.
        let mut v_before = Vector3::zeros();
        let mut w_before = Vector3::zeros();
        let mut velocity = [None; 3];
        let mut angular_velocity = [None; 3];
        for k in 0..3 {
            let v = "the pre-impact velocity in m/s";
            v_before[k] = match k {
                2 => f.number(c(col::V_BEFORE[k]), v, false)?.unwrap_or(0.0),
                _ => f.required(c(col::V_BEFORE[k]), v)?,
            };
            let w = "the pre-impact angular velocity in rad/s";
            w_before[k] = f.number(c(col::W_BEFORE[k]), w, false)?.unwrap_or(0.0);
            let v = "the post-impact velocity in m/s";
            let value = match k {
                2 => f.number(c(col::V_AFTER[k]), v, true)?,
                _ => Some(f.required(c(col::V_AFTER[k]), v)?),
            };
            velocity[k] = value.map(|value| Measured {
                value,
                sigma: v_sigma,
            });
            let w_col = c(col::W_AFTER[k]);
            if let Some(value) =
                f.number(w_col, "the post-impact angular velocity in rad/s", true)?
            {
                let sigma = w_sigma.ok_or_else(|| {
                    f.err(
                        r(col::W_SIGMA),
                        format!(
                            "missing; expected the angular velocity σ in rad/s, since `{}` is given",
                            f.header.columns[w_col.expect("a value came from it")]
                        ),
                    )
                })?;
                angular_velocity[k] = Some(Measured { value, sigma });
            }
        }
        let contact: Vec<Option<f64>> = col::CONTACT
            .iter()
            .map(|&k| f.number(c(k), "a contact point coordinate in m", true))
            .collect::<Result<_, _>>()?;
        let contact = match contact[..] {
            [Some(x), Some(y), Some(z)] => Some(Vector3::new(x, y, z)),
            [None, None, None] => None,
            _ => {
                let k = contact
                    .iter()
                    .position(Option::is_none)
                    .expect("one is empty");
                // A contact column that is absent altogether counts as empty.
                let at = c(col::CONTACT[k]).or_else(|| col::CONTACT.iter().find_map(|&j| c(j)));
                return Err(f.err(
                    at,
                    format!(
                        "expected all three contact point coordinates or none, found `{}` empty",
                        vehicle_column(VEHICLE_COLUMNS[col::CONTACT[k]], i + 1)
                    ),
                ));
            }
        };
        Ok(RunVehicle {
            label: f
                .text(c(col::LABEL))
                .filter(|l| !l.is_empty())
                .unwrap_or(if i == 0 { "1" } else { "2" })
                .to_string(),
            body: RigidBody::vehicle(mass, inertia, contact),
            before: Motion {
                heading,
                velocity: frame::to_ground(heading, &v_before),
                angular_velocity: Some(w_before),
            },
            after: PostMeasurement {
                frame: VelocityFrame::Body,
                velocity,
                angular_velocity,
            },
            outline: None,
        })
    };
    let vehicles = [vehicle(0)?, vehicle(1)?];
    if vehicles.iter().all(|v| v.body.fixed) {
        return Err(f.err(
            header.vehicle[1][col::KIND],
            "expected at most one fixed object: two immovable partners cannot collide",
        ));
    }
    let impulse = match f.number(r(col::IMPULSE), "the impulse magnitude in N·s", true)? {
        None => None,
        Some(s) if s <= 0.0 => {
            return Err(f.err(
                r(col::IMPULSE),
                format!("expected the impulse magnitude in N·s (> 0), found {s}"),
            ));
        }
        Some(value) => {
            let sigma = f
                .number(r(col::IMPULSE_SIGMA), "the impulse σ in N·s", true)?
                .unwrap_or(0.0);
            if sigma < 0.0 {
                return Err(f.err(
                    r(col::IMPULSE_SIGMA),
                    format!("expected the impulse σ in N·s (≥ 0; empty: exact), found {sigma}"),
                ));
            }
            Some(Measured { value, sigma })
        }
    };
    let restitution = f
        .number(r(col::RESTITUTION), "the simulator's restitution", true)?
        .map(StatedRestitution::Simulator);
    // θ_true may be ±∞ (a central impact), so it is read without the finite check.
    let truth_of = |k: Option<usize>| -> Result<Option<f64>, RowError> {
        match f.text(k) {
            None | Some("") => Ok(None),
            Some(t) => t
                .parse::<f64>()
                .ok()
                .filter(|x| !x.is_nan())
                .map(Some)
                .ok_or_else(|| f.err(k, format!("expected a number, found {t:?}"))),
        }
    };
    let truth = match (
        truth_of(r(col::THETA_TRUE))?,
        truth_of(r(col::THETA_B_TRUE))?,
    ) {
        (Some(t), Some(tb)) => Some((t, tb)),
        _ => None,
    };
    let group = group.map(|k| f.fields[k].to_string());
    Ok((
        Run {
            name,
            vehicles,
            normal,
            impulse,
            restitution,
            fitted: Vec::new(),
            truth,
            notes: Vec::new(),
            planar: false,
        },
        group,
    ))
}
