//! Command-line edge: raw arguments (clap) → validated configuration → library
//! calls → report on stdout, messages on stderr, exit code. One module per
//! subcommand, each with its arguments, its validation and its run.
//!
//! Exit codes: 0 a trustworthy answer; 1 no trustworthy answer (the status
//! says why); 2 bad input (the message names the file and key) or an output
//! that cannot be written. A closed pipe on stdout ends the output quietly
//! and keeps the answer's exit code. Nothing here panics on a failed write.

/// `eprintln!` that cannot panic: a message on stderr, dropped if stderr
/// cannot be written.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod args;
mod config;
mod fit_theta;
mod forward;
mod output;
mod reconstruct;
mod report;
mod validate;

use std::process::ExitCode;

use clap::Parser;

use args::{Args, Command};

/// Bad input: exit 2.
const BAD_INPUT: u8 = 2;

/// Parses the arguments and runs the command.
pub fn run() -> ExitCode {
    match Args::parse().command {
        Command::Reconstruct(a) => reconstruct::run(a),
        Command::Forward(a) => forward::run(a),
        Command::Validate(a) => validate::run(a),
        Command::FitTheta(a) => fit_theta::run(a),
        Command::Report(a) => report::run(a),
    }
}

/// Reports bad input or a failed output on stderr; exit code 2.
pub(crate) fn fail(message: &str) -> ExitCode {
    say!("precrash: error: {message}");
    ExitCode::from(BAD_INPUT)
}

/// Writes `text` to `out` and finishes it. A closed pipe on stdout is not an
/// error: the reader has what it wanted.
pub(crate) fn deliver(mut out: output::Output, text: &str) -> Result<(), output::OutputError> {
    let r = out.put(text).and_then(|()| out.finish());
    match r {
        Err(e) if e.is_broken_pipe() => Ok(()),
        r => r,
    }
}

/// Prints a loaded case's warnings (unusual values) on stderr.
pub(crate) fn warn(warnings: &[String]) {
    for w in warnings {
        say!("precrash: warning: {w}");
    }
}

/// A Monte Carlo progress bar on stderr for `samples`, only when stderr is
/// a terminal and not `--quiet`.
pub(crate) fn monte_carlo_bar(
    samples: Option<usize>,
    quiet: bool,
) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    let n = samples?;
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(n as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "Monte Carlo {bar:40} {pos}/{len} samples, {eta} left",
        )
        .expect("a valid template"),
    );
    Some(bar)
}
