//! Many runs at once: read in bounded chunks, fitted in parallel (rayon),
//! then emitted and pooled one by one in input order, so the output is the
//! same whatever the number of threads, and memory does not grow with the
//! number of runs.

use std::io::BufRead;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::csv::{CsvError, CsvRuns, Header, RawRow, parse_row};
use super::pool::Pools;
use super::theta::{self, RunFit};
use super::{CaseRun, Run, read_case};
use crate::case::CaseError;

/// Rows (or case files) read and fitted together.
pub const CHUNK: usize = 4096;

/// The groups a case file can be grouped by (`--group-by`).
pub const CASE_GROUPS: [&str; 3] = ["dir", "model", "software"];

/// One fitted run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Fitted {
    /// The fit.
    pub fit: RunFit,
    /// Its group, with `--group-by`.
    pub group: Option<String>,
    /// Where it came from: `file` or `file:line`.
    pub source: String,
    /// Its output line(s), made by [`Options::render`] in the parallel part.
    pub rendered: String,
}

/// Input that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// A case file.
    #[error(transparent)]
    Case(#[from] CaseError),
    /// A CSV file or row.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// A group that an input cannot give.
    #[error("{}: {message}", file.display())]
    Group {
        /// The file.
        file: PathBuf,
        /// What is missing.
        message: String,
    },
}

impl InputError {
    /// Whether `--skip-bad` may skip it (one row or one case file), rather
    /// than stop (a file that cannot be read at all, a header).
    pub fn skippable(&self) -> bool {
        match self {
            InputError::Case(CaseError::Io { .. }) => false,
            InputError::Case(_) => true,
            InputError::Csv(CsvError::Row { .. }) => true,
            InputError::Csv(_) => false,
            InputError::Group { .. } => true,
        }
    }
}

/// A batch that stopped.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// Bad input (exit 2).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The output could not be written.
    #[error("cannot write the output: {0}")]
    Output(#[from] std::io::Error),
}

/// How to run a batch.
#[derive(Debug, Clone)]
pub struct Options {
    /// `--group-by`: a CSV column, or one of [`CASE_GROUPS`] for case files.
    pub group_by: Option<String>,
    /// `--skip-bad`: report bad rows and case files and go on.
    pub skip_bad: bool,
    /// Rows or files per chunk.
    pub chunk: usize,
    /// Formats a fitted run for output; run on the worker threads, so the
    /// writing that stays in order is a copy.
    pub render: Option<fn(&Fitted) -> String>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            group_by: None,
            skip_bad: false,
            chunk: CHUNK,
            render: None,
        }
    }
}

