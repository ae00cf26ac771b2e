//! `precrash forward`: arguments, validated configuration, run.

use std::path::PathBuf;
use std::process::ExitCode;

use precrash::case::{
    self,
    synthetic::{EvidenceKind, EvidenceOptions, SyntheticOptions},
};
use precrash::report;

use super::config::{ConfigError, Units, opt_err};
use super::output::{Inputs, Output, Rules};
use super::{deliver, fail};

/// Arguments of `forward`.
#[derive(Debug, clap::Args)]
pub struct ForwardArgs {
    /// Case file with known speeds and headings and an [impact] impulse
    /// (impulse_vector; theta, theta_b and impulse; or restitution, theta and theta_b).
    case: PathBuf,
    /// Print JSON instead of tables.
    #[arg(long)]
    json: bool,
    /// Write a reconstructable case (truth included) to this file.
    #[arg(long, value_name = "OUT")]
    write_case: Option<PathBuf>,
    /// With --write-case: replace OUT if it exists (never the input case).
    #[arg(long)]
    force: bool,
    /// With --write-case: σ of the Gaussian noise on each velocity (m/s) and angular velocity (rad/s) component.
    #[arg(long, value_name = "SIGMA")]
    noise: Option<f64>,
    /// With --write-case: σ written into the case; defaults to --noise (required when --noise is 0).
    #[arg(long, value_name = "SIGMA")]
    sigma: Option<f64>,
    /// With --write-case: also write |S| as a measurement with this σ (N·s), with noise.
    #[arg(long, value_name = "SIGMA")]
    impulse_sigma: Option<f64>,
    /// With --write-case: bounds of the unknown speeds, m/s.
    #[arg(long, value_name = "MIN,MAX", default_value = "0,100")]
    speed_bounds: String,
    /// With --write-case: make this vehicle's heading (1 or 2) unknown.
    #[arg(long, value_name = "N")]
    free_heading: Vec<usize>,
    /// With --write-case: half-width of an unknown heading's window around the truth, degrees.
    #[arg(long, value_name = "DEG", default_value_t = 90.0)]
    heading_window: f64,
    /// With --write-case: seed of the noise.
    #[arg(long, value_name = "N", default_value_t = 0)]
    seed: u64,
    /// With --write-case: also write scene and recorder evidence computed from
    /// the truth, a comma-separated list of runout, rotation, departure, edr, ees, rest, marks
    /// (docs/evidence.md); noisy when --noise > 0. May be repeated
    /// (`--evidence rest --evidence marks`).
    #[arg(long, value_name = "KINDS")]
    evidence: Vec<String>,
    /// With --evidence: leave out the post-impact velocities, so the case rests on the evidence alone.
    #[arg(long)]
    evidence_only: bool,
    /// With --evidence: the run-outs' drag factor and the σ written with it.
    #[arg(long, value_name = "F,SIGMA", default_value = "0.7,0.05")]
    drag: String,
    /// With --evidence: grade along the run-outs (rise over run, positive uphill).
    #[arg(long, value_name = "G", default_value_t = 0.0)]
    grade: f64,
    /// With --write-case: write `[impact] restitution` into the case, a number
    /// E (given as data) or bounds MIN,MAX, for the fit (e.g. a barrier test's
    /// restitution from the literature).
    #[arg(long, value_name = "E|MIN,MAX")]
    restitution: Option<String>,
    /// With --write-case, model "planar": write `[impact]
    /// impulse_ratio_of_critical` into the case, a number F (given) or bounds
    /// MIN,MAX within [0, 1] (default: free in [0, 1]).
    #[arg(long, value_name = "F|MIN,MAX")]
    impulse_ratio_of_critical: Option<String>,
    /// Units of the tables: metric (SI, km/h) or us (mph, ft, lb, lbf·s, ft·lbf beside SI); JSON stays SI.
    #[arg(long, value_enum, value_name = "SYSTEM", default_value_t = Units::Metric)]
    units: Units,
}

