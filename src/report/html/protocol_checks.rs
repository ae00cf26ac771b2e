//! The protocol checks section: `precrash validate`'s checks of the case.

use crate::protocol::validate::{self, Verdict};
use crate::units;

use super::doc::Doc;

pub(super) fn protocol_section(d: &mut Doc, protocol: &Result<validate::Report, String>) {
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
