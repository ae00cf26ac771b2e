//! Planar impact mechanics (`physics::planar`, `docs/planar.md`) against values
//! worked out independently: closed forms of a central collinear impact, the
//! sticking condition solved numerically, conservation laws, the inverse map,
//! Kane's paradox, and figures printed by the open pycrash tool
//! (`benches/pycrash_compare.py`, stored in `tests/data/planar_pycrash.json`).

use approx::assert_relative_eq;
use nalgebra::Vector2;
use precrash::physics::planar::{PlanarBody, PlanarError, PlanarImpact, PlanarState};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use serde_json::Value;

fn body(mass: f64, yaw_inertia: f64, rn: f64, rt: f64) -> PlanarBody {
    PlanarBody::vehicle(mass, yaw_inertia, Vector2::new(rn, rt))
}

fn state(vn: f64, vt: f64, yaw_rate: f64) -> PlanarState {
    PlanarState {
        velocity: Vector2::new(vn, vt),
        yaw_rate,
    }
}

/// Linear momentum Σ m_i v_i (N·s, on n/t).
fn momentum(p: &PlanarImpact, s: &[PlanarState; 2]) -> Vector2<f64> {
    p.bodies[0].mass * s[0].velocity + p.bodies[1].mass * s[1].velocity
}

/// Angular momentum about the fixed point `o` (C at the origin, so the CG of
/// vehicle i is at `−r_i`): `Σ I_i Ω_i + m_i (x_i − o) × v_i` (N·m·s).
fn angular_momentum(p: &PlanarImpact, s: &[PlanarState; 2], o: Vector2<f64>) -> f64 {
    (0..2)
        .map(|i| {
            let b = &p.bodies[i];
            let x = -b.contact - o;
            b.yaw_inertia * s[i].yaw_rate + b.mass * (x.x * s[i].velocity.y - x.y * s[i].velocity.x)
        })
        .sum()
}

/// Its scale, for a relative tolerance: Σ |terms|.
fn angular_scale(p: &PlanarImpact, s: &[PlanarState; 2], o: Vector2<f64>) -> f64 {
    (0..2)
        .map(|i| {
            let b = &p.bodies[i];
            let x = -b.contact - o;
            (b.yaw_inertia * s[i].yaw_rate).abs() + b.mass * x.norm() * s[i].velocity.norm()
        })
        .sum()
}

/// A random eccentric geometry with rotation, approaching along n.
fn geometry() -> impl Strategy<Value = PlanarImpact> {
    (
        (800.0..3000.0f64, 0.8..1.6f64, 800.0..3000.0f64, 0.8..1.6f64),
        (-2.5..2.5f64, -1.5..1.5f64, -2.5..2.5f64, -1.5..1.5f64),
        (5.0..25.0f64, -8.0..8.0f64, -0.5..0.5f64),
        (-10.0..5.0f64, -8.0..8.0f64, -0.5..0.5f64),
    )
        .prop_filter_map(
            "approaching",
            |((m1, k1, m2, k2), (a1, b1, a2, b2), (v1n, v1t, o1), (v2n, v2t, o2))| {
                let p = PlanarImpact::new(
                    [
                        body(m1, m1 * k1 * k1, a1, b1),
                        body(m2, m2 * k2 * k2, a2, b2),
                    ],
                    [state(v1n, v1t, o1), state(v2n, v2t, o2)],
                )
                .ok()?;
                (p.approach().x < -1.0).then_some(p)
            },
        )
}

fn config(cases: u32, seed: u64) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