/// The validated configuration.
#[derive(Debug)]
struct Config {
    case: PathBuf,
    json: bool,
    write_case: Option<(PathBuf, SyntheticOptions)>,
    force: bool,
    evidence: Option<EvidenceOptions>,
    /// `--restitution`: a number, or bounds.
    restitution: Option<toml::Value>,
    /// `--impulse-ratio-of-critical`: a number, or bounds.
    impulse_ratio_of_critical: Option<toml::Value>,
    units: Units,
}

/// `--restitution E` or `MIN,MAX`, each within [0, 1], as the case's TOML value.
fn restitution_arg(s: &str) -> Result<toml::Value, ConfigError> {
    unit_arg(s, "--restitution")
}

/// A number or `MIN,MAX` within [0, 1] for option `option`, as TOML.
fn unit_arg(s: &str, option: &'static str) -> Result<toml::Value, ConfigError> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let nums: Option<Vec<f64>> = parts.iter().map(|p| p.parse::<f64>().ok()).collect();
    let bad = || {
        opt_err(
            option,
            format!("expected a number or bounds MIN,MAX within [0, 1], found {s:?}"),
        )
    };
    let nums = nums.ok_or_else(bad)?;
    if !nums.iter().all(|x| (0.0..=1.0).contains(x)) {
        return Err(bad());
    }
    match nums.as_slice() {
        [e] => Ok(toml::Value::Float(*e)),
        [lo, hi] if lo <= hi => Ok(toml::Value::Table(
            [("min", *lo), ("max", *hi)]
                .into_iter()
                .map(|(k, v)| (k.to_string(), toml::Value::Float(v)))
                .collect(),
        )),
        _ => Err(bad()),
    }
}

/// `--evidence KINDS`: a comma-separated list of evidence kinds.
fn evidence_arg(s: &str) -> Result<Vec<EvidenceKind>, ConfigError> {
    let names: Vec<&str> = EvidenceKind::ALL.iter().map(|k| k.name()).collect();
    let mut kinds = Vec::new();
    for part in s.split(',').map(str::trim) {
        let kind = EvidenceKind::ALL
            .iter()
            .find(|k| k.name() == part)
            .ok_or_else(|| {
                opt_err(
                    "--evidence",
                    format!("expected a comma-separated list of {names:?}, found {part:?}"),
                )
            })?;
        if !kinds.contains(kind) {
            kinds.push(*kind);
        }
    }
    if kinds.contains(&EvidenceKind::Rest) && kinds.contains(&EvidenceKind::Runout) {
        return Err(opt_err(
            "--evidence",
            "rest and runout describe the same path to rest (the fit would count it twice): expected one of them",
        ));
    }
    if kinds.contains(&EvidenceKind::Marks) && !kinds.contains(&EvidenceKind::Rest) {
        return Err(opt_err(
            "--evidence",
            "marks are predicted from the trajectory to rest, simulated only with a rest position: expected rest with marks",
        ));
    }
    if kinds.contains(&EvidenceKind::Rotation) && !kinds.contains(&EvidenceKind::Runout) {
        return Err(opt_err(
            "--evidence",
            "rotation is measured over the run-out: expected runout with rotation",
        ));
    }
    Ok(kinds)
}

/// `--drag F,SIGMA`: a positive drag factor and a σ > 0.
fn drag_arg(s: &str) -> Result<(f64, f64), ConfigError> {
    let malformed = || {
        opt_err(
            "--drag",
            format!("expected F,SIGMA (drag factor > 0, σ > 0), found {s:?}"),
        )
    };
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| malformed())?;
    match v[..] {
        [f, sd] if f.is_finite() && f > 0.0 && sd.is_finite() && sd > 0.0 => Ok((f, sd)),
        _ => Err(malformed()),
    }
}

/// `--speed-bounds MIN,MAX` (m/s), finite with MIN < MAX.
fn speed_bounds_arg(s: &str) -> Result<(f64, f64), ConfigError> {
    let malformed = || {
        opt_err(
            "--speed-bounds",
            format!("expected MIN,MAX in m/s, found {s:?}"),
        )
    };
    let bounds: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| malformed())?;
    let [lo, hi] = bounds[..] else {
        return Err(malformed());
    };
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(opt_err(
            "--speed-bounds",
            format!("expected finite MIN < MAX in m/s, found {lo},{hi}"),
        ));
    }
    Ok((lo, hi))
}

