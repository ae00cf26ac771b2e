//! Units written in case files: a physical number may be a bare number in
//! the case unit of its key (m/s, kg, kg·m², m, degrees, rad/s, N·s, J) or a
//! string `"<number> <unit>"` with a unit of the key's kind
//! (`docs/case-format.md`, "Units"). This module holds the table of units
//! per kind and the parser; the factors are exact, from NIST SP 811
//! (`crate::units`).

use std::f64::consts::PI;

use crate::units::{FOOT, FOOT_POUND_FORCE, INCH, MPH, POUND, POUND_FORCE, SLUG};

/// The kind of a physical number read from a case file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Speed,
    Length,
    Mass,
    Inertia,
    Angle,
    Rate,
    Impulse,
    Energy,
}

/// One accepted unit: how it is shown, the spellings accepted (normalised:
/// lower case, `·`, `*` and `-` read as a space, `²` as `^2`), and its
/// value in the kind's case unit.
struct Unit {
    shown: &'static str,
    names: &'static [&'static str],
    factor: f64,
}

const fn unit(shown: &'static str, names: &'static [&'static str], factor: f64) -> Unit {
    Unit {
        shown,
        names,
        factor,
    }
}

const KINDS: [Kind; 8] = [
    Kind::Speed,
    Kind::Length,
    Kind::Mass,
    Kind::Inertia,
    Kind::Angle,
    Kind::Rate,
    Kind::Impulse,
    Kind::Energy,
];

// Each factor is the unit in the kind's case unit (NIST SP 811, B.8/B.9; see
// crate::units). Inertia: slug·ft² = lbf·s²·ft = 1.355 818 kg·m²,
// lbm·ft² = 0.453 592 37 × 0.3048² kg·m², in·lbf·s² = 0.0254 × 4.448 222 kg·m².
const SPEED: &[Unit] = &[
    unit("m/s", &["m/s"], 1.0),
    unit("km/h", &["km/h", "kph"], 1.0 / 3.6),
    unit("mph", &["mph", "mi/h"], MPH),
    unit("ft/s", &["ft/s", "fps", "ft/sec"], FOOT),
];
const LENGTH: &[Unit] = &[
    unit("m", &["m"], 1.0),
    unit("cm", &["cm"], 0.01),
    unit("mm", &["mm"], 0.001),
    unit("ft", &["ft", "feet", "foot"], FOOT),
    unit("in", &["in", "inch", "inches"], INCH),
];
const MASS: &[Unit] = &[
    unit("kg", &["kg"], 1.0),
    unit("lb", &["lb", "lbm", "lbs"], POUND),
    unit("slug", &["slug", "slugs"], SLUG),
];
const INERTIA: &[Unit] = &[
    unit("kg m^2", &["kg m^2"], 1.0),
    unit(
        "slug ft^2",
        &["slug ft^2", "lbf ft s^2", "ft lbf s^2", "lbf s^2 ft"],
        SLUG * FOOT * FOOT,
    ),
    unit("lb ft^2", &["lb ft^2", "lbm ft^2"], POUND * FOOT * FOOT),
    unit(
        "in lbf s^2",
        &["in lbf s^2", "lbf in s^2", "lbf s^2 in"],
        INCH * POUND_FORCE,
    ),
];
const ANGLE: &[Unit] = &[
    unit("deg", &["deg", "degree", "degrees", "°"], 1.0),
    unit("rad", &["rad", "radian", "radians"], 180.0 / PI),
];
const RATE: &[Unit] = &[
    unit("rad/s", &["rad/s"], 1.0),
    unit("deg/s", &["deg/s", "°/s"], PI / 180.0),
    unit("rpm", &["rpm", "rev/min"], 2.0 * PI / 60.0),
];
const IMPULSE: &[Unit] = &[
    unit("N s", &["n s"], 1.0),
    unit("kN s", &["kn s"], 1000.0),
    unit("lbf s", &["lbf s"], POUND_FORCE),
];
const ENERGY: &[Unit] = &[
    unit("J", &["j", "n m"], 1.0),
    unit("kJ", &["kj"], 1000.0),
    unit("ft lbf", &["ft lbf", "lbf ft"], FOOT_POUND_FORCE),
];

impl Kind {
    /// The kind whose case unit (the unit of a bare number, as the readers
    /// of `validate` name it) is `unit`; `None` for a dimensionless key.
    pub(crate) fn of_case_unit(unit: &str) -> Option<Kind> {
        KINDS.into_iter().find(|k| k.case_unit() == unit)
    }

    /// The unit of a bare number of this kind, as the readers name it.
    pub(crate) fn case_unit(self) -> &'static str {
        match self {
            Kind::Speed => "m/s",
            Kind::Length => "m",
            Kind::Mass => "kg",
            Kind::Inertia => "kg·m²",
            Kind::Angle => "degrees",
            Kind::Rate => "rad/s",
            Kind::Impulse => "N·s",
            Kind::Energy => "J",
        }
    }

    /// The kind's name in messages.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Kind::Speed => "speed",
            Kind::Length => "length",
            Kind::Mass => "mass",
            Kind::Inertia => "moment of inertia",
            Kind::Angle => "angle",
            Kind::Rate => "angular rate",
            Kind::Impulse => "impulse",
            Kind::Energy => "energy",
        }
    }

    fn units(self) -> &'static [Unit] {
        match self {
            Kind::Speed => SPEED,
            Kind::Length => LENGTH,
            Kind::Mass => MASS,
            Kind::Inertia => INERTIA,
            Kind::Angle => ANGLE,
            Kind::Rate => RATE,
            Kind::Impulse => IMPULSE,
            Kind::Energy => ENERGY,
        }
    }

    /// The accepted units as listed in messages: `m/s, km/h, mph, ft/s`.
    pub(crate) fn accepted(self) -> String {
        let names: Vec<&str> = self.units().iter().map(|u| u.shown).collect();
        names.join(", ")
    }
}

