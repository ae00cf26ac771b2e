//! Seeded structured fuzz (issue 10): mutated case files and run CSVs through
//! the parser and validator in-process (proptest: at least 10 000 inputs),
//! and mutated-but-valid cases through the solver under a reduced evaluation
//! budget (never a wall-clock limit) and, for some, through the binary.
//!
//! Checks: no panic; every case/CSV error names the file and a key
//! (`` `key` ``) or a line; a converged answer has finite speeds, headings,
//! χ² and σ; the binary exits 0, 1 or 2 and prints no NaN or infinity in its
//! JSON.
//!
//! The parser fuzz draws each input as a list of edits of a shipped file
//! (proptest strategies below), from a fixed ChaCha seed and with no failure
//! file written, so it is the same on every run; a failure is shrunk to the
//! fewest, simplest edits that still fail and printed with the input. The
//! end-to-end part draws its perturbations with `precrash::rng::SplitMix64`
//! from fixed seeds.

use std::cell::Cell;
use std::io::Cursor;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::Command;

use precrash::case;
use precrash::estimation::{self, Settings};
use precrash::internals::problem::Problem;
use precrash::protocol::batch::{self, InputError};
use precrash::protocol::csv::{CsvRuns, parse_row};
use precrash::rng::SplitMix64;
use proptest::prelude::*;
use proptest::sample::{Index, select};
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

const CASES: [(&str, &str); 6] = [
    (
        "seed-table1.toml",
        include_str!("../cases/seed-table1.toml"),
    ),
    (
        "evidence-edr.toml",
        include_str!("../cases/evidence-edr.toml"),
    ),
    (
        "evidence-ees.toml",
        include_str!("../cases/evidence-ees.toml"),
    ),
    (
        "evidence-runout.toml",
        include_str!("../cases/evidence-runout.toml"),
    ),
    (
        "evidence-runout-edr.toml",
        include_str!("../cases/evidence-runout-edr.toml"),
    ),
    (
        "forward-example.toml",
        include_str!("../cases/forward-example.toml"),
    ),
];
const RUNS_CSV: &str = include_str!("../cases/runs/runs.csv");

/// Case-file inputs and CSV inputs of the parser fuzz.
const CASE_INPUTS: usize = 8_000;
const CSV_INPUTS: usize = 4_000;
/// Valid-case solves in-process, and how many of them also through the binary.
const SOLVES: usize = 200;
const BINARY_EVERY: usize = 10;

const EXTREMES: [&str; 16] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "+nan",
    "99999999999999999999999",
    "-9223372036854775808",
    "9223372036854775807",
    "0.0",
    "-0.0",
    "1e400",
    "2.5",
];

/// Values of another type, for `key = value`.
const VALUES: [&str; 10] = [
    "\"text\"",
    "{ a = 1 }",
    "{ value = 1.0, sigma = 0.0 }",
    "{ min = 5.0, max = 1.0 }",
    "[1, 2]",
    "[]",
    "[\"a\", 2.0]",
    "true",
    "1979-05-27T07:32:00Z",
    "{ uniform = [2.0, 1.0] }",
];

/// Text inserted into a case file.
const CASE_JUNK: [&str; 11] = [
    "\"",
    "[",
    "]]",
    "\n[[vehicles]]\n",
    "\n[impact]\n",
    " = ",
    "#",
    "\u{0}",
    "é",
    "\n[vehicles.after]\nframe = \"ground\"\n",
    "'''",
];

/// Odd CSV fields besides the extreme numbers.
const ODD_FIELDS: [&str; 9] = [
    "",
    "\"\"",
    "\"1,2\"",
    "\"a\"\"b\"",
    " 3 ",
    "#x",
    "abc",
    "1e",
    "--1",
];

/// Bytes inserted into a CSV: non-UTF-8, NUL, quotes, line ends.
const CSV_JUNK: [&[u8]; 10] = [
    b"\xff",
    b"\xc3",
    b"\xe2\x82",
    b"\x00",
    b"\"",
    b"\n",
    b"\r",
    b"\n#comment\n",
    b"\n\n",
    b"\"a\nb\"",
];

