//! The scene from impact to rest (`docs/report.md`, "Scene from impact to
//! rest"): the point of impact, each vehicle's outline at separation and at
//! its simulated rest pose, the simulated CG path between them, and the
//! measured rest pose with its 95 % ellipse, in the ground frame seen from
//! above (X right, Y up, as the sketch at impact; `docs/conventions.md`),
//! one scale in metres in both directions.
//!
//! Drawn from the result alone ([`crate::estimation::rest_path`]): the
//! report simulates nothing here. The SVG is written directly rather than
//! through plotters, which has no ellipse and no way to name an element;
//! the tests read the path, the ellipses and the scale bar back from it.

use std::fmt::Write;

use super::figure::{self, GRID, GUIDE, INK};
use super::markup::escape;
use crate::case::Case;
use crate::estimation::Reconstruction;
use crate::estimation::rest_path::{MeasuredRest, RestTrajectory};
use plotters::style::RGBColor;

/// `k` of the 95 % region of a 2-D Gaussian with independent x and y:
/// `(Δx/σx)² + (Δy/σy)² ≤ k` holds with probability `1 − e^(−k/2)` (the
/// χ² law with 2 degrees of freedom), so `k = −2 ln 0.05 = 5.991`, and the
/// ellipse's semi-axes are `√k σx` and `√k σy`.
pub fn chi2_2dof_95() -> f64 {
    -2.0 * 0.05f64.ln()
}

/// A vehicle's plan-view outline about its CG (m, body frame extents).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outline {
    /// Forward of the CG (m).
    pub front: f64,
    /// Behind the CG (m).
    pub rear: f64,
    /// Half the width (m).
    pub half_width: f64,
    /// Whether it is the case's `length` × `width` (else the rectangle of
    /// the wheel contact points, wheelbase × track).
    pub body: bool,
}

impl Outline {
    /// The outline of vehicle `i` of `case`: `length` × `width` centred on
    /// the CG where both are given (as the sketch at impact), else the
    /// wheelbase × track rectangle of the wheels' contact points, the CG
    /// `cg_to_front_axle` behind the front axle (`docs/trajectory.md`,
    /// "Vehicle"); `None` with neither.
    pub fn of(case: &Case, i: usize) -> Option<Self> {
        let v = case.vehicles.get(i)?;
        match (v.length, v.width, v.chassis) {
            (Some(l), Some(w), _) => Some(Self {
                front: 0.5 * l,
                rear: 0.5 * l,
                half_width: 0.5 * w,
                body: true,
            }),
            (_, _, Some(c)) => Some(Self {
                front: c.cg_to_front_axle,
                rear: c.wheelbase - c.cg_to_front_axle,
                half_width: 0.5 * c.track,
                body: false,
            }),
            _ => None,
        }
    }

    /// Corners (ground frame, m) at CG `(x, y)` and `heading` (rad),
    /// counter-clockwise from front left.
    pub fn corners(&self, x: f64, y: f64, heading: f64) -> [[f64; 2]; 4] {
        let (c, s) = (heading.cos(), heading.sin());
        [
            (self.front, self.half_width),
            (-self.rear, self.half_width),
            (-self.rear, -self.half_width),
            (self.front, -self.half_width),
        ]
        .map(|(bx, by)| [x + c * bx - s * by, y + s * bx + c * by])
    }
}

/// One vehicle of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneVehicle {
    /// The result's record.
    pub record: RestTrajectory,
    /// Its outline, where the case gives one.
    pub outline: Option<Outline>,
}

/// Pixel size and margins of the figure.
pub const WIDTH: f64 = 960.0;
const LEFT: f64 = 62.0;
const RIGHT: f64 = 18.0;
const TOP: f64 = 16.0;
const BOTTOM: f64 = 46.0;
const LEGEND_LINE: f64 = 21.0;

/// The plot's extent (m) and its size (px), one scale in x and y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// X range (m).
    pub x: (f64, f64),
    /// Y range (m).
    pub y: (f64, f64),
    /// Plot width (px).
    pub plot_width: f64,
    /// Plot height (px).
    pub plot_height: f64,
}

impl Layout {
    /// Pixels per metre (the same across and up).
    pub fn pixels_per_metre(&self) -> f64 {
        self.plot_width / (self.x.1 - self.x.0)
    }

