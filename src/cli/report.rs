//! `precrash report`: arguments, validated configuration, run.

use std::path::PathBuf;
use std::process::ExitCode;

use precrash::case::{self, ModelKind};
use precrash::report::analysis::{self, Options};
use precrash::report::html::{self, ModelOverride, ReportInput};

use super::config::{ConfigError, Units, opt_err};
use super::fail;
use super::output::{Inputs, Output, Rules};

/// Arguments of `report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Case file (TOML, docs/case-format.md).
    case: PathBuf,
    /// The HTML file to write (docs/report.md).
    /// `-` writes it on stdout.
    #[arg(short = 'o', long = "output", value_name = "OUT", required = true)]
    output: PathBuf,
    /// Replace OUT if it exists (never the case file).
    #[arg(long)]
    force: bool,
    /// Fit this model instead of the case's: rigid3d, ntb-ratio or planar.
    #[arg(long, value_name = "MODEL")]
    model: Option<String>,
    /// Monte Carlo: resample measurements and uncertain inputs N times, refit
    /// each, and add histograms of the speeds.
    #[arg(long, value_name = "N")]
    mc: Option<usize>,
    /// Seed of the Monte Carlo draws (same seed, same report, any thread count).
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Units of the report's tables: metric (SI, km/h) or us (mph, ft, lb, lbf·s, ft·lbf beside SI); JSON stays SI.
    #[arg(long, value_enum, value_name = "SYSTEM", default_value_t = Units::Metric)]
    units: Units,
}

/// The validated configuration.
#[derive(Debug)]
struct Config {
    case: PathBuf,
    output: PathBuf,
    force: bool,
    /// `--model`: overrides the case's `model`.
    model: Option<ModelKind>,
    /// `--mc N --seed S`.
    mc: Option<(usize, u64)>,
    quiet: bool,
    units: Units,
}

impl Config {
    fn from_args(a: ReportArgs) -> Result<Self, ConfigError> {
        let model = match &a.model {
            None => None,
            Some(m) => Some(ModelKind::from_name(m).ok_or_else(|| {
                opt_err(
                    "--model",
                    format!("expected rigid3d, ntb-ratio or planar, found {m:?}"),
                )
            })?),
        };
        if a.mc == Some(0) {
            return Err(opt_err("--mc", "expected a number of samples ≥ 1, found 0"));
        }
        Ok(Self {
            case: a.case,
            output: a.output,
            force: a.force,
            model,
            mc: a.mc.map(|n| (n, a.seed)),
            quiet: a.quiet,
            units: a.units,
        })
    }
}

/// Runs `report`.
pub fn run(args: ReportArgs) -> ExitCode {
    let c = match Config::from_args(args) {
        Ok(c) => c,
        Err(e) => return fail(&e.to_string()),
    };
    // The output first: one that cannot be written fails before the work.
    let inputs = Inputs::new([c.case.as_path()]);
    let out = match Output::open(
        &c.output,
        &Rules {
            option: "--output",
            force: c.force,
            stdout: true,
            inputs: &inputs,
        },
    ) {
        Ok(o) => o,
        Err(e) => return fail(&e.to_string()),
    };
    // The exact text is hashed and shown (`Case::text`): the text parsed.
    let mut case = match case::read(&c.case) {
        Ok(case) => case,
        Err(e) => return fail(&e.to_string()),
    };
    super::warn(&case.warnings);
    let model_override = c.model.map(|used| ModelOverride {
        used,
        case_file: case.model,
    });
    if let Some(m) = c.model {
        case.model = m;
    }
    let bar = super::monte_carlo_bar(c.mc.map(|(n, _)| n), c.quiet);
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let options = Options {
        monte_carlo: c.mc,
        progress: Some(&tick),
        ..Options::default()
    };
    let analysis = match analysis::analyse(&case, &options) {
        Ok(a) => a,
        Err(e) => return fail(&e.to_string()),
    };
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let settings = &options.settings;
    let model_name = c.model.map(|m| m.name());
    let command = format!(
        "precrash report {} -o {}{}{}{}",
        c.case.display(),
        c.output.display(),
        model_name.map_or(String::new(), |m| format!(" --model {m}")),
        c.mc.map_or(String::new(), |(n, s)| format!(" --mc {n} --seed {s}")),
        if c.units == Units::Us {
            " --units us"
        } else {
            ""
        }
    );
    let doc = html::document(&ReportInput {
        case: &case,
        analysis: &analysis,
        settings,
        model_override,
        command: Some(&command),
        units: c.units.system(),
    });
    let name = out.name().to_string();
    if let Err(e) = super::deliver(out, &doc) {
        return fail(&e.to_string());
    }
    say!("precrash: wrote {name} ({} bytes)", doc.len());
    let r = &analysis.result;
    if r.status.trustworthy() {
        ExitCode::SUCCESS
    } else {
        say!(
            "precrash: no trustworthy answer: {} — {} (the report says so)",
            r.status.name(),
            r.status_detail
        );
        ExitCode::from(1)
    }
}
