//! The plan view at impact: both vehicles, their headings and velocities,
//! the point of first contact O, the collision axes n and t, and the impulse
//! at O with its line of action, in the ground frame seen from above
//! (`docs/conventions.md`; `docs/report.md`, "Sketch").
//!
//! Everything is drawn to one scale in metres, X to the right and Y up, O at
//! the origin. Where a vehicle's contact point is given, its CG sits at
//! `−R(h) r` from O (the contact point `r` turned into the ground frame);
//! where it is not, the vehicle is placed on its side of the contact plane
//! (−n for vehicle 1, +n for vehicle 2), its outline touching the plane
//! through O normal to n, and the caption says the placement is schematic.
//! Outlines are centred on the CG, of the case's `length` × `width` where
//! given, else of a nominal 4.5 m × 1.8 m, drawn dashed and labelled.

use nalgebra::{Vector2, Vector3};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::figure::{self, Area, FigureError, GRID, GUIDE, IMPULSE, INK, fail, font};
use crate::case::Case;
use crate::estimation::model::Outcome;
use crate::physics::{CollisionFrame, Motion, frame};
use crate::units;

/// Nominal outline length (m) where the case gives none: a mid-size car.
pub const NOMINAL_LENGTH: f64 = 4.5;
/// Nominal outline width (m) where the case gives none.
pub const NOMINAL_WIDTH: f64 = 1.8;
/// The face drawn for a fixed object without `width` (m).
pub const NOMINAL_FACE: f64 = 3.0;
/// The depth of a fixed object's hatching (m).
const FIXED_DEPTH: f64 = 0.4;

/// One vehicle of the sketch (ground frame, metres, O at the origin).
#[derive(Debug, Clone, PartialEq)]
pub struct SketchVehicle {
    /// The case's label.
    pub label: String,
    /// Heading (rad).
    pub heading: f64,
    /// CG position (m).
    pub cg: Vector2<f64>,
    /// Whether the CG was placed from the contact point (else schematic).
    pub placed_by_contact: bool,
    /// The signed plan-view distance of the fitted line of action from the
    /// CG (m, `docs/inverse.md`, "Line of action from the rotations"),
    /// where it was fitted: the CG is then placed at that distance across
    /// the line through O, its position along S schematic.
    pub line_offset: Option<f64>,
    /// Outline length and width (m).
    pub length: f64,
    /// Outline width (m).
    pub width: f64,
    /// Whether length and width come from the case (else nominal).
    pub to_scale: bool,
    /// Pre-impact CG velocity, horizontal (m/s).
    pub velocity_before: Vector2<f64>,
    /// Post-impact CG velocity, horizontal (m/s).
    pub velocity_after: Vector2<f64>,
    /// A fixed object: drawn as its hatched face through O (`length` the
    /// depth of the hatching, `width` the face), its "front" the outward normal.
    pub fixed: bool,
}

impl SketchVehicle {
    /// The outline's corners (ground frame, counter-clockwise from front left).
    pub fn corners(&self) -> [Vector2<f64>; 4] {
        let (l, w) = (0.5 * self.length, 0.5 * self.width);
        [(l, w), (-l, w), (-l, -w), (l, -w)].map(|(x, y)| self.cg + body(self.heading, x, y))
    }
}

/// The scene at impact.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Vehicles 1 and 2.
    pub vehicles: [SketchVehicle; 2],
    /// Heading of n (rad).
    pub normal_heading: f64,
    /// Impulse received by each vehicle, horizontal part (N·s, ground frame).
    pub received: [Vector2<f64>; 2],
    /// Vertical part of the impulse on vehicle 2 (N·s).
    pub received_vertical: f64,
}

/// A body-frame offset `(x, y)` of a vehicle at `heading`, in the ground plane.
fn body(heading: f64, x: f64, y: f64) -> Vector2<f64> {
    let g = frame::to_ground(heading, &Vector3::new(x, y, 0.0));
    Vector2::new(g.x, g.y)
}

fn horizontal(v: &Vector3<f64>) -> Vector2<f64> {
    Vector2::new(v.x, v.y)
}

/// The scene of `case` at the model's `outcome` (the answer of a fit), with
/// the plan-view offsets of the lines of action fitted from the rotations
/// (m; `None` where a vehicle has none).
pub fn scene(case: &Case, outcome: &Outcome, line_offsets: [Option<f64>; 2]) -> Scene {
    let mut scene = place(
        case,
        outcome.frame,
        outcome.before,
        [outcome.after[0].motion, outcome.after[1].motion],
        outcome.received,
    );
    place_across_lines(&mut scene, line_offsets);
    scene
}