/// What a batch tells its caller, in input order.
#[derive(Debug)]
pub enum Event<'a> {
    /// A run was fitted.
    Run(&'a Fitted),
    /// Bad input skipped (with `--skip-bad`).
    Skipped(&'a InputError),
    /// Bytes of input consumed so far in this file.
    Progress(u64),
}

/// The emitter of a batch: writes runs, reports skipped input and progress.
pub type Emit<'a> = dyn FnMut(Event) -> std::io::Result<()> + 'a;

/// The fitted run with its output made.
fn rendered(mut f: Fitted, opts: &Options) -> Fitted {
    if let Some(render) = opts.render {
        f.rendered = render(&f);
    }
    f
}

/// Handles one result in order: emit and pool, or skip, or stop.
fn deliver(
    r: Result<Fitted, InputError>,
    opts: &Options,
    pools: &mut Pools,
    emit: &mut Emit,
) -> Result<(), BatchError> {
    match r {
        Ok(f) => {
            emit(Event::Run(&f))?;
            pools.add(&f.fit, f.group.as_deref());
            Ok(())
        }
        Err(e) if opts.skip_bad && e.skippable() => {
            emit(Event::Skipped(&e))?;
            Ok(())
        }
        Err(e) => Err(e.into()),
    }
}

/// The column of `--group-by` in a CSV, where given.
fn csv_group<R: BufRead>(csv: &CsvRuns<R>, opts: &Options) -> Result<Option<usize>, InputError> {
    match &opts.group_by {
        None => Ok(None),
        Some(g) => csv
            .header()
            .position(g)
            .map(Some)
            .ok_or_else(|| InputError::Group {
                file: csv.file().to_path_buf(),
                message: format!("--group-by {g}: the CSV has no column `{g}`"),
            }),
    }
}

/// One CSV row as a run and its group.
fn csv_run(
    header: &Header,
    row: &RawRow,
    group: Option<usize>,
    file: &Path,
) -> Result<(Run, Option<String>), InputError> {
    parse_row(header, row, group).map_err(|error| {
        InputError::Csv(CsvError::Row {
            file: file.to_path_buf(),
            error,
        })
    })
}

/// The first error of `results` that stops a batch (in input order): any
/// error, or with `--skip-bad` one that cannot be skipped.
fn first_stop<T>(
    results: Vec<Result<T, InputError>>,
    opts: &Options,
) -> Result<Vec<T>, InputError> {
    let mut ok = Vec::with_capacity(results.len());
    for r in results {
        match r {
            Ok(x) => ok.push(x),
            Err(e) if opts.skip_bad && e.skippable() => {}
            Err(e) => return Err(e),
        }
    }
    Ok(ok)
}

/// Reads and checks every row of a CSV as [`fit_csv`] does, without fitting
/// or emitting anything: the error [`fit_csv`] would stop at, found before
/// a caller writes any output (`precrash fit-theta` checks all its inputs
/// first, so bad input leaves stdout empty). `progress` is told the bytes
/// read so far after each chunk.
pub fn check_csv<R: BufRead>(
    csv: &mut CsvRuns<R>,
    opts: &Options,
    progress: &mut dyn FnMut(u64),
) -> Result<(), InputError> {
    let file = csv.file().to_path_buf();
    let group = csv_group(csv, opts)?;
    loop {
        let rows = csv.next_chunk(opts.chunk.max(1))?;
        if rows.is_empty() {
            return Ok(());
        }
        let header = csv.header();
        let results: Vec<Result<(), InputError>> = rows
            .par_iter()
            .map(|row| csv_run(header, row, group, &file).map(|_| ()))
            .collect();
        first_stop(results, opts)?;
        progress(csv.bytes_read());
    }
}

/// Fits every row of a CSV.
pub fn fit_csv<R: BufRead>(
    csv: &mut CsvRuns<R>,
    opts: &Options,
    pools: &mut Pools,
    emit: &mut Emit,
) -> Result<(), BatchError> {
    let file = csv.file().to_path_buf();
    let group = csv_group(csv, opts)?;
    let source = file.display().to_string();
    loop {
        let rows = csv
            .next_chunk(opts.chunk.max(1))
            .map_err(InputError::from)?;
        if rows.is_empty() {
            return Ok(());
        }
        let header = csv.header();
        let results: Vec<Result<Fitted, InputError>> = rows
            .par_iter()
            .map(|row| {
                let (run, group) = csv_run(header, row, group, &file)?;
                Ok(rendered(
                    Fitted {
                        fit: theta::fit(&run),
                        group,
                        source: format!("{source}:{}", row.line),
                        rendered: String::new(),
                    },
                    opts,
                ))
            })
            .collect();
        for r in results {
            deliver(r, opts, pools, emit)?;
        }
        emit(Event::Progress(csv.bytes_read()))?;
    }
}

/// The group of a case file.
fn case_group(path: &Path, c: &CaseRun, key: &str) -> Result<String, InputError> {
    match key {
        "dir" => Ok(path
            .parent()
            .map(|p| p.display().to_string())
            .unwrap_or_default()),
        "model" => Ok(c.model.to_string()),
        "software" => c.software.clone().ok_or_else(|| InputError::Group {
            file: path.to_path_buf(),
            message: "--group-by software: the case has no [protocol] software".into(),
        }),
        other => Err(InputError::Group {
            file: path.to_path_buf(),
            message: format!(
                "--group-by {other}: a case file can be grouped by {}",
                CASE_GROUPS.join(", ")
            ),
        }),
    }
}

/// A case file as a run and its group.
fn case_run(p: &Path, opts: &Options) -> Result<(CaseRun, Option<String>), InputError> {
    let c = read_case(p)?;
    let group = match &opts.group_by {
        Some(key) => Some(case_group(p, &c, key)?),
        None => None,
    };
    Ok((c, group))
}

/// Reads and checks case files as [`fit_cases`] does, without fitting or
/// emitting anything: the error [`fit_cases`] would stop at, found before a
/// caller writes any output. Returns the warnings of the files that will be
/// fitted (unusual values, [`crate::case::Case::warnings`]), in order.
/// `progress` is told the bytes read so far after each chunk.
pub fn check_cases(
    paths: &[PathBuf],
    opts: &Options,
    progress: &mut dyn FnMut(u64),
) -> Result<Vec<String>, InputError> {
    let mut warnings = Vec::new();
    let mut bytes = 0;
    for chunk in paths.chunks(opts.chunk.max(1)) {
        let results: Vec<Result<Vec<String>, InputError>> = chunk
            .par_iter()
            .map(|p| case_run(p, opts).map(|(c, _)| c.warnings))
            .collect();
        warnings.extend(first_stop(results, opts)?.into_iter().flatten());
        bytes += chunk_bytes(chunk);
        progress(bytes);
    }
    Ok(warnings)
}

/// The size of a chunk's files, for progress.
fn chunk_bytes(chunk: &[PathBuf]) -> u64 {
    chunk
        .iter()
        .map(|p| std::fs::metadata(p).map_or(0, |m| m.len()))
        .sum()
}

/// Fits case files, in the order given.
pub fn fit_cases(
    paths: &[PathBuf],
    opts: &Options,
    pools: &mut Pools,
    emit: &mut Emit,
) -> Result<(), BatchError> {
    let mut bytes = 0;
    for chunk in paths.chunks(opts.chunk.max(1)) {
        let results: Vec<Result<Fitted, InputError>> = chunk
            .par_iter()
            .map(|p| {
                let (c, group) = case_run(p, opts)?;
                Ok(rendered(
                    Fitted {
                        fit: theta::fit(&c.run),
                        group,
                        source: p.display().to_string(),
                        rendered: String::new(),
                    },
                    opts,
                ))
            })
            .collect();
        for r in results {
            deliver(r, opts, pools, emit)?;
        }
        bytes += chunk_bytes(chunk);
        emit(Event::Progress(bytes))?;
    }
    Ok(())
}