impl Config {
    fn from_args(a: ForwardArgs) -> Result<Self, ConfigError> {
        let ForwardArgs {
            units,
            case,
            json,
            write_case,
            force,
            noise,
            sigma,
            impulse_sigma,
            speed_bounds,
            free_heading,
            heading_window,
            seed,
            evidence,
            evidence_only,
            drag,
            grade,
            restitution,
            impulse_ratio_of_critical,
        } = a;
        let restitution = restitution.as_deref().map(restitution_arg).transpose()?;
        let impulse_ratio_of_critical = impulse_ratio_of_critical
            .as_deref()
            .map(|s| unit_arg(s, "--impulse-ratio-of-critical"))
            .transpose()?;
        if impulse_ratio_of_critical.is_some() && write_case.is_none() {
            return Err(opt_err("--impulse-ratio-of-critical", "needs --write-case"));
        }
        if restitution.is_some() && write_case.is_none() {
            return Err(opt_err("--restitution", "needs --write-case"));
        }
        let drag = drag_arg(&drag)?;
        if !(grade.is_finite() && grade.abs() < 1.0) {
            return Err(opt_err(
                "--grade",
                format!("expected a grade as rise over run with |G| < 1, found {grade}"),
            ));
        }
        let evidence = match (!evidence.is_empty()).then(|| evidence.join(",")) {
            Some(e) => {
                if write_case.is_none() {
                    return Err(opt_err(
                        "--write-case",
                        "missing: --evidence only applies with --write-case OUT",
                    ));
                }
                Some(EvidenceOptions {
                    kinds: evidence_arg(&e)?,
                    keep_after: !evidence_only,
                    drag,
                    grade,
                    noise: noise.is_some_and(|n| n > 0.0),
                    seed,
                })
            }
            None => {
                if evidence_only {
                    return Err(opt_err(
                        "--evidence",
                        "missing: --evidence-only needs --evidence KINDS",
                    ));
                }
                None
            }
        };
        // These have defaults, so they cannot be told apart from a
        // user's value without --write-case; a malformed value is
        // rejected all the same rather than silently ignored.
        let (lo, hi) = speed_bounds_arg(&speed_bounds)?;
        if !(heading_window.is_finite() && heading_window > 0.0 && heading_window <= 180.0) {
            return Err(opt_err(
                "--heading-window",
                format!("expected degrees within (0, 180], found {heading_window}"),
            ));
        }
        let write_case = match write_case {
            None => {
                if force
                    || noise.is_some()
                    || sigma.is_some()
                    || impulse_sigma.is_some()
                    || !free_heading.is_empty()
                {
                    return Err(opt_err(
                        "--write-case",
                        "missing: --force, --noise, --sigma, --impulse-sigma and --free-heading only apply with --write-case OUT",
                    ));
                }
                None
            }
            Some(out) => {
                let noise = noise.ok_or_else(|| {
                    opt_err(
                        "--noise",
                        "missing: --write-case needs --noise SIGMA (0 for exact data)",
                    )
                })?;
                if !(noise.is_finite() && noise >= 0.0) {
                    return Err(opt_err(
                        "--noise",
                        format!("expected a standard deviation ≥ 0, found {noise}"),
                    ));
                }
                let sigma = sigma.unwrap_or(noise);
                if !(sigma.is_finite() && sigma > 0.0) {
                    return Err(opt_err(
                        "--sigma",
                        format!(
                            "expected the σ to write into the case (> 0), found {sigma}; with --noise 0 give --sigma"
                        ),
                    ));
                }
                if let Some(s) = impulse_sigma
                    && !(s.is_finite() && s > 0.0)
                {
                    return Err(opt_err(
                        "--impulse-sigma",
                        format!("expected a standard deviation in N·s > 0, found {s}"),
                    ));
                }
                if let Some(n) = free_heading.iter().find(|n| !matches!(n, 1 | 2)) {
                    return Err(opt_err(
                        "--free-heading",
                        format!("expected vehicle 1 or 2, found {n}"),
                    ));
                }
                Some((
                    out,
                    SyntheticOptions {
                        noise,
                        sigma,
                        impulse_sigma,
                        speed_bounds: (lo, hi),
                        free_headings: free_heading.iter().map(|n| n - 1).collect(),
                        heading_window_deg: heading_window,
                        seed,
                    },
                ))
            }
        };
        Ok(Self {
            units,
            case,
            json,
            write_case,
            force,
            evidence,
            restitution,
            impulse_ratio_of_critical,
        })
    }
}