/// The scene of `case` for the motions just before and after the impact and
/// the impulse each vehicle receives (ground frame, N·s).
pub fn place(
    case: &Case,
    frame: CollisionFrame,
    before: [Motion; 2],
    after: [Motion; 2],
    received: [Vector3<f64>; 2],
) -> Scene {
    let n = horizontal(&frame.n());
    let vehicles: [SketchVehicle; 2] = std::array::from_fn(|i| {
        let v = &case.vehicles[i];
        let heading = before[i].heading;
        // To scale with both dimensions; with one alone the outline is nominal.
        let (length, width, to_scale) = match (v.length, v.width) {
            (Some(l), Some(w)) => (l, w, true),
            _ if v.body.fixed => (
                FIXED_DEPTH,
                v.width.unwrap_or(NOMINAL_FACE),
                v.width.is_some(),
            ),
            _ => (NOMINAL_LENGTH, NOMINAL_WIDTH, false),
        };
        let placement = if v.body.fixed {
            // The face through O, the hatching behind it.
            (-body(heading, 0.5 * length, 0.0), true)
        } else {
            match v.body.contact {
                // O = CG + R(h) r, so CG = −R(h) r with O at the origin.
                Some(r) => (-body(heading, r.x, r.y), true),
                None => {
                    // Vehicle 1 on the −n side, vehicle 2 on the +n side: the
                    // outline's farthest point towards the other vehicle on the
                    // plane through O normal to n.
                    let side = if i == 0 { 1.0 } else { -1.0 };
                    let (l, w) = (0.5 * length, 0.5 * width);
                    let reach = [(l, w), (-l, w), (-l, -w), (l, -w)]
                        .iter()
                        .map(|&(x, y)| side * body(heading, x, y).dot(&n))
                        .fold(f64::NEG_INFINITY, f64::max);
                    (-n * side * reach, false)
                }
            }
        };
        let (cg, placed_by_contact) = placement;
        SketchVehicle {
            label: v.label.clone(),
            heading,
            cg,
            placed_by_contact,
            line_offset: None,
            length,
            width,
            to_scale,
            velocity_before: horizontal(&before[i].velocity),
            velocity_after: horizontal(&after[i].velocity),
            fixed: v.body.fixed,
        }
    });
    Scene {
        vehicles,
        normal_heading: frame.normal_heading(),
        received: [horizontal(&received[0]), horizontal(&received[1])],
        received_vertical: received[1].z,
    }
}

/// Places each vehicle without a contact point whose line of action was
/// fitted (`line_offsets`, m) at that distance across the line through O:
/// `L_z = (r × S)_z` for r from the CG to the line, so the CG lies `d` to
/// the left of the line looking along S; its position along S, which the
/// rotations do not give, stays where the schematic placement put it.
fn place_across_lines(scene: &mut Scene, line_offsets: [Option<f64>; 2]) {
    for (i, v) in scene.vehicles.iter_mut().enumerate() {
        let (Some(d), false) = (line_offsets[i], v.placed_by_contact) else {
            continue;
        };
        let s = scene.received[i];
        let norm = s.norm();
        if !d.is_finite() || norm == 0.0 {
            continue;
        }
        let u = s / norm;
        let left = Vector2::new(-u.y, u.x);
        v.cg = left * d + u * v.cg.dot(&u);
        v.line_offset = Some(d);
    }
}

/// 1, 2 or 5 × 10ᵏ: the smallest such number ≥ `x` (> 0).
fn nice_up(x: f64) -> f64 {
    let e = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * e)
        .find(|v| *v >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * e)
}

/// The scales of the arrows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    /// Velocity arrows show the distance travelled in τ seconds.
    pub tau: f64,
    /// Impulse arrows: N·s per metre of arrow.
    pub impulse_per_metre: f64,
}

impl Scene {
    /// Arrow scales on round numbers: the longest velocity arrow at most
    /// 0.8 × the longest outline, the impulse arrow about 0.8 ×.
    pub fn scales(&self) -> Scales {
        let size = self.vehicles[0].length.max(self.vehicles[1].length);
        let vmax = self
            .vehicles
            .iter()
            .flat_map(|v| [v.velocity_before.norm(), v.velocity_after.norm()])
            .fold(0.0, f64::max);
        let tau = if vmax > 0.0 {
            [2.0, 1.0, 0.5, 0.25, 0.2, 0.1, 0.05, 0.02, 0.01]
                .into_iter()
                .find(|t| vmax * t <= 0.8 * size)
                .unwrap_or(0.01)
        } else {
            1.0
        };
        let smax = self.received[0].norm().max(self.received[1].norm());
        let impulse_per_metre = if smax > 0.0 {
            nice_up(smax / (0.8 * size))
        } else {
            1.0
        };
        Scales {
            tau,
            impulse_per_metre,
        }
    }