/// Header names a column may be renamed to.
const COLUMN_NAMES: [&str; 6] = ["", "run", "m1", "x", "RUN", "m1 "];

/// The seed of the parser fuzz's ChaCha generator (32 bytes).
const SEED: [u8; 32] = *b"precrash issue 10 parser fuzz 01";

/// `i` of `n` items (0 where there are none).
fn at(i: &Index, n: usize) -> usize {
    if n == 0 { 0 } else { i.index(n) }
}

fn floor_char(text: &str, mut i: usize) -> usize {
    i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Byte spans of the numbers in `text` (not parts of names such as `run-00` or `vx1`).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let prev_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit());
        if starts && !prev_word {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_digit() || b"._eE+-".contains(&b[j])) {
                j += 1;
            }
            if j >= b.len() || !(b[j].is_ascii_alphabetic() || b[j] == b'_') {
                spans.push((i, j));
            }
            i = j;
        } else {
            i += 1;
        }
    }
    spans
}

/// One edit of case text (TOML).
#[derive(Debug, Clone)]
enum CaseEdit {
    /// A number replaced by an extreme one.
    Number(Index, &'static str),
    DeleteLine(Index),
    DuplicateLine(Index),
    /// `key = value` → `key = other`: a value of another type.
    Retype(Index, &'static str),
    /// The text cut at a byte.
    Truncate(Index),
    /// A UTF-8 byte-order mark in front.
    Bom,
    /// CRLF line ends.
    Crlf,
    /// Text inserted at a byte.
    Insert(Index, &'static str),
    SwapLines(Index, Index),
}

fn case_edit() -> impl Strategy<Value = CaseEdit> {
    prop_oneof![
        4 => (any::<Index>(), select(&EXTREMES[..])).prop_map(|(i, x)| CaseEdit::Number(i, x)),
        1 => any::<Index>().prop_map(CaseEdit::DeleteLine),
        1 => any::<Index>().prop_map(CaseEdit::DuplicateLine),
        1 => (any::<Index>(), select(&VALUES[..])).prop_map(|(i, v)| CaseEdit::Retype(i, v)),
        1 => any::<Index>().prop_map(CaseEdit::Truncate),
        1 => Just(CaseEdit::Bom),
        1 => Just(CaseEdit::Crlf),
        1 => (any::<Index>(), select(&CASE_JUNK[..])).prop_map(|(i, j)| CaseEdit::Insert(i, j)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(i, j)| CaseEdit::SwapLines(i, j)),
    ]
}

/// `text` with `edit` applied.
fn edit_case(text: &str, edit: &CaseEdit) -> String {
    let lines: Vec<&str> = text.split('\n').collect();
    let owned = || lines.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    match edit {
        CaseEdit::Number(i, x) => {
            let spans = numbers(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[at(i, spans.len())];
            format!("{}{x}{}", &text[..a], &text[b..])
        }
        CaseEdit::DeleteLine(i) => {
            let mut l = owned();
            l.remove(at(i, l.len()));
            l.join("\n")
        }
        CaseEdit::DuplicateLine(i) => {
            let mut l = owned();
            let k = at(i, l.len());
            l.insert(k, lines[k].to_string());
            l.join("\n")
        }
        CaseEdit::Retype(i, v) => {
            let with_eq: Vec<usize> = (0..lines.len())
                .filter(|&k| lines[k].contains(" = "))
                .collect();
            if with_eq.is_empty() {
                return text.to_string();
            }
            let k = with_eq[at(i, with_eq.len())];
            let key = lines[k].split(" = ").next().unwrap_or_default();
            let mut l = owned();
            l[k] = format!("{key} = {v}");
            l.join("\n")
        }
        CaseEdit::Truncate(i) => text[..floor_char(text, at(i, text.len() + 1))].to_string(),
        CaseEdit::Bom => format!("\u{feff}{text}"),
        CaseEdit::Crlf => text.replace('\n', "\r\n"),
        CaseEdit::Insert(i, junk) => {
            let k = floor_char(text, at(i, text.len() + 1));
            format!("{}{junk}{}", &text[..k], &text[k..])
        }
        CaseEdit::SwapLines(i, j) => {
            let mut l = owned();
            let n = l.len();
            l.swap(at(i, n), at(j, n));
            l.join("\n")
        }
    }
}

/// One edit of CSV bytes.
#[derive(Debug, Clone)]
enum CsvEdit {
    /// A field (line, field) replaced by an extreme number or an odd field.
    Field(Index, Index, &'static str),
    DeleteLine(Index),
    DuplicateLine(Index),
    /// A field deleted (`true`) or duplicated: a column shift.
    Shift(Index, Index, bool),
    /// The bytes cut.
    Truncate(Index),
    /// A UTF-8 byte-order mark in front.
    Bom,
    /// CRLF line ends.
    Crlf,
    /// Bytes inserted.
    Insert(Index, &'static [u8]),
    /// A header column renamed.
    Rename(Index, &'static str),
}

fn csv_edit() -> impl Strategy<Value = CsvEdit> {
    let value = prop_oneof![3 => select(&EXTREMES[..]), 2 => select(&ODD_FIELDS[..])];
    prop_oneof![
        4 => (any::<Index>(), any::<Index>(), value).prop_map(|(l, f, v)| CsvEdit::Field(l, f, v)),
        1 => any::<Index>().prop_map(CsvEdit::DeleteLine),
        1 => any::<Index>().prop_map(CsvEdit::DuplicateLine),
        1 => (any::<Index>(), any::<Index>(), any::<bool>())
            .prop_map(|(l, f, d)| CsvEdit::Shift(l, f, d)),
        1 => any::<Index>().prop_map(CsvEdit::Truncate),
        1 => Just(CsvEdit::Bom),
        1 => Just(CsvEdit::Crlf),
        1 => (any::<Index>(), select(&CSV_JUNK[..])).prop_map(|(i, j)| CsvEdit::Insert(i, j)),
        1 => (any::<Index>(), select(&COLUMN_NAMES[..])).prop_map(|(i, c)| CsvEdit::Rename(i, c)),
    ]
}

/// `bytes` with `edit` applied.
fn edit_csv(bytes: &[u8], edit: &CsvEdit) -> Vec<u8> {
    let text = String::from_utf8_lossy(bytes).into_owned();
    let lines: Vec<&str> = text.split('\n').collect();
    let owned = || lines.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    match edit {
        CsvEdit::Field(line, field, value) => {
            let k = at(line, lines.len());
            let mut fields: Vec<&str> = lines[k].split(',').collect();
            let f = at(field, fields.len());
            fields[f] = value;
            let mut l = owned();
            l[k] = fields.join(",");
            l.join("\n").into_bytes()
        }
        CsvEdit::DeleteLine(i) => {
            let mut l = owned();
            l.remove(at(i, l.len()));
            l.join("\n").into_bytes()
        }
        CsvEdit::DuplicateLine(i) => {
            let mut l = owned();
            let k = at(i, l.len());
            l.insert(k, lines[k].to_string());
            l.join("\n").into_bytes()
        }
        CsvEdit::Shift(line, field, delete) => {
            let k = at(line, lines.len());
            let mut fields: Vec<&str> = lines[k].split(',').collect();
            let f = at(field, fields.len());
            if *delete {
                fields.remove(f);
            } else {
                fields.insert(f, fields[f]);
            }
            let mut l = owned();
            l[k] = fields.join(",");
            l.join("\n").into_bytes()
        }
        CsvEdit::Truncate(i) => bytes[..at(i, bytes.len() + 1)].to_vec(),
        CsvEdit::Bom => [b"\xef\xbb\xbf".as_slice(), bytes].concat(),
        CsvEdit::Crlf => text.replace('\n', "\r\n").into_bytes(),
        CsvEdit::Insert(i, junk) => {
            let k = at(i, bytes.len() + 1);
            [&bytes[..k], junk, &bytes[k..]].concat()
        }
        CsvEdit::Rename(i, name) => {
            let mut l = owned();
            let mut cols: Vec<&str> = lines[0].split(',').collect();
            let c = at(i, cols.len());
            cols[c] = name;
            l[0] = cols.join(",");
            l.join("\n").into_bytes()
        }
    }
}

/// Whether an error message has the shape of the project's messages: the
/// file, and a backquoted key or a line.
fn well_formed(message: &str, file: &Path) -> bool {
    let names_file = message.contains(&file.display().to_string());
    let key = message.contains("key `") || message.contains("column `");
    let line = message.contains("line ");
    names_file && (key || line)
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

/// A short, printable form of an input for a failure report.
fn show(input: &[u8]) -> String {
    let s = String::from_utf8_lossy(input);
    if s.len() > 4000 {
        format!("{}…({} bytes)", &s[..floor_char(&s, 4000)], input.len())
    } else {
        s.into_owned()
    }
}

/// A runner of `cases` inputs from the fixed seed, writing no failure file.
fn runner(cases: usize, stream: u8) -> TestRunner {
    let config = Config {
        cases: cases as u32,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        fork: false,
        timeout: 0,
        verbose: 0,
        ..Config::default()
    };
    let mut seed = SEED;
    seed[31] ^= stream;
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed))
}

/// Counts of one part of the parser fuzz.
#[derive(Default)]
struct Counts {
    inputs: Cell<usize>,
    accepted: Cell<usize>,
    posed: Cell<usize>,
    errors: Cell<usize>,
}

fn bump(c: &Cell<usize>) {
    c.set(c.get() + 1);
}

/// Case files: the parser (`case::from_str`) and, for a case it accepts,
/// the validator of the inverse problem (`Problem::from_case`).
#[test]
fn parser_and_validator_fuzz_of_case_files() {
    let counts = Counts::default();
    let inputs = (0..CASES.len(), prop::collection::vec(case_edit(), 1..=3));
    let result = runner(CASE_INPUTS, 0).run(&inputs, |(k, edits)| {
        bump(&counts.inputs);
        let (name, source) = CASES[k];
        let text = edits
            .iter()
            .fold(source.to_string(), |t, e| edit_case(&t, e));
        let file = PathBuf::from(format!("fuzz/{name}"));
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            let mut messages = Vec::new();
            let mut ok = (false, false);
            match case::from_str(&text, &file) {
                Err(e) => messages.push(e.to_string()),
                Ok(c) => {
                    ok.0 = true;
                    match Problem::from_case(&c) {
                        Err(e) => messages.push(e.to_string()),
                        Ok(_) => ok.1 = true,
                    }
                }
            }
            (messages, ok)
        }));
        let (messages, ok) = outcome.map_err(|p| {
            TestCaseError::fail(format!(
                "{name} panicked: {}\n--- input ---\n{}",
                panic_text(p.as_ref()),
                show(text.as_bytes())
            ))
        })?;
        if ok.0 {
            bump(&counts.accepted);
        }
        if ok.1 {
            bump(&counts.posed);
        }
        for m in messages {
            bump(&counts.errors);
            if !well_formed(&m, &file) {
                return Err(TestCaseError::fail(format!(
                    "{name}: message names no file+key/line: {m}\n--- input ---\n{}",
                    show(text.as_bytes())
                )));
            }
        }
        Ok(())
    });
    println!(
        "parser fuzz, case files: {} inputs ({} parsed, {} posed, {} errors)",
        counts.inputs.get(),
        counts.accepted.get(),
        counts.posed.get(),
        counts.errors.get()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(counts.inputs.get() >= CASE_INPUTS);
    // The edits reach both sides: some inputs are refused, some accepted.
    assert!(counts.errors.get() > 0 && counts.posed.get() > 0);
}

/// Run CSVs: the reader (`CsvRuns`) and the row parser (`parse_row`), and
/// `fit-theta`'s check pass (`batch::check_csv`) against them.
#[test]
fn parser_fuzz_of_run_csvs() {
    let counts = Counts::default();
    let source: Vec<u8> = RUNS_CSV
        .lines()
        .take(8)
        .collect::<Vec<_>>()
        .join("\n")
        .into_bytes();
    let inputs = prop::collection::vec(csv_edit(), 1..=3);
    let check_options = batch::Options {
        chunk: 3,
        ..batch::Options::default()
    };
    let result = runner(CSV_INPUTS, 1).run(&inputs, |edits| {
        bump(&counts.inputs);
        let bytes = edits.iter().fold(source.clone(), |b, e| edit_csv(&b, e));
        let file = PathBuf::from("fuzz/runs.csv");
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            let mut messages = Vec::new();
            let mut rows = 0usize;
            match CsvRuns::from_reader(Cursor::new(&bytes[..]), &file) {
                Err(e) => messages.push(e.to_string()),
                Ok(mut runs) => loop {
                    match runs.next_chunk(3) {
                        Err(e) => {
                            messages.push(e.to_string());
                            break;
                        }
                        Ok(chunk) if chunk.is_empty() => break,
                        Ok(chunk) => {
                            for row in &chunk {
                                let group = runs.header().position("group");
                                match parse_row(runs.header(), row, group) {
                                    Ok(_) => rows += 1,
                                    // As fit-theta prints a row error: the file, then the row's error.
                                    Err(e) => messages.push(format!("{}: {e}", file.display())),
                                }
                            }
                        }
                    }
                },
            }
            // fit-theta's check pass (read in chunks of the same size) stops
            // at the first of these errors, and at none where there is none.
            let checked = CsvRuns::from_reader(Cursor::new(&bytes[..]), &file)
                .map_err(InputError::from)
                .and_then(|mut runs| batch::check_csv(&mut runs, &check_options, &mut |_| {}))
                .err()
                .map(|e| e.to_string());
            (messages, rows, checked)
        }));
        let (messages, rows, checked) = outcome.map_err(|p| {
            TestCaseError::fail(format!(
                "CSV panicked: {}\n--- input ---\n{}",
                panic_text(p.as_ref()),
                show(&bytes)
            ))
        })?;
        if checked.as_ref() != messages.first() {
            return Err(TestCaseError::fail(format!(
                "CSV: the check pass stops at {checked:?}, reading row by row at {:?}\n--- input ---\n{}",
                messages.first(),
                show(&bytes)
            )));
        }
        counts.accepted.set(counts.accepted.get() + rows);
        for m in messages {
            bump(&counts.errors);
            if !well_formed(&m, &file) {
                return Err(TestCaseError::fail(format!(
                    "CSV: message names no file+line: {m}\n--- input ---\n{}",
                    show(&bytes)
                )));
            }
        }
        Ok(())
    });
    println!(
        "parser fuzz, run CSVs: {} inputs ({} rows read, {} errors)",
        counts.inputs.get(),
        counts.accepted.get(),
        counts.errors.get()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(counts.inputs.get() >= CSV_INPUTS);
    assert!(counts.errors.get() > 0 && counts.accepted.get() > 0);
}

fn pick<'a, T>(rng: &mut SplitMix64, xs: &'a [T]) -> &'a T {
    &xs[(rng.next_u64() % xs.len() as u64) as usize]
}

