//! A value with its standard deviation: the one type for a measured input
//! (`value ± sigma` in a case file), a value a protocol states and a
//! first-order propagated result (the run-out formulas).

/// A value and its standard deviation σ, in the same unit: SI, angles in
/// radians (`docs/conventions.md`).
///
/// σ = 0 marks a value known exactly (an exact grade, a protocol's exact
/// impulse); a measurement read from a case has σ > 0, which the case reader
/// checks. σ is never negative.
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
}