    /// The SVG pixel of ground point `(x, y)` (m): X to the right, Y up.
    pub fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        let k = self.pixels_per_metre();
        (LEFT + (x - self.x.0) * k, TOP + (self.y.1 - y) * k)
    }

    /// The layout of `points` (m): their bounding box with a margin,
    /// widened across or up to one scale.
    pub fn of(points: &[[f64; 2]]) -> Self {
        let (mut x0, mut x1, mut y0, mut y1) = points.iter().fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), p| (a.min(p[0]), b.max(p[0]), c.min(p[1]), d.max(p[1])),
        );
        if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
            (x0, x1, y0, y1) = (-5.0, 5.0, -5.0, 5.0);
        }
        let pad = 0.06 * (x1 - x0).max(y1 - y0).max(10.0);
        (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
        let plot_width = WIDTH - LEFT - RIGHT;
        let plot_height = (plot_width * (y1 - y0) / (x1 - x0))
            .clamp(300.0, 760.0)
            .round();
        let aspect = plot_height / plot_width;
        let (w, h) = (x1 - x0, y1 - y0);
        if h < w * aspect {
            let c = 0.5 * (y0 + y1);
            (y0, y1) = (c - 0.5 * w * aspect, c + 0.5 * w * aspect);
        } else {
            let c = 0.5 * (x0 + x1);
            (x0, x1) = (c - 0.5 * h / aspect, c + 0.5 * h / aspect);
        }
        Self {
            x: (x0, x1),
            y: (y0, y1),
            plot_width,
            plot_height,
        }
    }
}

/// The scene figure's content and scale.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenePlan {
    /// The point of impact O (m, ground frame), where the case gives it.
    pub point_of_impact: Option<[f64; 2]>,
    /// The vehicles with a measured rest pose.
    pub vehicles: Vec<SceneVehicle>,
    /// The surveyed tyre-mark points of those vehicles
    /// (`[[vehicles.marks]]`, `docs/trajectory.md`, "Tyre marks").
    pub marks: Vec<SceneMark>,
    /// Extent and scale.
    pub layout: Layout,
}

/// One surveyed tyre mark drawn in the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneMark {
    /// Vehicle index.
    pub vehicle: usize,
    /// The wheel (`case::WHEEL_NAMES`).
    pub wheel: usize,
    /// Its points (m, ground frame, survey coordinates).
    pub points: Vec<[f64; 2]>,
}

/// The scale bar: a round length (m) about a sixth of the plot's width.
pub fn scale_bar_metres(layout: &Layout) -> f64 {
    let span = layout.x.1 - layout.x.0;
    let target = span / 6.0;
    let e = 10f64.powf(target.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * e)
        .find(|v| *v <= target)
        .unwrap_or(e)
}

/// Grid step (m): a round number giving 5 to 12 lines across.
fn grid_step(span: f64) -> f64 {
    let e = 10f64.powf((span / 10.0).log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * e)
        .find(|v| span / v <= 12.0)
        .unwrap_or(10.0 * e)
}

impl ScenePlan {
    /// The semi-axes (px) of the 95 % ellipse of a measured rest position:
    /// `√k σ` along X and Y, σ the fit's (survey and model in quadrature),
    /// `k` = [`chi2_2dof_95`].
    pub fn ellipse_px(&self, m: &MeasuredRest) -> [f64; 2] {
        let k = chi2_2dof_95().sqrt() * self.layout.pixels_per_metre();
        [k * m.sigma[0], k * m.sigma[1]]
    }

    /// The scale bar's length in metres and in pixels.
    pub fn scale_bar(&self) -> (f64, f64) {
        let m = scale_bar_metres(&self.layout);
        (m, m * self.layout.pixels_per_metre())
    }

    /// Total SVG height (px): plot, axis labels and the legend.
    pub fn height(&self) -> f64 {
        TOP + self.layout.plot_height
            + BOTTOM
            + LEGEND_LINE * (2 + self.vehicles.len() + usize::from(!self.marks.is_empty())) as f64
            + 8.0
    }
}

/// The scene of `case` at the answer `r`; `None` where no vehicle has a
/// measured rest pose (the report then has no scene figure).
pub fn plan(case: &Case, r: &Reconstruction) -> Option<ScenePlan> {
    if r.rest_trajectories.is_empty() {
        return None;
    }
    let vehicles: Vec<SceneVehicle> = r
        .rest_trajectories
        .iter()
        .map(|t| SceneVehicle {
            record: t.clone(),
            outline: Outline::of(case, t.vehicle),
        })
        .collect();
    let marks = vehicles
        .iter()
        .flat_map(|v| {
            let i = v.record.vehicle;
            case.vehicles[i].marks.iter().map(move |m| SceneMark {
                vehicle: i,
                wheel: m.wheel,
                points: m.points.clone(),
            })
        })
        .collect();
    Some(ScenePlan::new(case.scene.point_of_impact, vehicles).with_marks(marks))
}