#[test]
fn central_collinear_impact_matches_the_closed_form() {
    // Both CGs on the line of the normal (r_t = 0), velocities along n, μ = 0.
    let (m1, m2, v1, v2) = (1800.0, 1100.0, 16.0, -4.0);
    let p = PlanarImpact::new(
        [body(m1, 3000.0, 2.1, 0.0), body(m2, 1500.0, -1.9, 0.0)],
        [state(v1, 0.0, 0.0), state(v2, 0.0, 0.0)],
    )
    .unwrap();
    for e in [0.0, 0.15, 0.4, 1.0] {
        let o = p.forward(e, 0.0).unwrap();
        // Momentum and restitution alone: v1' = v1 − m2(1+e)(v1−v2)/(m1+m2), etc.
        let v1a = v1 - m2 * (1.0 + e) * (v1 - v2) / (m1 + m2);
        let v2a = v2 + m1 * (1.0 + e) * (v1 - v2) / (m1 + m2);
        assert_relative_eq!(o.after[0].velocity.x, v1a, max_relative = 1e-12);
        assert_relative_eq!(o.after[1].velocity.x, v2a, max_relative = 1e-12);
        assert_eq!(o.after[0].velocity.y, 0.0);
        assert_eq!(o.after[1].velocity.y, 0.0);
        assert_eq!(o.after[0].yaw_rate, 0.0);
        assert_eq!(o.after[1].yaw_rate, 0.0);
        // S_n = m̄ (1 + e)(v1 − v2).
        let mbar = m1 * m2 / (m1 + m2);
        assert_relative_eq!(
            o.impulse.x,
            mbar * (1.0 + e) * (v1 - v2),
            max_relative = 1e-12
        );
        // No slip to oppose: μ₀ = 0 and μ/μ₀ undefined.
        assert_eq!(p.critical_ratio(e).unwrap(), 0.0);
        let c = p.coefficients(&o.impulse).unwrap();
        assert_relative_eq!(c.restitution, e, epsilon = 1e-12);
        assert_eq!(c.ratio_of_critical, None);
    }
}

#[test]
fn central_oblique_critical_ratio_by_hand() {
    // Central (r_t = 0 on both, K_nt = 0) with a tangential approach:
    // μ₀ = K_nn r / (K_tt (1 + e)), K_nn = 1/m1 + 1/m2, K_tt = K_nn + Σ r_n²/I.
    let p = PlanarImpact::new(
        [
            body(1500.0, 2400.0, 1.8, 0.0),
            body(1000.0, 1400.0, -1.2, 0.0),
        ],
        [state(12.0, 3.0, 0.0), state(0.0, -2.0, 0.0)],
    )
    .unwrap();
    let (wn, wt) = (-12.0, -5.0);
    let knn = 1.0 / 1500.0 + 1.0 / 1000.0;
    let ktt = knn + 1.8 * 1.8 / 2400.0 + 1.2 * 1.2 / 1400.0;
    let e = 0.25;
    let mu0 = knn * (wt / wn) / (ktt * (1.0 + e));
    assert_relative_eq!(p.critical_ratio(e).unwrap(), mu0, max_relative = 1e-12);
    // Friction opposes the slip: w_t < 0, so S_t > 0 on vehicle 2.
    assert!(mu0 * wt < 0.0);
    // Carpenter–Welcher scales the stopping impulse by (1 + e): μ_CW = μ₀(0),
    // (1 + e) times critical in a central impact, and w' = −e w.
    let cw = p.carpenter_welcher(e, None).unwrap();
    assert_relative_eq!(cw.y / cw.x / mu0, 1.0 + e, max_relative = 1e-12);
    let w1 = p.relative_velocity(&p.apply(&cw));
    assert_relative_eq!(w1, -e * p.approach(), max_relative = 1e-12);
}

