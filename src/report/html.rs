//! The self-contained HTML report (`docs/report.md`): one file with inline
//! CSS and inline SVG, no script, no network, no external asset, readable on
//! screen and on paper.
//!
//! Sections: summary, sketch at impact, inputs, results, residuals, χ²
//! profile over θ, Monte Carlo, protocol checks, and the audit record (the
//! exact input file, its SHA-256, the precrash version and the settings).
//! The report holds no date and no path but the one given, so the same
//! file, version and settings give a byte-identical report.

use std::fmt::Write;

use crate::case::{Case, ImpulseMagnitude, Quantity, RatioMode, Restitution};
use crate::estimation::Settings;
use crate::estimation::montecarlo::COLUMNS;
use crate::estimation::problem::{Measurement, Observable};
use crate::estimation::result::{CiMethod, Estimate, Interval as Ci, Reconstruction, Status};
use crate::protocol::validate::{self, Verdict};
use crate::units::{self, kmh};

use super::analysis::Analysis;
use super::charts::{self, Bar, Histogram};
use super::figure::FigureError;
use super::profile::{End, Interval, Profile, ProfilePoint};
use super::sketch;

/// The precrash version that writes the report.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// What the report is made of.
#[derive(Debug, Clone, Copy)]
pub struct ReportInput<'a> {
    /// The validated case (with any `--model` override applied).
    pub case: &'a Case,
    /// The exact text of the case file.
    pub source_text: &'a str,
    /// The case file's name as given on the command line.
    pub source_name: &'a str,
    /// The reconstruction and what the report computed with it.
    pub analysis: &'a Analysis,
    /// The solver settings.
    pub settings: &'a Settings,
    /// `--model`, where it overrode the case's model.
    pub model_override: Option<&'a str>,
    /// The command line that makes this report again.
    pub command: &'a str,
}

/// HTML-escaping, re-exported from [`super::markup`] for callers of `html::escape`.
pub use super::markup::escape;

