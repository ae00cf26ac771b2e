//! `precrash fit-theta`: arguments, validated configuration, run.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use indicatif::{ProgressBar, ProgressStyle};
use precrash::protocol::batch::{self, BatchError, CASE_GROUPS, Event, InputError, Options};
use precrash::protocol::csv::{CsvError, CsvRuns};
use precrash::protocol::output;
use precrash::protocol::pool::Pools;

use super::config::{ConfigError, opt_err};
use super::fail;
use super::output::{Inputs, Output, OutputError};

/// Arguments of `fit-theta`.
#[derive(Debug, clap::Args)]
pub struct FitThetaArgs {
    /// Protocol case files (.toml), directories of them (searched recursively,
    /// in name order) and CSV files of runs (.csv, docs/fit-theta.md).
    #[arg(required = true, value_name = "INPUT")]
    inputs: Vec<PathBuf>,
    /// Pool per group too: a CSV column, or for case files dir, model or software.
    #[arg(long, value_name = "COLUMN")]
    group_by: Option<String>,
    /// Print JSON (docs/fit-theta.md) instead of tables.
    #[arg(long, conflicts_with = "csv")]
    json: bool,
    /// Print the per-run results as CSV (the pooled summary goes to stderr).
    #[arg(long)]
    csv: bool,
    /// Report bad rows and case files on stderr and go on without them.
    #[arg(long)]
    skip_bad: bool,
    /// No progress bar and no notes on stderr.
    #[arg(long)]
    quiet: bool,
    /// Worker threads (default: one per core); the output does not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Format {
    Text,
    Json,
    Csv,
}

/// One input, as found on the command line.
#[derive(Debug)]
enum Input {
    /// Case files, in order.
    Cases(Vec<PathBuf>),
    /// A CSV of runs.
    Csv(PathBuf),
}

/// The validated configuration.
#[derive(Debug)]
struct Config {
    inputs: Vec<Input>,
    format: Format,
    options: Options,
    quiet: bool,
    threads: Option<usize>,
    /// Each input's size in bytes, for the progress bar.
    sizes: Vec<u64>,
}

/// The `.toml` files under `dir`, recursively, in name order.
fn cases_in(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), ConfigError> {
    let unreadable = |e: std::io::Error| {
        opt_err(
            "INPUT",
            format!("{}: cannot read the directory: {e}", dir.display()),
        )
    };
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(unreadable)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .map_err(unreadable)?;
    entries.sort();
    for p in entries {
        if p.is_dir() {
            cases_in(&p, out)?;
        } else if p.extension().is_some_and(|x| x == "toml") {
            out.push(p);
        }
    }
    Ok(())
}

impl Config {
    fn from_args(a: FitThetaArgs) -> Result<Self, ConfigError> {
        let mut inputs: Vec<Input> = Vec::new();
        let mut any_case = false;
        for p in &a.inputs {
            let mut cases = Vec::new();
            if p.is_dir() {
                cases_in(p, &mut cases)?;
                if cases.is_empty() {
                    return Err(opt_err(
                        "INPUT",
                        format!("{}: the directory holds no .toml case files", p.display()),
                    ));
                }
            } else if !p.exists() {
                return Err(opt_err(
                    "INPUT",
                    format!("{}: no such file or directory", p.display()),
                ));
            } else if p.extension().is_some_and(|x| x == "csv") {
                inputs.push(Input::Csv(p.clone()));
                continue;
            } else if p.extension().is_some_and(|x| x == "toml") {
                cases.push(p.clone());
            } else {
                return Err(opt_err(
                    "INPUT",
                    format!(
                        "{}: expected a .toml case file, a .csv of runs or a directory",
                        p.display()
                    ),
                ));
            }
            any_case = true;
            match inputs.last_mut() {
                Some(Input::Cases(c)) => c.extend(cases),
                _ => inputs.push(Input::Cases(cases)),
            }
        }
        if let Some(g) = &a.group_by
            && any_case
            && !CASE_GROUPS.contains(&g.as_str())
        {
            return Err(opt_err(
                "--group-by",
                format!(
                    "case files can be grouped by {}, found {g:?} (a CSV column works for CSV inputs only)",
                    CASE_GROUPS.join(", ")
                ),
            ));
        }
        if let Some(n) = a.threads
            && n == 0
        {
            return Err(opt_err("--threads", "expected at least 1 thread, found 0"));
        }
        let size = |p: &Path| std::fs::metadata(p).map_or(0, |m| m.len());
        let sizes = inputs
            .iter()
            .map(|i| match i {
                Input::Cases(c) => c.iter().map(|p| size(p)).sum(),
                Input::Csv(p) => size(p),
            })
            .collect();
        let format = if a.json {
            Format::Json
        } else if a.csv {
            Format::Csv
        } else {
            Format::Text
        };
        Ok(Self {
            inputs,
            format,
            options: Options {
                group_by: a.group_by,
                skip_bad: a.skip_bad,
                render: Some(match format {
                    Format::Json => output::run_json_text,
                    Format::Csv => output::csv_line,
                    Format::Text => output::text_row,
                }),
                ..Options::default()
            },
            quiet: a.quiet,
            threads: a.threads,
            sizes,
        })
    }
}

