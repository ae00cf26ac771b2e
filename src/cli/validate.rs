//! `precrash validate`: arguments, validated configuration, run.

use std::path::PathBuf;
use std::process::ExitCode;

use precrash::protocol::validate::{self, Options, Outline};
use precrash::protocol::{output, read_case};

use super::config::{ConfigError, Units, opt_err};
use super::output::{Inputs, Output};
use super::{deliver, fail};

/// Arguments of `validate`.
#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// Protocol: a case file whose pre- and post-impact states are both given
    /// (speeds known or in [truth]; docs/validate.md).
    protocol: PathBuf,
    /// Print JSON (docs/validate.md) instead of tables.
    #[arg(long)]
    json: bool,
    /// A vehicle's plan-view outline, metres from its CG to the front, rear,
    /// left and right sides: N:FRONT,REAR,LEFT,RIGHT (N = 1 or 2).
    #[arg(long, value_name = "N:FRONT,REAR,LEFT,RIGHT")]
    outline: Vec<String>,
    /// Units of the tables: metric (SI, km/h) or us (mph, ft, lb, lbf·s, ft·lbf beside SI); JSON stays SI.
    #[arg(long, value_enum, value_name = "SYSTEM", default_value_t = Units::Metric)]
    units: Units,
}

/// The validated configuration.
#[derive(Debug)]
struct Config {
    protocol: PathBuf,
    json: bool,
    options: Options,
    units: Units,
}

/// `--outline N:FRONT,REAR,LEFT,RIGHT`.
fn outline_arg(s: &str) -> Result<(usize, Outline), ConfigError> {
    let bad = || {
        opt_err(
            "--outline",
            format!(
                "expected N:FRONT,REAR,LEFT,RIGHT (vehicle 1 or 2, four distances in m from the CG, each > 0), found {s:?}"
            ),
        )
    };
    let (n, rest) = s.split_once(':').ok_or_else(bad)?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    let d: Vec<f64> = rest
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    let [front, rear, left, right] = d[..] else {
        return Err(bad());
    };
    if !matches!(n, 1 | 2) || d.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
        return Err(bad());
    }
    Ok((
        n - 1,
        Outline {
            front,
            rear,
            left,
            right,
        },
    ))
}

impl Config {
    fn from_args(a: ValidateArgs) -> Result<Self, ConfigError> {
        let mut options = Options::default();
        for s in &a.outline {
            let (i, o) = outline_arg(s)?;
            if options.outlines[i].is_some() {
                return Err(opt_err(
                    "--outline",
                    format!("vehicle {} given twice", i + 1),
                ));
            }
            options.outlines[i] = Some(o);
        }
        Ok(Self {
            protocol: a.protocol,
            json: a.json,
            options,
            units: a.units,
        })
    }
}

/// Runs `validate`: exit 0 when no physics check fails, 1 when one does, 2 bad input.
pub fn run(args: ValidateArgs) -> ExitCode {
    let c = match Config::from_args(args) {
        Ok(c) => c,
        Err(e) => return fail(&e.to_string()),
    };
    let stdout = match Output::stdout(&Inputs::new([c.protocol.as_path()])) {
        Ok(o) => o,
        Err(e) => return fail(&e.to_string()),
    };
    let protocol = match read_case(&c.protocol) {
        Ok(p) => p,
        Err(e) => return fail(&e.to_string()),
    };
    super::warn(&protocol.warnings);
    let report = validate::validate(&protocol.run, &c.options);
    let text = if c.json {
        output::validate_json_text(&report)
    } else {
        output::validate_text_in(&report, c.units.system())
    };
    if let Err(e) = deliver(stdout, &text) {
        return fail(&e.to_string());
    }
    if report.physics_failed() {
        let failed: Vec<&str> = report
            .checks
            .iter()
            .filter(|k| {
                k.kind == validate::CheckKind::Physics && k.verdict == validate::Verdict::Fail
            })
            .map(|k| k.name.as_str())
            .collect();
        say!("precrash: physics check failed: {}", failed.join(", "));
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