#[test]
fn sticking_at_100_percent_of_critical_ends_with_no_slip() {
    // Eccentric, rotating before the impact.
    let p = PlanarImpact::new(
        [
            body(1650.0, 2900.0, 2.3, 0.7),
            body(1250.0, 1900.0, -0.6, -1.1),
        ],
        [state(14.0, 4.0, 0.35), state(-2.0, -1.5, -0.2)],
    )
    .unwrap();
    let w = p.approach();
    for e in [0.0, 0.1, 0.3] {
        let o = p.forward_of_critical(e, 1.0).unwrap();
        let w1 = p.relative_velocity(&o.after);
        assert!(w1.y.abs() <= 1e-12 * w.norm(), "e = {e}: w_t' = {}", w1.y);
        // Round-off relative to the approach speed (at e = 0 the target is 0).
        assert!(
            (w1.x + e * w.x).abs() <= 1e-12 * w.norm(),
            "e = {e}: w_n' = {}",
            w1.x
        );
        assert_relative_eq!(
            p.coefficients(&o.impulse)
                .unwrap()
                .ratio_of_critical
                .unwrap(),
            1.0,
            max_relative = 1e-12
        );
        // Half of critical leaves slip of the original sign.
        let h = p.forward_of_critical(e, 0.5).unwrap();
        let slip = p.frictionless_slip(e).unwrap();
        assert!(p.relative_velocity(&h.after).y * slip > 0.0);
    }
    // Carpenter–Welcher at e = 0 is Brach at 100 % of critical.
    assert_relative_eq!(
        p.carpenter_welcher(0.0, None).unwrap(),
        p.forward_of_critical(0.0, 1.0).unwrap().impulse,
        max_relative = 1e-12
    );
}

/// w_t' after Brach's law with ratio μ, through the momentum equations.
fn slip_after(p: &PlanarImpact, e: f64, mu: f64) -> f64 {
    p.relative_velocity(&p.forward(e, mu).unwrap().after).y
}

/// The sticking condition w_t'(μ) = 0 solved by bisection on φ = atan μ over
/// the ratios with a positive normal impulse, where w_t' increases with μ.
fn mu0_by_bisection(p: &PlanarImpact, e: f64) -> Option<f64> {
    let k = p.compliance();
    let phik = k[(0, 1)].atan2(k[(0, 0)]);
    let half = std::f64::consts::FRAC_PI_2;
    let (mut lo, mut hi) = ((phik - half).max(-half), (phik + half).min(half));
    let shrink = 1e-9;
    let (a, b) = (lo + shrink, hi - shrink);
    let f = |phi: f64| slip_after(p, e, phi.tan());
    if f(a) > 0.0 || f(b) < 0.0 {
        return None;
    }
    (lo, hi) = (a, b);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some((0.5 * (lo + hi)).tan())
}

