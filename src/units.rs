//! Unit conversions between what people read (km/h, degrees, US customary
//! units) and what the code computes in (SI, radians). See
//! `docs/conventions.md`, "Units", and `docs/case-format.md`, "Units".
//!
//! The US customary factors are exact by definition: NIST Special
//! Publication 811 (2008), "Guide for the Use of the International System of
//! Units", Appendix B.8 and B.9 (the international foot and the avoirdupois
//! pound of 1959; the pound-force from the standard acceleration of gravity
//! g₀ = 9.80665 m/s², adopted by the 3rd CGPM, 1901).

/// The international foot in metres, exactly (NIST SP 811, B.8).
pub const FOOT: f64 = 0.3048;
/// The inch in metres, exactly: 1/12 ft (NIST SP 811, B.8).
pub const INCH: f64 = 0.0254;
/// The international mile in metres, exactly: 5280 ft (NIST SP 811, B.8).
pub const MILE: f64 = 1609.344;
/// The mile per hour in m/s, exactly: 1609.344/3600 (NIST SP 811, B.8).
pub const MPH: f64 = MILE / 3600.0;
/// The avoirdupois pound (lb, lbm) in kg, exactly (NIST SP 811, B.8).
pub const POUND: f64 = 0.45359237;
/// Standard acceleration of gravity g₀ in m/s², exactly (NIST SP 811, B.8,
/// footnote to the kilogram-force; 3rd CGPM 1901).
pub const STANDARD_GRAVITY: f64 = 9.80665;
/// The pound-force in N, exactly lb · g₀ = 4.448 221 615 260 5 N (NIST SP 811, B.8).
pub const POUND_FORCE: f64 = POUND * STANDARD_GRAVITY;
/// The slug in kg: 1 lbf·s²/ft = 14.593 90… kg (NIST SP 811, B.8).
pub const SLUG: f64 = POUND_FORCE / FOOT;
/// The foot pound-force in J: 1.355 818… J (NIST SP 811, B.8).
pub const FOOT_POUND_FORCE: f64 = FOOT * POUND_FORCE;

/// The units of the human-readable output (`--units`): metric (SI with
/// km/h, the default) or US customary beside SI (mph, ft, lb, lbf·s,
/// ft·lbf). JSON and CSV are always SI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum System {
    /// SI, speeds also in km/h.
    #[default]
    Metric,
    /// SI and km/h, and US customary units beside them.
    Us,
}

impl System {
    /// Whether US customary figures are shown.
    pub fn us(self) -> bool {
        self == System::Us
    }
}

/// `x` in the SI unit `si` (as output names it: "m/s", "m", "kg", "N·s",
/// "J") in US customary units, with the unit's name; `None` for another unit.
pub fn us_customary(x: f64, si: &str) -> Option<(f64, &'static str)> {
    Some(match si {
        "m/s" => (mph(x), "mph"),
        "m" => (feet(x), "ft"),
        "kg" => (pounds(x), "lb"),
        "N·s" | "N s" => (lbf_s(x), "lbf·s"),
        "J" => (ft_lbf(x), "ft·lbf"),
        _ => return None,
    })
}

/// Metres per second to miles per hour.
pub fn mph(mps: f64) -> f64 {
    mps / MPH
}

/// Metres to feet.
pub fn feet(m: f64) -> f64 {
    m / FOOT
}

/// Kilograms to pounds (lbm).
pub fn pounds(kg: f64) -> f64 {
    kg / POUND
}

/// Newton-seconds to pound-force seconds.
pub fn lbf_s(ns: f64) -> f64 {
    ns / POUND_FORCE
}

/// Joules to foot pound-force.
pub fn ft_lbf(j: f64) -> f64 {
    j / FOOT_POUND_FORCE
}

/// Metres per second to kilometres per hour.
pub fn kmh(mps: f64) -> f64 {
    mps * 3.6
}

/// Degrees to radians.
pub fn rad(deg: f64) -> f64 {
    deg.to_radians()
}

/// Radians to degrees.
pub fn deg(rad: f64) -> f64 {
    rad.to_degrees()
}

