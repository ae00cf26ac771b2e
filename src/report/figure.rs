//! What every figure of the HTML report shares: an SVG drawn by plotters into
//! a `String`, made to scale with the page, and the report's colours.

use plotters::coord::Shift;
use plotters::prelude::*;

/// A figure that could not be drawn (the report says so in its place).
#[derive(Debug, thiserror::Error)]
#[error("the figure could not be drawn: {0}")]
pub struct FigureError(pub String);

/// Turns any drawing error into a [`FigureError`].
pub fn fail(e: impl std::fmt::Display) -> FigureError {
    FigureError(e.to_string())
}

/// A drawing area of the SVG backend.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Vehicle 1's colour (blue) and its light fill.
pub const VEHICLE1: RGBColor = RGBColor(0x1f, 0x5f, 0xa8);
/// Vehicle 1's outline fill.
pub const VEHICLE1_FILL: RGBColor = RGBColor(0xdb, 0xe7, 0xf5);
/// Vehicle 2's colour (orange; lighter than blue in grey print).
pub const VEHICLE2: RGBColor = RGBColor(0xc8, 0x6a, 0x10);
/// Vehicle 2's outline fill.
pub const VEHICLE2_FILL: RGBColor = RGBColor(0xfb, 0xe6, 0xd0);
/// The impulse.
pub const IMPULSE: RGBColor = RGBColor(0x5a, 0x10, 0x10);
/// Guides: axes, lines of action, levels.
pub const GUIDE: RGBColor = RGBColor(0x80, 0x80, 0x80);
/// Grid lines.
pub const GRID: RGBColor = RGBColor(0xe4, 0xe4, 0xe4);
/// A value that needs the reader's attention.
pub const WARN: RGBColor = RGBColor(0xc0, 0x39, 0x2b);
/// Text.
pub const INK: RGBColor = RGBColor(0x20, 0x20, 0x20);

/// The colour and light fill of vehicle `i` (0 or 1).
pub fn vehicle_colours(i: usize) -> (RGBColor, RGBColor) {
    if i == 0 {
        (VEHICLE1, VEHICLE1_FILL)
    } else {
        (VEHICLE2, VEHICLE2_FILL)
    }
}

/// The report's font at `size` (plotters' units; the SVG gets `size / 1.24` px).
pub fn font(size: f64) -> TextStyle<'static> {
    ("sans-serif", size).into_font().color(&INK)
}

/// Draws a `width × height` SVG with `draw` and returns it, ready to inline in
/// HTML: with `role="img"`, a `<title>` and a class, scaling down to the page
/// width (the report's CSS sets `max-width: 100%; height: auto`).
pub fn svg(
    width: u32,
    height: u32,
    title: &str,
    class: &str,
    draw: impl FnOnce(&Area<'_>) -> Result<(), FigureError>,
) -> Result<String, FigureError> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(fail)?;
        draw(&root)?;
        root.present().map_err(fail)?;
    }
    let Some(rest) = buf.strip_prefix("<svg ") else {
        return Err(FigureError("the SVG backend wrote no <svg> element".into()));
    };
    let Some(end) = rest.find('>') else {
        return Err(FigureError(
            "the SVG backend wrote an unclosed <svg> tag".into(),
        ));
    };
    Ok(format!(
        "<svg class=\"{class}\" role=\"img\" {}><title>{}</title>{}",
        &rest[..end],
        super::markup::escape(title),
        &rest[end + 1..]
    ))
}