impl ScenePlan {
    /// The plan of `vehicles` around the point of impact, its extent
    /// holding everything drawn: O, the outlines at separation and at rest,
    /// the paths, the 95 % ellipses and the measured headings.
    pub fn new(point_of_impact: Option<[f64; 2]>, vehicles: Vec<SceneVehicle>) -> Self {
        let mut pts: Vec<[f64; 2]> = point_of_impact.into_iter().collect();
        let k = chi2_2dof_95().sqrt();
        for v in &vehicles {
            let m = &v.record.measured;
            pts.push([m.x - k * m.sigma[0], m.y - k * m.sigma[1]]);
            pts.push([m.x + k * m.sigma[0], m.y + k * m.sigma[1]]);
            if let (Some(o), Some(h)) = (v.outline, m.heading) {
                let len = o.front + o.rear;
                pts.push([m.x + len * h.cos(), m.y + len * h.sin()]);
            }
            if let Some(s) = &v.record.simulated {
                pts.push(s.start);
                if let Some(o) = v.outline {
                    pts.extend(o.corners(s.start[0], s.start[1], s.start_heading));
                }
            }
            if let Some(s) = v.record.drawable() {
                pts.extend(s.path.iter().map(|p| [p.x, p.y]));
                if let Some(o) = v.outline {
                    pts.extend(o.corners(s.rest[0], s.rest[1], s.rest[2]));
                }
            }
        }
        pts.retain(|p| p[0].is_finite() && p[1].is_finite());
        Self {
            point_of_impact,
            vehicles,
            marks: Vec::new(),
            layout: Layout::of(&pts),
        }
    }

    /// The same plan with the surveyed tyre marks drawn, its extent
    /// widened to hold their points.
    pub fn with_marks(self, marks: Vec<SceneMark>) -> Self {
        let mut plan = Self::new(self.point_of_impact, self.vehicles);
        if marks.is_empty() {
            return plan;
        }
        let mut pts: Vec<[f64; 2]> = marks.iter().flat_map(|m| m.points.clone()).collect();
        let lay = plan.layout;
        pts.push([lay.x.0, lay.y.0]);
        pts.push([lay.x.1, lay.y.1]);
        pts.retain(|p| p[0].is_finite() && p[1].is_finite());
        // The plan's own extent already has its margin: widen it only
        // where a mark point lies outside it.
        if marks
            .iter()
            .flat_map(|m| m.points.iter())
            .any(|p| p[0] < lay.x.0 || p[0] > lay.x.1 || p[1] < lay.y.0 || p[1] > lay.y.1)
        {
            plan.layout = Layout::of(&pts);
        }
        plan.marks = marks;
        plan
    }
}

fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// The SVG writer: numbers to 0.01 px.
struct Svg {
    o: String,
}

impl Svg {
    fn points(pts: &[(f64, f64)]) -> String {
        pts.iter()
            .map(|(x, y)| format!("{x:.2},{y:.2}"))
            .collect::<Vec<_>>()
            .join(" ")
    }

    fn line(&mut self, a: (f64, f64), b: (f64, f64), colour: &str, width: f64, extra: &str) {
        let _ = writeln!(
            self.o,
            "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"{colour}\" stroke-width=\"{width}\"{extra}/>",
            a.0, a.1, b.0, b.1
        );
    }

    fn text(&mut self, at: (f64, f64), size: f64, anchor: &str, colour: &str, s: &str) {
        let _ = writeln!(
            self.o,
            "<text x=\"{:.2}\" y=\"{:.2}\" font-family=\"sans-serif\" font-size=\"{size}\" text-anchor=\"{anchor}\" dominant-baseline=\"middle\" fill=\"{colour}\">{}</text>",
            at.0,
            at.1,
            escape(s)
        );
    }

    /// An arrow from `a` to `b` (px) with a filled head of fixed size.
    fn arrow(&mut self, a: (f64, f64), b: (f64, f64), colour: &str, width: f64, class: &str) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = dx.hypot(dy);
        if len < 1.0 {
            return;
        }
        let (ux, uy) = (dx / len, dy / len);
        let head = 10f64.min(0.6 * len);
        let base = (b.0 - ux * head, b.1 - uy * head);
        let _ = writeln!(self.o, "<g class=\"{class}\">");
        self.line(a, base, colour, width, "");
        let _ = writeln!(
            self.o,
            "<polygon points=\"{}\" fill=\"{colour}\"/>",
            Self::points(&[
                b,
                (base.0 - uy * 4.5, base.1 + ux * 4.5),
                (base.0 + uy * 4.5, base.1 - ux * 4.5)
            ])
        );
        self.o.push_str("</g>\n");
    }
}

/// Draws an outline (corners in px) with a heavy front edge.
fn outline_px(
    svg: &mut Svg,
    c: &[(f64, f64)],
    colour: &str,
    fill: &str,
    dashed: bool,
    class: &str,
) {
    let dash = if dashed {
        " stroke-dasharray=\"7 4\""
    } else {
        ""
    };
    let _ = writeln!(
        svg.o,
        "<polygon class=\"{class}\" points=\"{}\" fill=\"{fill}\" fill-opacity=\"0.75\" stroke=\"{colour}\" stroke-width=\"2\"{dash}/>",
        Svg::points(c)
    );
    svg.line(c[3], c[0], colour, 4.0, "");
}