fn below(rng: &mut SplitMix64, n: usize) -> usize {
    if n == 0 {
        0
    } else {
        (rng.next_u64() % n as u64) as usize
    }
}

/// Every number below `v` scaled by a factor from `f`, where `keep(key)`.
fn scale_numbers(
    v: &mut toml::Value,
    key: &str,
    keep: &dyn Fn(&str) -> bool,
    f: &mut dyn FnMut() -> f64,
) {
    match v {
        toml::Value::Float(x) if keep(key) => *x *= f(),
        toml::Value::Integer(n) if keep(key) && *n != 0 => *v = toml::Value::Float(*n as f64 * f()),
        toml::Value::Table(t) => {
            for (k, x) in t.iter_mut() {
                scale_numbers(x, k, keep, f)
            }
        }
        toml::Value::Array(a) => {
            for x in a.iter_mut() {
                scale_numbers(x, key, keep, f)
            }
        }
        _ => {}
    }
}

/// A small, valid-looking perturbation of a shipped case.
fn perturb(rng: &mut SplitMix64, source: &str) -> String {
    let mut doc: toml::Value = toml::from_str(source).expect("a shipped case is TOML");
    let kind = below(rng, 5);
    match kind {
        0 => {
            // σ scaled.
            let s = 0.3 + 2.7 * rng.uniform();
            scale_numbers(&mut doc, "", &|k| k.contains("sigma"), &mut || s);
        }
        1 => {
            // Measured values nudged by up to ±3 %.
            let mut r = SplitMix64::new(rng.next_u64());
            scale_numbers(
                &mut doc,
                "",
                &|k| matches!(k, "velocity" | "angular_velocity" | "value"),
                &mut || 1.0 + 0.06 * (r.uniform() - 0.5),
            );
        }
        2 => {
            // Bounds narrowed.
            let (lo, hi) = (0.3 * rng.uniform(), 0.7 + 0.3 * rng.uniform());
            if let Some(vs) = doc.get_mut("vehicles").and_then(|v| v.as_array_mut()) {
                for v in vs {
                    for q in ["speed", "heading"] {
                        if let Some(t) = v.get_mut(q).and_then(|x| x.as_table_mut())
                            && let (Some(a), Some(b)) = (
                                t.get("min").and_then(|x| x.as_float()),
                                t.get("max").and_then(|x| x.as_float()),
                            )
                        {
                            t.insert("min".into(), (a + lo * (b - a)).into());
                            t.insert("max".into(), (a + hi * (b - a)).into());
                        }
                    }
                }
            }
        }
        3 => {
            // A component removed.
            let k = below(rng, 2);
            let which = below(rng, 6);
            if let Some(v) = doc
                .get_mut("vehicles")
                .and_then(|v| v.as_array_mut())
                .and_then(|vs| vs.get_mut(k))
                .and_then(|v| v.as_table_mut())
            {
                match which {
                    0 => {
                        if let Some(a) = v.get_mut("after").and_then(|a| a.as_table_mut()) {
                            a.remove("angular_velocity");
                            a.remove("angular_velocity_sigma");
                        }
                    }
                    1 => {
                        v.remove("departure");
                    }
                    2 => {
                        if let Some(r) = v.get_mut("runout").and_then(|a| a.as_table_mut()) {
                            r.remove("rotation");
                        }
                    }
                    3 => {
                        v.remove("edr");
                        v.remove("ees");
                    }
                    4 => {
                        v.remove("contact");
                    }
                    _ => {
                        if let Some(t) = doc.get_mut("impact").and_then(|a| a.as_table_mut()) {
                            t.remove("impulse");
                        }
                    }
                }
            }
        }
        _ => {
            // Masses and inertias nudged by up to ±5 %.
            let mut r = SplitMix64::new(rng.next_u64());
            scale_numbers(
                &mut doc,
                "",
                &|k| matches!(k, "mass" | "inertia"),
                &mut || 1.0 + 0.1 * (r.uniform() - 0.5),
            );
        }
    }
    toml::to_string(&doc).expect("serialise the case")
}

