//! A value with its standard deviation: the one type for a measured input
//! (`value ± sigma` in a case file), a value a protocol states and a
//! first-order propagated result (the run-out formulas, the per-run results
//! of `validate` and `fit-theta`).

/// A value and its standard deviation σ, in the same unit: SI, angles in
/// radians (`docs/conventions.md`).
///
/// σ = 0 marks a value known exactly (an exact grade, a protocol's exact
/// impulse); a measurement read from a case has σ > 0, which the case reader
/// checks. σ is never negative. A propagated σ that cannot be determined (a
/// variance that is not a finite number ≥ 0) is NaN: see
/// [`Measured::undetermined`] and [`Measured::determined_sigma`]; it is
/// never 0, which would claim an exact value.
///
/// Serialised as `{ "value", "sigma" }`; through `serde_json` a number that
/// is not finite (that NaN, θ of a central impact) is `null`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Measured {
    /// The value.
    pub value: f64,
    /// Its standard deviation (≥ 0), same unit.
    pub sigma: f64,
}

impl Measured {
    /// A value with a standard deviation.
    pub fn new(value: f64, sigma: f64) -> Self {
        Self { value, sigma }
    }

    /// An exact value (σ = 0).
    pub fn exact(value: f64) -> Self {
        Self { value, sigma: 0.0 }
    }

    /// A value whose σ is not determined (σ NaN).
    pub fn undetermined(value: f64) -> Self {
        Self {
            value,
            sigma: f64::NAN,
        }
    }

    /// σ, or `None` where it is not determined (NaN).
    pub fn determined_sigma(&self) -> Option<f64> {
        (!self.sigma.is_nan()).then_some(self.sigma)
    }

    /// Value and σ times `k` (> 0), a change of unit: 1 for SI, degrees per
    /// radian for an angle.
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            value: self.value * k,
            sigma: self.sigma * k,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Measured;

    #[test]
    fn an_undetermined_sigma_is_none_and_stays_so_when_scaled() {
        let u = Measured::undetermined(2.0);
        assert_eq!(u.determined_sigma(), None);
        assert_eq!(u.scaled(3.0).determined_sigma(), None);
        assert_eq!(u.scaled(3.0).value, 6.0);
        let m = Measured::new(2.0, 0.5).scaled(4.0);
        assert_eq!((m.value, m.determined_sigma()), (8.0, Some(2.0)));
        // An exact value's σ is determined: 0.
        assert_eq!(Measured::exact(1.0).determined_sigma(), Some(0.0));
        // null in JSON, as an absent σ was.
        assert_eq!(
            serde_json::to_string(&u).unwrap(),
            r#"{"value":2.0,"sigma":null}"#
        );
    }
}