/// The figure as an inline SVG element.
pub fn svg(plan: &ScenePlan) -> String {
    let lay = &plan.layout;
    let ppm = lay.pixels_per_metre();
    let height = plan.height();
    let mut s = Svg { o: String::new() };
    let labels: Vec<&str> = plan
        .vehicles
        .iter()
        .map(|v| v.record.label.as_str())
        .collect();
    let title = format!(
        "Scene from impact to rest: simulated paths of {} with the measured rest poses",
        labels.join(" and ")
    );
    let _ = writeln!(
        s.o,
        "<svg class=\"scene\" role=\"img\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{height:.0}\" viewBox=\"0 0 {WIDTH} {height:.0}\" data-pixels-per-metre=\"{ppm}\"><title>{}</title>",
        escape(&title)
    );
    let _ = writeln!(
        s.o,
        "<rect x=\"0\" y=\"0\" width=\"{WIDTH}\" height=\"{height:.0}\" fill=\"#ffffff\"/>"
    );
    let (px0, py0) = lay.to_px(lay.x.0, lay.y.1);
    let (px1, py1) = lay.to_px(lay.x.1, lay.y.0);
    let _ = writeln!(
        s.o,
        "<clipPath id=\"scene-plot\"><rect x=\"{px0:.2}\" y=\"{py0:.2}\" width=\"{:.2}\" height=\"{:.2}\"/></clipPath>",
        px1 - px0,
        py1 - py0
    );

    // Grid and tick labels (m).
    let step = grid_step((lay.x.1 - lay.x.0).max(lay.y.1 - lay.y.0));
    let grid = hex(GRID);
    let ink = hex(INK);
    let mut gx = (lay.x.0 / step).ceil() * step;
    while gx <= lay.x.1 {
        let (x, _) = lay.to_px(gx, 0.0);
        s.line((x, py0), (x, py1), &grid, 1.0, "");
        s.text((x, py1 + 14.0), 13.0, "middle", &ink, &round(gx));
        gx += step;
    }
    let mut gy = (lay.y.0 / step).ceil() * step;
    while gy <= lay.y.1 {
        let (_, y) = lay.to_px(0.0, gy);
        s.line((px0, y), (px1, y), &grid, 1.0, "");
        s.text((px0 - 6.0, y), 13.0, "end", &ink, &round(gy));
        gy += step;
    }
    let _ = writeln!(
        s.o,
        "<rect x=\"{px0:.2}\" y=\"{py0:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1\"/>",
        px1 - px0,
        py1 - py0,
        hex(GUIDE)
    );
    s.text(
        (0.5 * (px0 + px1), py1 + 32.0),
        14.0,
        "middle",
        &ink,
        "ground X (m)",
    );
    let _ = writeln!(
        s.o,
        "<text x=\"16\" y=\"{:.2}\" font-family=\"sans-serif\" font-size=\"14\" text-anchor=\"middle\" dominant-baseline=\"middle\" fill=\"{ink}\" transform=\"rotate(-90 16 {:.2})\">ground Y (m)</text>",
        0.5 * (py0 + py1),
        0.5 * (py0 + py1)
    );

    s.o.push_str("<g clip-path=\"url(#scene-plot)\">\n");
    // Measured rest poses: ellipse, CG cross, heading arrow (under the paths).
    for v in &plan.vehicles {
        let (colour, _) = figure::vehicle_colours(v.record.vehicle);
        let c = hex(colour);
        let m = &v.record.measured;
        let (cx, cy) = lay.to_px(m.x, m.y);
        let [rx, ry] = plan.ellipse_px(m);
        let _ = writeln!(
            s.o,
            "<ellipse class=\"rest-ellipse\" data-vehicle=\"{}\" cx=\"{cx:.2}\" cy=\"{cy:.2}\" rx=\"{rx:.3}\" ry=\"{ry:.3}\" fill=\"{c}\" fill-opacity=\"0.08\" stroke=\"{c}\" stroke-width=\"1.5\" stroke-dasharray=\"5 3\"/>",
            v.record.vehicle + 1
        );
        s.line((cx - 6.0, cy - 6.0), (cx + 6.0, cy + 6.0), &c, 2.0, "");
        s.line((cx - 6.0, cy + 6.0), (cx + 6.0, cy - 6.0), &c, 2.0, "");
        if let Some(h) = m.heading {
            let len = v.outline.map_or(2.0, |o| o.front + o.rear).max(20.0 / ppm);
            let tip = lay.to_px(m.x + len * h.cos(), m.y + len * h.sin());
            s.arrow((cx, cy), tip, &c, 2.0, "rest-heading");
        }
    }
    // Outlines at separation (dashed), paths, outlines at the simulated rest.
    for v in &plan.vehicles {
        let (colour, fill) = figure::vehicle_colours(v.record.vehicle);
        let (c, f) = (hex(colour), hex(fill));
        let n = v.record.vehicle + 1;
        let Some(sim) = &v.record.simulated else {
            continue;
        };
        if let Some(o) = v.outline {
            let corners = o
                .corners(sim.start[0], sim.start[1], sim.start_heading)
                .map(|p| lay.to_px(p[0], p[1]));
            outline_px(&mut s, &corners, &c, "#ffffff", true, "outline-start");
        }
        let start = lay.to_px(sim.start[0], sim.start[1]);
        let _ = writeln!(
            s.o,
            "<circle class=\"cg-start\" data-vehicle=\"{n}\" cx=\"{:.2}\" cy=\"{:.2}\" r=\"3.5\" fill=\"{c}\"/>",
            start.0, start.1
        );
        let Some(sim) = v.record.drawable() else {
            continue;
        };
        let pts: Vec<(f64, f64)> = sim.path.iter().map(|p| lay.to_px(p.x, p.y)).collect();
        let _ = writeln!(
            s.o,
            "<polyline class=\"sim-path\" data-vehicle=\"{n}\" points=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"2.5\" stroke-linejoin=\"round\"/>",
            Svg::points(&pts)
        );
        // A dot each whole second along the path.
        for p in sim
            .path
            .iter()
            .filter(|p| p.t > 0.0 && (p.t - p.t.round()).abs() < 1e-6 && p.t < sim.time - 1e-9)
        {
            let (x, y) = lay.to_px(p.x, p.y);
            let _ = writeln!(
                s.o,
                "<circle class=\"second\" cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"3\" fill=\"#ffffff\" stroke=\"{c}\" stroke-width=\"1.5\"/>"
            );
        }
        if let Some(o) = v.outline {
            let corners = o
                .corners(sim.rest[0], sim.rest[1], sim.rest[2])
                .map(|p| lay.to_px(p[0], p[1]));
            outline_px(&mut s, &corners, &c, &f, false, "outline-rest");
        }
        let rest = lay.to_px(sim.rest[0], sim.rest[1]);
        let _ = writeln!(
            s.o,
            "<circle class=\"cg-rest\" data-vehicle=\"{n}\" cx=\"{:.2}\" cy=\"{:.2}\" r=\"3.5\" fill=\"{c}\"/>",
            rest.0, rest.1
        );
    }
    // Surveyed tyre-mark points: a small open square each, in the
    // vehicle's colour, beside the simulated CG paths.
    for m in &plan.marks {
        let (colour, _) = figure::vehicle_colours(m.vehicle);
        let c = hex(colour);
        for p in &m.points {
            let (x, y) = lay.to_px(p[0], p[1]);
            let _ = writeln!(
                s.o,
                "<rect class=\"mark-point\" data-vehicle=\"{}\" data-wheel=\"{}\" x=\"{:.2}\" y=\"{:.2}\" width=\"5\" height=\"5\" fill=\"#ffffff\" stroke=\"{c}\" stroke-width=\"1.2\"/>",
                m.vehicle + 1,
                crate::case::WHEEL_NAMES[m.wheel],
                x - 2.5,
                y - 2.5
            );
        }
    }
    // Vehicle numbers beside the measured rest, and O.
    for v in &plan.vehicles {
        let (colour, _) = figure::vehicle_colours(v.record.vehicle);
        let m = &v.record.measured;
        let [rx, _] = plan.ellipse_px(m);
        let (cx, cy) = lay.to_px(m.x, m.y);
        let at = (cx + rx.max(10.0) + 14.0, cy);
        let _ = writeln!(
            s.o,
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"11\" fill=\"#ffffff\" stroke=\"{}\" stroke-width=\"2\"/>",
            at.0,
            at.1,
            hex(colour)
        );
        s.text(
            at,
            14.0,
            "middle",
            &hex(colour),
            &format!("{}", v.record.vehicle + 1),
        );
    }
    if let Some(o) = plan.point_of_impact {
        let (x, y) = lay.to_px(o[0], o[1]);
        let _ = writeln!(
            s.o,
            "<circle class=\"point-of-impact\" cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"5\" fill=\"{ink}\"/>"
        );
        let _ = writeln!(
            s.o,
            "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"16\" height=\"18\" fill=\"#ffffff\" fill-opacity=\"0.88\"/>",
            x - 24.0,
            y + 3.0
        );
        s.text((x - 16.0, y + 12.0), 15.0, "middle", &ink, "O");
    }
    s.o.push_str("</g>\n");

    // Axes key (top left) and scale bar (bottom left), on white.
    let key = (px0 + 16.0, py0 + 52.0);
    let _ = writeln!(
        s.o,
        "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"150\" height=\"58\" fill=\"#ffffff\" fill-opacity=\"0.88\"/>",
        px0 + 4.0,
        py0 + 4.0
    );
    let guide = hex(GUIDE);
    s.arrow(key, (key.0 + 36.0, key.1), &guide, 2.0, "axis-x");
    s.arrow(key, (key.0, key.1 - 36.0), &guide, 2.0, "axis-y");
    s.text((key.0 + 42.0, key.1), 14.0, "start", &guide, "X");
    s.text(
        (key.0 + 10.0, key.1 - 34.0),
        14.0,
        "start",
        &guide,
        "Y (ground frame)",
    );
    let (bar_m, bar_px) = plan.scale_bar();
    let bar = (px0 + 18.0, py1 - 18.0);
    let _ = writeln!(
        s.o,
        "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"34\" fill=\"#ffffff\" fill-opacity=\"0.88\"/>",
        bar.0 - 8.0,
        bar.1 - 26.0,
        bar_px + 16.0
    );
    let _ = writeln!(
        s.o,
        "<rect class=\"scale-bar\" data-metres=\"{bar_m}\" x=\"{:.2}\" y=\"{:.2}\" width=\"{bar_px:.3}\" height=\"5\" fill=\"{ink}\"/>",
        bar.0, bar.1
    );
    s.text(
        (bar.0 + 0.5 * bar_px, bar.1 - 11.0),
        13.0,
        "middle",
        &ink,
        &format!("{} m", round(bar_m)),
    );

    // Legend, under the plot.
    let mut y = py1 + BOTTOM + 10.0;
    let x = LEFT;
    let x2 = WIDTH / 2.0 + 10.0;
    s.line((x, y), (x + 34.0, y), &ink, 2.5, "");
    s.text(
        (x + 42.0, y),
        13.0,
        "start",
        &ink,
        "simulated CG path, separation to rest (○ every 1 s)",
    );
    let _ = writeln!(
        s.o,
        "<ellipse cx=\"{:.2}\" cy=\"{y:.2}\" rx=\"17\" ry=\"7\" fill=\"none\" stroke=\"{ink}\" stroke-width=\"1.5\" stroke-dasharray=\"5 3\"/>",
        x2 + 17.0
    );
    s.text(
        (x2 + 42.0, y),
        13.0,
        "start",
        &ink,
        "measured rest CG ×, 95 % ellipse, → heading",
    );
    y += LEGEND_LINE;
    s.text(
        (x, y),
        13.0,
        "start",
        &ink,
        "dashed outline: at separation; filled outline: simulated rest pose; heavy edge: front; ● O: point of impact",
    );
    if !plan.marks.is_empty() {
        y += LEGEND_LINE;
        let _ = writeln!(
            s.o,
            "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"5\" height=\"5\" fill=\"#ffffff\" stroke=\"{ink}\" stroke-width=\"1.2\"/>",
            x + 14.5,
            y - 2.5
        );
        let wheels: Vec<String> = plan
            .marks
            .iter()
            .map(|m| format!("{} {}", m.vehicle + 1, crate::case::WHEEL_NAMES[m.wheel]))
            .collect();
        s.text(
            (x + 42.0, y),
            13.0,
            "start",
            &ink,
            &format!("surveyed tyre-mark points ({})", wheels.join(", ")),
        );
    }
    for v in &plan.vehicles {
        y += LEGEND_LINE;
        let (colour, fill) = figure::vehicle_colours(v.record.vehicle);
        let _ = writeln!(
            s.o,
            "<rect x=\"{x:.2}\" y=\"{:.2}\" width=\"34\" height=\"14\" fill=\"{}\" stroke=\"{}\" stroke-width=\"2\"/>",
            y - 7.0,
            hex(fill),
            hex(colour)
        );
        s.text(
            (x + 17.0, y),
            13.0,
            "middle",
            &hex(colour),
            &format!("{}", v.record.vehicle + 1),
        );
        s.text((x + 42.0, y), 13.0, "start", &ink, &legend_line(v));
    }
    s.o.push_str("</svg>");
    s.o
}