    /// The impulse on vehicle 2 as an arrow from O (m).
    fn impulse_tip(&self, s: &Scales, i: usize) -> Vector2<f64> {
        self.received[i] / s.impulse_per_metre
    }

    /// Everything drawn, for the extent of the plot (m).
    fn points(&self, s: &Scales) -> Vec<Vector2<f64>> {
        let mut pts = vec![Vector2::zeros(), self.impulse_tip(s, 1)];
        if self.imbalanced() {
            pts.push(self.impulse_tip(s, 0));
        }
        for v in &self.vehicles {
            pts.extend(v.corners());
            pts.push(v.cg + v.velocity_before * s.tau);
            pts.push(v.cg + v.velocity_after * s.tau);
        }
        pts
    }

    /// Whether the impulses received are not equal and opposite (the seed's
    /// eq. 13 as printed): then both are drawn.
    pub fn imbalanced(&self) -> bool {
        let scale = self.received[1].norm().max(1.0);
        (self.received[0] + self.received[1]).norm() > 1e-6 * scale
    }
}

/// Pixel size of the sketch.
pub const WIDTH: u32 = 960;
const MARGIN: u32 = 14;
const Y_LABELS: u32 = 52;
const X_LABELS: u32 = 40;
const LEGEND: u32 = 122;

/// The plot's extent in metres and its pixel height, at one scale in x and y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// X range (m).
    pub x: (f64, f64),
    /// Y range (m).
    pub y: (f64, f64),
    /// Plot width (px).
    pub plot_width: u32,
    /// Plot height (px).
    pub plot_height: u32,
}

impl Layout {
    /// Pixels per metre.
    pub fn pixels_per_metre(&self) -> f64 {
        self.plot_width as f64 / (self.x.1 - self.x.0)
    }

    /// Total SVG height (px).
    pub fn height(&self) -> u32 {
        self.plot_height + 2 * MARGIN + X_LABELS + LEGEND
    }
}

/// The layout of `points`: their bounding box plus a margin, widened in x or
/// y so that a metre is as many pixels across as up.
pub fn layout(points: &[Vector2<f64>]) -> Layout {
    let (mut x0, mut x1, mut y0, mut y1) = points.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), p| (a.min(p.x), b.max(p.x), c.min(p.y), d.max(p.y)),
    );
    let pad = 0.06 * (x1 - x0).max(y1 - y0).max(4.0);
    (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let plot_width = WIDTH - 2 * MARGIN - Y_LABELS;
    let ideal = plot_width as f64 * (y1 - y0) / (x1 - x0);
    let plot_height = ideal.clamp(280.0, 640.0).round() as u32;
    // Widen the short side about its centre to the plot's aspect ratio.
    let aspect = plot_height as f64 / plot_width as f64;
    let (w, h) = (x1 - x0, y1 - y0);
    if h < w * aspect {
        let c = 0.5 * (y0 + y1);
        (y0, y1) = (c - 0.5 * w * aspect, c + 0.5 * w * aspect);
    } else {
        let c = 0.5 * (x0 + x1);
        (x0, x1) = (c - 0.5 * h / aspect, c + 0.5 * h / aspect);
    }
    Layout {
        x: (x0, x1),
        y: (y0, y1),
        plot_width,
        plot_height,
    }
}

/// The part of the line through `p` along `d` inside the box of `l`.
fn clip_line(l: &Layout, p: Vector2<f64>, d: Vector2<f64>) -> Option<(Vector2<f64>, Vector2<f64>)> {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for (pc, dc, (a, b)) in [(p.x, d.x, l.x), (p.y, d.y, l.y)] {
        if dc.abs() < 1e-15 {
            if pc < a || pc > b {
                return None;
            }
        } else {
            let (t0, t1) = ((a - pc) / dc, (b - pc) / dc);
            lo = lo.max(t0.min(t1));
            hi = hi.min(t0.max(t1));
        }
    }
    (lo < hi).then(|| (p + d * lo, p + d * hi))
}

type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn pt(v: Vector2<f64>) -> (f64, f64) {
    (v.x, v.y)
}

/// An arrow from `a` to `b` (m): shaft (dashed or solid) and a filled head
/// of fixed pixel size.
fn arrow(
    chart: &mut Chart<'_, '_>,
    ppm: f64,
    a: Vector2<f64>,
    b: Vector2<f64>,
    colour: RGBColor,
    width: u32,
    dashed: bool,
) -> Result<(), FigureError> {
    let d = b - a;
    let len = d.norm();
    if len * ppm < 1.0 {
        return Ok(());
    }
    let u = d / len;
    let nrm = Vector2::new(-u.y, u.x);
    let head = (14.0 / ppm).min(0.6 * len);
    let half = 5.0 / ppm;
    let base = b - u * head;
    let style = colour.stroke_width(width);
    if dashed {
        chart
            .draw_series(std::iter::once(DashedPathElement::new(
                vec![pt(a), pt(base)],
                8,
                5,
                style,
            )))
            .map_err(fail)?;
    } else {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![pt(a), pt(base)],
                style,
            )))
            .map_err(fail)?;
    }
    chart
        .draw_series(std::iter::once(Polygon::new(
            vec![pt(b), pt(base + nrm * half), pt(base - nrm * half)],
            colour.filled(),
        )))
        .map_err(fail)?;
    Ok(())
}