/// What went wrong in a batch, with its exit code.
enum Stop {
    Bad(String),
    Output(OutputError),
}

/// Runs `fit-theta`.
pub fn run(args: FitThetaArgs) -> ExitCode {
    let c = match Config::from_args(args) {
        Ok(c) => c,
        Err(e) => return fail(&e.to_string()),
    };
    // Stdout checked first: on /dev/full, or an input, nothing is fitted.
    let mut files: Vec<&Path> = Vec::new();
    for i in &c.inputs {
        match i {
            Input::Cases(paths) => files.extend(paths.iter().map(PathBuf::as_path)),
            Input::Csv(p) => files.push(p),
        }
    }
    let out = match Output::stdout(&Inputs::new(files)) {
        Ok(o) => o,
        Err(e) => return fail(&e.to_string()),
    };
    let result = match c.threads {
        Some(n) => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
            Ok(pool) => pool.install(|| fit_all(&c, out)),
            Err(e) => return fail(&format!("option --threads: cannot start {n} threads: {e}")),
        },
        None => fit_all(&c, out),
    };
    match result {
        Ok(pooled) if pooled > 0 => ExitCode::SUCCESS,
        Ok(_) => {
            say!("precrash: no trustworthy answer: no run could be pooled");
            ExitCode::from(1)
        }
        Err(Stop::Bad(m)) => fail(&m),
        // The reader has what it wanted; the rest is not fitted.
        Err(Stop::Output(e)) if e.is_broken_pipe() => ExitCode::SUCCESS,
        Err(Stop::Output(e)) => fail(&e.to_string()),
    }
}

/// Whether `path` can be read a second time: a regular file (not a FIFO or
/// a device, whose text is gone once read).
fn rereadable(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| m.is_file())
}

/// Reads and checks every input as the batch will ([`batch::check_cases`],
/// [`batch::check_csv`]), before anything is written: bad input stops here
/// with stdout empty. Returns the case files' warnings, and per input the
/// text of a CSV that cannot be read twice (a FIFO), held for the fit.
#[allow(clippy::type_complexity)]
fn check_all(
    c: &Config,
    bar: Option<&ProgressBar>,
) -> Result<(Vec<String>, Vec<Option<Vec<u8>>>), InputError> {
    let mut warnings = Vec::new();
    let mut held = Vec::new();
    let mut done = 0u64;
    for (input, size) in c.inputs.iter().zip(&c.sizes) {
        let mut progress = |bytes: u64| {
            if let Some(b) = bar {
                b.set_position(done + bytes);
            }
        };
        match input {
            Input::Cases(paths) => {
                warnings.extend(batch::check_cases(paths, &c.options, &mut progress)?);
                held.push(None);
            }
            Input::Csv(path) if rereadable(path) => {
                let mut csv = CsvRuns::open(path).map_err(InputError::from)?;
                batch::check_csv(&mut csv, &c.options, &mut progress)?;
                held.push(None);
            }
            Input::Csv(path) => {
                let text = std::fs::read(path).map_err(|source| {
                    InputError::from(CsvError::Io {
                        file: path.clone(),
                        source,
                    })
                })?;
                let mut csv = CsvRuns::from_reader(text.as_slice(), path)?;
                batch::check_csv(&mut csv, &c.options, &mut progress)?;
                held.push(Some(text));
            }
        }
        done += size;
    }
    Ok((warnings, held))
}

