//! The sketch at impact: the plan view and its caption.

use std::fmt::Write;

use crate::report::sketch;

use super::ReportInput;
use super::doc::Doc;

pub(super) fn sketch_section(d: &mut Doc, input: &ReportInput<'_>) {
    d.h2("sketch", "Sketch at impact");
    let outcome = input.analysis.outcome();
    let r = &input.analysis.result;
    let offsets = [0, 1].map(|i| {
        r.lines_of_action
            .iter()
            .find(|l| l.vehicle == i)
            .map(|l| l.plan_offset.value)
    });
    let scene = sketch::scene(input.case, &outcome, offsets);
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
        if v.fixed {
            let _ = write!(
                caption,
                "Vehicle {} ({}): a fixed object, drawn as its face through O ({}), hatched on the object's side. ",
                i + 1,
                v.label,
                if v.to_scale {
                    format!("{:.2} m wide, from the case", v.width)
                } else {
                    format!("width not given: NOMINAL {} m", sketch::NOMINAL_FACE)
                }
            );
            continue;
        }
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
                "CG placed from the contact point (outline centred on the CG)".to_string()
            } else if let Some(d) = v.line_offset {
                format!(
                    "no contact point given: the line of action fitted from its rotations passes {:.3} m from the CG (the line drawn through O), so the CG is placed at that distance across it; its position along S is not observable and is drawn SCHEMATICALLY",
                    d.abs()
                )
            } else {
                "no contact point given: placed SCHEMATICALLY, touching the plane through O normal to n on its own side; the true offset of O from the CG is unknown".to_string()
            }
        );
    }
    d.figure(sketch::svg(&scene), caption.trim_end());
}
