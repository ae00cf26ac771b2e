//! The scene from impact to rest: the figure, its caption and the table of
//! rest poses (only where some vehicle has a measured rest pose).

use std::fmt::Write;

use crate::report::scene::{self, ScenePlan};
use crate::units::{self, kmh};

use super::ReportInput;
use super::doc::Doc;
use super::format::{deg, num, signed};

/// The section's id and title (in the contents where the section is).
pub(super) const SECTION: (&str, &str) = ("scene", "Scene from impact to rest");

/// The scene of the report's case at its answer, where it has one.
pub(super) fn plan(input: &ReportInput<'_>) -> Option<ScenePlan> {
    scene::plan(input.case, &input.analysis.result)
}

/// The caption: what is drawn, the 95 % rule, and what is not drawn.
pub(super) fn caption(plan: &ScenePlan, status: &str) -> String {
    let mut c = format!(
        "Ground frame seen from above (X right, Y up, as the sketch at impact; the case gives no north), one scale in metres across and up (scale bar: {} m), at the reconstructed answer (status: {status}). ",
        plan.scale_bar().0
    );
    c.push_str("Each vehicle's CG path from separation to rest is simulated from the fitted post-impact velocity and yaw rate and the fitted tyre–road μ, with the fit's own step, so it ends at the rest pose the fit compared with the survey. ");
    c.push_str("The measured rest CG is a cross with its 95 % ellipse: semi-axes √5.991·σ in X and in Y (5.991 the 95 % point of χ² with 2 degrees of freedom, X and Y independent), σ = √(σ_survey² + σ_model²), the survey's σ and the trajectory model's in quadrature as in the fit; the arrow is the measured heading at rest. ");
    for v in &plan.vehicles {
        let r = &v.record;
        let m = &r.measured;
        let _ = write!(
            c,
            "Vehicle {} ({}): σ = √({}² + {}²) = {} m in X, {} m in Y",
            r.vehicle + 1,
            r.label,
            num(m.sigma_survey[0], 3),
            num(m.sigma_model, 3),
            num(m.sigma[0], 3),
            num(m.sigma[1], 3)
        );
        if let Some(hs) = m.heading_sigma {
            let _ = write!(c, ", heading σ {}°", num(units::deg(hs), 1));
        }
        match (r.drawable(), &r.note) {
            (Some(_), _) => c.push_str(". "),
            (None, Some(why)) => {
                let _ = write!(c, "; NO PATH OR REST POSE DRAWN: {why}. ");
            }
            (None, None) => c.push_str("; no path. "),
        }
        if v.outline.is_some_and(|o| !o.body) {
            c.push_str("No length and width in the case: drawn as its wheelbase × track rectangle (the wheels' contact points), not the body. ");
        }
    }
    c.trim_end().to_string()
}

pub(super) fn scene_section(d: &mut Doc, input: &ReportInput<'_>) {
    let Some(plan) = plan(input) else {
        return;
    };
    d.h2(SECTION.0, SECTION.1);
    let status = input.analysis.result.status.name();
    d.figure(Ok(scene::svg(&plan)), &caption(&plan, status));
    let rows: Vec<Vec<String>> = plan
        .vehicles
        .iter()
        .map(|v| {
            let r = &v.record;
            let m = &r.measured;
            let measured = format!(
                "({}, {}){}",
                num(m.x, 2),
                num(m.y, 2),
                m.heading
                    .map_or(String::new(), |h| format!(", {}°", num(deg(h), 1)))
            );
            let sigma = format!(
                "#{}{}",
                num(m.sigma[0].max(m.sigma[1]), 2),
                m.heading_sigma
                    .map_or(String::new(), |h| format!(", {}°", num(units::deg(h), 1)))
            );
            match r.drawable() {
                Some(s) => {
                    let v = s.velocity[0].hypot(s.velocity[1]);
                    vec![
                        format!("{} {}", r.vehicle + 1, r.label),
                        measured,
                        format!(
                            "({}, {}), {}°",
                            num(s.rest[0], 2),
                            num(s.rest[1], 2),
                            num(deg(s.rest[2]), 1)
                        ),
                        format!(
                            "#{}{}",
                            num(s.position_residual, 2),
                            s.heading_residual.map_or(String::new(), |h| format!(
                                ", {}°",
                                signed(units::deg(h), 1)
                            ))
                        ),
                        sigma,
                        format!(
                            "{} m/s ({} km/h), {}°/s, μ {}",
                            num(v, 2),
                            num(kmh(v), 1),
                            num(units::deg(s.yaw_rate), 1),
                            num(s.road_friction, 3)
                        ),
                        format!("#{}", num(s.time, 2)),
                    ]
                }
                None => vec![
                    format!("{} {}", r.vehicle + 1, r.label),
                    measured,
                    format!("!{}", r.note.as_deref().unwrap_or("no trajectory")),
                    "–".into(),
                    sigma,
                    "–".into(),
                    "–".into(),
                ],
            }
        })
        .collect();
    d.table(
        "rest-poses",
        &[
            "vehicle",
            "measured rest: x, y (m), heading",
            "simulated rest: x, y (m), heading",
            "#residual: distance (m), heading",
            "#σ used (m, heading)",
            "post-impact: speed, yaw rate, μ",
            "#time to rest (s)",
        ],
        &rows,
    );
}
