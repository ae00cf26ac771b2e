//! `precrash reconstruct`: arguments, validated configuration, run.

use std::path::PathBuf;
use std::process::ExitCode;

use precrash::case::{self, ModelKind};

use precrash::estimation::{self, Settings, Uncertainty};
use precrash::report;

use super::config::{ConfigError, Units, opt_err};
use super::output::{Inputs, Output, Rules};
use super::{deliver, fail};

/// Arguments of `reconstruct`.
#[derive(Debug, clap::Args)]
pub struct ReconstructArgs {
    /// Case file (TOML, docs/case-format.md).
    case: PathBuf,
    /// Print JSON (docs/output.md) instead of tables.
    #[arg(long)]
    json: bool,
    /// Fit this model instead of the case's: rigid3d, ntb-ratio or planar.
    #[arg(long, value_name = "MODEL")]
    model: Option<String>,
    /// Monte Carlo: resample measurements and uncertain inputs N times and refit each.
    #[arg(long, value_name = "N")]
    mc: Option<usize>,
    /// Seed of the Monte Carlo draws (same seed, same output, any thread count).
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// With --mc: write the joint samples to this CSV file (SI, headings in degrees).
    #[arg(long, value_name = "OUT.csv")]
    samples: Option<PathBuf>,
    /// Replace the --samples file if it exists (never the case file).
    #[arg(long)]
    force: bool,
    /// Skip the χ² profiles of the speeds and θ (linear intervals only).
    #[arg(long)]
    no_profile: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Units of the tables: metric (SI, km/h) or us (mph, ft, lb, lbf·s, ft·lbf beside SI); JSON stays SI.
    #[arg(long, value_enum, value_name = "SYSTEM", default_value_t = Units::Metric)]
    units: Units,
}

/// The validated configuration.
#[derive(Debug)]
struct Config {
    case: PathBuf,
    json: bool,
    /// `--model`: overrides the case's `model`.
    model: Option<ModelKind>,
    mc: Option<(usize, u64)>,
    samples: Option<PathBuf>,
    force: bool,
    profiles: bool,
    quiet: bool,
    units: Units,
}

impl Config {
    fn from_args(a: ReconstructArgs) -> Result<Self, ConfigError> {
        let model = match a.model {
            None => None,
            Some(m) => Some(ModelKind::from_name(&m).ok_or_else(|| {
                opt_err(
                    "--model",
                    format!("expected rigid3d, ntb-ratio or planar, found {m:?}"),
                )
            })?),
        };
        if a.mc == Some(0) {
            return Err(opt_err("--mc", "expected a number of samples ≥ 1, found 0"));
        }
        if a.samples.is_some() && a.mc.is_none() {
            return Err(opt_err(
                "--samples",
                "missing --mc N: the samples are the Monte Carlo's",
            ));
        }
        Ok(Self {
            case: a.case,
            json: a.json,
            model,
            mc: a.mc.map(|n| (n, a.seed)),
            samples: a.samples,
            force: a.force,
            profiles: !a.no_profile,
            quiet: a.quiet,
            units: a.units,
        })
    }
}

/// Runs `reconstruct`.
pub fn run(args: ReconstructArgs) -> ExitCode {
    let c = match Config::from_args(args) {
        Ok(c) => c,
        Err(e) => return fail(&e.to_string()),
    };
    // Outputs first: one that cannot be written fails before the work.
    let inputs = Inputs::new([c.case.as_path()]);
    let stdout = match Output::stdout(&inputs) {
        Ok(o) => o,
        Err(e) => return fail(&e.to_string()),
    };
    let samples = match &c.samples {
        None => None,
        Some(p) => match Output::open(
            p,
            &Rules {
                option: "--samples",
                force: c.force,
                stdout: false,
                inputs: &inputs,
            },
        ) {
            Ok(o) => Some(o),
            Err(e) => return fail(&e.to_string()),
        },
    };
    let mut case = match case::read(&c.case) {
        Ok(case) => case,
        Err(e) => return fail(&e.to_string()),
    };
    super::warn(&case.warnings);
    if let Some(m) = c.model {
        case.model = m;
    }
    let bar = super::monte_carlo_bar(c.mc.map(|(n, _)| n), c.quiet);
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let u = Uncertainty {
        profiles: c.profiles,
        monte_carlo: c.mc,
        progress: Some(&tick),
    };
    let result = match estimation::reconstruct_with(&case, &Settings::default(), &u) {
        Ok(r) => r,
        Err(e) => return fail(&e.to_string()),
    };
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if let (Some(out), Some(mc)) = (samples, &result.monte_carlo)
        && let Err(e) = deliver(out, &report::csv::samples(mc))
    {
        return fail(&e.to_string());
    }
    let text = if c.json {
        report::json::reconstruction_text(&result)
    } else {
        report::text::reconstruction_in(&result, c.units.system())
    };
    if let Err(e) = deliver(stdout, &text) {
        return fail(&e.to_string());
    }
    if result.status.trustworthy() {
        ExitCode::SUCCESS
    } else {
        say!(
            "precrash: no trustworthy answer: {} — {}",
            result.status.name(),
            result.status_detail
        );
        ExitCode::from(1)
    }
}
