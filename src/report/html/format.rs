//! Number and interval formatting shared by the report's sections.

use crate::estimation::problem::Observable;
use crate::estimation::result::{Estimate, Interval as Ci};
use crate::report::profile::{End, Interval};
use crate::units::{self, kmh};

/// `x` to `prec` decimals, without the sign of a value that rounds to zero.
pub(super) fn num(x: f64, prec: usize) -> String {
    let s = format!("{x:.prec$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// `x` with an explicit sign (none for a value that rounds to zero).
pub(super) fn signed(x: f64, prec: usize) -> String {
    let s = num(x, prec);
    if s.starts_with('-') || s.chars().all(|c| c == '0' || c == '.') {
        s
    } else {
        format!("+{s}")
    }
}

pub(super) fn pm(value: f64, sigma: Option<f64>, prec: usize) -> String {
    match sigma {
        Some(s) if s.is_finite() => format!("{value:.prec$} ± {s:.prec$}"),
        _ => format!("{value:.prec$}"),
    }
}

pub(super) fn deg(rad: f64) -> f64 {
    units::normalize_deg(units::deg(rad))
}

pub(super) fn origin(e: &Estimate) -> &'static str {
    match (e.estimated, e.at_bound) {
        (false, _) => "given",
        (true, true) => "AT BOUND",
        (true, false) => "reconstructed",
    }
}

pub(super) fn sigma_cell(s: Option<f64>, scale: f64, prec: usize) -> String {
    match s {
        Some(s) if s.is_finite() => format!("{:.prec$}", s * scale),
        _ => "–".into(),
    }
}

/// A 95 % interval in words, `scale`d from SI (degrees shifted with the
/// estimate's normalisation), with km/h for a speed.
pub(super) fn ci_text(
    i: &Ci,
    e: &Estimate,
    scale: f64,
    prec: usize,
    heading: bool,
    speed: bool,
) -> String {
    let shift = if heading {
        deg(e.value) - units::deg(e.value)
    } else {
        0.0
    };
    let (lo, hi) = (i.lo * scale + shift, i.hi * scale + shift);
    let bound = |open: bool| if open { " (bound)" } else { "" };
    let body = if i.through_infinity {
        // The interval runs from `lo` up through ∞ to `hi`.
        format!("≤ {hi:.prec$} or ≥ {lo:.prec$} (through ±∞, a central impact)")
    } else {
        format!(
            "[{lo:.prec$}{}, {hi:.prec$}{}]",
            bound(i.open.0),
            bound(i.open.1)
        )
    };
    let kmh_part = if speed && !i.through_infinity {
        format!(" = [{:.1}, {:.1}] km/h", kmh(i.lo), kmh(i.hi))
    } else {
        String::new()
    };
    format!("95 % {}: {body}{kmh_part}", i.method.name())
}

/// Every 95 % interval of an estimate, as [`ci_text`].
pub(super) fn ci_list(
    e: &Estimate,
    scale: f64,
    prec: usize,
    heading: bool,
    speed: bool,
) -> Vec<String> {
    e.intervals
        .iter()
        .map(|i| ci_text(i, e, scale, prec, heading, speed))
        .collect()
}

/// Whether a measurement is a speed or velocity (shown in km/h too).
pub(super) fn is_velocity(o: &Observable) -> bool {
    matches!(
        o,
        Observable::Velocity { .. }
            | Observable::DeltaV { .. }
            | Observable::HorizontalSpeed { .. }
    ) || matches!(o, Observable::Prior(k) if k.display_unit().1 == "m/s")
}

pub(super) fn interval_text(i: &Interval) -> String {
    let end = |e: End| match e {
        End::At(x) => format!("{x:.3}"),
        End::BeyondGrid => "beyond the grid".into(),
        End::Excluded => "an excluded point".into(),
    };
    format!("[{}, {}]", end(i.lower), end(i.upper))
}
