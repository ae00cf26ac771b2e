//! The audit record: version, hash, command, settings and the case file.

use super::doc::Doc;
use super::{ReportInput, VERSION};

pub(super) fn audit_section(d: &mut Doc, input: &ReportInput<'_>, hash: &str) {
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