proptest! {
    #![proptest_config(config(300, 0x11_0002))]

    #[test]
    fn mu0_closed_form_equals_a_direct_solve(p in geometry(), e in 0.0..1.0f64) {
        let closed = p.critical_ratio(e);
        let numeric = mu0_by_bisection(&p, e);
        match (closed, numeric) {
            (Ok(m0), Some(mn)) => {
                prop_assert!((m0 - mn).abs() <= 1e-9 * (1.0 + m0.abs()), "{m0} vs {mn}");
            }
            (Err(PlanarError::NoCriticalRatio(_)), None) => {}
            other => prop_assert!(false, "closed form and bisection disagree: {other:?}"),
        }
    }

    #[test]
    fn momentum_is_conserved(p in geometry(), e in 0.0..1.0f64, f in 0.0..1.0f64,
                             ox in -20.0..20.0f64, oy in -20.0..20.0f64) {
        let Ok(o) = p.forward_of_critical(e, f) else { return Ok(()) };
        let (g0, g1) = (momentum(&p, &p.before), momentum(&p, &o.after));
        let scale = (0..2).map(|i| p.bodies[i].mass * p.before[i].velocity.norm()).sum::<f64>();
        prop_assert!((g1 - g0).norm() <= 1e-12 * scale, "{g0} → {g1}");
        for point in [Vector2::zeros(), Vector2::new(ox, oy)] {
            let (l0, l1) = (angular_momentum(&p, &p.before, point), angular_momentum(&p, &o.after, point));
            let scale = angular_scale(&p, &p.before, point).max(angular_scale(&p, &o.after, point));
            prop_assert!((l1 - l0).abs() <= 1e-12 * scale, "about {point}: {l0} → {l1}");
        }
        // Energy: the closed form (P13) against the kinetic energies.
        let direct = p.kinetic_energy(&p.before) - p.kinetic_energy(&o.after);
        prop_assert!((p.energy_loss(&o.impulse) - direct).abs() <= 1e-9 * p.kinetic_energy(&p.before));
    }

    #[test]
    fn inverse_of_forward_is_the_identity(p in geometry(), e in 0.0..1.0f64, f in 0.0..1.0f64) {
        let Ok(m0) = p.critical_ratio(e) else { return Ok(()) };
        let mu = f * m0;
        let Ok(o) = p.forward(e, mu) else { return Ok(()) };
        let c = p.coefficients(&o.impulse).unwrap();
        prop_assert!((c.restitution - e).abs() <= 1e-10, "{} vs {e}", c.restitution);
        prop_assert!((c.impulse_ratio - mu).abs() <= 1e-10 * (1.0 + mu.abs()));
        if m0.abs() > 1e-6 {
            let r = c.ratio_of_critical.unwrap();
            prop_assert!((r - f).abs() <= 1e-8, "{r} vs {f}");
        }
    }

    #[test]
    fn constraint_rows_are_the_bounds(p in geometry(), e in 0.0..1.0f64, f in -0.5..1.5f64) {
        let (e_min, e_max) = (0.0, 0.6);
        let rows = match p.constraint_rows(e_min, e_max) {
            Ok(r) => r,
            Err(PlanarError::SlipReversesWithin { e_switch }) => {
                prop_assert!(e_switch > e_min && e_switch < e_max);
                // Each side on its own is linear.
                prop_assert!(p.constraint_rows(e_min, e_switch).is_ok());
                prop_assert!(p.constraint_rows(e_switch, e_max).is_ok());
                return Ok(());
            }
            Err(other) => return Err(TestCaseError::fail(format!("{other}"))),
        };
        let Ok(m0) = p.critical_ratio(e) else { return Ok(()) };
        prop_assume!(m0.abs() > 1e-4);
        let Ok(o) = p.forward(e, f * m0) else { return Ok(()) };
        let s = o.impulse;
        prop_assume!(s.x > 0.0);
        let tol = 1e-9 * s.norm().max(1.0);
        let holds = |r: &precrash::physics::planar::LinearRow| r.violation(&s) <= tol;
        prop_assert!(holds(&rows.restitution_min));
        prop_assume!((e - e_max).abs() > 1e-3);
        prop_assert_eq!(holds(&rows.restitution_max), e <= e_max);
        // Within the bounds and away from the edges, the rows say exactly
        // 0 ≤ μ/μ₀ ≤ 1.
        if e <= e_max && f.abs() > 1e-3 && (f - 1.0).abs() > 1e-3 {
            prop_assert_eq!(holds(&rows.friction_opposes), f >= 0.0);
            prop_assert_eq!(holds(&rows.slip_not_reversed), f <= 1.0);
        }
        prop_assert!(holds(&rows.compression));
    }

    #[test]
    fn constraint_rows_are_linear_in_the_approach_velocity(
        p in geometry(),
        v in (5.0..25.0f64, -8.0..8.0f64, -0.5..0.5f64, -10.0..5.0f64, -8.0..8.0f64, -0.5..0.5f64),
    ) {
        // Same bodies, another pre-impact state: the rows keep a and c, and
        // b = −c·w follows w; slip_side tells whether σ still holds.
        let Ok(q) = PlanarImpact::new(p.bodies, [state(v.0, v.1, v.2), state(v.3, v.4, v.5)]) else {
            return Ok(());
        };
        prop_assume!(q.approach().x < -1.0);
        let (Ok(r1), Ok(r2)) = (p.constraint_rows(0.0, 0.6), q.constraint_rows(0.0, 0.6)) else {
            return Ok(());
        };
        let wq = q.approach();
        let scale = 1e-12 * (1.0 + wq.norm());
        if r1.sigma == r2.sigma {
            for (a, b) in r1.rows().iter().zip(r2.rows()) {
                prop_assert_eq!(a.a, b.a);
                prop_assert_eq!(a.c, b.c);
                prop_assert!((b.b + a.c.dot(&wq)).abs() <= scale * (1.0 + a.c.norm()));
            }
        }
        for row in r2.slip_side {
            prop_assert!(row.b >= -scale, "σ of q holds at q's w");
        }
        let p_side_holds_at_q = r1.slip_side.iter().all(|row| row.c.dot(&wq) <= scale);
        if r1.sigma == r2.sigma {
            prop_assert!(p_side_holds_at_q);
        } else {
            prop_assert!(!p_side_holds_at_q || q.frictionless_slip(0.0).unwrap().abs() < 1e-9);
        }
    }

    #[test]
    fn central_impacts_never_gain_energy(m1 in 800.0..3000.0f64, m2 in 800.0..3000.0f64,
                                         a1 in 0.5..2.5f64, a2 in -2.5..-0.5f64,
                                         vt in -8.0..8.0f64, e in 0.0..1.0f64, f in 0.0..1.0f64) {
        let p = PlanarImpact::new(
            [body(m1, m1, a1, 0.0), body(m2, m2, a2, 0.0)],
            [state(15.0, vt, 0.0), state(0.0, 0.0, 0.0)],
        ).unwrap();
        let o = p.forward_of_critical(e, f).unwrap();
        prop_assert!(p.energy_loss(&o.impulse) >= -1e-9 * p.kinetic_energy(&p.before));
    }
}

