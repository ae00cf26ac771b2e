//! The tyre force law (`docs/trajectory.md`, "Tyre forces", (T1)–(T4)): the
//! force of the road on one wheel from its state, its contact point's velocity,
//! its normal load and the friction coefficient there. Body frame.

use super::Scalar;
use super::wheel::{WheelMode, WheelState};

/// The force on one wheel (N, body frame), split into its friction-limited
/// part (sliding, braking, cornering) and its rolling resistance.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TyreForce<D> {
    pub friction: [D; 2],
    pub rolling: [D; 2],
}

/// The smoothing speeds (m/s) of the force law's sign and slip functions.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Smoothing {
    /// `ε` of a sliding force's direction `v/√(v² + ε²)` (T1) and of the sign
    /// of the longitudinal force (T3).
    pub slide: f64,
    /// `v_α` of the slip angle's denominator `√(v_l² + v_α²)` (T2).
    pub slip: f64,
}

/// The tyre force on a wheel in `state` whose contact point moves at `c`
/// (m/s, body frame), with normal load `fz` (N) and friction coefficient `mu`;
/// `c_alpha` the cornering stiffness (N/rad), `c_rr` the rolling-resistance
/// coefficient.
pub(crate) fn force<D: Scalar>(
    state: WheelState,
    c: [D; 2],
    fz: D,
    mu: D,
    c_alpha: f64,
    c_rr: f64,
    eps: Smoothing,
) -> TyreForce<D> {
    let zero = D::from(0.0);
    let mu_fz = mu * fz;
    let share = match state.mode() {
        WheelMode::Locked => {
            // (T1): F = −μ F_z v / √(|v|² + ε²), opposing the slip velocity.
            let k = -mu_fz / (c[0] * c[0] + c[1] * c[1] + eps.slide * eps.slide).sqrt();
            return TyreForce {
                friction: [k * c[0], k * c[1]],
                rolling: [zero, zero],
            };
        }
        WheelMode::Rolling => 0.0,
        WheelMode::Braked { share } => share,
    };
    // Wheel axes in the body frame: e_l along the wheel, e_t across it.
    // Straight wheels (most of them) skip the sine and cosine: this runs at
    // every wheel of every RK4 stage.
    let (s, co) = match state.steer() {
        0.0 => (0.0, 1.0),
        steer => steer.sin_cos(),
    };
    let v_l = c[0] * co + c[1] * s;
    let v_t = -c[0] * s + c[1] * co;
    // (T3): the smooth sign of the rolling direction, so braking and rolling
    // resistance oppose the motion whichever way the wheel rolls.
    let sign_l = v_l / (v_l * v_l + eps.slide * eps.slide).sqrt();
    let f_brake = -mu_fz * share * sign_l;
    let f_rr = -fz * c_rr * sign_l;
    // (T2): the cornering force, linear in tan α at small slip and saturating
    // at what the friction circle leaves beside the brake, μF_z √(1 − n²).
    let f_max = mu_fz * (1.0 - share * share).sqrt();
    let f_t = if f_max.re() > 0.0 {
        let tan_alpha = v_t / (v_l * v_l + eps.slip * eps.slip).sqrt();
        let x = tan_alpha * c_alpha / f_max;
        if x.re().abs() > 20.0 {
            // Saturated (tanh(20) is 1 to 4·10⁻¹⁸): F_t = −f_max sign(x),
            // the same number, without the dual part of x/f_max, which
            // overflows where a wheel's load (and so f_max) nears zero
            // under load transfer (a dual run diverged there, the real one
            // did not).
            -f_max * x.re().signum()
        } else {
            -f_max * tanh(x)
        }
    } else {
        zero
    };
    TyreForce {
        friction: [f_brake * co - f_t * s, f_brake * s + f_t * co],
        rolling: [f_rr * co, f_rr * s],
    }
}

/// tanh from one exponential: `sign(x) (1 − e)/(1 + e)` with `e =
/// exp(−2|x|)` ≤ 1 (no overflow), exact in any scalar (the dual part is
/// `1 − tanh²` by the arithmetic). num-dual's `tanh` is `sinh/cosh`, four
/// real transcendentals a dual number; this is one, and the tyre force
/// calls it at every wheel of every RK4 stage (a fifth of a rest fit's
/// time). Its error is round-off of the quotient, ~10⁻¹⁶ absolute (tested).
fn tanh<D: Scalar>(x: D) -> D {
    let sign = if x.re() < 0.0 { -1.0 } else { 1.0 };
    let e = (x * (-2.0 * sign)).exp();
    (D::from(1.0) - e) / (D::from(1.0) + e) * sign
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-exponential tanh against the library's, in value and (in
    /// `Dual64`) derivative 1 − tanh², over the range the force uses.
    #[test]
    fn tanh_matches_the_library() {
        use num_dual::Dual64;
        for k in -400..=400 {
            let x = k as f64 * 0.05 + 1e-3;
            let t = tanh(x);
            assert!((t - x.tanh()).abs() <= 4e-16, "{x}: {t} vs {}", x.tanh());
            let d = tanh(Dual64::new(x, 1.0));
            assert!((d.re - x.tanh()).abs() <= 4e-16, "{x}");
            let slope = 1.0 - x.tanh() * x.tanh();
            assert!((d.eps - slope).abs() <= 1e-15, "{x}: {} vs {slope}", d.eps);
        }
        assert_eq!(tanh(0.0f64), 0.0);
        assert!((tanh(1e-10f64) - 1e-10).abs() < 1e-16);
    }

    const EPS: Smoothing = Smoothing {
        slide: 1e-9,
        slip: 1e-9,
    };

    #[test]
    fn locked_opposes_slip_and_rolling_stays_in_the_friction_circle() {
        // Locked, sliding at (3, 4) m/s: F = −μ F_z (0.6, 0.8).
        let f = force::<f64>(
            WheelState::locked(),
            [3.0, 4.0],
            4000.0,
            0.7,
            6e4,
            0.015,
            EPS,
        );
        assert!((f.friction[0] + 0.7 * 4000.0 * 0.6).abs() < 1e-6);
        assert!((f.friction[1] + 0.7 * 4000.0 * 0.8).abs() < 1e-6);
        // Rolling forward with a 0.01 rad slip angle: F_y ≈ −C_α tan α (tanh
        // of 600/2800 = 0.2143 is 0.2111: 1.5 % below linear).
        let c = [10.0, 10.0 * 0.01_f64.tan()];
        let f = force::<f64>(WheelState::rolling(), c, 4000.0, 0.7, 6e4, 0.015, EPS);
        let lin = -6e4 * 0.01_f64.tan();
        assert!((f.friction[1] - 2800.0 * (lin / 2800.0).tanh()).abs() < 1e-9);
        assert!((f.rolling[0] + 0.015 * 4000.0).abs() < 1e-9);
        // Rolling backwards: the rolling resistance points forward.
        let f = force::<f64>(
            WheelState::rolling(),
            [-2.0, 0.0],
            4000.0,
            0.7,
            6e4,
            0.015,
            EPS,
        );
        assert!((f.rolling[0] - 60.0).abs() < 1e-9);
        // Braked at 80 % while sliding sideways: |F| = μ F_z (0.8 and 0.6).
        let w = WheelState::new(WheelMode::Braked { share: 0.8 }, 0.3).unwrap();
        let f = force::<f64>(w, [5.0, 20.0], 4000.0, 0.7, 6e4, 0.0, EPS);
        let m = f.friction[0].hypot(f.friction[1]);
        assert!(m <= 2800.0 * (1.0 + 1e-12) && m > 2799.0, "{m}");
    }
}