/// Text at `at` (m) on a white box, so that it reads over lines and fills.
/// The box is sized from the font: 0.56 em per character, 1.25 em high.
#[allow(clippy::too_many_arguments)]
fn label(
    chart: &mut Chart<'_, '_>,
    ppm: f64,
    text: String,
    at: Vector2<f64>,
    size: f64,
    colour: RGBColor,
    pos: Pos,
    boxed: bool,
) -> Result<(), FigureError> {
    if boxed {
        let em = size / 1.24;
        let w = (text.chars().count() as f64 * 0.56 * em + 6.0) / ppm;
        let h = 1.25 * em / ppm;
        let x0 = match pos.h_pos {
            HPos::Left => at.x - 3.0 / ppm,
            HPos::Right => at.x - w + 3.0 / ppm,
            HPos::Center => at.x - 0.5 * w,
        };
        let y0 = match pos.v_pos {
            VPos::Top => at.y - h,
            VPos::Bottom => at.y,
            VPos::Center => at.y - 0.5 * h,
        };
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x0, y0), (x0 + w, y0 + h)],
                WHITE.mix(0.88).filled(),
            )))
            .map_err(fail)?;
    }
    chart
        .draw_series(std::iter::once(Text::new(
            text,
            pt(at),
            font(size).color(&colour).pos(pos),
        )))
        .map_err(fail)?;
    Ok(())
}

/// Text anchor on the far side of a point seen along `d`.
fn anchor_along(d: Vector2<f64>) -> Pos {
    let h = if d.x > 0.3 * d.norm() {
        HPos::Left
    } else if d.x < -0.3 * d.norm() {
        HPos::Right
    } else {
        HPos::Center
    };
    let v = if d.y > 0.3 * d.norm() {
        VPos::Bottom
    } else if d.y < -0.3 * d.norm() {
        VPos::Top
    } else {
        VPos::Center
    };
    Pos::new(h, v)
}

fn kn(x: f64) -> String {
    format!("{:.2} kN·s", x / 1e3)
}

/// The sketch as an SVG element.
pub fn svg(scene: &Scene) -> Result<String, FigureError> {
    let scales = scene.scales();
    let lay = layout(&scene.points(&scales));
    let ppm = lay.pixels_per_metre();
    let title = format!(
        "Plan view at impact: {} and {}, impulse at O",
        scene.vehicles[0].label, scene.vehicles[1].label
    );
    figure::svg(WIDTH, lay.height(), &title, "sketch", |root| {
        let (plot, legend) = root.split_vertically(lay.height() - LEGEND);
        draw_plot(&plot, scene, &scales, &lay, ppm)?;
        draw_legend(&legend, scene, &scales)
    })
}

fn ring(c: &[Vector2<f64>; 4]) -> Vec<(f64, f64)> {
    c.iter()
        .chain(std::iter::once(&c[0]))
        .map(|p| pt(*p))
        .collect()
}