/// Normalises an angle in degrees to (−180°, 180°] (`docs/conventions.md`, "Heading").
pub fn normalize_deg(angle_deg: f64) -> f64 {
    let mut a = angle_deg.rem_euclid(360.0);
    if a > 180.0 {
        a -= 360.0;
    }
    a
}

/// A χ² for people: three decimals, or three significant digits in
/// exponent form where decimals would print a run of digits (≥ 10⁶) or only
/// zeros (below 10⁻³); `∞` and `undefined` where it is not finite.
pub fn chi2(x: f64) -> String {
    if x.is_nan() {
        "undefined".into()
    } else if x.is_infinite() {
        "∞".into()
    } else if x != 0.0 && !(1e-3..1e6).contains(&x.abs()) {
        format!("{x:.2e}")
    } else {
        format!("{x:.3}")
    }
}

/// A p-value for people: three decimals from 0.001 up, three significant
/// digits in exponent form below; a p-value that underflowed to 0 (the χ²
/// tail is below the smallest double, about 10⁻³⁰⁸) prints as `< 1e-300`,
/// never as a bare 0, which would read as certainty.
pub fn p_value(p: f64) -> String {
    if p.is_nan() {
        "undefined".into()
    } else if p <= 0.0 {
        "< 1e-300".into()
    } else if p < 1e-3 {
        format!("{p:.2e}")
    } else {
        format!("{p:.3}")
    }
}

/// `p = …` for prose, or `p < 1e-300` where the p-value underflowed
/// ([`p_value`]).
pub fn p_equals(p: f64) -> String {
    if p <= 0.0 {
        format!("p {}", p_value(p))
    } else {
        format!("p = {}", p_value(p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p_values_never_print_as_a_bare_zero() {
        assert_eq!(p_value(0.0), "< 1e-300");
        assert_eq!(p_value(2.03e-8), "2.03e-8");
        assert_eq!(p_value(0.0013), "0.001");
        assert_eq!(p_value(0.366), "0.366");
        assert_eq!(p_value(1.0), "1.000");
        // The smallest positive p the tail function can return still prints.
        assert_eq!(p_value(5e-324), "4.94e-324");
        assert_eq!(p_equals(0.0), "p < 1e-300");
        assert_eq!(p_equals(0.25), "p = 0.250");
    }

    #[test]
    fn normalisation_lands_in_half_open_interval() {
        assert_eq!(normalize_deg(180.0), 180.0);
        assert_eq!(normalize_deg(-180.0), 180.0);
        assert_eq!(normalize_deg(540.0), 180.0);
        assert_eq!(normalize_deg(-190.0), 170.0);
        assert_eq!(normalize_deg(370.0), 10.0);
        assert_eq!(normalize_deg(-0.0), 0.0);
    }

    #[test]
    fn us_customary_factors_are_nist_sp_811() {
        // NIST SP 811, B.9: pound-force 4.448 222 N, slug 1.459 390 E+01 kg,
        // foot pound-force 1.355 818 J, mile per hour 4.4704 E-01 m/s (exact).
        assert!((POUND_FORCE - 4.4482216152605).abs() < 1e-13);
        assert!((SLUG - 14.59390293720636).abs() < 1e-11);
        assert!((FOOT_POUND_FORCE - 1.3558179483314004).abs() < 1e-14);
        assert!((MPH - 0.44704).abs() < 1e-15);
        // 25 m/s = 55.923 mph; 3451 lb = 1565.347 kg.
        assert!((mph(25.0) - 55.92340730136006).abs() < 1e-9);
        assert!((pounds(1565.34726887) - 3451.0).abs() < 1e-9);
        assert!((feet(0.3048) - 1.0).abs() < 1e-15);
        assert!((lbf_s(4.4482216152605) - 1.0).abs() < 1e-15);
        assert!((ft_lbf(1.3558179483314004) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn kmh_of_the_seed_speeds() {
        // Seed §2: 70 km/h "19.44 m/s", 90 km/h "about 25 m/s".
        assert!((kmh(19.44) - 69.984).abs() < 1e-12);
        assert!((kmh(25.0) - 90.0).abs() < 1e-12);
    }
}
