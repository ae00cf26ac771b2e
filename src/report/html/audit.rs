//! The audit record: version, hash, command, settings and the case file.

use super::doc::Doc;
use super::{ReportInput, Shown, ShownKind, VERSION};

pub(super) fn audit_section(d: &mut Doc, input: &ReportInput<'_>, shown: &Shown<'_>) {
    d.raw("<section class=\"audit\">\n");
    d.h2("audit", "Audit record");
    d.p(
        "",
        "Everything needed to reproduce and check this report. It contains no date, time or machine name: the same case file, precrash version and settings give a byte-identical report on any machine and with any number of threads.",
    );
    let r = &input.analysis.result;
    let c = &r.counters;
    let (name, size, hash) = match shown.kind {
        ShownKind::File => (
            "case file (as given)",
            "case file size",
            "SHA-256 of the case file",
        ),
        ShownKind::BuiltToml => (
            "case (built in code)",
            "size of its TOML (below)",
            "SHA-256 of its TOML (below)",
        ),
        ShownKind::BuiltStatement => (
            "case (built in code)",
            "size of the statement (below)",
            "SHA-256 of the statement (below)",
        ),
    };
    let rows = vec![
        vec!["precrash version".into(), VERSION.into()],
        vec![name.into(), shown.name.clone()],
        vec![size.into(), format!("{} bytes", shown.text.len())],
        vec![hash.into(), shown.hash.clone()],
        vec![
            "command".into(),
            input
                .command
                .unwrap_or("none: the report was made in code (precrash::report::html)")
                .into(),
        ],
        vec![
            "model".into(),
            match input.model_override {
                Some(m) => format!(
                    "{} (--model; the case file says {})",
                    m.used.name(),
                    m.case_file.name()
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
        match shown.kind {
            ShownKind::File => {
                "Check the hash with sha256sum FILE (or shasum -a 256 FILE); the same numbers come from precrash reconstruct FILE with the same --model."
            }
            ShownKind::BuiltToml => {
                "Saved as a file, the TOML below has this hash (sha256sum FILE) and is a case file of the same case: precrash reconstruct FILE gives the same numbers with the same --model."
            }
            ShownKind::BuiltStatement => {
                "The hash is that of the statement below: there is no case text to check."
            }
        },
    );
    d.h3("Settings");
    d.raw("<pre class=\"source settings\">");
    d.text(&format!(
        "{:#?}\n{:#?}",
        input.settings, input.analysis.profile.settings
    ));
    d.raw("</pre>\n");
    match shown.kind {
        ShownKind::File => d.h3("The case file, exactly as read"),
        ShownKind::BuiltToml => {
            d.h3("The case, built in code: its keys as TOML");
            d.p(
                "",
                "This case was not read from a file: it was built in code (precrash::case::CaseBuilder). Below are its keys written as TOML in the case-file format (docs/case-format.md); read back, they give the same case. The hash above is that of this text.",
            );
        }
        ShownKind::BuiltStatement => d.h3("The case, built in code"),
    }
    if shown.kind == ShownKind::BuiltStatement {
        d.p("note", &shown.text);
    } else {
        d.raw("<pre class=\"source input\">");
        d.text(&shown.text);
        d.raw("</pre>\n");
    }
    d.raw("</section>\n");
}
