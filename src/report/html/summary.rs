//! The page's header and the summary section.

use std::fmt::Write;

use crate::estimation::result::Reconstruction;
use crate::report::markup::escape;
use crate::units::{self, kmh};

use super::doc::Doc;
use super::format::{ci_text, deg, origin, pm};
use super::{ReportInput, Shown, ShownKind, VERSION};

pub(super) fn header(d: &mut Doc, input: &ReportInput<'_>, shown: &Shown<'_>) {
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
            " (set by --model {}; the case says {})",
            m.used.name(),
            m.case_file.name()
        ),
        None => String::new(),
    };
    let case_is = match shown.kind {
        ShownKind::File => format!("Case file {} · SHA-256", shown.name),
        ShownKind::BuiltToml => {
            format!("Case built in code ({}) · SHA-256 of its TOML", shown.name)
        }
        ShownKind::BuiltStatement => format!(
            "Case built in code ({}), no text to show · SHA-256 of the statement",
            shown.name
        ),
    };
    d.p(
        "meta",
        &format!(
            "{case_is} {}… · model {model}{over} · precrash {VERSION}",
            &shown.hash[..16]
        ),
    );
    d.raw("</header>\n");
}

pub(super) fn summary(d: &mut Doc, r: &Reconstruction, sys: units::System) {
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
                if sys.us() {
                    format!(
                        "#{} ({} mph)",
                        pm(kmh(s.value), s.sigma.map(kmh), 1),
                        pm(units::mph(s.value), s.sigma.map(units::mph), 1)
                    )
                } else {
                    format!("#{}", pm(kmh(s.value), s.sigma.map(kmh), 1))
                },
                format!(
                    "#{}",
                    pm(deg(v.heading.value), v.heading.sigma.map(units::deg), 2)
                ),
                s.ci95()
                    .map_or("–".into(), |i| ci_text(i, s, 1.0, 3, false, true)),
                if v.fixed {
                    "fixed object (at rest; heading: its face's normal)".to_string()
                } else {
                    format!("speed {}, heading {}", origin(s), origin(&v.heading))
                },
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