/// Fits every input, writing as it goes; returns the number of runs pooled.
fn fit_all(c: &Config, mut out: Output) -> Result<usize, Stop> {
    // Each input is read twice: checked, then fitted.
    let total: u64 = c.sizes.iter().sum();
    let bar = (!c.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = ProgressBar::new(2 * total);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {bytes}/{total_bytes} ({bytes_per_sec}, {eta})")
                .expect("a valid template"),
        );
        b
    });
    let note = |m: &str| match &bar {
        Some(b) => b.suspend(|| say!("precrash: {m}")),
        None => say!("precrash: {m}"),
    };
    let io = |e| {
        Stop::Output(OutputError::Write {
            target: "stdout".into(),
            source: e,
        })
    };
    // Nothing is written before every input has been read and checked.
    let (warnings, held) = match check_all(c, bar.as_ref()) {
        Ok(checked) => checked,
        Err(e) => {
            if let Some(b) = &bar {
                b.finish_and_clear();
            }
            return Err(Stop::Bad(e.to_string()));
        }
    };
    match &bar {
        Some(b) => b.suspend(|| super::warn(&warnings)),
        None => super::warn(&warnings),
    }
    match c.format {
        Format::Json => write!(
            out,
            "{{\n\"schema_version\": {},\n\"runs\": [",
            output::SCHEMA_VERSION
        )
        .map_err(io)?,
        Format::Csv => write!(out, "{}", output::csv_header_line()).map_err(io)?,
        Format::Text => write!(out, "{}", output::text_header()).map_err(io)?,
    }
    let mut pools = Pools::default();
    let mut first = true;
    let mut skipped = 0usize;
    let mut done_bytes = total;
    for ((input, size), text) in c.inputs.iter().zip(&c.sizes).zip(&held) {
        let mut emit = |e: Event| -> std::io::Result<()> {
            match e {
                Event::Run(f) => {
                    if c.format == Format::Json {
                        write!(out, "{}\n  ", if first { "" } else { "," })?;
                        first = false;
                    }
                    out.write_all(f.rendered.as_bytes())?;
                }
                Event::Skipped(err) => {
                    skipped += 1;
                    note(&format!("skipped: {err}"));
                }
                Event::Progress(bytes) => {
                    if let Some(b) = &bar {
                        b.set_position(done_bytes + bytes);
                    }
                }
            }
            Ok(())
        };
        let labels = |labels: &[String], path: &Path| {
            if !c.quiet && !labels.is_empty() {
                note(&format!(
                    "{}: columns not in the format, kept as labels: {}",
                    path.display(),
                    labels.join(", ")
                ));
            }
        };
        let r = match (input, text) {
            (Input::Cases(paths), _) => batch::fit_cases(paths, &c.options, &mut pools, &mut emit),
            (Input::Csv(path), None) => match CsvRuns::open(path) {
                Ok(mut csv) => {
                    labels(csv.header().labels(), path);
                    batch::fit_csv(&mut csv, &c.options, &mut pools, &mut emit)
                }
                Err(e) => Err(BatchError::Input(e.into())),
            },
            (Input::Csv(path), Some(text)) => match CsvRuns::from_reader(text.as_slice(), path) {
                Ok(mut csv) => {
                    labels(csv.header().labels(), path);
                    batch::fit_csv(&mut csv, &c.options, &mut pools, &mut emit)
                }
                Err(e) => Err(BatchError::Input(e.into())),
            },
        };
        match r {
            Ok(()) => {}
            Err(BatchError::Input(e)) => {
                if let Some(b) = &bar {
                    b.finish_and_clear();
                }
                let _ = out.flush();
                return Err(Stop::Bad(e.to_string()));
            }
            Err(BatchError::Output(e)) => return Err(io(e)),
        }
        done_bytes += size;
    }
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let runs = pools.runs();
    let (all, groups) = pools.finish();
    match c.format {
        Format::Json => {
            let text = output::pooled_json_text(&all, &groups);
            writeln!(out, "\n],\n\"pooled\": {text}\n}}").map_err(io)?;
        }
        Format::Csv => {
            if !c.quiet {
                let mut s = output::pool_text(&all);
                for g in &groups {
                    s += &output::pool_text(g);
                }
                out.flush().map_err(io)?;
                {
                    use std::io::Write as _;
                    let _ = std::io::stderr().write_all(s.as_bytes());
                }
            }
        }
        Format::Text => {
            write!(out, "{}", output::pool_text(&all)).map_err(io)?;
            for g in &groups {
                write!(out, "{}", output::pool_text(g)).map_err(io)?;
            }
        }
    }
    out.finish().map_err(Stop::Output)?;
    if skipped > 0 {
        say!("precrash: {skipped} bad row(s) or case file(s) skipped (--skip-bad)");
    }
    Ok(runs)
}