/// JSON string values that spell a non-finite number, with their paths.
fn non_finite_strings(v: &serde_json::Value, path: &str, out: &mut Vec<String>) {
    match v {
        serde_json::Value::String(s) => {
            let t = s.trim().to_ascii_lowercase();
            if ["nan", "inf", "-inf", "+inf", "infinity", "-infinity"].contains(&t.as_str()) {
                out.push(format!("{path} = {s:?}"));
            }
        }
        serde_json::Value::Array(a) => {
            for (k, x) in a.iter().enumerate() {
                non_finite_strings(x, &format!("{path}[{k}]"), out);
            }
        }
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                non_finite_strings(x, &format!("{path}.{k}"), out);
            }
        }
        _ => {}
    }
}

/// Whether `word` occurs in `text` not as part of a longer word.
fn has_word(text: &str, word: &str) -> bool {
    text.match_indices(word).any(|(i, _)| {
        let before = text[..i].chars().next_back();
        let after = text[i + word.len()..].chars().next();
        !before.is_some_and(char::is_alphanumeric) && !after.is_some_and(char::is_alphanumeric)
    })
}

fn finite_estimate(e: &estimation::result::Estimate) -> bool {
    e.value.is_finite() && e.sigma.is_none_or(f64::is_finite)
}

#[test]
fn end_to_end_solves() {
    let settings = Settings {
        grid_points: [7, 5, 4],
        starts: 2,
        iterations_per_dim: 150,
        restarts: 1,
        lm_iterations: 20,
        ..Settings::default()
    };
    let solvable: Vec<(&str, &str)> = CASES
        .iter()
        .copied()
        .filter(|(n, _)| *n != "forward-example.toml")
        .collect();
    let dir = std::env::temp_dir().join(format!("precrash-fuzz-cases-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the test directory");
    let mut failures: Vec<String> = Vec::new();
    let (mut solved, mut converged, mut rejected, mut through_binary) = (0, 0, 0, 0);
    let mut exits = [0usize; 3];
    let mut rng = SplitMix64::new(0x1000_0012);
    for i in 0..SOLVES {
        let (name, source) = *pick(&mut rng, &solvable);
        let text = perturb(&mut rng, source);
        let file = dir.join(format!("{i}-{name}"));
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            let c = case::from_str(&text, &file)?;
            estimation::reconstruct(&c, &settings).map(Some)
        }));
        match outcome {
            Err(p) => {
                failures.push(format!(
                    "solve {i} ({name}) panicked: {}\n--- input ---\n{text}",
                    panic_text(p.as_ref())
                ));
                continue;
            }
            Ok(Err(e)) => {
                rejected += 1;
                let m = e.to_string();
                if !well_formed(&m, &file) {
                    failures.push(format!(
                        "solve {i} ({name}): message names no file+key/line: {m}"
                    ));
                }
            }
            Ok(Ok(None)) => {}
            Ok(Ok(Some(r))) => {
                solved += 1;
                if r.status.trustworthy() {
                    converged += 1;
                    let ok = r
                        .vehicles
                        .iter()
                        .all(|v| finite_estimate(&v.speed) && finite_estimate(&v.heading))
                        && r.chi2.is_finite()
                        && r.p_value.is_none_or(f64::is_finite);
                    if !ok {
                        failures.push(format!(
                            "solve {i} ({name}): converged with a non-finite answer: {r:?}\n--- input ---\n{text}"
                        ));
                    }
                }
            }
        }
        if i % BINARY_EVERY == 0 {
            through_binary += 1;
            std::fs::write(&file, &text).expect("write the case");
            let out = Command::new(env!("CARGO_BIN_EXE_precrash"))
                .args(["reconstruct", "--json", "--no-profile", "--quiet"])
                .arg(&file)
                .output()
                .expect("run precrash");
            let stdout = String::from_utf8_lossy(&out.stdout);
            let stderr = String::from_utf8_lossy(&out.stderr);
            match out.status.code() {
                Some(c @ 0..=2) => exits[c as usize] += 1,
                other => failures.push(format!(
                    "binary on solve {i} ({name}): exit {other:?}\n{stderr}"
                )),
            }
            if stderr.contains("panicked") {
                failures.push(format!("binary on solve {i} ({name}) panicked:\n{stderr}"));
            }
            // serde_json prints null for a non-finite number, so a raw NaN or
            // Infinity token, or a value that is the text of one, is a bug.
            // (Prose in a warning, such as "condition number inf", is not an answer.)
            let mut bad_values = Vec::new();
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(&stdout) {
                non_finite_strings(&v, "", &mut bad_values);
            }
            for bad in bad_values {
                failures.push(format!(
                    "binary on solve {i} ({name}): JSON value {bad} is a non-finite number as text"
                ));
            }
            for bad in ["NaN", "Infinity"] {
                if has_word(&stdout, bad) {
                    failures.push(format!(
                        "binary on solve {i} ({name}): JSON holds {bad}:\n{stdout}"
                    ));
                }
            }
            if out.status.code() == Some(2) && !well_formed(&stderr, &file) {
                failures.push(format!(
                    "binary on solve {i} ({name}): exit 2 message names no file+key/line:\n{stderr}"
                ));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    println!(
        "end-to-end: {SOLVES} perturbed cases ({solved} solved, {converged} converged, \
         {rejected} rejected), {through_binary} through the binary (exit 0/1/2: {exits:?}), {} failures",
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} failures; the first ones:\n\n{}",
        failures.len(),
        failures
            .iter()
            .take(5)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n\n")
    );
}