/// A unit spelling normalised for lookup.
fn normalise(unit: &str) -> String {
    let s = unit
        .to_lowercase()
        .replace(['·', '⋅', '*', '-'], " ")
        .replace('²', "^2");
    let words: Vec<&str> = s
        .split_whitespace()
        .map(|w| if w == "sec" { "s" } else { w })
        .collect();
    words.join(" ")
}

/// `s`, `"<number> <unit>"`, as a value in `kind`'s case unit, with the
/// unit's factor (for a σ in the same unit); or what is wrong with it, as
/// the rest of a sentence "found …" (the accepted units listed).
pub(crate) fn parse(s: &str, kind: Kind) -> Result<(f64, f64), String> {
    let accepted = || format!("accepted units of {}: {}", kind.name(), kind.accepted());
    let t = s.trim();
    let (number, unit) = match t.split_once(char::is_whitespace) {
        Some((n, u)) => (n, u.trim()),
        None => {
            return Err(format!(
                "found the string {t:?}, not \"<number> <unit>\" (a number, a space and a unit); {}",
                accepted()
            ));
        }
    };
    let x: f64 = number.parse().map_err(|_| {
        format!(
            "found the string {t:?}: {number:?} is not a number, expected \"<number> <unit>\"; {}",
            accepted()
        )
    })?;
    if !x.is_finite() {
        return Err(format!(
            "found the string {t:?}: the number is not finite; expected \"<number> <unit>\" with a finite number; {}",
            accepted()
        ));
    }
    let n = normalise(unit);
    let find = |k: Kind| k.units().iter().find(|u| u.names.contains(&n.as_str()));
    if let Some(u) = find(kind) {
        let si = x * u.factor;
        if !si.is_finite() {
            return Err(format!(
                "found the string {t:?}: {x:e} {unit} is beyond the largest number in {} ({:e})",
                kind.case_unit(),
                f64::MAX
            ));
        }
        return Ok((si, u.factor));
    }
    if let Some(other) = KINDS.into_iter().find(|&k| find(k).is_some()) {
        return Err(format!(
            "found {t:?}: {unit:?} is a unit of {}, not of {}; {}",
            other.name(),
            kind.name(),
            accepted()
        ));
    }
    let hint = if matches!(kind, Kind::Impulse | Kind::Energy) && n.split(' ').any(|w| w == "lb") {
        " (a pound of force is lbf; lb is a mass)"
    } else {
        ""
    };
    Err(format!(
        "found {t:?}: unknown unit {unit:?}{hint}; {}",
        accepted()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn si(s: &str, kind: Kind) -> f64 {
        parse(s, kind).unwrap().0
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1.0)
    }

    #[test]
    fn hand_converted_values() {
        // 35 mph = 35 × 1609.344 / 3600 = 15.6464 m/s.
        assert!(close(si("35 mph", Kind::Speed), 15.6464, 1e-14));
        // 90 km/h = 25 m/s; 10 ft/s = 3.048 m/s.
        assert!(close(si("90 km/h", Kind::Speed), 25.0, 1e-14));
        assert!(close(si("10 ft/s", Kind::Speed), 3.048, 1e-14));
        // 3451 lb = 3451 × 0.45359237 = 1565.34726887 kg.
        assert!(close(si("3451 lb", Kind::Mass), 1565.34726887, 1e-14));
        // 1 slug = 4.4482216152605 / 0.3048 = 14.59390293720636 kg.
        assert!(close(si("1 slug", Kind::Mass), 14.59390293720636, 1e-13));
        // 2.6 ft = 0.79248 m; 12 in = 0.3048 m; 250 mm = 0.25 m.
        assert!(close(si("2.6 ft", Kind::Length), 0.79248, 1e-14));
        assert!(close(si("12 in", Kind::Length), 0.3048, 1e-14));
        assert!(close(si("250 mm", Kind::Length), 0.25, 1e-14));
        // 1200 slug ft² = 1200 × 1.3558179483314004 = 1626.98153799768 kg·m².
        assert!(close(
            si("1200 slug ft^2", Kind::Inertia),
            1626.98153799768,
            1e-13
        ));
        assert!(close(
            si("1200 slug·ft²", Kind::Inertia),
            1626.98153799768,
            1e-13
        ));
        // 100 lbm ft² = 100 × 0.45359237 × 0.09290304 = 4.21401100938048 kg·m².
        assert!(close(
            si("100 lb ft^2", Kind::Inertia),
            4.21401100938048,
            1e-13
        ));
        // 1000 in·lbf·s² = 1000 × 0.0254 × 4.4482216152605 = 112.98482902761670 kg·m².
        assert!(close(
            si("1000 in lbf s^2", Kind::Inertia),
            112.9848290276167,
            1e-13
        ));
        assert!(close(si("1500 kg·m²", Kind::Inertia), 1500.0, 1e-15));
        // 31 deg/s = 31 π/180 = 0.5410520681182421 rad/s; 60 rpm = 2π rad/s.
        assert!(close(si("31 deg/s", Kind::Rate), 0.5410520681182421, 1e-14));
        assert!(close(si("60 rpm", Kind::Rate), 2.0 * PI, 1e-14));
        // π rad = 180 degrees (the case unit of an angle).
        assert!(close(
            si("3.141592653589793 rad", Kind::Angle),
            180.0,
            1e-14
        ));
        assert!(close(si("-90 deg", Kind::Angle), -90.0, 1e-15));
        // 7900 lbf s = 7900 × 4.4482216152605 = 35140.95076055795 N·s.
        assert!(close(
            si("7900 lbf s", Kind::Impulse),
            35140.95076055795,
            1e-14
        ));
        assert!(close(
            si("7900 lbf·s", Kind::Impulse),
            35140.95076055795,
            1e-14
        ));
        assert!(close(si("35.3 kN s", Kind::Impulse), 35300.0, 1e-14));
        assert!(close(si("35300 N·s", Kind::Impulse), 35300.0, 1e-14));
        // 120000 ft lbf = 120000 × 1.3558179483314004 = 162698.15379976805 J.
        assert!(close(
            si("120000 ft lbf", Kind::Energy),
            162698.153799768,
            1e-13
        ));
        assert!(close(
            si("120000 ft-lbf", Kind::Energy),
            162698.153799768,
            1e-13
        ));
        assert!(close(si("12 kJ", Kind::Energy), 12000.0, 1e-15));
        // The factor is returned for a σ in the same unit.
        assert_eq!(parse("35 mph", Kind::Speed).unwrap().1, MPH);
    }

    #[test]
    fn bad_strings_say_what_is_accepted() {
        let e = parse("35 mph", Kind::Mass).unwrap_err();
        assert!(e.contains("\"mph\" is a unit of speed, not of mass"), "{e}");
        assert!(e.contains("accepted units of mass: kg, lb, slug"), "{e}");
        let e = parse("3 furlong", Kind::Length).unwrap_err();
        assert!(e.contains("unknown unit \"furlong\""), "{e}");
        assert!(e.contains("m, cm, mm, ft, in"), "{e}");
        let e = parse("35mph", Kind::Speed).unwrap_err();
        assert!(e.contains("\"<number> <unit>\""), "{e}");
        let e = parse("fast mph", Kind::Speed).unwrap_err();
        assert!(e.contains("\"fast\" is not a number"), "{e}");
        let e = parse("inf mph", Kind::Speed).unwrap_err();
        assert!(e.contains("not finite"), "{e}");
        let e = parse("nan mph", Kind::Speed).unwrap_err();
        assert!(e.contains("not finite"), "{e}");
        // 1e308 kN s overflows to infinity in N·s: refused, never an infinite value.
        let e = parse("1e308 kN s", Kind::Impulse).unwrap_err();
        assert!(e.contains("beyond the largest number"), "{e}");
        let e = parse("7900 lb s", Kind::Impulse).unwrap_err();
        assert!(e.contains("lbf"), "{e}");
        // lb is a mass, never a force.
        assert!(parse("3 lb", Kind::Impulse).is_err());
    }

    #[test]
    fn every_case_unit_has_a_kind_and_every_kind_a_unit_of_factor_one() {
        for k in KINDS {
            assert_eq!(Kind::of_case_unit(k.case_unit()), Some(k));
            assert_eq!(k.units()[0].factor, 1.0);
        }
        assert_eq!(Kind::of_case_unit("–"), None);
        // No spelling names two units.
        let mut all: Vec<&str> = KINDS
            .iter()
            .flat_map(|k| k.units().iter().flat_map(|u| u.names.iter().copied()))
            .collect();
        let n = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), n);
    }
}
