//! The Monte Carlo section: speed histograms and percentiles.

use crate::estimation::montecarlo::COLUMNS;
use crate::estimation::result::Reconstruction;
use crate::report::charts::{self, Histogram};
use crate::units::{self, kmh};

use super::doc::Doc;

pub(super) fn monte_carlo_section(d: &mut Doc, r: &Reconstruction) {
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