fn draw_plot(
    area: &Area<'_>,
    scene: &Scene,
    s: &Scales,
    lay: &Layout,
    ppm: f64,
) -> Result<(), FigureError> {
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(lay.x.0..lay.x.1, lay.y.0..lay.y.1)
        .map_err(fail)?;
    chart
        .configure_mesh()
        .x_desc("ground X (m)")
        .y_desc("ground Y (m)")
        .light_line_style(GRID.mix(0.6))
        .bold_line_style(GRID)
        .axis_desc_style(font(15.0))
        .label_style(font(14.0))
        .draw()
        .map_err(fail)?;

    // 1. Fills, under everything else.
    for (i, v) in scene.vehicles.iter().enumerate().filter(|(_, v)| !v.fixed) {
        let (_, fill) = figure::vehicle_colours(i);
        chart
            .draw_series(std::iter::once(Polygon::new(
                v.corners().iter().map(|p| pt(*p)).collect::<Vec<_>>(),
                fill.filled(),
            )))
            .map_err(fail)?;
    }

    // 2. The line of action of S through O.
    let s2 = scene.received[1];
    let along = (s2.norm() > 0.0).then(|| s2 / s2.norm());
    if let Some(u) = along
        && let Some((a, b)) = clip_line(lay, Vector2::zeros(), u)
    {
        chart
            .draw_series(std::iter::once(DashedPathElement::new(
                vec![pt(a), pt(b)],
                10,
                6,
                GUIDE.stroke_width(1),
            )))
            .map_err(fail)?;
    }

    // 3. Outlines (solid to scale, dashed nominal), fronts, CGs, numbers.
    for (i, v) in scene.vehicles.iter().enumerate() {
        let (colour, _) = figure::vehicle_colours(i);
        let c = v.corners();
        if v.fixed {
            // A fixed object: its face (a heavy line through O) hatched
            // behind at 45°, the engineering symbol of an immovable support.
            let (fwd, left) = (body(v.heading, 1.0, 0.0), body(v.heading, 0.0, 1.0));
            let centre = v.cg + fwd * (0.5 * v.length);
            let half = 0.5 * v.width;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![pt(centre - left * half), pt(centre + left * half)],
                    colour.stroke_width(4),
                )))
                .map_err(fail)?;
            let ticks = ((v.width / v.length).round() as usize).clamp(3, 40);
            let d = v.length;
            chart
                .draw_series((0..=ticks).map(|j| {
                    let p = centre + left * (-half + v.width * j as f64 / ticks as f64);
                    PathElement::new(
                        vec![pt(p), pt(p - fwd * d - left * d)],
                        colour.stroke_width(2),
                    )
                }))
                .map_err(fail)?;
            continue;
        }
        if v.to_scale {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    ring(&c),
                    colour.stroke_width(2),
                )))
                .map_err(fail)?;
        } else {
            chart
                .draw_series(std::iter::once(DashedPathElement::new(
                    ring(&c),
                    7,
                    4,
                    colour.stroke_width(2),
                )))
                .map_err(fail)?;
        }
        // The front: a heavier edge and a chevron pointing forward.
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![pt(c[3]), pt(c[0])],
                colour.stroke_width(4),
            )))
            .map_err(fail)?;
        let fwd = body(v.heading, 1.0, 0.0);
        let left = body(v.heading, 0.0, 1.0);
        let tip = v.cg + fwd * (0.5 * v.length - 8.0 / ppm);
        let back = tip - fwd * (0.2 * v.length).min(18.0 / ppm);
        let wing = (0.25 * v.width).min(10.0 / ppm);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![pt(back + left * wing), pt(tip), pt(back - left * wing)],
                colour.stroke_width(2),
            )))
            .map_err(fail)?;
    }

    // 4. The impulse at O (and vehicle 1's, where it is not −S).
    let tip = scene.impulse_tip(s, 1);
    arrow(&mut chart, ppm, Vector2::zeros(), tip, IMPULSE, 4, false)?;
    if let Some(u) = along {
        label(
            &mut chart,
            ppm,
            "S".into(),
            tip + u * (8.0 / ppm),
            16.0,
            IMPULSE,
            anchor_along(u),
            true,
        )?;
    }
    if scene.imbalanced() {
        let tip1 = scene.impulse_tip(s, 0);
        arrow(
            &mut chart,
            ppm,
            Vector2::zeros(),
            tip1,
            figure::WARN,
            3,
            true,
        )?;
        if tip1.norm() > 0.0 {
            label(
                &mut chart,
                ppm,
                "S on 1 (not −S)".into(),
                tip1 + tip1.normalize() * (8.0 / ppm),
                14.0,
                figure::WARN,
                anchor_along(tip1),
                true,
            )?;
        }
    }
    // 5. Velocity arrows from the CGs: before solid, after dashed.
    for (i, v) in scene.vehicles.iter().enumerate() {
        let (colour, _) = figure::vehicle_colours(i);
        for (vel, dashed, name) in [
            (v.velocity_before, false, format!("v{}", i + 1)),
            (v.velocity_after, true, format!("v{}′", i + 1)),
        ] {
            let tip = v.cg + vel * s.tau;
            arrow(&mut chart, ppm, v.cg, tip, colour, 3, dashed)?;
            if vel.norm() * s.tau * ppm > 4.0 {
                label(
                    &mut chart,
                    ppm,
                    name,
                    tip + vel.normalize() * (7.0 / ppm),
                    15.0,
                    colour,
                    anchor_along(vel),
                    true,
                )?;
            }
        }
    }

    // 6. CGs and the vehicles' numbers, on top.
    for (i, v) in scene.vehicles.iter().enumerate() {
        let (colour, _) = figure::vehicle_colours(i);
        let fwd = body(v.heading, 1.0, 0.0);
        let left = body(v.heading, 0.0, 1.0);
        chart
            .draw_series(std::iter::once(Circle::new(pt(v.cg), 4, colour.filled())))
            .map_err(fail)?;
        // The vehicle's number, circled, in the rear half of the outline.
        let at = v.cg - fwd * (0.25 * v.length) + left * (0.22 * v.width);
        chart
            .draw_series(std::iter::once(Circle::new(pt(at), 12, WHITE.filled())))
            .map_err(fail)?;
        chart
            .draw_series(std::iter::once(Circle::new(
                pt(at),
                12,
                colour.stroke_width(2),
            )))
            .map_err(fail)?;
        label(
            &mut chart,
            ppm,
            format!("{}", i + 1),
            at,
            17.0,
            colour,
            Pos::new(HPos::Center, VPos::Center),
            false,
        )?;
    }

    chart
        .draw_series(std::iter::once(Circle::new((0.0, 0.0), 5, INK.filled())))
        .map_err(fail)?;
    // O's label away from S, across the contact plane's tangent.
    let t = body(scene.normal_heading, 0.0, 1.0);
    let o_dir = match along {
        Some(u) if u.dot(&t).abs() > 0.7 => -u,
        _ => -t,
    };
    label(
        &mut chart,
        ppm,
        "O".into(),
        o_dir * (9.0 / ppm),
        17.0,
        INK,
        anchor_along(o_dir),
        true,
    )?;

    // 7. The collision axes n, t as a key, top left.
    let key = Vector2::new(lay.x.0 + 52.0 / ppm, lay.y.1 - 66.0 / ppm);
    let n = body(scene.normal_heading, 1.0, 0.0);
    for (d, name) in [(n, "n"), (t, "t")] {
        arrow(
            &mut chart,
            ppm,
            key,
            key + d * (30.0 / ppm),
            GUIDE,
            2,
            false,
        )?;
        label(
            &mut chart,
            ppm,
            name.into(),
            key + d * (38.0 / ppm),
            15.0,
            GUIDE,
            anchor_along(d),
            false,
        )?;
    }

    // 8. Scale bar, bottom left.
    let span = lay.x.1 - lay.x.0;
    let mut bar = nice_up(0.12 * span);
    if bar > 0.2 * span {
        bar /= 2.0;
    }
    let x0 = lay.x.0 + 18.0 / ppm;
    let y0 = lay.y.0 + 16.0 / ppm;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(x0, y0), (x0 + bar, y0 + 5.0 / ppm)],
            INK.filled(),
        )))
        .map_err(fail)?;
    label(
        &mut chart,
        ppm,
        format!("{bar} m"),
        Vector2::new(x0 + 0.5 * bar, y0 + 9.0 / ppm),
        14.0,
        INK,
        Pos::new(HPos::Center, VPos::Bottom),
        false,
    )
}

