//! The inputs section: vehicles, impact and model, measurements.

use crate::case::{ImpulseMagnitude, Quantity, RatioMode, Restitution};
use crate::estimation::problem::Measurement;
use crate::units::{self, kmh};

use super::ReportInput;
use super::doc::Doc;
use super::format::{deg, is_velocity};

pub(super) fn quantity(q: &Quantity, unit: &str, scale: f64, prec: usize, speed: bool) -> String {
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

pub(super) fn inputs_section(d: &mut Doc, input: &ReportInput<'_>) {
    let case = input.case;
    let problem = &input.analysis.problem;
    let us = input.units.us();
    d.h2("inputs", "Inputs");
    d.p(
        "note",
        if us {
            "As read from the case file (its full text is in the audit record). SI units; angles in degrees; speeds also in km/h; US customary units (mph, lb, ft, lbf·s, ft·lbf) beside them (--units us)."
        } else {
            "As read from the case file (its full text is in the audit record). SI units; angles in degrees; speeds also in km/h."
        },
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
    add(
        if us { "mass (kg, lb)" } else { "mass (kg)" },
        per(&|i| {
            if us {
                format!(
                    "#{:.1} ({:.0} lb)",
                    v[i].body.mass,
                    units::pounds(v[i].body.mass)
                )
            } else {
                format!("#{:.1}", v[i].body.mass)
            }
        }),
    );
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
        per(&|i| {
            let q = quantity(&v[i].speed, "m/s", 1.0, 3, true);
            match v[i].speed {
                _ if !us => q,
                Quantity::Known(x) => format!("{q} ({:.1} mph)", units::mph(x)),
                Quantity::Bounded { min, max } => {
                    format!("{q} ([{:.1}, {:.1}] mph)", units::mph(min), units::mph(max))
                }
            }
        }),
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
            Some(m) => format!("{} (set by --model)", m.used.name()),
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
        .map(|(k, m)| {
            let mut row = measurement_row(k + 1, m);
            if us {
                // US customary beside SI (`--units us`): m/s → mph, m → ft, N·s → lbf·s, J → ft·lbf.
                match (
                    units::us_customary(m.value, m.observable.unit()),
                    units::us_customary(m.sigma, m.observable.unit()),
                ) {
                    (Some((v, name)), Some((sg, _))) => {
                        row.push(format!("#{v:.3} {name}"));
                        row.push(format!("#{sg:.3}"));
                    }
                    _ => row.extend([String::new(), String::new()]),
                }
            }
            row
        })
        .collect();
    let mut head = vec![
        "#",
        "measurement",
        "key",
        "#value",
        "#σ",
        "unit",
        "#value (km/h)",
        "#σ (km/h)",
    ];
    if us {
        head.extend(["#value (US)", "#σ (US)"]);
    }
    d.table("measurements", &head, &rows);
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

pub(super) fn measurement_row(k: usize, m: &Measurement) -> Vec<String> {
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