/// Runs `forward`.
pub fn run(args: ForwardArgs) -> ExitCode {
    let c = match Config::from_args(args) {
        Ok(c) => c,
        Err(e) => return fail(&e.to_string()),
    };
    // Outputs first, so that bad input leaves stdout empty and the input
    // case whole.
    let inputs = Inputs::new([c.case.as_path()]);
    let stdout = match Output::stdout(&inputs) {
        Ok(o) => o,
        Err(e) => return fail(&e.to_string()),
    };
    let written = match &c.write_case {
        None => None,
        Some((path, opts)) => match Output::open(
            path,
            &Rules {
                option: "--write-case",
                force: c.force,
                stdout: false,
                inputs: &inputs,
            },
        ) {
            Ok(o) => Some((o, opts)),
            Err(e) => return fail(&e.to_string()),
        },
    };
    let case = match case::read(&c.case) {
        Ok(case) => case,
        Err(e) => return fail(&e.to_string()),
    };
    super::warn(&case.warnings);
    let (collision, source) = match precrash::forward::collision(&case) {
        Ok(x) => x,
        Err(e) => return fail(&e.to_string()),
    };
    // An impact law can be stated that creates kinetic energy (θ's sign
    // against the sliding direction, a large restitution with a large
    // tangential share): no collision does that, and reconstruct will say so.
    // The prediction is printed (it shows what the stated law implies) but
    // is no answer: exit 1, and no synthetic case is written from it (its
    // "truth" would be one no collision can have).
    let gains = collision
        .energy_dissipated()
        .filter(|e| *e < -1e-9 * (1.0 + e.abs()));
    if let Some(e) = gains {
        say!(
            "precrash: warning: this impulse gains {:.1} kJ of kinetic energy: not a physical collision (check θ's sign against the sliding direction at the contact, and the restitution)",
            -e / 1e3
        );
    }
    let text = if c.json {
        report::json::forward_text(&case.name, &collision, source)
    } else {
        report::text::forward_in(&case.name, &collision, source, c.units.system())
    };
    // A closed pipe on stdout still writes the case.
    if let Err(e) = deliver(stdout, &text) {
        return fail(&e.to_string());
    }
    if gains.is_some() {
        if let Some((out, _)) = written {
            say!(
                "precrash: not writing {}: a synthetic case from a collision that gains kinetic energy would state a truth no collision can have",
                out.name()
            );
        }
        return ExitCode::from(1);
    }
    if let Some((out, opts)) = written {
        let mut raw = case::synthetic::synthetic_case(&case, &collision, opts);
        if let Some(ev) = &c.evidence {
            case::synthetic::add_evidence(&mut raw, &collision, ev);
            if ev.kinds.contains(&EvidenceKind::Rest)
                && let Err(e) = case::synthetic::add_rest(&mut raw, &case, &collision, ev)
            {
                say!("precrash: {e}");
                return ExitCode::from(2);
            }
            if ev.kinds.contains(&EvidenceKind::Marks)
                && let Err(e) = case::synthetic::add_marks(&mut raw, &case, &collision, ev)
            {
                say!("precrash: {e}");
                return ExitCode::from(2);
            }
        }
        if let (Some(e), Some(impact)) = (&c.restitution, raw.impact.as_mut()) {
            impact.restitution = Some(e.clone());
        }
        if let (Some(f), Some(impact)) = (&c.impulse_ratio_of_critical, raw.impact.as_mut()) {
            impact.impulse_ratio_of_critical = Some(f.clone());
        }
        let text = match toml::to_string(&raw) {
            Ok(t) => t,
            Err(e) => return fail(&format!("cannot write the case as TOML: {e}")),
        };
        let name = out.name().to_string();
        if let Err(e) = deliver(out, &text) {
            return fail(&e.to_string());
        }
        say!("precrash: wrote {name}");
    }
    ExitCode::SUCCESS
}
