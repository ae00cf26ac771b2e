//! The residuals section: chart and table.

use crate::report::charts::{self, Bar};

use super::ReportInput;
use super::doc::Doc;
use super::format::signed;

pub(super) fn residuals_section(d: &mut Doc, input: &ReportInput<'_>) {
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