const CSS: &str = r#"
:root { --ink: #202020; --muted: #555; --rule: #c4c4c4; --v1: #1f5fa8; --v2: #c86a10; --warn: #c0392b; --ok: #2e7d32; }
* { box-sizing: border-box; }
html { font-family: "DejaVu Sans", "Liberation Sans", "Helvetica Neue", Arial, sans-serif; font-size: 15px; color: var(--ink); background: #fff; }
body { max-width: 1010px; margin: 0 auto; padding: 24px 28px 48px; line-height: 1.45; }
header { border-bottom: 3px solid var(--ink); padding-bottom: .6rem; }
h1 { font-size: 1.65rem; margin: 0 0 .25rem; }
h2 { font-size: 1.3rem; border-bottom: 1px solid var(--ink); padding-bottom: .15rem; margin: 2.2rem 0 .6rem; break-after: avoid; page-break-after: avoid; }
h3 { font-size: 1.05rem; margin: 1.3rem 0 .4rem; break-after: avoid; page-break-after: avoid; }
p { margin: .4rem 0; }
.meta { color: var(--muted); font-size: .9rem; margin: .15rem 0; }
table { border-collapse: collapse; width: 100%; margin: .4rem 0 1rem; font-size: .9rem; }
th, td { border: 1px solid var(--rule); padding: .22rem .45rem; text-align: left; vertical-align: top; }
th { background: #efefef; font-weight: 600; }
thead { display: table-header-group; }
tr { break-inside: avoid; page-break-inside: avoid; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.flag { color: var(--warn); font-weight: 600; }
table.results td:last-child { white-space: pre-line; }
figure { margin: 1rem 0 1.4rem; break-inside: avoid; page-break-inside: avoid; }
figcaption { font-size: .86rem; color: var(--muted); margin-top: .35rem; }
svg { display: block; max-width: 100%; height: auto; border: 1px solid #e2e2e2; }
.status { border: 2px solid var(--ok); padding: .55rem .8rem; margin: .9rem 0; }
.status.bad { border-color: var(--warn); background: #fdf0ee; }
.status strong { letter-spacing: .03em; }
.absent { border-left: 4px solid var(--rule); padding: .3rem .75rem; color: var(--muted); margin: .6rem 0; }
.error { border-left: 4px solid var(--warn); padding: .3rem .75rem; color: var(--warn); }
ul.warnings li { margin: .15rem 0; }
code, pre, .mono { font-family: "DejaVu Sans Mono", "Liberation Mono", "Courier New", monospace; }
code { font-size: .88em; }
pre.source { white-space: pre-wrap; overflow-wrap: anywhere; font-size: .78rem; line-height: 1.35; border: 1px solid var(--rule); padding: .6rem .7rem; background: #fafafa; }
.hash { font-family: "DejaVu Sans Mono", "Liberation Mono", monospace; overflow-wrap: anywhere; }
nav.toc ol { columns: 2; margin: .3rem 0; padding-left: 1.4rem; }
nav.toc a { color: inherit; }
@page { size: A4; margin: 14mm 12mm 16mm;
  @bottom-left { content: "precrash report"; font-size: 8pt; color: #555; }
  @bottom-right { content: counter(page) " / " counter(pages); font-size: 8pt; color: #555; } }
@media print {
  html { font-size: 10pt; }
  body { max-width: none; padding: 0; }
  * { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
  a { color: inherit; text-decoration: none; }
  .status.bad, pre.source { background: none; }
  h2 { break-before: auto; }
  section.audit { break-before: page; page-break-before: always; }
}
"#;

/// `x` to `prec` decimals, without the sign of a value that rounds to zero.
fn num(x: f64, prec: usize) -> String {
    let s = format!("{x:.prec$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// `x` with an explicit sign (none for a value that rounds to zero).
fn signed(x: f64, prec: usize) -> String {
    let s = num(x, prec);
    if s.starts_with('-') || s.chars().all(|c| c == '0' || c == '.') {
        s
    } else {
        format!("+{s}")
    }
}

fn pm(value: f64, sigma: Option<f64>, prec: usize) -> String {
    match sigma {
        Some(s) if s.is_finite() => format!("{value:.prec$} ± {s:.prec$}"),
        _ => format!("{value:.prec$}"),
    }
}

fn deg(rad: f64) -> f64 {
    units::normalize_deg(units::deg(rad))
}

fn origin(e: &Estimate) -> &'static str {
    match (e.estimated, e.at_bound) {
        (false, _) => "given",
        (true, true) => "AT BOUND",
        (true, false) => "reconstructed",
    }
}

fn sigma_cell(s: Option<f64>, scale: f64, prec: usize) -> String {
    match s {
        Some(s) if s.is_finite() => format!("{:.prec$}", s * scale),
        _ => "–".into(),
    }
}

/// A 95 % interval in words, `scale`d from SI (degrees shifted with the
/// estimate's normalisation), with km/h for a speed.
fn ci_text(i: &Ci, e: &Estimate, scale: f64, prec: usize, heading: bool, speed: bool) -> String {
    let shift = if heading {
        deg(e.value) - units::deg(e.value)
    } else {
        0.0
    };
    let (lo, hi) = (i.lo * scale + shift, i.hi * scale + shift);
    let bound = |open: bool| if open { " (bound)" } else { "" };
    let body = if i.through_infinity {
        format!("≤ {lo:.prec$} or ≥ {hi:.prec$} (through ±∞, a central impact)")
    } else {
        format!(
            "[{lo:.prec$}{}, {hi:.prec$}{}]",
            bound(i.open.0),
            bound(i.open.1)
        )
    };
    let kmh_part = if speed && !i.through_infinity {
        format!(" = [{:.1}, {:.1}] km/h", kmh(i.lo), kmh(i.hi))
    } else {
        String::new()
    };
    format!("95 % {}: {body}{kmh_part}", i.method.name())
}

/// Every 95 % interval of an estimate, as [`ci_text`].
fn ci_list(e: &Estimate, scale: f64, prec: usize, heading: bool, speed: bool) -> Vec<String> {
    e.intervals
        .iter()
        .map(|i| ci_text(i, e, scale, prec, heading, speed))
        .collect()
}

/// Whether a measurement is a speed or velocity (shown in km/h too).
fn is_velocity(o: &Observable) -> bool {
    matches!(o, Observable::Velocity { .. } | Observable::DeltaV { .. })
        || matches!(o, Observable::Prior(k) if k.display_unit().1 == "m/s")
}

struct Doc {
    o: String,
}

impl Doc {
    fn raw(&mut self, s: &str) {
        self.o.push_str(s);
    }

    fn text(&mut self, s: &str) {
        self.o.push_str(&escape(s));
    }

    fn p(&mut self, class: &str, s: &str) {
        if class.is_empty() {
            let _ = writeln!(self.o, "<p>{}</p>", escape(s));
        } else {
            let _ = writeln!(self.o, "<p class=\"{class}\">{}</p>", escape(s));
        }
    }

    /// A table with a header row; cells are escaped; a cell starting with
    /// `#` is right-aligned (a number), with `!` flagged.
    fn table(&mut self, class: &str, head: &[&str], rows: &[Vec<String>]) {
        let _ = writeln!(self.o, "<table class=\"{class}\"><thead><tr>");
        for h in head {
            let (cls, h) = match h.strip_prefix('#') {
                Some(h) => (" class=\"num\"", h),
                None => ("", *h),
            };
            let _ = write!(self.o, "<th{cls}>{}</th>", escape(h));
        }
        self.raw("</tr></thead><tbody>\n");
        for r in rows {
            self.raw("<tr>");
            for c in r {
                let (cls, c) = if let Some(c) = c.strip_prefix('#') {
                    (" class=\"num\"", c)
                } else if let Some(c) = c.strip_prefix('!') {
                    (" class=\"flag\"", c)
                } else {
                    ("", c.as_str())
                };
                let _ = write!(self.o, "<td{cls}>{}</td>", escape(c));
            }
            self.raw("</tr>\n");
        }
        self.raw("</tbody></table>\n");
    }

    fn figure(&mut self, svg: Result<String, FigureError>, caption: &str) {
        self.raw("<figure>\n");
        match svg {
            Ok(s) => self.raw(&s),
            Err(e) => {
                let _ = write!(self.o, "<p class=\"error\">{}</p>", escape(&e.to_string()));
            }
        }
        let _ = writeln!(
            self.o,
            "<figcaption>{}</figcaption></figure>",
            escape(caption)
        );
    }

    fn h2(&mut self, id: &str, title: &str) {
        let _ = writeln!(self.o, "<h2 id=\"{id}\">{}</h2>", escape(title));
    }

    fn h3(&mut self, title: &str) {
        let _ = writeln!(self.o, "<h3>{}</h3>", escape(title));
    }

    fn absent(&mut self, s: &str) {
        let _ = writeln!(self.o, "<p class=\"absent\">{}</p>", escape(s));
    }
}

const SECTIONS: [(&str, &str); 9] = [
    ("summary", "Summary"),
    ("sketch", "Sketch at impact"),
    ("inputs", "Inputs"),
    ("results", "Results"),
    ("residuals", "Residuals"),
    ("profile", "χ² profile over θ"),
    ("monte-carlo", "Monte Carlo"),
    ("protocol", "Protocol checks"),
    ("audit", "Audit record"),
];

/// The SHA-256 digest (FIPS 180-4, by the `sha2` crate) of `bytes` as 64
/// lower-case hexadecimal digits, as `sha256sum` prints it: the audit
/// record's name for the exact bytes of the case file.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .fold(String::with_capacity(64), |mut s, b| {
            let _ = write!(s, "{b:02x}");
            s
        })
}

/// The report as one HTML document.
pub fn document(input: &ReportInput<'_>) -> String {
    let r = &input.analysis.result;
    let case = input.case;
    let hash = sha256_hex(input.source_text.as_bytes());
    let mut d = Doc { o: String::new() };
    d.raw("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    d.raw("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    let _ = writeln!(
        d.o,
        "<meta name=\"generator\" content=\"precrash {VERSION}\">\n<title>precrash report — {}</title>",
        escape(&case.name)
    );
    let _ = writeln!(d.o, "<style>{CSS}</style>\n</head>\n<body>");

    header(&mut d, input, &hash);
    summary(&mut d, r);
    d.raw("<nav class=\"toc\"><strong>Contents</strong><ol>");
    for (id, title) in SECTIONS.iter().skip(1) {
        let _ = write!(d.o, "<li><a href=\"#{id}\">{}</a></li>", escape(title));
    }
    d.raw("</ol></nav>\n");
    sketch_section(&mut d, input);
    inputs_section(&mut d, input);
    results_section(&mut d, input);
    residuals_section(&mut d, input);
    profile_section(&mut d, &input.analysis.profile);
    monte_carlo_section(&mut d, r);
    protocol_section(&mut d, &input.analysis.protocol);
    audit_section(&mut d, input, &hash);
    d.raw("</body>\n</html>\n");
    d.o
}

fn header(d: &mut Doc, input: &ReportInput<'_>, hash: &str) {
    let case = input.case;
    let r = &input.analysis.result;
    d.raw("<header>\n");
    let _ = writeln!(
        d.o,
        "<h1>Collision reconstruction: {}</h1>",
        escape(&case.name)
    );
    if let Some(desc) = &case.description {
        d.p("", desc.trim());
    }
    let model = match r.ratio {
        Some(ratio) => format!("{}, ratio {ratio}", r.model),
        None => r.model.to_string(),
    };
    let over = match input.model_override {
        Some(m) => format!(
            " (set by --model {m}; the case says {})",
            case_model_name(input)
        ),
        None => String::new(),
    };
    d.p(
        "meta",
        &format!(
            "Case file {} · SHA-256 {}… · model {model}{over} · precrash {VERSION}",
            input.source_name,
            &hash[..16]
        ),
    );
    d.raw("</header>\n");
}

fn case_model_name(input: &ReportInput<'_>) -> String {
    // The case text's own `model` key, for the override note.
    toml::from_str::<toml::Table>(input.source_text)
        .ok()
        .and_then(|t| t.get("model").and_then(|m| m.as_str().map(String::from)))
        .unwrap_or_else(|| "another model".into())
}

fn summary(d: &mut Doc, r: &Reconstruction) {
    d.h2("summary", "Summary");
    let ok = r.status.trustworthy();
    let _ = write!(
        d.o,
        "<div class=\"status{}\"><strong>Status: {}</strong> — {}",
        if ok { "" } else { " bad" },
        escape(&r.status.name().to_uppercase()),
        escape(&r.status_detail)
    );
    if !ok {
        d.raw("<br><strong>The numbers in this report are NOT a trustworthy answer</strong>: see the status, the warnings and the residuals.");
    }
    d.raw("</div>\n");
    let rows: Vec<Vec<String>> = r
        .vehicles
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let s = &v.speed;
            vec![
                format!("{} {}", i + 1, v.label),
                format!("#{}", pm(s.value, s.sigma, 3)),
                format!("#{}", pm(kmh(s.value), s.sigma.map(kmh), 1)),
                format!(
                    "#{}",
                    pm(deg(v.heading.value), v.heading.sigma.map(units::deg), 2)
                ),
                s.ci95()
                    .map_or("–".into(), |i| ci_text(i, s, 1.0, 3, false, true)),
                format!("speed {}, heading {}", origin(s), origin(&v.heading)),
            ]
        })
        .collect();
    d.table(
        "summary",
        &[
            "vehicle",
            "#pre-impact speed (m/s)",
            "#(km/h)",
            "#heading (deg)",
            "95 % interval of the speed",
            "origin",
        ],
        &rows,
    );
    d.p(
        "note",
        "± is one linearised standard deviation (68 % for a Gaussian error). The 95 % interval is Monte Carlo's where it ran, else the χ² profile's, else the linearised ±1.96 σ (docs/uncertainty.md); every interval is in “Results”.",
    );
}

fn sketch_section(d: &mut Doc, input: &ReportInput<'_>) {
    d.h2("sketch", "Sketch at impact");
    let outcome = input.analysis.outcome();
    let scene = sketch::scene(input.case, &outcome);
    let scales = scene.scales();
    let mut caption = format!(
        "Plan view at the instant of impact, ground frame seen from above (X right, Y up), O at the origin, at the reconstructed answer. Velocity arrows start at each CG and show the distance travelled in {} s; the impulse arrow shows the horizontal part of S on vehicle 2 (1 m = {:.2} kN·s), vehicle 1 receiving the opposite. ",
        scales.tau,
        scales.impulse_per_metre / 1e3
    );
    let _ = write!(
        caption,
        "S has a vertical part of {:.2} kN·s (not drawn). ",
        scene.received_vertical / 1e3
    );
    for (i, v) in scene.vehicles.iter().enumerate() {
        let _ = write!(
            caption,
            "Vehicle {} ({}): {}; {}. ",
            i + 1,
            v.label,
            if v.to_scale {
                format!(
                    "outline {:.2} m × {:.2} m from the case, to scale",
                    v.length, v.width
                )
            } else {
                format!(
                    "length/width not given: NOMINAL outline {} m × {} m, dashed, not to scale",
                    sketch::NOMINAL_LENGTH,
                    sketch::NOMINAL_WIDTH
                )
            },
            if v.placed_by_contact {
                "CG placed from the contact point (outline centred on the CG)"
            } else {
                "no contact point given: placed SCHEMATICALLY, touching the plane through O normal to n on its own side; the true offset of O from the CG is unknown"
            }
        );
    }
    d.figure(sketch::svg(&scene), caption.trim_end());
}

fn quantity(q: &Quantity, unit: &str, scale: f64, prec: usize, speed: bool) -> String {
    let kmh_of = |x: f64| {
        if speed {
            format!(" ({:.1} km/h)", kmh(x))
        } else {
            String::new()
        }
    };
    // Degrees stick to the number (12.5°); other units are spaced (12.5 m/s).
    let unit = if unit == "°" {
        unit.to_string()
    } else {
        format!(" {unit}")
    };
    match *q {
        Quantity::Known(v) => format!("{:.prec$}{unit}{}, given", v * scale, kmh_of(v)),
        Quantity::Bounded { min, max } if min == max => {
            format!("{:.prec$}{unit}{}, given", min * scale, kmh_of(min))
        }
        Quantity::Bounded { min, max } => {
            let range = if speed {
                format!(" ([{:.1}, {:.1}] km/h)", kmh(min), kmh(max))
            } else {
                String::new()
            };
            format!(
                "unknown, within [{:.prec$}{unit}, {:.prec$}{unit}]{range}",
                min * scale,
                max * scale
            )
        }
    }
}

fn inputs_section(d: &mut Doc, input: &ReportInput<'_>) {
    let case = input.case;
    let problem = &input.analysis.problem;
    d.h2("inputs", "Inputs");
    d.p(
        "note",
        "As read from the case file (its full text is in the audit record). SI units; angles in degrees; speeds also in km/h.",
    );
    d.h3("Vehicles");
    let v = &case.vehicles;
    let per = |f: &dyn Fn(usize) -> String| -> Vec<String> { vec![f(0), f(1)] };
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut add = |name: &str, cells: Vec<String>| {
        let mut r = vec![name.to_string()];
        r.extend(cells);
        rows.push(r);
    };
    add("label", per(&|i| v[i].label.clone()));
    add("mass (kg)", per(&|i| format!("#{:.1}", v[i].body.mass)));
    add(
        "inertia roll / pitch / yaw (kg·m²)",
        per(&|i| {
            let j = v[i].body.inertia;
            format!("#{:.0} / {:.0} / {:.0}", j.x, j.y, j.z)
        }),
    );
    add(
        "outline length × width (m)",
        per(&|i| match (v[i].length, v[i].width) {
            (Some(l), Some(w)) => format!("{l:.2} × {w:.2}"),
            (l, w) => format!(
                "not given{}{} (nominal outline in the sketch)",
                l.map_or(String::new(), |l| format!(", length {l:.2}")),
                w.map_or(String::new(), |w| format!(", width {w:.2}"))
            ),
        }),
    );
    add(
        "contact point O, body frame from the CG (m)",
        per(&|i| match v[i].body.contact {
            Some(c) => format!("({:.3}, {:.3}, {:.3})", c.x, c.y, c.z),
            None => "not given".into(),
        }),
    );
    add(
        "pre-impact speed",
        per(&|i| quantity(&v[i].speed, "m/s", 1.0, 3, true)),
    );
    add(
        "heading",
        per(&|i| quantity(&v[i].heading, "°", units::deg(1.0), 2, false)),
    );
    d.table(
        "vehicles",
        &[
            "",
            &format!("vehicle 1: {}", v[0].label),
            &format!("vehicle 2: {}", v[1].label),
        ],
        &rows,
    );

    d.h3("Impact and model");
    let imp = &case.impact;
    let mut rows: Vec<Vec<String>> = vec![vec![
        "model".into(),
        match input.model_override {
            Some(m) => format!("{m} (set by --model)"),
            None => case.model.name().to_string(),
        },
    ]];
    rows.push(vec![
        "impulse magnitude |S|".into(),
        match imp.impulse {
            Some(ImpulseMagnitude::Known(s)) => format!("{s:.1} N·s, known exactly (not fitted)"),
            Some(ImpulseMagnitude::Measured(m)) => {
                format!("measured {:.1} ± {:.1} N·s", m.value, m.sigma)
            }
            None => "not given: fitted".into(),
        },
    ]);
    rows.push(vec![
        "collision normal n".into(),
        match imp.normal {
            Some(nh) => format!("{:.2}° (given)", deg(nh)),
            None => "vehicle 2's heading + 180° (default, seed §3)".into(),
        },
    ]);
    rows.push(vec![
        "restitution at O".into(),
        match imp.restitution {
            Some(Restitution::Known(e)) => format!("{e} (constraint e = value)"),
            Some(Restitution::Bounds { min, max }) => format!("within [{min}, {max}] (constraint)"),
            Some(Restitution::Measured(m)) => format!("measured {} ± {}", m.value, m.sigma),
            None => "not given (0 ≤ e ≤ 1 where both contact points are known)".into(),
        },
    ]);
    rows.push(vec![
        "friction between the vehicles μ".into(),
        imp.friction.map_or("not given".into(), |m| {
            format!("{m} (√(S_t² + S_b²) ≤ μ S_n)")
        }),
    ]);
    if let Some(ratio) = imp.ratio {
        rows.push(vec![
            "ntb-ratio hypothesis".into(),
            match ratio {
                RatioMode::Same => "same (eq. 13 as printed)".into(),
                RatioMode::Separate => "separate (θ_b for the binormal)".into(),
            },
        ]);
    }
    if let Some(t) = case.truth.speeds {
        rows.push(vec![
            "truth (for comparison only)".into(),
            format!(
                "speeds {:.3} and {:.3} m/s ({:.1} and {:.1} km/h)",
                t[0],
                t[1],
                kmh(t[0]),
                kmh(t[1])
            ),
        ]);
    }
    d.table("impact", &["", "value"], &rows);

    d.h3("Measurements");
    let rows: Vec<Vec<String>> = problem
        .measurements
        .iter()
        .enumerate()
        .map(|(k, m)| measurement_row(k + 1, m))
        .collect();
    d.table(
        "measurements",
        &[
            "#",
            "measurement",
            "key",
            "#value",
            "#σ",
            "unit",
            "#value (km/h)",
            "#σ (km/h)",
        ],
        &rows,
    );
    if !problem.unused.is_empty() {
        d.h3("Measurements kept but not used");
        let rows: Vec<Vec<String>> = problem
            .unused
            .iter()
            .map(|u| {
                vec![
                    u.label.clone(),
                    u.key.clone(),
                    format!("#{:.4}", u.value),
                    u.reason.clone(),
                ]
            })
            .collect();
        d.table(
            "unused",
            &["measurement", "key", "#value", "why not used"],
            &rows,
        );
    }
}

fn measurement_row(k: usize, m: &Measurement) -> Vec<String> {
    let (vk, sk) = if is_velocity(&m.observable) {
        (
            format!("#{:.2}", kmh(m.value)),
            format!("#{:.3}", kmh(m.sigma)),
        )
    } else {
        ("".into(), "".into())
    };
    let (f, u) = m.observable.display();
    vec![
        format!("#{k}"),
        m.label.clone(),
        m.key.clone(),
        format!("#{:.4}", m.value * f),
        format!("#{:.4}", m.sigma * f),
        u.into(),
        vk,
        sk,
    ]
}

fn interval_text(i: &Interval) -> String {
    let end = |e: End| match e {
        End::At(x) => format!("{x:.3}"),
        End::BeyondGrid => "beyond the grid".into(),
        End::Excluded => "an excluded point".into(),
    };
    format!("[{}, {}]", end(i.lower), end(i.upper))
}

fn results_section(d: &mut Doc, input: &ReportInput<'_>) {
    let r = &input.analysis.result;
    let profile = &input.analysis.profile;
    d.h2("results", "Results");
    d.h3("Pre-impact state and impulse");
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (i, v) in r.vehicles.iter().enumerate() {
        let s = &v.speed;
        let truth = r.truth_speeds.map(|t| t[i]);
        rows.push(vec![
            format!("speed {} ({})", i + 1, v.label),
            format!("#{:.3}", s.value),
            format!("#{}", sigma_cell(s.sigma, 1.0, 3)),
            "m/s".into(),
            format!("#{}", pm(kmh(s.value), s.sigma.map(kmh), 2)),
            origin(s).into(),
            {
                let mut remarks = ci_list(s, 1.0, 3, false, true);
                if let Some(t) = truth {
                    let z = s.sigma.map_or(String::new(), |sg| {
                        format!(" ({:+.1} σ)", (s.value - t) / sg)
                    });
                    remarks.push(format!(
                        "truth {t:.3} m/s: estimate − truth {:+.3} m/s{z}",
                        s.value - t
                    ));
                }
                remarks.join("\n")
            },
        ]);
    }
    for (i, v) in r.vehicles.iter().enumerate() {
        let h = &v.heading;
        rows.push(vec![
            format!("heading {} ({})", i + 1, v.label),
            format!("#{:.2}", deg(h.value)),
            format!("#{}", sigma_cell(h.sigma, units::deg(1.0), 2)),
            "deg".into(),
            String::new(),
            origin(h).into(),
            ci_list(h, units::deg(1.0), 2, true, false).join("\n"),
        ]);
    }
    rows.push(vec![
        "impulse magnitude |S|".into(),
        format!("#{:.3}", r.magnitude.value / 1e3),
        format!("#{}", sigma_cell(r.magnitude.sigma, 1e-3, 3)),
        "kN·s".into(),
        String::new(),
        origin(&r.magnitude).into(),
        {
            let mut remarks = ci_list(&r.magnitude, 1e-3, 3, false, false);
            remarks.push(format!(
                "on vehicle 2: S_n {:.3}, S_t {:.3}, S_b {:.3} kN·s",
                r.impulse.x / 1e3,
                r.impulse.y / 1e3,
                r.impulse.z / 1e3
            ));
            remarks.join("\n")
        },
    ]);
    let mut theta_remarks = ci_list(&r.theta, 1.0, 3, false, false);
    theta_remarks.extend(profile.intervals.iter().map(|i| {
        format!(
            "{:.1} % grid profile (this report): {}",
            100.0 * i.coverage,
            interval_text(i)
        )
    }));
    for (name, e, extra) in [
        ("θ = S_n/S_t", &r.theta, theta_remarks.join("\n")),
        (
            "θ_b = S_b/S_t",
            &r.theta_b,
            ci_list(&r.theta_b, 1.0, 3, false, false).join("\n"),
        ),
    ] {
        rows.push(vec![
            name.into(),
            if e.value.is_finite() {
                format!("#{:.3}", e.value)
            } else {
                "∞ (central impact)".into()
            },
            format!("#{}", sigma_cell(e.sigma, 1.0, 3)),
            "–".into(),
            String::new(),
            origin(e).into(),
            extra,
        ]);
    }
    for (name, e) in [
        ("impulse azimuth φ", &r.azimuth),
        ("impulse elevation ψ", &r.elevation),
    ] {
        rows.push(vec![
            name.into(),
            format!("#{:.3}", units::deg(e.value)),
            format!("#{}", sigma_cell(e.sigma, units::deg(1.0), 3)),
            "deg".into(),
            String::new(),
            origin(e).into(),
            String::new(),
        ]);
    }
    rows.push(vec![
        "collision normal n".into(),
        format!("#{:.2}", deg(r.normal_heading)),
        "#–".into(),
        "deg".into(),
        String::new(),
        "heading of n".into(),
        String::new(),
    ]);
    d.table(
        "results",
        &[
            "quantity",
            "#estimate",
            "#σ",
            "unit",
            "#km/h",
            "origin",
            "remarks and intervals",
        ],
        &rows,
    );
    d.p(
        "note",
        "σ: linearised standard deviation at the answer (docs/inverse.md, “Uncertainty”); – where the value is given, on a bound or not determined. Profile intervals: refits with θ fixed (section “χ² profile over θ”).",
    );

    if !r.run_outs.is_empty() {
        d.h3("Run-out to rest, read by its formulas alone");
        d.p(
            "",
            "From the scene evidence alone (docs/evidence.md): deceleration a = g (f cos α + sin α), speed at separation v = √(2 a d), yaw rate ω = Δψ √(2a/d), σ propagated from every input; beside them the post-impact values at the reconstructed answer.",
        );
        let rows: Vec<Vec<String>> = r
            .run_outs
            .iter()
            .map(|x| {
                vec![
                    format!("{} {}", x.vehicle + 1, x.label),
                    format!("#{:.3} ± {:.3}", x.deceleration.value, x.deceleration.sigma),
                    format!(
                        "#{:.3} ± {:.3} ({:.2} ± {:.2} km/h)",
                        x.speed.value,
                        x.speed.sigma,
                        kmh(x.speed.value),
                        kmh(x.speed.sigma)
                    ),
                    format!("#{:.3}", x.fitted_speed),
                    x.yaw_rate.map_or("–".into(), |w| {
                        format!(
                            "#{:.3} ± {:.3} ({:.1} ± {:.1} deg/s)",
                            w.value,
                            w.sigma,
                            w.value.to_degrees(),
                            w.sigma.to_degrees()
                        )
                    }),
                    x.fitted_yaw_rate.map_or("–".into(), |w| format!("#{w:.3}")),
                ]
            })
            .collect();
        d.table(
            "runouts",
            &[
                "vehicle",
                "#a (m/s²)",
                "#v' from the run-out (m/s)",
                "#v' fitted (m/s)",
                "#ω' from the rotation (rad/s)",
                "#ω' fitted (rad/s)",
            ],
            &rows,
        );
    }
    d.h3("Per vehicle");
    let rows: Vec<Vec<String>> = r
        .vehicles
        .iter()
        .enumerate()
        .map(|(i, v)| {
            vec![
                format!("{} {}", i + 1, v.label),
                format!("#{:.3}", v.delta_v),
                format!("#{:.2}", kmh(v.delta_v)),
                format!("#{:.1}", v.pdof_deg),
                format!(
                    "#{:.3} / {:.3} / {:.3}",
                    v.impulse_received.x / 1e3,
                    v.impulse_received.y / 1e3,
                    v.impulse_received.z / 1e3
                ),
            ]
        })
        .collect();
    d.table(
        "per-vehicle",
        &[
            "vehicle",
            "#|Δv| (m/s)",
            "#|Δv| (km/h)",
            "#PDOF (deg, body)",
            "#impulse received n / t / b (kN·s)",
        ],
        &rows,
    );

    d.h3("Fit");
    let rows = vec![
        vec!["χ²".into(), format!("#{}", super::text::chi2(r.chi2))],
        vec!["degrees of freedom".into(), format!("#{}", r.dof)],
        vec![
            "p-value P(χ² > observed)".into(),
            r.p_value
                .map_or("#n/a (dof ≤ 0)".into(), |p| format!("#{p:.4}")),
        ],
        vec![
            "singular-value ratio (identifiability)".into(),
            format!("#{:.2e}", r.singular_ratio),
        ],
        vec![
            "kinetic energy dissipated".into(),
            r.energy_dissipated
                .map_or("not computable (needs both contact points)".into(), |e| {
                    format!("#{:.2} kJ", e / 1e3)
                }),
        ],
        vec![
            "restitution at O implied".into(),
            r.restitution
                .map_or("not computable (needs both contact points)".into(), |e| {
                    format!("#{e:.4}")
                }),
        ],
    ];
    d.table("fit", &["", "value"], &rows);
    if let Some(u) = &r.undetermined {
        d.p("error", &format!("Undetermined: {u}"));
    }

    d.h3("Physical checks of the answer");
    d.table(
        "checks",
        &["check", "value", "verdict"],
        &checks(r, profile),
    );

    d.h3("Warnings");
    // Unused measurements are listed under “Inputs”.
    let warnings: Vec<&String> = r
        .warnings
        .iter()
        .filter(|w| !w.contains(" is not used: "))
        .collect();
    if warnings.is_empty() {
        d.p(
            "",
            &format!(
                "None{}.",
                if r.unused.is_empty() {
                    ""
                } else {
                    " besides the measurements not used (listed under “Inputs”)"
                }
            ),
        );
    } else {
        d.raw("<ul class=\"warnings\">\n");
        for w in warnings {
            d.raw("<li>");
            d.text(w);
            d.raw("</li>\n");
        }
        d.raw("</ul>\n");
    }
}

fn checks(r: &Reconstruction, profile: &Profile) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let s = r.magnitude.value.abs().max(1.0);
    let balanced = r.momentum_imbalance <= 1e-6 * s;
    rows.push(vec![
        "momentum: impulses received equal and opposite".into(),
        format!("|Σ| = {:.3} N·s", r.momentum_imbalance),
        if balanced {
            "conserved".into()
        } else {
            "!NOT conserved: the model breaks Newton's third law".into()
        },
    ]);
    rows.push(vec![
        "compression: S_n ≥ 0".into(),
        format!("S_n = {:.3} kN·s", r.impulse.x / 1e3),
        if r.impulse.x >= 0.0 {
            "holds".into()
        } else {
            "!VIOLATED".into()
        },
    ]);
    rows.push(vec![
        "energy: kinetic energy does not increase".into(),
        r.energy_dissipated
            .map_or("–".into(), |e| format!("{:.2} kJ dissipated", e / 1e3)),
        match r.energy_dissipated {
            None => "not checked: needs both contact points".into(),
            Some(e) if e >= -1e-6 * s => "holds".into(),
            Some(_) => "!VIOLATED: energy created".into(),
        },
    ]);
    rows.push(vec![
        "restitution within [0, 1]".into(),
        r.restitution.map_or("–".into(), |e| format!("e = {e:.4}")),
        match r.restitution {
            None => "not checked: needs both contact points".into(),
            Some(e) if (-1e-9..=1.0 + 1e-9).contains(&e) => "holds".into(),
            Some(_) => "!VIOLATED".into(),
        },
    ]);
    let bounds: Vec<&String> = r
        .warnings
        .iter()
        .filter(|w| w.contains("sits on its bound"))
        .collect();
    rows.push(vec![
        "unknowns on their bounds".into(),
        format!("{}", bounds.len()),
        if bounds.is_empty() {
            "none: the data decide every unknown".into()
        } else {
            "!the bounds, not the data, decide some unknowns (see the warnings)".into()
        },
    ]);
    rows.push(vec![
        "global minimum (refits over θ)".into(),
        match &profile.lower_minimum {
            Some(p) => format!("χ² = {:.4} at θ = {:.4}", p.chi2, p.theta),
            None => format!("no refit below χ²min = {:.4}", profile.chi2_min),
        },
        if profile.lower_minimum.is_some() {
            "!a refit with θ fixed fits better: the search missed the global minimum".into()
        } else {
            "no lower χ² found on the profile grids".into()
        },
    ]);
    let root_found = r
        .theta
        .intervals
        .iter()
        .find(|i| i.method == CiMethod::Profile && !i.through_infinity);
    if let (Some(i), Some(grid)) = (root_found, profile.intervals.get(1))
        && let (End::At(lo), End::At(hi)) = (grid.lower, grid.upper)
    {
        let width = (i.hi - i.lo).abs().max(1e-12);
        let off = (lo - i.lo).abs().max((hi - i.hi).abs()) / width;
        rows.push(vec![
            "95 % θ interval: grid profile against the root-found profile".into(),
            format!("[{lo:.3}, {hi:.3}] against [{:.3}, {:.3}]", i.lo, i.hi),
            if off <= 0.02 {
                "the two computations agree".into()
            } else {
                format!("!they differ by {:.1} % of the width", 100.0 * off)
            },
        ]);
    }
    if let (Some(sig), false) = (profile.sigma_theta, profile.local.is_empty()) {
        let at = |t: f64| profile.local_delta_at(t);
        if let (Some(lo), Some(hi)) = (at(profile.theta_hat - sig), at(profile.theta_hat + sig)) {
            let worst = (lo - 1.0).abs().max((hi - 1.0).abs());
            rows.push(vec![
                "linearisation: Δχ²(θ̂ ± σ_θ) = 1".into(),
                format!("Δχ² = {lo:.3} and {hi:.3}"),
                if worst <= 0.25 {
                    "linearised σ_θ agrees with the profile".into()
                } else {
                    "!the linearised σ_θ misrepresents the profile: use the profile interval".into()
                },
            ]);
        }
    }
    rows
}

fn residuals_section(d: &mut Doc, input: &ReportInput<'_>) {
    let r = &input.analysis.result;
    d.h2("residuals", "Residuals");
    let bars: Vec<Bar> = r
        .residuals
        .iter()
        .map(|x| Bar {
            label: x.measurement.clone(),
            value: x.normalized,
        })
        .collect();
    if bars.is_empty() {
        d.absent("No measurement is used: there are no residuals.");
        return;
    }
    d.figure(
        charts::residuals(&bars),
        "Normalised residual (predicted − measured)/σ of every measurement used, at the answer; dashed guides at ±1, ±2 and ±3 σ. Blue within 2 σ, orange within 3 σ, red beyond.",
    );
    let rows: Vec<Vec<String>> = r
        .residuals
        .iter()
        .map(|x| {
            // Angles in degrees, as in the inputs table; the rest SI.
            let (f, u) = if x.unit == "rad" {
                (180.0 / std::f64::consts::PI, "deg")
            } else {
                (1.0, x.unit)
            };
            vec![
                x.measurement.clone(),
                x.key.clone(),
                format!("#{:.4}", x.measured * f),
                format!("#{:.4}", x.predicted * f),
                format!("#{:.4}", x.sigma * f),
                u.into(),
                if x.normalized.abs() > 3.0 {
                    format!("!{}", signed(x.normalized, 2))
                } else {
                    format!("#{}", signed(x.normalized, 2))
                },
            ]
        })
        .collect();
    d.table(
        "residuals",
        &[
            "measurement",
            "key",
            "#measured",
            "#predicted",
            "#σ",
            "unit",
            "#(pred − meas)/σ",
        ],
        &rows,
    );
}

fn profile_rows(points: &[ProfilePoint]) -> Vec<Vec<String>> {
    points
        .iter()
        .map(|p| {
            vec![
                if p.theta.is_finite() {
                    format!("#{}", num(p.theta, 4))
                } else {
                    "#∞".into()
                },
                format!("#{}", num(p.azimuth.to_degrees(), 4)),
                format!("#{:.4}", p.chi2),
                format!("#{}", num(p.delta_chi2, 4)),
                format!("#{:.3}", p.speeds[0]),
                format!("#{:.3}", p.speeds[1]),
                match &p.excluded {
                    Some(why) => format!("!excluded: {why}"),
                    None if p.status == Status::IterationLimit => {
                        "!iteration limit: value uncertain".into()
                    }
                    None => p.status.name().into(),
                },
            ]
        })
        .collect()
}

fn profile_section(d: &mut Doc, p: &Profile) {
    d.h2("profile", "χ² profile over θ");
    d.p(
        "",
        "Each point is a refit with the impulse azimuth fixed at φ = atan(1/θ) and every other unknown free: χ²(θ) is the best fit the data allow with that impulse ratio. Δχ² = χ²(θ) − χ²min ≤ 1 is a 68.3 % and ≤ 3.84 a 95 % profile-likelihood interval for θ (Wilks' theorem, one parameter); it needs no linearisation, which the dashed parabola of the linearised σ_θ is checked against.",
    );
    match charts::local_profile(p) {
        Some(svg) => {
            let intervals: Vec<String> = p
                .intervals
                .iter()
                .map(|i| format!("{:.1} %: θ in {}", 100.0 * i.coverage, interval_text(i)))
                .collect();
            d.figure(
                svg,
                &format!(
                    "Local profile over θ̂ ± {} σ_θ (θ̂ = {:.4}, linearised σ_θ = {:.4}), {} refits. Profile intervals: {}.",
                    p.settings.local_half_width_sigma,
                    p.theta_hat,
                    p.sigma_theta.unwrap_or(f64::NAN),
                    p.local.len(),
                    intervals.join("; ")
                ),
            );
        }
        None => d.absent(&format!(
            "No local profile: {}",
            p.local_note.as_deref().unwrap_or("no grid")
        )),
    }
    if let Some(svg) = charts::global_profile(p) {
        d.figure(
            svg,
            &format!(
                "Global profile over the whole range of the impulse azimuth, φ from −90° to 90° in steps of {}° ({} refits; θ = cot φ, so φ near 0 is a nearly central impact and ±90° a purely tangential one). The vertical line is the answer; a second valley below the dashed level would be a second answer the data cannot rule out.",
                p.settings.global_step_deg,
                p.global.len()
            ),
        );
    }
    if let Some(low) = &p.lower_minimum {
        d.p(
            "error",
            &format!(
                "A refit with θ = {:.4} gives χ² = {:.4}, below the reconstruction's χ²min = {:.4}: the search did not find the global minimum, and the results above are not the best fit.",
                low.theta, low.chi2, p.chi2_min
            ),
        );
    }
    d.p(
        "note",
        "Refit status: the status of the fit with θ fixed; “model rejected” there means the data reject that θ, “not identifiable” that some other unknown is then left undetermined.",
    );
    let head = [
        "#θ",
        "#φ (deg)",
        "#χ²",
        "#Δχ²",
        "#speed 1 (m/s)",
        "#speed 2 (m/s)",
        "refit status",
    ];
    if !p.local.is_empty() {
        d.h3("Local profile: the refits");
        d.table("profile-local", &head, &profile_rows(&p.local));
    }
    d.h3("Global profile: the refits");
    d.table("profile-global", &head, &profile_rows(&p.global));
}

fn audit_section(d: &mut Doc, input: &ReportInput<'_>, hash: &str) {
    d.raw("<section class=\"audit\">\n");
    d.h2("audit", "Audit record");
    d.p(
        "",
        "Everything needed to reproduce and check this report. It contains no date, time or machine name: the same case file, precrash version and settings give a byte-identical report on any machine and with any number of threads.",
    );
    let r = &input.analysis.result;
    let c = &r.counters;
    let rows = vec![
        vec!["precrash version".into(), VERSION.into()],
        vec!["case file (as given)".into(), input.source_name.into()],
        vec![
            "case file size".into(),
            format!("{} bytes", input.source_text.len()),
        ],
        vec!["SHA-256 of the case file".into(), hash.into()],
        vec!["command".into(), input.command.into()],
        vec![
            "model".into(),
            match input.model_override {
                Some(m) => format!(
                    "{m} (--model; the case file says {})",
                    case_model_name(input)
                ),
                None => format!("{} (from the case file)", r.model),
            },
        ],
        vec![
            "solver effort".into(),
            format!(
                "{} evaluations, {} bounded QP solves, {} local runs, {} iterations",
                c.evaluations, c.qp_solves, c.local_runs, c.iterations
            ),
        ],
    ];
    d.table("audit", &["", "value"], &rows);
    d.p(
        "note",
        "Check the hash with sha256sum FILE (or shasum -a 256 FILE); the same numbers come from precrash reconstruct FILE with the same --model.",
    );
    d.h3("Settings");
    d.raw("<pre class=\"source settings\">");
    d.text(&format!(
        "{:#?}\n{:#?}",
        input.settings, input.analysis.profile.settings
    ));
    d.raw("</pre>\n");
    d.h3("The case file, exactly as read");
    d.raw("<pre class=\"source input\">");
    d.text(input.source_text);
    d.raw("</pre>\n</section>\n");
}

fn monte_carlo_section(d: &mut Doc, r: &Reconstruction) {
    d.h2("monte-carlo", "Monte Carlo");
    let Some(mc) = &r.monte_carlo else {
        d.absent("No Monte Carlo in this report: precrash report … --mc N [--seed S] adds N refits of resampled measurements and uncertain inputs, with histograms of the speeds.");
        return;
    };
    d.p(
        "",
        &format!(
            "{} samples (seed {}): every measurement resampled from its Gaussian, every uncertain input from its distribution, each sample refitted from the answer (docs/uncertainty.md, “Monte Carlo”); {} refits failed and are left out. The same seed gives the same samples on any number of threads.",
            mc.n, mc.seed, mc.failed
        ),
    );
    let usable: Vec<_> = mc.samples.iter().filter(|s| s.ok).collect();
    for (i, v) in r.vehicles.iter().enumerate() {
        let Some(q) = mc.percentiles[i] else {
            continue;
        };
        let values: Vec<f64> = usable
            .iter()
            .map(|s| s.values[i])
            .filter(|x| x.is_finite())
            .collect();
        let h = Histogram {
            axis: format!("pre-impact speed {} {} (m/s)", i + 1, v.label),
            values: &values,
            point: v.speed.value,
            sigma: v.speed.sigma,
            percentiles: Some((q.p2_5, q.p97_5)),
        };
        if let Some(svg) = charts::histogram(&h) {
            d.figure(
                svg,
                &format!(
                    "Pre-impact speed of vehicle {} ({}) over {} usable samples: 2.5 % {:.3} m/s ({:.1} km/h), median {:.3} m/s, 97.5 % {:.3} m/s ({:.1} km/h); the point estimate {:.3} m/s. The dashed curve is the Gaussian of the linearised σ; where the bars depart from it the linearisation misleads.",
                    i + 1,
                    v.label,
                    values.len(),
                    q.p2_5,
                    kmh(q.p2_5),
                    q.p50,
                    q.p97_5,
                    kmh(q.p97_5),
                    v.speed.value
                ),
            );
        }
    }
    let rows: Vec<Vec<String>> = COLUMNS
        .iter()
        .zip(&mc.percentiles)
        .filter_map(|(name, q)| {
            let q = (*q)?;
            let (scale, unit) = if name.ends_with("_deg") {
                (units::deg(1.0), "deg")
            } else if name.starts_with("speed") {
                (1.0, "m/s")
            } else if name.starts_with("impulse") {
                (1.0, "N·s")
            } else {
                (1.0, "–")
            };
            Some(vec![
                (*name).to_string(),
                format!("#{:.4}", q.p2_5 * scale),
                format!("#{:.4}", q.p50 * scale),
                format!("#{:.4}", q.p97_5 * scale),
                unit.into(),
            ])
        })
        .collect();
    d.table(
        "monte-carlo",
        &["quantity", "#2.5 %", "#median", "#97.5 %", "unit"],
        &rows,
    );
    if let Some(c) = mc.speed_correlation {
        d.p(
            "note",
            &format!("Correlation of the two speeds over the samples: {c:+.3}."),
        );
    }
}

fn protocol_section(d: &mut Doc, protocol: &Result<validate::Report, String>) {
    d.h2("protocol", "Protocol checks");
    let report = match protocol {
        Ok(r) => r,
        Err(why) => {
            d.absent(&format!(
                "The case is not a protocol (a run whose pre- and post-impact states are both given), so precrash validate's checks do not apply: {why}"
            ));
            return;
        }
    };
    d.p(
        "",
        "The case read as a protocol: pre-impact speeds and headings as given (or from [truth]), post-impact states as measured, checked as precrash validate checks them (docs/validate.md). Physics checks must pass; comparisons and the seed's hypotheses (eqs. 12, 13) are verdicts on the protocol's own numbers and on the model, not on the mechanics.",
    );
    for f in report.fitted() {
        d.p(
            "note",
            &format!(
                "Heading of {} fitted from the momentum balance: {:.3}°{} (within [{:.1}°, {:.1}°]{}).",
                f.label,
                units::deg(f.value),
                f.sigma
                    .map_or(String::new(), |s| format!(" ± {:.3}°", units::deg(s))),
                units::deg(f.bounds.0),
                units::deg(f.bounds.1),
                if f.at_bound { ", ON A BOUND" } else { "" }
            ),
        );
    }
    for n in &report.run.notes {
        d.p("note", &format!("Note: {n}"));
    }
    let rows: Vec<Vec<String>> = report
        .checks
        .iter()
        .map(|c| {
            let verdict = match c.verdict {
                Verdict::Fail => format!("!{}", c.verdict.name().to_uppercase()),
                _ => c.verdict.name().to_string(),
            };
            vec![
                c.name.clone(),
                c.kind.name().into(),
                verdict,
                c.value.map_or("#–".into(), |v| format!("#{v:.4}")),
                c.tolerance.map_or("#–".into(), |t| format!("#{t:.4}")),
                c.unit.into(),
                c.expected.describe(),
                c.explanation.clone(),
            ]
        })
        .collect();
    d.table(
        "protocol-checks",
        &[
            "check",
            "kind",
            "verdict",
            "#value",
            "#tolerance",
            "unit",
            "expected",
            "what was found",
        ],
        &rows,
    );
    if report.physics_failed() {
        d.p(
            "error",
            "A physics check fails: the protocol's numbers violate the mechanics (precrash validate exits 1 on it).",
        );
    }
}

#[cfg(test)]
mod tests {
    use super::sha256_hex;

    // FIPS 180-4's examples (NIST, "SHA256.pdf" of the Cryptographic
    // Standards and Guidelines examples): one block, two blocks, and the
    // empty message.
    #[test]
    fn sha256_abc() {
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn sha256_empty_message() {
        assert_eq!(
            sha256_hex(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
    }

    #[test]
    fn sha256_the_448_bit_message() {
        assert_eq!(
            sha256_hex(b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
        );
    }

    #[test]
    fn sha256_the_896_bit_message_and_a_million_a() {
        assert_eq!(
            sha256_hex(b"abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu"),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1"
        );
        assert_eq!(
            sha256_hex(&vec![b'a'; 1_000_000]),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"
        );
    }

    /// The padding's edge cases: 55 bytes fit one block with the length, 56
    /// and 63 need a second, 64 is a whole block plus a padding block.
    /// Expected values from a second implementation (Python's hashlib).
    #[test]
    fn sha256_padding_boundaries() {
        for (n, expected) in [
            (
                55,
                "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318",
            ),
            (
                56,
                "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a",
            ),
            (
                63,
                "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34",
            ),
            (
                64,
                "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb",
            ),
        ] {
            assert_eq!(sha256_hex(&vec![b'a'; n]), expected, "{n} bytes of 'a'");
        }
    }
}
