//! The results section: estimates and intervals, run-outs, per vehicle, fit,
//! physical checks and warnings.

use crate::units::{self, kmh};

use super::ReportInput;
use super::checks::checks;
use super::doc::Doc;
use super::format::{ci_list, deg, interval_text, origin, pm, sigma_cell};

pub(super) fn results_section(d: &mut Doc, input: &ReportInput<'_>) {
    let r = &input.analysis.result;
    let profile = &input.analysis.profile;
    let us = input.units.us();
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
            if us {
                format!(
                    "#{} ({} mph)",
                    pm(kmh(s.value), s.sigma.map(kmh), 2),
                    pm(units::mph(s.value), s.sigma.map(units::mph), 2)
                )
            } else {
                format!("#{}", pm(kmh(s.value), s.sigma.map(kmh), 2))
            },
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
        if us {
            format!("#{:.0} lbf·s", units::lbf_s(r.magnitude.value))
        } else {
            String::new()
        },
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
                if us {
                    format!("#{:.2} ({:.2} mph)", kmh(v.delta_v), units::mph(v.delta_v))
                } else {
                    format!("#{:.2}", kmh(v.delta_v))
                },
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
        vec![
            "χ²".into(),
            format!("#{}", crate::report::text::chi2(r.chi2)),
        ],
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
                    if us {
                        format!("#{:.2} kJ ({:.0} ft·lbf)", e / 1e3, units::ft_lbf(e))
                    } else {
                        format!("#{:.2} kJ", e / 1e3)
                    }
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
