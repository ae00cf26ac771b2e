//! Unit conversions between what people read (km/h, degrees) and what the code
//! computes in (SI, radians). See `docs/conventions.md`, "Units".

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

#[cfg(test)]
mod tests {
    use super::*;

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
    fn kmh_of_the_seed_speeds() {
        // Seed §2: 70 km/h "19.44 m/s", 90 km/h "about 25 m/s".
        assert!((kmh(19.44) - 69.984).abs() < 1e-12);
        assert!((kmh(25.0) - 90.0).abs() < 1e-12);
    }
}