/// Kane's paradox: restitution ≤ 1 and friction at most critical, yet energy
/// is gained, in an eccentric impact with small initial slip.
#[test]
fn kanes_paradox_energy_is_gained() {
    // Vehicle 2 struck far from its CG (r_2 = (−1, 2) m, k_2 = 1 m), so the normal
    // impulse turns it and reverses the slip at C; friction then acts along the
    // initial slip w_t = −1 m/s.
    let p = PlanarImpact::new(
        [
            body(1000.0, 1000.0, 0.5, 0.0),
            body(1000.0, 1000.0, -1.0, 2.0),
        ],
        [state(10.0, 0.0, 0.0), state(0.0, -1.0, 0.0)],
    )
    .unwrap();
    let w = p.approach();
    assert_relative_eq!(w, Vector2::new(-10.0, -1.0), epsilon = 1e-12);
    // By hand: K_nn = 0.006, K_nt = 0.002, K_tt = 0.00325, det = 1.55e-5 (m/s per N·s).
    let k = p.compliance();
    assert_relative_eq!(k[(0, 0)], 0.006, epsilon = 1e-15);
    assert_relative_eq!(k[(0, 1)], 0.002, epsilon = 1e-15);
    assert_relative_eq!(k[(1, 1)], 0.00325, epsilon = 1e-15);
    // The slip that friction opposes runs against the initial slip (P11):
    // w_t + K_tn (1 + e)|w_n|/K_nn = −1 + 0.002·2·10/0.006 = +5.667 at e = 1.
    assert_relative_eq!(
        p.frictionless_slip(1.0).unwrap(),
        -1.0 + 0.04 / 0.006,
        max_relative = 1e-12
    );
    // e = 1 at 100 % of critical: w' = (10, 0), T_L = −S_t* w_t / 2 with
    // S_t* = (K_nt (1 + e) w_n − K_nn w_t)/det = −0.034/1.55e-5 N·s.
    let o = p.forward_of_critical(1.0, 1.0).unwrap();
    let st = -0.034 / 1.55e-5;
    assert_relative_eq!(o.impulse.y, st, max_relative = 1e-12);
    let gain = -p.energy_loss(&o.impulse);
    assert_relative_eq!(gain, -st / 2.0, max_relative = 1e-12);
    assert!(gain > 1000.0, "energy gained: {gain} J");
    assert_relative_eq!(
        p.kinetic_energy(&o.after) - p.kinetic_energy(&p.before),
        gain,
        max_relative = 1e-9
    );
    // Every linear row holds: only the energy constraint rules this impulse out.
    let rows = p.constraint_rows(0.0, 1.0).unwrap();
    for r in rows.rows() {
        assert!(r.violation(&o.impulse) <= 1e-9 * o.impulse.norm());
    }
    // The restitution above which 100 % of critical gains energy, by bisection
    // on T_L(e); at e = 0 energy is lost.
    let loss = |e: f64| p.energy_loss(&p.forward_of_critical(e, 1.0).unwrap().impulse);
    assert!(loss(0.0) > 0.0);
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if loss(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    // Closed form of the threshold (docs/planar.md, "Kane's paradox"): with
    // S* = K⁻¹(−(1+e) w_n, −w_t), T_L = ½ (1+e)(1−e)|w_n| S_n* − ½ w_t S_t* = 0,
    // S_n* = (K_tt (1+e)|w_n| + K_nt w_t)/det, S_t* = −(K_nt (1+e)|w_n| + K_nn w_t)/det.
    let (wn_abs, wt) = (10.0, -1.0);
    let tl = |e: f64| {
        let sn = (0.00325 * (1.0 + e) * wn_abs + 0.002 * wt) / 1.55e-5;
        let st = -(0.002 * (1.0 + e) * wn_abs + 0.006 * wt) / 1.55e-5;
        0.5 * (1.0 - e) * wn_abs * sn - 0.5 * wt * st
    };
    assert!(tl(lo) > -1e-6 && tl(hi) < 1e-6, "{} {}", tl(lo), tl(hi));
    assert!(lo > 0.5 && lo < 1.0, "threshold e = {lo}");
}

#[test]
fn degenerate_inputs_give_documented_errors() {
    // Separating at C: no restitution, no μ₀, no rows.
    let p = PlanarImpact::new(
        [
            body(1500.0, 2000.0, 1.0, 0.0),
            body(1500.0, 2000.0, -1.0, 0.0),
        ],
        [state(-1.0, 0.0, 0.0), state(0.0, 0.0, 0.0)],
    )
    .unwrap();
    assert!(matches!(p.forward(0.2, 0.0), Err(PlanarError::NotApproaching(w)) if w == 1.0));
    assert!(matches!(
        p.critical_ratio(0.2),
        Err(PlanarError::NotApproaching(_))
    ));
    assert!(matches!(
        p.constraint_rows(0.0, 0.5),
        Err(PlanarError::NotApproaching(_))
    ));
    assert!(matches!(
        p.coefficients(&Vector2::new(100.0, 0.0)),
        Err(PlanarError::NotApproaching(_))
    ));
    // Touching, w_n = 0 exactly: not approaching either.
    let q = PlanarImpact::new(p.bodies, [state(0.0, 3.0, 0.0), state(0.0, 0.0, 0.0)]).unwrap();
    assert!(matches!(q.forward(0.2, 0.0), Err(PlanarError::NotApproaching(w)) if w == 0.0));
    // Bad bounds and non-finite input.
    let r = PlanarImpact::new(p.bodies, [state(5.0, 0.0, 0.0), state(0.0, 0.0, 0.0)]).unwrap();
    assert!(matches!(
        r.constraint_rows(0.5, 0.2),
        Err(PlanarError::BadBounds(..))
    ));
    assert!(matches!(
        r.constraint_rows(f64::NAN, 0.2),
        Err(PlanarError::BadBounds(..))
    ));
    let mut bodies = p.bodies;
    bodies[0].yaw_inertia = f64::INFINITY;
    assert_eq!(
        PlanarImpact::new(bodies, p.before),
        Err(PlanarError::InvalidBody(0))
    );
    // Sticking would need a pulling normal impulse (K_tt (1 + e) − K_nt r ≤ 0):
    // no μ₀, and the direct solve finds no root either. Kane's geometry with
    // r = w_t/w_n = 5 > K_tt/K_nt = 1.625.
    let kane = PlanarImpact::new(
        [
            body(1000.0, 1000.0, 0.5, 0.0),
            body(1000.0, 1000.0, -1.0, 2.0),
        ],
        [state(1.0, 0.0, 0.0), state(0.0, -5.0, 0.0)],
    )
    .unwrap();
    assert!(matches!(
        kane.critical_ratio(0.0),
        Err(PlanarError::NoCriticalRatio(_))
    ));
    assert_eq!(mu0_by_bisection(&kane, 0.0), None);
    assert!(matches!(
        kane.forward_of_critical(0.0, 1.0),
        Err(PlanarError::NoCriticalRatio(_))
    ));
    let c = kane.coefficients(&Vector2::new(100.0, 10.0)).unwrap();
    assert_eq!((c.critical_ratio, c.ratio_of_critical), (None, None));
    // A ratio with no separating normal impulse: K_nn + μ K_nt ≤ 0.
    let s = PlanarImpact::new(
        [
            body(1000.0, 1000.0, 0.0, 0.0),
            body(1000.0, 1000.0, -2.0, 2.0),
        ],
        [state(10.0, 0.0, 0.0), state(0.0, 0.0, 0.0)],
    )
    .unwrap();
    let k = s.compliance();
    let mu = -2.0 * k[(0, 0)] / k[(0, 1)];
    assert!(matches!(
        s.forward(0.1, mu),
        Err(PlanarError::NotCompressive(_))
    ));
}

/// Figures printed by the open pycrash tool (Carpenter–Welcher IMPC,
/// `pycrash.impc.impc_calcs`), written by `benches/pycrash_compare.py`:
/// in sliding and at e = 0 without sliding the law is Brach's.
#[test]
fn agrees_with_pycrash_where_the_laws_agree() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/planar_pycrash.json"
    ))
    .unwrap();
    let data: Value = serde_json::from_str(&text).unwrap();
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 4);
    let f = |v: &Value| v.as_f64().unwrap();
    for c in cases {
        let b = c["bodies"].as_array().unwrap();
        let s = c["before"].as_array().unwrap();
        let p = PlanarImpact::new(
            [0, 1].map(|i| {
                body(
                    f(&b[i]["mass"]),
                    f(&b[i]["yaw_inertia"]),
                    f(&b[i]["contact"][0]),
                    f(&b[i]["contact"][1]),
                )
            }),
            [0, 1].map(|i| {
                state(
                    f(&s[i]["velocity"][0]),
                    f(&s[i]["velocity"][1]),
                    f(&s[i]["yaw_rate"]),
                )
            }),
        )
        .unwrap();
        let e = f(&c["e"]);
        let friction = f(&c["friction"]);
        // Brach's own law, independently of carpenter_welcher: sliding at
        // μ = ±friction, else (e = 0) 100 % of critical.
        let brach = match c["regime"].as_str().unwrap() {
            "sliding" => {
                let sign = f(&c["pycrash"]["impulse"][1]).signum();
                p.forward(e, sign * friction).unwrap()
            }
            "sticking" => {
                assert_eq!(e, 0.0);
                p.forward_of_critical(0.0, 1.0).unwrap()
            }
            other => panic!("regime {other}"),
        };
        let py = &c["pycrash"];
        let tol = 1e-9;
        assert_relative_eq!(brach.impulse.x, f(&py["impulse"][0]), max_relative = tol);
        assert_relative_eq!(brach.impulse.y, f(&py["impulse"][1]), max_relative = tol);
        for i in 0..2 {
            let a = &py["after"][i];
            assert_relative_eq!(
                brach.after[i].velocity.x,
                f(&a["velocity"][0]),
                max_relative = tol,
                epsilon = 1e-9
            );
            assert_relative_eq!(
                brach.after[i].velocity.y,
                f(&a["velocity"][1]),
                max_relative = tol,
                epsilon = 1e-9
            );
            assert_relative_eq!(
                brach.after[i].yaw_rate,
                f(&a["yaw_rate"]),
                max_relative = tol,
                epsilon = 1e-9
            );
        }
        assert_relative_eq!(
            p.carpenter_welcher(e, Some(friction)).unwrap(),
            brach.impulse,
            max_relative = tol
        );
    }
}
