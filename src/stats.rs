//! The χ² distribution's upper tail and quantiles, by the `statrs` crate
//! (its regularised incomplete gamma function), for the fits' p-values and
//! the profiles' Δχ² levels: shared by the estimator ([`crate::estimation`])
//! and the protocol checks ([`crate::protocol`]), so that neither depends on
//! the other for them.
//!
//! A χ² that is not finite (NaN from a failed evaluation, or ∞) has no
//! p-value: [`chi2_p_value`] returns `None`, as for zero degrees of freedom.
//! Callers must read `None` as "not tested", never as p = 1: a NaN χ² must
//! never pass as "not rejected".

use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Δχ² of a 95 % interval for one parameter: the 0.95 quantile of χ²₁,
/// 1.959963984540054² (checked against [`chi2_upper_quantile`] in the tests;
/// a constant so that it can be used in `const` items).
pub const DELTA_CHI2_1_95: f64 = 3.841_458_820_694_124;

/// `P(χ²_dof > chi2)`: the probability of a χ² at least this large if the
/// model and the σ are right. `None` for `dof == 0` (an exact fit tests
/// nothing) and for a `chi2` that is NaN or infinite (no p-value: see the
/// module's note). A slightly negative `chi2` (round-off) counts as 0.
pub fn chi2_p_value(chi2: f64, dof: usize) -> Option<f64> {
    if dof == 0 || !chi2.is_finite() {
        return None;
    }
    let d = ChiSquared::new(dof as f64).ok()?;
    let p = d.sf(chi2.max(0.0));
    p.is_finite().then(|| p.clamp(0.0, 1.0))
}

/// `P(max |z_k| ≥ z)` for `n` independent standard normal residuals: the
/// Šidák-corrected two-sided tail `1 − (1 − erfc(z/√2))ⁿ` (Šidák, JASA 62,
/// 1967), computed as `−expm1(n · ln(1 − p₁))` so that small tails keep their
/// digits. `None` for `n == 0` or a `z` that is not finite. Post-fit
/// residuals have variance below 1 (their leverage), so the test is
/// conservative.
pub fn largest_residual_p_value(z: f64, n: usize) -> Option<f64> {
    if n == 0 || !z.is_finite() {
        return None;
    }
    let p1 = statrs::function::erf::erfc(z.abs() / std::f64::consts::SQRT_2);
    let p = -((n as f64) * (-p1).ln_1p()).exp_m1();
    p.is_finite().then(|| p.clamp(0.0, 1.0))
}

