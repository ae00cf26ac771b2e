//! Run-out from separation to rest: the standard constant-deceleration
//! formulas of scene reconstruction (`docs/evidence.md`, which cites them).
//!
//! - deceleration on a grade, [`deceleration`]: `a = g (f cos α + sin α)`,
//!   `α = atan(G)`, `G` the grade (rise over run, positive uphill in the
//!   direction of travel), `f` the drag factor; with a friction coefficient μ
//!   and a share `n` of the weight on braked (locked) wheels, `f = μ n`;
//! - speed at separation, [`speed`]: `v = √(2 a d)` for a run-out of length
//!   `d` at constant deceleration (energy: `½ m v² = m a d`);
//! - yaw rate at separation, [`yaw_rate`]: `ω = 2 Δψ / t` with `t = v / a`,
//!   i.e. `ω = Δψ v / d`, for a rotation `Δψ` that decays linearly to rest in
//!   the same time as the speed (Marquard's approximation).
//!
//! Each function also returns the first-order standard deviation propagated
//! from the standard deviations of its inputs (independent inputs).

/// Standard gravity (m/s²), ISO 80000-3.
pub const G: f64 = 9.806_65;

use crate::value::Measured;

/// The run-out's former name for [`Measured`], kept while `src/estimation`
/// still uses it.
pub type Uncertain = Measured;

/// First-order σ of a function from its partial derivatives and the inputs' σ.
fn propagate(terms: &[(f64, f64)]) -> f64 {
    terms
        .iter()
        .map(|(d, s)| (d * s).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Deceleration along the run-out (m/s², positive slowing down):
/// `a = g (f cos α + sin α)` with `α = atan(grade)`.
pub fn deceleration(drag: Measured, grade: Measured) -> Measured {
    let alpha = grade.value.atan();
    let (s, c) = alpha.sin_cos();
    let a = G * (drag.value * c + s);
    // dα/dG = 1/(1 + G²) = cos² α.
    let da_dgrade = G * (-drag.value * s + c) * c * c;
    Measured::new(
        a,
        propagate(&[(G * c, drag.sigma), (da_dgrade, grade.sigma)]),
    )
}

/// Drag factor of a vehicle with friction coefficient μ and a share `braked`
/// of its weight on braked wheels: `f = μ n`.
pub fn drag_factor(friction: Measured, braked: Measured) -> Measured {
    Measured::new(
        friction.value * braked.value,
        propagate(&[
            (braked.value, friction.sigma),
            (friction.value, braked.sigma),
        ]),
    )
}

/// Speed at separation (m/s) from the run-out distance (m) and the
/// deceleration (m/s²): `v = √(2 a d)`.
pub fn speed(distance: Measured, decel: Measured) -> Measured {
    let v = (2.0 * decel.value * distance.value).sqrt();
    Measured::new(
        v,
        propagate(&[
            (v / (2.0 * distance.value), distance.sigma),
            (v / (2.0 * decel.value), decel.sigma),
        ]),
    )
}

/// Yaw rate at separation (rad/s) from the rotation to rest (rad), the
/// run-out distance (m) and the deceleration (m/s²):
/// `ω = Δψ v / d = Δψ √(2 a / d)`.
pub fn yaw_rate(rotation: Measured, distance: Measured, decel: Measured) -> Measured {
    let k = (2.0 * decel.value / distance.value).sqrt();
    let w = rotation.value * k;
    Measured::new(
        w,
        propagate(&[
            (k, rotation.sigma),
            (-w / (2.0 * distance.value), distance.sigma),
            (w / (2.0 * decel.value), decel.sigma),
        ]),
    )
}

/// The run-out distance (m) a vehicle leaving at horizontal speed `v` (m/s)
/// travels at deceleration `a` (m/s²): `d = v² / (2 a)`; the inverse of [`speed`].
pub fn distance(v: f64, a: f64) -> f64 {
    v * v / (2.0 * a)
}

/// The rotation to rest (rad) of a vehicle leaving at speed `v` (m/s) and yaw
/// rate `w` (rad/s) at deceleration `a` (m/s²): `Δψ = ω t / 2 = ω v / (2 a)`;
/// the inverse of [`yaw_rate`].
pub fn rotation(v: f64, w: f64, a: f64) -> f64 {
    w * v / (2.0 * a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_calculations() {
        // 20 m at f = 0.7, level: v = √(2·0.7·9.80665·20) = 16.5706 m/s (59.65 km/h).
        let a = deceleration(Measured::exact(0.7), Measured::exact(0.0));
        assert!((a.value - 6.864_655).abs() < 1e-6);
        let v = speed(Measured::exact(20.0), a);
        assert!((v.value - 16.570_64).abs() < 1e-4, "{v:?}");
        // 5 % uphill: a = g (0.7 cos α + sin α), α = atan 0.05 = 2.8624°.
        let a = deceleration(Measured::exact(0.7), Measured::exact(0.05));
        assert!((a.value - 9.80665 * (0.7 * 0.998_752_3 + 0.049_937_6)).abs() < 1e-5);
        // 90° in 20 m at 6.864655 m/s²: ω = (π/2)·√(2·6.864655/20) = 1.30146 rad/s.
        let a = deceleration(Measured::exact(0.7), Measured::exact(0.0));
        let w = yaw_rate(
            Measured::exact(std::f64::consts::FRAC_PI_2),
            Measured::exact(20.0),
            a,
        );
        assert!((w.value - 1.301_455).abs() < 1e-5, "{w:?}");
        assert!((rotation(v.value, w.value, a.value) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((distance(v.value, a.value) - 20.0).abs() < 1e-12);
        // f = μ n: 0.8 with half the weight braked.
        let f = drag_factor(Measured::exact(0.8), Measured::exact(0.5));
        assert_eq!(f.value, 0.4);
    }

    #[test]
    fn propagated_sigma_matches_finite_differences() {
        let (d, f, g, r) = (18.0, 0.65, 0.03, 1.2);
        let (sd, sf, sg, sr) = (0.5, 0.05, 0.01, 0.1);
        let w_of = |d: f64, f: f64, g: f64, r: f64| {
            let a = deceleration(Measured::exact(f), Measured::exact(g));
            (
                speed(Measured::exact(d), a).value,
                yaw_rate(Measured::exact(r), Measured::exact(d), a).value,
            )
        };
        let h = 1e-6;
        let base = w_of(d, f, g, r);
        let fd = |p: (f64, f64)| ((p.0 - base.0) / h, (p.1 - base.1) / h);
        let dd = fd(w_of(d + h, f, g, r));
        let df = fd(w_of(d, f + h, g, r));
        let dg = fd(w_of(d, f, g + h, r));
        let dr = fd(w_of(d, f, g, r + h));
        let sv = ((dd.0 * sd).powi(2) + (df.0 * sf).powi(2) + (dg.0 * sg).powi(2)).sqrt();
        // The yaw rate's σ from all four inputs at once (d and a enter twice).
        let sw =
            ((dd.1 * sd).powi(2) + (df.1 * sf).powi(2) + (dg.1 * sg).powi(2) + (dr.1 * sr).powi(2))
                .sqrt();
        let a = deceleration(Measured::new(f, sf), Measured::new(g, sg));
        let v = speed(Measured::new(d, sd), a);
        let w = yaw_rate(Measured::new(r, sr), Measured::new(d, sd), a);
        assert!((v.sigma - sv).abs() < 1e-5 * sv, "{} vs {sv}", v.sigma);
        assert!((w.sigma - sw).abs() < 1e-5 * sw, "{} vs {sw}", w.sigma);
    }
}