fn draw_legend(area: &Area<'_>, scene: &Scene, s: &Scales) -> Result<(), FigureError> {
    let line = |x: i32, y: i32, colour: RGBColor, dashed: bool, width: u32| {
        let style = colour.stroke_width(width);
        if dashed {
            area.draw(&DashedPathElement::new(
                vec![(x, y), (x + 34, y)],
                8,
                5,
                style,
            ))
        } else {
            area.draw(&PathElement::new(vec![(x, y), (x + 34, y)], style))
        }
        .map_err(fail)
    };
    let text = |x: i32, y: i32, t: String| {
        area.draw(&Text::new(
            t,
            (x, y),
            font(14.0).pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(fail)
    };
    let x = MARGIN as i32 + 8;
    let x2 = WIDTH as i32 / 2 + 10;
    let mut y = 14;
    line(x, y, INK, false, 3)?;
    text(
        x + 44,
        y,
        format!(
            "v: pre-impact velocity of the CG (arrow = distance in {} s)",
            s.tau
        ),
    )?;
    line(x2, y, INK, true, 3)?;
    text(
        x2 + 44,
        y,
        "v′: post-impact velocity (model), same scale".into(),
    )?;
    y += 21;
    line(x, y, IMPULSE, false, 4)?;
    text(
        x + 44,
        y,
        format!(
            "S: impulse on vehicle 2 at O, horizontal (1 m = {})",
            kn(s.impulse_per_metre)
        ),
    )?;
    line(x2, y, GUIDE, true, 1)?;
    text(
        x2 + 44,
        y,
        "line of action of S; ● CG; heavy edge: front".into(),
    )?;
    for (i, v) in scene.vehicles.iter().enumerate() {
        let (colour, fill) = figure::vehicle_colours(i);
        let x = if i == 0 { x } else { x2 };
        let mut y = y + 23;
        area.draw(&Rectangle::new(
            [(x, y - 7), (x + 34, y + 7)],
            fill.filled(),
        ))
        .map_err(fail)?;
        area.draw(&Rectangle::new(
            [(x, y - 7), (x + 34, y + 7)],
            colour.stroke_width(2),
        ))
        .map_err(fail)?;
        area.draw(&Text::new(
            format!("{}", i + 1),
            (x + 17, y),
            font(15.0)
                .color(&colour)
                .pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(fail)?;
        if v.fixed {
            text(
                x + 44,
                y,
                format!(
                    "{}: fixed object, face normal {:.2}°",
                    v.label,
                    units::normalize_deg(units::deg(v.heading))
                ),
            )?;
            y += 20;
            text(
                x + 44,
                y,
                if v.to_scale {
                    format!("face {:.2} m, hatched, through O", v.width)
                } else {
                    format!("face width not given: NOMINAL {NOMINAL_FACE} m, through O")
                },
            )?;
            continue;
        }
        let speed = v.velocity_before.norm();
        text(
            x + 44,
            y,
            format!(
                "{}: h {:.2}°, v {:.2} m/s ({:.1} km/h), v′ {:.2} m/s",
                v.label,
                units::normalize_deg(units::deg(v.heading)),
                speed,
                units::kmh(speed),
                v.velocity_after.norm()
            ),
        )?;
        y += 20;
        text(
            x + 44,
            y,
            if v.to_scale {
                format!("outline {:.2} m × {:.2} m, to scale", v.length, v.width)
            } else {
                format!(
                    "NOMINAL outline {NOMINAL_LENGTH} m × {NOMINAL_WIDTH} m, dashed (no length/width)"
                )
            },
        )?;
        y += 20;
        text(
            x + 44,
            y,
            if v.placed_by_contact {
                "placed from its contact point".to_string()
            } else if v.line_offset.is_some() {
                "placed across its fitted line of action (along S schematic)".to_string()
            } else {
                "SCHEMATIC placement (no contact point)".to_string()
            },
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn vehicle(heading_deg: f64, cg: (f64, f64), l: f64, w: f64) -> SketchVehicle {
        SketchVehicle {
            label: "v".into(),
            heading: heading_deg.to_radians(),
            cg: Vector2::new(cg.0, cg.1),
            placed_by_contact: true,
            line_offset: None,
            length: l,
            width: w,
            to_scale: true,
            velocity_before: body(heading_deg.to_radians(), 10.0, 0.0),
            velocity_after: Vector2::new(2.0, 1.0),
            fixed: false,
        }
    }

    #[test]
    fn corners_of_a_vehicle_heading_90_degrees() {
        // Heading +Y: the front-left corner is forward (+Y) and left (−X).
        let v = vehicle(90.0, (1.0, 2.0), 4.0, 2.0);
        let c = v.corners();
        assert_relative_eq!(c[0], Vector2::new(0.0, 4.0), epsilon = 1e-12);
        assert_relative_eq!(c[2], Vector2::new(2.0, 0.0), epsilon = 1e-12);
    }

    #[test]
    fn layout_has_one_scale_in_x_and_y() {
        for pts in [
            vec![Vector2::new(0.0, 0.0), Vector2::new(30.0, 2.0)],
            vec![Vector2::new(0.0, 0.0), Vector2::new(2.0, 30.0)],
            vec![Vector2::new(-5.0, -5.0), Vector2::new(5.0, 5.0)],
        ] {
            let l = layout(&pts);
            let sx = l.plot_width as f64 / (l.x.1 - l.x.0);
            let sy = l.plot_height as f64 / (l.y.1 - l.y.0);
            assert_relative_eq!(sx, sy, max_relative = 1e-9);
            for p in &pts {
                assert!(p.x > l.x.0 && p.x < l.x.1 && p.y > l.y.0 && p.y < l.y.1);
            }
        }
    }

    const CASE: &str = r#"
name = "placement"
model = "rigid3d"
[impact]
normal = 0.0
[[vehicles]]
label = "one"
mass = 1500.0
inertia = [500.0, 2500.0, 2500.0]
speed = 10.0
heading = HEADING1
CONTACT1
length = 4.0
width = 2.0
[[vehicles]]
label = "two"
mass = 1200.0
inertia = [400.0, 1800.0, 1800.0]
speed = 12.0
heading = HEADING2
CONTACT2
"#;

    fn case(h1: f64, h2: f64, contacts: bool) -> Case {
        let (c1, c2) = if contacts {
            ("contact = [2.0, 0.5, 0.3]", "contact = [1.8, -0.4, 0.0]")
        } else {
            ("", "")
        };
        let text = CASE
            .replace("HEADING1", &h1.to_string())
            .replace("HEADING2", &h2.to_string())
            .replace("CONTACT1", c1)
            .replace("CONTACT2", c2);
        crate::case::from_str(&text, std::path::Path::new("placement.toml")).unwrap()
    }

    fn placed(c: &Case) -> Scene {
        let h = [0, 1].map(|i| c.vehicles[i].heading.known().unwrap());
        let before = [
            Motion::translating(10.0, h[0]),
            Motion::translating(12.0, h[1]),
        ];
        let s = Vector3::new(-3000.0, 500.0, 0.0);
        place(c, CollisionFrame::new(0.0), before, before, [-s, s])
    }

    #[test]
    fn contact_points_place_the_cgs() {
        // Hand values: CG = −R(h) r. Vehicle 1 at 90°: R r = (−0.5, 2.0), so
        // CG = (0.5, −2.0); vehicle 2 at 180°: R r = (−1.8, 0.4), CG = (1.8, −0.4).
        let sc = placed(&case(90.0, 180.0, true));
        assert!(sc.vehicles.iter().all(|v| v.placed_by_contact));
        assert_relative_eq!(sc.vehicles[0].cg, Vector2::new(0.5, -2.0), epsilon = 1e-12);
        assert_relative_eq!(sc.vehicles[1].cg, Vector2::new(1.8, -0.4), epsilon = 1e-12);
        // Vehicle 1's dimensions come from the case, vehicle 2's are nominal.
        assert!(sc.vehicles[0].to_scale && !sc.vehicles[1].to_scale);
        assert_eq!((sc.vehicles[1].length, sc.vehicles[1].width), (4.5, 1.8));
        assert!(!sc.imbalanced());
    }

    #[test]
    fn without_contact_points_the_outlines_touch_the_contact_plane() {
        // n = +X. Vehicle 1 (30°, 4 m × 2 m) reaches 2 cos 30° + 1 sin 30° =
        // 2.2321 m forward along n; vehicle 2 (200°, nominal 4.5 × 1.8)
        // reaches 2.25 |cos 200°| + 0.9 |sin 200°| = 2.4221 m back along −n.
        let sc = placed(&case(30.0, 200.0, false));
        assert_relative_eq!(
            sc.vehicles[0].cg,
            Vector2::new(-2.232_050_8, 0.0),
            epsilon = 1e-6
        );
        assert_relative_eq!(
            sc.vehicles[1].cg,
            Vector2::new(2.422_126_5, 0.0),
            epsilon = 1e-6
        );
        let xmax1 = sc.vehicles[0]
            .corners()
            .iter()
            .map(|c| c.x)
            .fold(f64::MIN, f64::max);
        let xmin2 = sc.vehicles[1]
            .corners()
            .iter()
            .map(|c| c.x)
            .fold(f64::MAX, f64::min);
        assert!(
            xmax1.abs() < 1e-12 && xmin2.abs() < 1e-12,
            "{xmax1} {xmin2}"
        );
        assert!(sc.vehicles.iter().all(|v| !v.placed_by_contact));
    }

    #[test]
    fn a_fitted_line_of_action_places_the_cg_across_it() {
        let c = case(30.0, -150.0, false);
        let mut sc = placed(&c);
        let schematic = sc.vehicles.clone();
        place_across_lines(&mut sc, [Some(0.4), None]);
        let v = &sc.vehicles[0];
        assert_eq!(v.line_offset, Some(0.4));
        // The line through O along S: the CG at 0.4 m to its left, its
        // position along S unchanged; vehicle 2 (no line) unchanged.
        let u = sc.received[0] / sc.received[0].norm();
        let cross = u.x * v.cg.y - u.y * v.cg.x;
        assert!((cross - 0.4).abs() < 1e-12, "{cross}");
        assert!((v.cg.dot(&u) - schematic[0].cg.dot(&u)).abs() < 1e-12);
        assert_eq!(sc.vehicles[1], schematic[1]);
        // L_z/|S| = (r × u)_z with r = O − CG = −cg, the validate sign.
        let lz = -v.cg.x * u.y + v.cg.y * u.x;
        assert!((lz - 0.4).abs() < 1e-12, "{lz}");
    }

    #[test]
    fn nice_numbers() {
        assert_eq!(nice_up(3.2), 5.0);
        assert_eq!(nice_up(0.012), 0.02);
        assert_eq!(nice_up(20.0), 20.0);
        assert_eq!(nice_up(7_000.0), 10_000.0);
    }

    #[test]
    fn line_clipped_to_the_box() {
        let l = Layout {
            x: (-2.0, 2.0),
            y: (-1.0, 1.0),
            plot_width: 400,
            plot_height: 200,
        };
        let (a, b) = clip_line(&l, Vector2::zeros(), Vector2::new(1.0, 1.0).normalize()).unwrap();
        assert_relative_eq!(a, Vector2::new(-1.0, -1.0), epsilon = 1e-12);
        assert_relative_eq!(b, Vector2::new(1.0, 1.0), epsilon = 1e-12);
        assert!(clip_line(&l, Vector2::new(0.0, 5.0), Vector2::new(1.0, 0.0)).is_none());
    }
}