/// A number for a tick or the scale bar: no trailing zeros, no "-0".
fn round(x: f64) -> String {
    let r = (x * 1e6).round() / 1e6;
    let r = if r == 0.0 { 0.0 } else { r };
    format!("{r}")
}

/// Vehicle `v`'s legend line: outline and the residual of its rest pose.
fn legend_line(v: &SceneVehicle) -> String {
    let outline = match v.outline {
        Some(o) if o.body => format!(
            "outline {:.2} m × {:.2} m",
            o.front + o.rear,
            2.0 * o.half_width
        ),
        Some(o) => format!(
            "wheelbase × track {:.2} m × {:.2} m (no length/width)",
            o.front + o.rear,
            2.0 * o.half_width
        ),
        None => "no outline".to_string(),
    };
    let rest = match (&v.record.drawable(), &v.record.note) {
        (Some(s), _) => format!(
            "rest {:.2} m{} from the measured, {:.1} s after separation",
            s.position_residual,
            s.heading_residual.map_or(String::new(), |h| format!(
                " and {:+.1}°",
                crate::units::deg(h)
            )),
            s.time
        ),
        (None, Some(_)) => "NO PATH DRAWN (the caption says why)".to_string(),
        (None, None) => "no path".to_string(),
    };
    format!("{}: {outline}; {rest}", v.record.label)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimation::rest_path::{PathPoint, SimulatedRest};

    /// A straight slide along +X from (2, 1) to (12, 1), heading 0 → 0.3 rad,
    /// measured at (11, 2) with survey σ 0.05 m, model σ 0.5 m.
    fn record(stopped: bool) -> RestTrajectory {
        let path: Vec<PathPoint> = (0..=20)
            .map(|k| PathPoint {
                t: 0.1 * k as f64,
                x: 2.0 + 0.5 * k as f64,
                y: 1.0,
                heading: 0.015 * k as f64,
            })
            .collect();
        RestTrajectory {
            vehicle: 0,
            label: "car".into(),
            measured: MeasuredRest {
                x: 11.0,
                y: 2.0,
                sigma_survey: [0.05, 0.05],
                sigma_model: 0.5,
                sigma: [0.05f64.hypot(0.5), 0.05f64.hypot(0.5)],
                heading: Some(0.25),
                heading_sigma_survey: Some(0.01),
                heading_sigma_model: 0.087,
                heading_sigma: Some(0.01f64.hypot(0.087)),
            },
            simulated: Some(SimulatedRest {
                start: [2.0, 1.0],
                start_heading: 0.0,
                velocity: [10.0, 0.0],
                yaw_rate: 0.3,
                road_friction: 0.8,
                path,
                rest: [12.0, 1.0, 0.3],
                time: 2.0,
                stopped,
                position_residual: 2f64.sqrt(),
                heading_residual: Some(0.05),
            }),
            note: (!stopped).then(|| "not stopped".into()),
        }
    }

    fn plan_of(r: RestTrajectory) -> ScenePlan {
        let o = Outline {
            front: 1.2,
            rear: 1.5,
            half_width: 0.75,
            body: false,
        };
        let v = SceneVehicle {
            record: r,
            outline: Some(o),
        };
        ScenePlan::new(Some([0.0, 0.0]), vec![v])
    }

    /// The `points` of the polyline of class `class`.
    fn polyline(svg: &str, class: &str) -> Option<Vec<(f64, f64)>> {
        let at = svg.find(&format!("<polyline class=\"{class}\""))?;
        let tag = &svg[at..at + svg[at..].find("/>")?];
        let p = tag.find("points=\"")? + 8;
        let list = &tag[p..p + tag[p..].find('"')?];
        Some(
            list.split(' ')
                .map(|xy| {
                    let (x, y) = xy.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect(),
        )
    }

    fn attr(tag: &str, name: &str) -> f64 {
        let p = tag.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        tag[p..p + tag[p..].find('"').unwrap()].parse().unwrap()
    }

    fn tag<'a>(svg: &'a str, start: &str) -> &'a str {
        let at = svg.find(start).unwrap();
        &svg[at..at + svg[at..].find("/>").unwrap()]
    }

    #[test]
    fn the_95_percent_constant_of_two_degrees_of_freedom() {
        // χ²₂ tables give 5.991 at 0.95 (the CDF is 1 − e^(−k/2)).
        assert!((chi2_2dof_95() - 5.991).abs() < 5e-4);
        assert!((1.0 - (-chi2_2dof_95() / 2.0).exp() - 0.95).abs() < 1e-12);
    }

    #[test]
    fn the_ellipse_has_semi_axes_of_the_quadrature_sigma() {
        let plan = plan_of(record(true));
        let ppm = plan.layout.pixels_per_metre();
        // Hand value: √5.991 · √(0.05² + 0.5²) = 2.44765 · 0.502494 = 1.22993 m.
        let svg = svg(&plan);
        let e = tag(&svg, "<ellipse class=\"rest-ellipse\"");
        for key in ["rx", "ry"] {
            let px = attr(e, key);
            assert!(
                (px / ppm - 1.22993).abs() < 1e-3,
                "{key} {px} px at {ppm} px/m"
            );
        }
        // Centred on the measured CG.
        let (cx, cy) = plan.layout.to_px(11.0, 2.0);
        assert!((attr(e, "cx") - cx).abs() < 0.006 && (attr(e, "cy") - cy).abs() < 0.006);
    }

    #[test]
    fn the_path_runs_from_the_start_to_the_simulated_rest() {
        let plan = plan_of(record(true));
        let svg = svg(&plan);
        let p = polyline(&svg, "sim-path").expect("a path");
        assert_eq!(p.len(), 21);
        let a = plan.layout.to_px(2.0, 1.0);
        let b = plan.layout.to_px(12.0, 1.0);
        let near =
            |u: (f64, f64), v: (f64, f64)| (u.0 - v.0).abs() < 0.006 && (u.1 - v.1).abs() < 0.006;
        assert!(near(p[0], a), "{:?} {a:?}", p[0]);
        assert!(near(p[20], b), "{:?} {b:?}", p[20]);
        // Y up: the rest lies right of the start at the same height, and
        // the measured rest (y = 2) above it on screen (smaller pixel y).
        assert!(p[20].0 > p[0].0 && (p[20].1 - p[0].1).abs() < 0.006);
        assert!(plan.layout.to_px(11.0, 2.0).1 < b.1);
        // 10 m between them on one scale.
        let ppm = plan.layout.pixels_per_metre();
        assert!(((p[20].0 - p[0].0) / ppm - 10.0).abs() < 1e-3);
    }

    #[test]
    fn a_trajectory_that_did_not_stop_is_not_drawn() {
        let plan = plan_of(record(false));
        let svg = svg(&plan);
        assert!(polyline(&svg, "sim-path").is_none());
        assert!(!svg.contains("outline-rest"));
        // The measurement and the start are still drawn.
        assert!(svg.contains("rest-ellipse") && svg.contains("outline-start"));
        assert!(svg.contains("NO PATH DRAWN"));
    }

    #[test]
    fn the_scale_bar_is_metres_times_pixels_per_metre() {
        let plan = plan_of(record(true));
        let svg = svg(&plan);
        let bar = tag(&svg, "<rect class=\"scale-bar\"");
        let (m, px) = plan.scale_bar();
        // Span about 14.4 m: a sixth is 2.4 m, so the bar is 2 m.
        assert_eq!(m, 2.0);
        assert_eq!(attr(bar, "data-metres"), m);
        let ppm = (WIDTH - LEFT - RIGHT) / (plan.layout.x.1 - plan.layout.x.0);
        assert!((attr(bar, "width") - m * ppm).abs() < 1e-3);
        assert!((px - m * ppm).abs() < 1e-9);
        // One scale across and up.
        let up = plan.layout.plot_height / (plan.layout.y.1 - plan.layout.y.0);
        assert!((up - ppm).abs() < 1e-9 * ppm);
    }

    #[test]
    fn everything_drawn_lies_inside_the_plot() {
        let plan = plan_of(record(true));
        let lay = &plan.layout;
        let m = &plan.vehicles[0].record.measured;
        let k = chi2_2dof_95().sqrt();
        for (x, y) in [
            (m.x - k * m.sigma[0], m.y - k * m.sigma[1]),
            (m.x + k * m.sigma[0], m.y + k * m.sigma[1]),
            (2.0, 1.0),
            (12.0, 1.0),
        ] {
            assert!(x > lay.x.0 && x < lay.x.1 && y > lay.y.0 && y < lay.y.1);
        }
    }

    /// Surveyed mark points: one open square each, at its pixel, inside
    /// the widened extent (one point far beyond the path), and a legend
    /// line naming the wheel.
    #[test]
    fn mark_points_are_drawn_inside_the_plot_with_a_legend() {
        let points = vec![[3.0, 1.5], [4.0, 1.6], [30.0, -12.0]];
        let plan = plan_of(record(true)).with_marks(vec![SceneMark {
            vehicle: 0,
            wheel: 1,
            points: points.clone(),
        }]);
        let lay = plan.layout;
        for p in &points {
            assert!(p[0] > lay.x.0 && p[0] < lay.x.1 && p[1] > lay.y.0 && p[1] < lay.y.1);
        }
        let svg = svg(&plan);
        assert_eq!(svg.matches("class=\"mark-point\"").count(), 3);
        let t = tag(&svg, "<rect class=\"mark-point\"");
        let (x, y) = lay.to_px(points[0][0], points[0][1]);
        assert!((attr(t, "x") + 2.5 - x).abs() < 0.01 && (attr(t, "y") + 2.5 - y).abs() < 0.01);
        assert!(svg.contains("surveyed tyre-mark points (1 front-right)"));
        assert_eq!(plan_of(record(true)).with_marks(Vec::new()).marks.len(), 0);
    }
}