/// The χ² value `x` with upper tail `P(χ²_dof > x) = p`. `None` for
/// `dof == 0` and for `p` outside (0, 1] or NaN (`statrs`' `inverse_cdf`
/// panics outside [0, 1]; p = 0 has no finite quantile); p = 1 gives 0.
pub fn chi2_upper_quantile(p: f64, dof: usize) -> Option<f64> {
    if dof == 0 || !(p > 0.0 && p <= 1.0) {
        return None;
    }
    let d = ChiSquared::new(dof as f64).ok()?;
    let x = d.inverse_cdf(1.0 - p);
    x.is_finite().then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two-sided normal tails from tables: z = 1.959964 → 0.05, z = 4 →
    /// 6.334248e-5; for 17 residuals at z = 4, 1 − (1 − 6.334248e-5)¹⁷ =
    /// 1.076303e-3 by hand (binomial expansion: 17 p − 136 p² + …).
    #[test]
    fn largest_residual_tails_by_hand() {
        let p = largest_residual_p_value(1.959_964, 1).unwrap();
        assert!((p - 0.05).abs() < 1e-7, "{p}");
        let p = largest_residual_p_value(-4.0, 1).unwrap();
        assert!((p - 6.334_248e-5).abs() < 1e-10, "{p}");
        let p = largest_residual_p_value(4.0, 17).unwrap();
        let p1 = 6.334_248e-5_f64;
        let by_hand = 17.0 * p1 - 136.0 * p1 * p1 + 680.0 * p1.powi(3);
        assert!((p - by_hand).abs() < 1e-9, "{p} vs {by_hand}");
        assert!(largest_residual_p_value(f64::NAN, 3).is_none());
        assert!(largest_residual_p_value(2.0, 0).is_none());
    }

    /// (χ², k, upper-tail p): critical values from standard χ² tables
    /// (e.g. NIST/SEMATECH e-Handbook §1.3.6.7.4).
    const TABLE: [(f64, usize, f64); 7] = [
        (3.841_459, 1, 0.05),
        (6.634_897, 1, 0.01),
        (10.827_566, 1, 0.001),
        (5.991_465, 2, 0.05),
        (18.307_038, 10, 0.05),
        (29.588_298, 10, 0.001),
        (124.342_113, 100, 0.05),
    ];

    #[test]
    fn chi2_table_values() {
        for (x, k, p) in TABLE {
            let got = chi2_p_value(x, k).unwrap();
            assert!(
                (got - p).abs() < 1e-6 * p.max(1e-3) * 10.0,
                "χ²={x}, k={k}: {got} vs {p}"
            );
        }
    }

    #[test]
    fn closed_forms() {
        // k = 2: P = exp(−x/2) exactly.
        for x in [0.1, 1.0, 4.0, 30.0] {
            let got = chi2_p_value(x, 2).unwrap();
            assert!((got - (-x / 2.0f64).exp()).abs() < 1e-14, "x={x}");
        }
        assert_eq!(chi2_p_value(0.0, 3), Some(1.0));
        assert_eq!(chi2_p_value(-1e-15, 3), Some(1.0));
        assert_eq!(chi2_p_value(1.0, 0), None);
        // k = 1: P = erfc(√(x/2)); erfc(1) = 0.157 299 207 050 285 1 (A&S 7.1).
        assert!((chi2_p_value(2.0, 1).unwrap() - 0.157_299_207_050_285_1).abs() < 1e-13);
        // k = 4: P = exp(−x/2) (1 + x/2).
        for x in [0.5, 3.0, 12.0] {
            let got = chi2_p_value(x, 4).unwrap();
            assert!(
                (got - (-x / 2.0f64).exp() * (1.0 + x / 2.0)).abs() < 1e-13,
                "x={x}"
            );
        }
    }

    #[test]
    fn a_chi2_that_is_not_finite_has_no_p_value() {
        // Before statrs, NaN.max(0.0) = 0 made a NaN χ² read as p = 1.
        assert_eq!(chi2_p_value(f64::NAN, 3), None);
        assert_eq!(chi2_p_value(f64::INFINITY, 3), None);
        assert_eq!(chi2_p_value(f64::NEG_INFINITY, 3), None);
    }

    #[test]
    fn quantiles_invert_the_table_values() {
        // The same table, read the other way, to the table's 7 digits.
        for (x, k, p) in TABLE {
            let got = chi2_upper_quantile(p, k).unwrap();
            assert!((got - x).abs() < 2e-6 * x, "p={p}, k={k}: {got} vs {x}");
        }
        // k = 2: x = −2 ln p exactly; the deep tail of the validate checks.
        for p in [0.5, 2.699_796e-3, 5.733_031e-7] {
            let got = chi2_upper_quantile(p, 2).unwrap();
            assert!((got + 2.0 * p.ln()).abs() < 1e-8 * got, "p={p}: {got}");
        }
        assert_eq!(chi2_upper_quantile(1.0, 3), Some(0.0));
        for p in [0.0, -0.1, 1.5, f64::NAN, f64::INFINITY] {
            assert_eq!(chi2_upper_quantile(p, 3), None, "p={p}");
        }
        assert_eq!(chi2_upper_quantile(0.05, 0), None);
    }

    #[test]
    fn the_95_percent_delta_is_the_chi2_1_quantile() {
        // 1.959963984540054² (the two-sided 95 % normal quantile, squared).
        assert!((DELTA_CHI2_1_95 - 1.959_963_984_540_054f64.powi(2)).abs() < 1e-14);
        let q = chi2_upper_quantile(0.05, 1).unwrap();
        assert!((q - DELTA_CHI2_1_95).abs() < 1e-9, "{q}");
        assert!((chi2_p_value(DELTA_CHI2_1_95, 1).unwrap() - 0.05).abs() < 1e-14);
    }
}
