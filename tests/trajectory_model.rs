//! The post-impact motion model (`src/physics/trajectory`, `docs/trajectory.md`)
//! against hand calculations: every expected value is derived in the comments.
//!
//! The sliding and rolling forces are regularised near zero speed (T1, T3):
//! `F = μ F_z v/√(v² + ε²)`. For motion along a line at deceleration `a`
//! scaled by that factor, `dv/dt = −a v/√(v² + ε²)`, the distance and time
//! from `v₀` to the stop speed `v_s` and on through the stop's tail (T14, the
//! last `v_s` at the deceleration of that instant, `a_s = a v_s/√(v_s² + ε²)`)
//! have closed forms (`docs/trajectory.md`, "Regularisation bias"):
//!
//!     d = [v₀ √(v₀² + ε²) + ε² asinh(v₀/ε) − ε² asinh(v_s/ε)] / (2a)
//!     t = [√(v₀² + ε²) − ε ln((ε + √(v₀² + ε²))/v₀) + ε ln((ε + √(v_s² + ε²))/v_s)] / a
//!
//! (x dx = −√(v² + ε²) dv / a integrated, plus the tail v_s²/(2 a_s); the time
//! from ∫ √(v² + ε²)/(a v) dv plus v_s/a_s). The simulation must meet these
//! to the integrator's error, and the Coulomb values (ε = 0) `v₀²/(2a)`,
//! `v₀/a` to the regularisation's bias computed from them.

use num_dual::Dual64;
use precrash::physics::runout::G;
use precrash::physics::trajectory::{
    Options, PlanarState, Surface, TrajectoryError, TrajectoryVehicle, WheelMode, WheelSchedule,
    WheelState, simulate,
};

const M: f64 = 1500.0;
const IZ: f64 = 2500.0;
const MU: f64 = 0.7;

fn car() -> TrajectoryVehicle {
    TrajectoryVehicle::new(M, IZ, 1.2, 1.5, 1.5).unwrap()
}

fn all(s: WheelState) -> [WheelSchedule; 4] {
    std::array::from_fn(|_| WheelSchedule::constant(s))
}

fn state(vx: f64, vy: f64, w: f64) -> PlanarState {
    PlanarState {
        x: 0.0,
        y: 0.0,
        heading: 0.0,
        vx,
        vy,
        yaw_rate: w,
    }
}

fn reg_distance(v0: f64, a: f64, eps: f64, vs: f64) -> f64 {
    (v0 * v0.hypot(eps) + eps * eps * (v0 / eps).asinh() - eps * eps * (vs / eps).asinh())
        / (2.0 * a)
}

fn reg_time(v0: f64, a: f64, eps: f64, vs: f64) -> f64 {
    let r0 = v0.hypot(eps);
    let rs = vs.hypot(eps);
    (r0 - eps * ((eps + r0) / v0).ln() + eps * ((eps + rs) / vs).ln()) / a
}

/// Front wheels rolling (steered 0.1 rad to the left), rear wheels locked.
fn mixed() -> [WheelSchedule; 4] {
    let front = WheelState::new(WheelMode::Rolling, 0.1).unwrap();
    [
        WheelSchedule::constant(front),
        WheelSchedule::constant(front),
        WheelSchedule::constant(WheelState::locked()),
        WheelSchedule::constant(WheelState::locked()),
    ]
}

#[test]
fn locked_straight_stops_at_v2_over_2mug() {
    // v₀ = 20 m/s, μ = 0.7, level, all wheels locked, no rotation: a = μg =
    // 6.864655 m/s², d = v₀²/(2μg) = 400/13.72931 = 29.134749 m,
    // t = v₀/(μg) = 2.913475 s.
    let o = Options::default();
    let r = simulate(
        &car(),
        &all(WheelState::locked()),
        &Surface::new(MU).unwrap(),
        &state(20.0, 0.0, 0.0),
        &o,
    )
    .unwrap();
    let a = MU * G;
    assert!(r.stopped);
    assert!((29.134_749 - 400.0 / (2.0 * a)).abs() < 1e-6);
    // Regularised closed form (ε = 0.05, v_s = 0.1): d = (400.00125 +
    // 0.016712 − 0.003609)/13.72931 = 29.135794 m, t = (20.0000625 −
    // 0.000125 + 0.0240606)/6.864655 = 2.916970 s. RK4 integrates a constant
    // deceleration exactly; the error left is the stop's location (1e-12)
    // and the ε-factor's variation over a step: within 1 µm.
    let (eps, vs) = (o.slide_smoothing, o.stop_speed);
    assert!(
        (r.rest.x - reg_distance(20.0, a, eps, vs)).abs() < 1e-6,
        "{}",
        r.rest.x
    );
    assert!((r.rest.x - 29.135_794).abs() < 1e-6);
    assert!(
        (r.time - reg_time(20.0, a, eps, vs)).abs() < 1e-6,
        "{}",
        r.time
    );
    // Coulomb: the bias of the regularisation is +1.05 mm and +3.5 ms here.
    assert!((r.rest.x - 400.0 / (2.0 * a)).abs() < 2e-3);
    assert!((r.time - 20.0 / a).abs() < 5e-3);
    assert_eq!((r.rest.y, r.rest.heading), (0.0, 0.0));
    // All ½ m v₀² = 300 kJ goes into friction, none into rolling resistance.
    assert!((r.work.friction - 300_000.0).abs() < 1e-3);
    assert_eq!(r.work.rolling, 0.0);
    // The path runs from the start to the rest pose.
    assert_eq!(r.path.first().unwrap().x, 0.0);
    assert_eq!(r.path.last().unwrap().x, r.rest.x);
}

#[test]
fn locked_pure_spin_decays_linearly() {
    // A car with a = b = 1.35 m, track 1.5 m: every wheel at
    // r = √(1.35² + 0.75²) = 1.544345 m with F_z = mg/4, so a pure spin
    // stays a pure spin (the wheel forces ⊥ r_i cancel in sum). Friction
    // torque T = Σ μ F_z,i r_i = μ m g r = 0.7·1500·9.80665·1.544345 =
    // 15902.09 N·m, α = T/I_z = 6.360835 rad/s²: ω falls linearly and stops at
    // t = ω₀/α, having turned Δψ = ω₀²/(2α).
    let car = TrajectoryVehicle::new(M, IZ, 1.35, 1.35, 1.5).unwrap();
    let r_w = 1.35_f64.hypot(0.75);
    let alpha = MU * M * G * r_w / IZ;
    assert!((alpha - 6.360_835).abs() < 1e-6);
    let o = Options::default();
    for w0 in [3.0, 12.0] {
        let r = simulate(
            &car,
            &all(WheelState::locked()),
            &Surface::new(MU).unwrap(),
            &state(0.0, 0.0, w0),
            &o,
        )
        .unwrap();
        assert!(
            r.rest.x.abs() < 1e-9 && r.rest.y.abs() < 1e-9,
            "{:?}",
            r.rest
        );
        // Regularised: each wheel's speed w = r ω obeys dw/dt = −A w/√(w² + ε²)
        // with A = α r, and the stop (T12) comes at ω L/2 = v_s, i.e. at
        // w_s = r v_s/1.35: the closed forms above in w, the angle d_w / r.
        let (a_w, w_s) = (alpha * r_w, r_w * o.stop_speed / 1.35);
        let (eps, w0r) = (o.slide_smoothing, w0 * r_w);
        let turn = reg_distance(w0r, a_w, eps, w_s) / r_w;
        let time = reg_time(w0r, a_w, eps, w_s);
        assert!(
            (r.rest.heading - turn).abs() < 1e-6,
            "{} {turn}",
            r.rest.heading
        );
        assert!((r.time - time).abs() < 1e-6, "{} {time}", r.time);
        // Coulomb: ω₀ = 3: Δψ = 9/12.72167 = 0.707453 rad, t = 0.471636 s;
        // the regularisation adds 0.34 mrad and 2.1 ms, within 1 mrad and 5 ms.
        let coulomb = w0 * w0 / (2.0 * alpha);
        assert!(
            (r.rest.heading - coulomb).abs() < 1e-3,
            "{}",
            r.rest.heading - coulomb
        );
        assert!((r.time - w0 / alpha).abs() < 5e-3);
        // All of ½ I ω₀² goes into friction.
        let ke = 0.5 * IZ * w0 * w0;
        assert!(
            (r.work.friction - ke).abs() < 1e-6 * ke,
            "{} {ke}",
            r.work.friction
        );
    }
    // ω₀ = 12 rad/s turns 144/12.72 = 11.32 rad, more than a turn: the rest
    // heading is not wrapped (docs/trajectory.md, "Heading").
    let r = simulate(
        &car,
        &all(WheelState::locked()),
        &Surface::new(MU).unwrap(),
        &state(0.0, 0.0, 12.0),
        &o,
    )
    .unwrap();
    assert!(r.rest.heading > std::f64::consts::TAU);
}

#[test]
fn energy_goes_into_friction_and_rolling_resistance() {
    // Sliding and spinning (v = (15, 3) m/s, ω = 1.5 rad/s), front wheels
    // rolling and steered, rear wheels locked, load transfer from a 0.55 m CG:
    // ½ m |v|² + ½ I ω² = ½·1500·234 + ½·2500·2.25 = 175500 + 2812.5 =
    // 178312.5 J must equal friction + rolling-resistance work (T9), up to
    // the integrator's error and the stop's tail (½ m v_s² = 7.5 J at most,
    // itself booked by the tail's powers).
    let car = car().with_cg_height(0.55).unwrap();
    let r = simulate(
        &car,
        &mixed(),
        &Surface::new(MU).unwrap(),
        &state(15.0, 3.0, 1.5),
        &Options::default(),
    )
    .unwrap();
    let ke = 178_312.5;
    assert!(r.stopped);
    assert!(r.work.friction > 0.0 && r.work.rolling > 0.0);
    let sum = r.work.friction + r.work.rolling;
    assert!((sum - ke).abs() < 1e-5 * ke, "{sum} vs {ke}");
    assert_eq!(r.work.grade, 0.0);
    // All locked, same start: no rolling work, all friction.
    let r = simulate(
        &car,
        &all(WheelState::locked()),
        &Surface::new(MU).unwrap(),
        &state(15.0, 3.0, 1.5),
        &Options::default(),
    )
    .unwrap();
    assert_eq!(r.work.rolling, 0.0);
    assert!(
        (r.work.friction - ke).abs() < 1e-5 * ke,
        "{}",
        r.work.friction
    );
}

#[test]
fn free_rolling_decelerates_at_crr_g() {
    // Free rolling, straight, c_rr = 0.02: the only force is the rolling
    // resistance c_rr F_z against the motion, a = c_rr g = 0.196133 m/s², so
    // x(t) = v₀ t − ½ a t² and the car stops at v₀²/(2a) = 25/0.392266 =
    // 63.732 m after v₀/a = 25.49 s. Regularised (the closed forms): d =
    // (25.00125 + 0.013246 − 0.003609)/0.392266 = 63.760 m: at this small
    // deceleration the bias ε²(½ + asinh(v₀/ε) − asinh(v_s/ε))/(2a) is 2.8 cm.
    let car = car().with_rolling_resistance(0.02).unwrap();
    let o = Options::default();
    let r = simulate(
        &car,
        &all(WheelState::rolling()),
        &Surface::new(MU).unwrap(),
        &state(5.0, 0.0, 0.0),
        &o,
    )
    .unwrap();
    let a = 0.02 * G;
    assert!(r.stopped);
    assert_eq!((r.rest.y, r.rest.heading), (0.0, 0.0));
    assert_eq!(r.work.friction, 0.0);
    let (eps, vs) = (o.slide_smoothing, o.stop_speed);
    assert!((r.rest.x - reg_distance(5.0, a, eps, vs)).abs() < 1e-6);
    assert!((r.time - reg_time(5.0, a, eps, vs)).abs() < 1e-5);
    assert!((r.rest.x - 25.0 / (2.0 * a)).abs() < 0.03, "{}", r.rest.x);
    // Constant deceleration on the way: at t ≈ 5, 10, 15 s the path lies on
    // v₀ t − ½ a t². The ε-factor 1 − ε²/(2v²) lowers the deceleration by
    // δa = a ε²/(2v²); δx(T) = ∫₀ᵀ (T − t) δa dt is 1.8 mm at T = 15 s
    // (v from 5 down to 2.06 m/s): 3 mm.
    for target in [5.0, 10.0, 15.0] {
        let p = r
            .path
            .iter()
            .min_by(|p, q| (p.t - target).abs().total_cmp(&(q.t - target).abs()))
            .unwrap();
        let x = 5.0 * p.t - 0.5 * a * p.t * p.t;
        assert!((p.x - x).abs() < 3e-3, "t = {}: {} vs {x}", p.t, p.x);
    }
}

#[test]
fn uphill_stops_shorter() {
    // 5 % grade along +X, α = atan 0.05 = 2.862°, all wheels locked, v₀ = 20:
    // uphill a = g (μ cos α + sin α) = 9.80665 (0.7·0.998752 + 0.049938) =
    // 7.34578 m/s², d = 400/14.69157 = 27.2264 m; downhill
    // a = g (μ cos α − sin α) = 6.37635, d = 31.3659 m (runout::deceleration).
    let alpha = 0.05_f64.atan();
    let surface = Surface::new(MU).unwrap().with_grade([0.05, 0.0]).unwrap();
    let o = Options::default();
    let up = simulate(
        &car(),
        &all(WheelState::locked()),
        &surface,
        &state(20.0, 0.0, 0.0),
        &o,
    )
    .unwrap();
    let a_up = G * (MU * alpha.cos() + alpha.sin());
    // The regularisation acts on the friction part only (1.0 mm on the level,
    // less here): 2 mm.
    assert!(
        (up.rest.x - 400.0 / (2.0 * a_up)).abs() < 2e-3,
        "{}",
        up.rest.x
    );
    assert!((up.time - 20.0 / a_up).abs() < 5e-3);
    let mut down_start = state(-20.0, 0.0, 0.0);
    down_start.heading = std::f64::consts::PI;
    let down = simulate(
        &car(),
        &all(WheelState::locked()),
        &surface,
        &down_start,
        &o,
    )
    .unwrap();
    let a_down = G * (MU * alpha.cos() - alpha.sin());
    assert!(
        (down.rest.x + 400.0 / (2.0 * a_down)).abs() < 2e-3,
        "{}",
        down.rest.x
    );
    assert!(up.rest.x < -down.rest.x);
    // Gravity's work is −m g sin α · (distance along the slope), and
    // ½ m v₀² + W_grade = W_friction.
    let w = -M * G * alpha.sin() * up.rest.x;
    assert!((up.work.grade - w).abs() < 1e-6 * w.abs());
    assert!((300_000.0 + up.work.grade - up.work.friction).abs() < 1e-2);
    assert!(down.work.grade > 0.0);
    // The same grade turned to +Y with the car heading +Y: the same stop.
    let surface_y = Surface::new(MU).unwrap().with_grade([0.0, 0.05]).unwrap();
    let mut s = state(0.0, 20.0, 0.0);
    s.heading = std::f64::consts::FRAC_PI_2;
    let r = simulate(&car(), &all(WheelState::locked()), &surface_y, &s, &o).unwrap();
    assert!((r.rest.y - up.rest.x).abs() < 1e-9 && r.rest.x.abs() < 1e-9);
}

#[test]
fn mirrored_start_gives_mirrored_rest() {
    // Mirroring in the X axis: (x, y, ψ, v_x, v_y, ω) → (x, −y, −ψ, v_x, −v_y,
    // −ω), left and right wheels swapped and steer angles negated; the car is
    // left-right symmetric, so the rest pose mirrors exactly.
    let car = car().with_cg_height(0.55).unwrap();
    let steer = |d: f64| WheelState::new(WheelMode::Braked { share: 0.3 }, d).unwrap();
    let wheels = |d: f64, left: WheelState, right: WheelState| {
        [
            WheelSchedule::constant(steer(d)),
            WheelSchedule::constant(steer(d)),
            WheelSchedule::new(vec![(0.0, WheelState::rolling()), (0.4, left)]).unwrap(),
            WheelSchedule::constant(right),
        ]
    };
    let surface = Surface::new(MU).unwrap();
    let o = Options::default();
    let start = PlanarState {
        x: 1.0,
        y: 2.0,
        heading: 0.4,
        vx: 14.0,
        vy: 5.0,
        yaw_rate: -1.2,
    };
    let mirrored = PlanarState {
        y: -2.0,
        heading: -0.4,
        vy: -5.0,
        yaw_rate: 1.2,
        ..start
    };
    let lock = WheelState::locked();
    let roll = WheelState::rolling();
    let a = simulate(&car, &wheels(0.15, lock, roll), &surface, &start, &o).unwrap();
    // Mirrored: rear left ↔ rear right, so the left wheel rolls, the right
    // one rolls then locks at 0.4 s.
    let b_wheels = [
        WheelSchedule::constant(steer(-0.15)),
        WheelSchedule::constant(steer(-0.15)),
        WheelSchedule::constant(roll),
        WheelSchedule::new(vec![(0.0, roll), (0.4, lock)]).unwrap(),
    ];
    let b = simulate(&car, &b_wheels, &surface, &mirrored, &o).unwrap();
    assert!(a.stopped && b.stopped);
    assert!(
        (a.rest.x - b.rest.x).abs() < 1e-9,
        "{:?} {:?}",
        a.rest,
        b.rest
    );
    assert!((a.rest.y + b.rest.y).abs() < 1e-9);
    assert!((a.rest.heading + b.rest.heading).abs() < 1e-9);
    assert!((a.time - b.time).abs() < 1e-9);
}

fn dual_state(s: &PlanarState, seed: usize) -> PlanarState<Dual64> {
    let d = |v: f64, k: usize| Dual64::new(v, if k == seed { 1.0 } else { 0.0 });
    PlanarState {
        x: d(s.x, 0),
        y: d(s.y, 1),
        heading: d(s.heading, 2),
        vx: d(s.vx, 3),
        vy: d(s.vy, 4),
        yaw_rate: d(s.yaw_rate, 5),
    }
}

#[test]
fn dual_derivatives_match_finite_differences() {
    let o = Options::default();
    // Straight, locked: d = v₀²/(2μg) so ∂d/∂v₀ = v₀/(μg) = 2.913475 s;
    // regularised, ∂d/∂v₀ = √(v₀² + ε²)/(μg) (the closed form's derivative),
    // 3·10⁻⁶ above it.
    let s = state(20.0, 0.0, 0.0);
    let surface = Surface::new(Dual64::from(MU)).unwrap();
    let r = simulate(
        &car(),
        &all(WheelState::locked()),
        &surface,
        &dual_state(&s, 3),
        &o,
    )
    .unwrap();
    let exact = 20.0 / (MU * G);
    assert!(
        (r.rest.x.eps - exact).abs() < 1e-5 * exact,
        "{}",
        r.rest.x.eps
    );
    let x_at = |v: f64| {
        simulate(
            &car(),
            &all(WheelState::locked()),
            &Surface::new(MU).unwrap(),
            &state(v, 0.0, 0.0),
            &o,
        )
        .unwrap()
        .rest
        .x
    };
    let h = 1e-3;
    let fd = (x_at(20.0 + h) - x_at(20.0 - h)) / (2.0 * h);
    assert!(
        (r.rest.x.eps - fd).abs() < 1e-4 * fd.abs(),
        "{} {fd}",
        r.rest.x.eps
    );

    // Sliding, spinning, mixed wheels, load transfer: the rest pose's
    // derivatives with respect to v_x and to μ against central differences.
    let car = car().with_cg_height(0.55).unwrap();
    let s = state(15.0, 3.0, 1.5);
    let run = |s: &PlanarState, mu: f64| {
        simulate(&car, &mixed(), &Surface::new(mu).unwrap(), s, &o)
            .unwrap()
            .rest
    };
    let d = simulate(&car, &mixed(), &surface, &dual_state(&s, 3), &o).unwrap();
    let h = 1e-4;
    let (p, m) = (
        run(&state(15.0 + h, 3.0, 1.5), MU),
        run(&state(15.0 - h, 3.0, 1.5), MU),
    );
    for (dual, fd) in [
        (d.rest.x.eps, (p.x - m.x) / (2.0 * h)),
        (d.rest.y.eps, (p.y - m.y) / (2.0 * h)),
        (d.rest.heading.eps, (p.heading - m.heading) / (2.0 * h)),
    ] {
        assert!(
            (dual - fd).abs() < 1e-4 * fd.abs().max(1e-2),
            "{dual} vs {fd}"
        );
    }
    let surface_mu = Surface::new(Dual64::new(MU, 1.0)).unwrap();
    let s_d = dual_state(&s, usize::MAX);
    let d = simulate(&car, &mixed(), &surface_mu, &s_d, &o).unwrap();
    let (p, m) = (run(&s, MU + h), run(&s, MU - h));
    for (dual, fd) in [
        (d.rest.x.eps, (p.x - m.x) / (2.0 * h)),
        (d.rest.y.eps, (p.y - m.y) / (2.0 * h)),
        (d.rest.heading.eps, (p.heading - m.heading) / (2.0 * h)),
    ] {
        assert!(
            (dual - fd).abs() < 1e-4 * fd.abs().max(1e-2),
            "{dual} vs {fd}"
        );
    }
}

#[test]
fn friction_zone_by_the_piecewise_energy_balance() {
    // μ₁ = 0.7 on the road, μ₂ = 0.3 for X ≥ 10 m; straight, locked, from
    // X = 0 at 20 m/s. Wheel i (static share s_i, at x_i from the CG) is on μ₁
    // until the CG has moved 10 − x_i: ½ m v₀² = m g Σ s_i [μ₁ (10 − x_i) +
    // μ₂ (d − 10 + x_i)] for d beyond the last crossing, and Σ s_i x_i = 0
    // (the CG is the load centroid), so
    //   d = (v₀²/(2g) − (μ₁ − μ₂)·10)/μ₂ = (20.394324 − 4)/0.3 = 54.6477 m.
    // The front and rear axles cross at different times but left and right
    // together: no yaw.
    let mu2 = 0.3;
    let zone = vec![[10.0, -50.0], [500.0, -50.0], [500.0, 50.0], [10.0, 50.0]];
    let surface = Surface::new(MU).unwrap().with_zone(zone, mu2).unwrap();
    let r = simulate(
        &car(),
        &all(WheelState::locked()),
        &surface,
        &state(20.0, 0.0, 0.0),
        &Options::default(),
    )
    .unwrap();
    let d = (400.0 / (2.0 * G) - (MU - mu2) * 10.0) / mu2;
    assert!((d - 54.6477).abs() < 1e-4);
    // The zone's edge is blended over 0.5 m (T15), which keeps ∫ μ ds across
    // it; the regularisation's bias at μ₂ (a = 2.94 m/s²) is
    // ε²(½ + asinh(17/ε) − asinh(v_s/ε))/(2a) = 2.4 mm: 5 mm.
    assert!((r.rest.x - d).abs() < 5e-3, "{} vs {d}", r.rest.x);
    assert_eq!((r.rest.y, r.rest.heading), (0.0, 0.0));
    // The blend makes μ smooth along the path, so the rest is differentiable
    // across the edge: ∂d/∂v₀ = v₀/(g μ₂) = 20/2.941995 = 6.79811 s, and
    // ∂d/∂μ₂ = −(d − 10)/μ₂ = −148.826 m (from d μ₂ = v₀²/(2g) − (μ₁ − μ₂)·10).
    let zone = vec![[10.0, -50.0], [500.0, -50.0], [500.0, 50.0], [10.0, 50.0]];
    let zoned = |eps: f64| {
        Surface::new(Dual64::from(MU))
            .unwrap()
            .with_zone(zone.clone(), Dual64::new(mu2, eps))
            .unwrap()
    };
    let s = state(20.0, 0.0, 0.0);
    let dv = simulate(
        &car(),
        &all(WheelState::locked()),
        &zoned(0.0),
        &dual_state(&s, 3),
        &Options::default(),
    )
    .unwrap();
    let dmu = simulate(
        &car(),
        &all(WheelState::locked()),
        &zoned(1.0),
        &dual_state(&s, usize::MAX),
        &Options::default(),
    )
    .unwrap();
    // The bias of the regularisation (2.4 mm of 44.6 m beyond the edge) sets
    // the relative tolerance: 2·10⁻⁴.
    let ddv = 20.0 / (G * mu2);
    assert!(
        (dv.rest.x.eps - ddv).abs() < 2e-4 * ddv,
        "{} vs {ddv}",
        dv.rest.x.eps
    );
    let ddmu = -(d - 10.0) / mu2;
    assert!(
        (dmu.rest.x.eps - ddmu).abs() < 2e-4 * ddmu.abs(),
        "{} vs {ddmu}",
        dmu.rest.x.eps
    );
}

#[test]
fn halved_step_moves_the_rest_pose_by_microns() {
    // The stated error (docs/trajectory.md, "Step and error"): on the mixed
    // sliding/spinning case the rest pose at 5 ms and at 2.5 ms agree within
    // 0.1 mm and 0.1 mrad.
    let car = car().with_cg_height(0.55).unwrap();
    let surface = Surface::new(MU).unwrap();
    let s = state(15.0, 3.0, 1.5);
    let a = simulate(&car, &mixed(), &surface, &s, &Options::default()).unwrap();
    let half = Options {
        step: 0.0025,
        ..Options::default()
    };
    let b = simulate(&car, &mixed(), &surface, &s, &half).unwrap();
    let dp = (a.rest.x - b.rest.x).hypot(a.rest.y - b.rest.y);
    assert!(dp < 1e-4, "{dp}");
    assert!((a.rest.heading - b.rest.heading).abs() < 1e-4);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let surface = Surface::new(MU).unwrap();
    let w = all(WheelState::locked());
    let mut s = state(20.0, 0.0, 0.0);
    s.vy = f64::NAN;
    assert_eq!(
        simulate(&car(), &w, &surface, &s, &Options::default()),
        Err(TrajectoryError::NotFinite("initial vy"))
    );
    let s = state(20.0, 0.0, 0.0);
    for o in [
        Options {
            step: 0.0,
            ..Options::default()
        },
        Options {
            stop_speed: -1.0,
            ..Options::default()
        },
        Options {
            max_time: 1e9,
            ..Options::default()
        },
    ] {
        assert!(simulate(&car(), &w, &surface, &s, &o).is_err());
    }
    assert!(Surface::new(f64::NAN).is_err());
    // Absurd but finite input: an error, not a panic nor a NaN rest pose.
    let r = simulate(
        &car(),
        &w,
        &surface,
        &state(1e200, 0.0, 1e200),
        &Options::default(),
    );
    assert_eq!(
        r.err(),
        Some(TrajectoryError::NotFinite("initial speed squared"))
    );
    assert!(TrajectoryVehicle::new(-1.0, IZ, 1.2, 1.5, 1.5).is_err());
    // Below the stop speed at separation: at rest there, at once.
    let r = simulate(
        &car(),
        &w,
        &surface,
        &state(0.05, 0.0, 0.0),
        &Options::default(),
    )
    .unwrap();
    assert!(r.stopped && r.time == 0.0 && r.rest.x == 0.0);
}

fn mode(k: u8, share: f64) -> WheelMode {
    match k % 3 {
        0 => WheelMode::Rolling,
        1 => WheelMode::Braked { share },
        _ => WheelMode::Locked,
    }
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(13),
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    })]
    /// Any separation state and wheel states, with load transfer, on a
    /// grade: the motion ends (or runs to max_time) without error, and
    /// ½ m |V₀|² + ½ I ω₀² + W_grade = W_friction + W_rolling (T9) to 10⁻⁵
    /// of the initial energy at rest; the friction and rolling work are ≥ 0.
    #[test]
    fn energy_balance_holds_for_any_start(
        vx in -25.0..25.0f64, vy in -10.0..10.0f64, w in -4.0..4.0f64,
        heading in -3.0..3.0f64, modes in proptest::array::uniform4(0u8..3),
        share in 0.0..1.0f64, steer in -0.5..0.5f64, grade in -0.08..0.08f64,
    ) {
        let car = car().with_cg_height(0.55).unwrap();
        let wheels: [WheelSchedule; 4] = std::array::from_fn(|i| {
            let d = if i < 2 { steer } else { 0.0 };
            WheelSchedule::constant(WheelState::new(mode(modes[i], share), d).unwrap())
        });
        let surface = Surface::new(MU).unwrap().with_grade([grade, 0.5 * grade]).unwrap();
        let s = PlanarState { x: 0.0, y: 0.0, heading, vx, vy, yaw_rate: w };
        let r = simulate(&car, &wheels, &surface, &s, &Options::default()).unwrap();
        let ke = 0.5 * M * (vx * vx + vy * vy) + 0.5 * IZ * w * w;
        proptest::prop_assert!(r.work.friction >= -1e-9 && r.work.rolling >= -1e-9);
        proptest::prop_assert!(r.rest.x.is_finite() && r.rest.heading.is_finite());
        if r.stopped {
            let balance = ke + r.work.grade - r.work.friction - r.work.rolling;
            proptest::prop_assert!(balance.abs() < 1e-5 * ke.max(1.0), "{balance} of {ke}");
        }
    }
}

#[test]
fn dual_jacobian_of_the_rest_pose_matches_central_differences() {
    // The later fit needs ∂(rest x, y, ψ, time)/∂(x₀, y₀, ψ₀, v_x, v_y, ω):
    // every column from one Dual64 run, against a central difference of the
    // f64 runs (h = 10⁻⁵ on each component), on the mixed, load-transfer case.
    let car = car().with_cg_height(0.55).unwrap();
    let surface = Surface::new(MU).unwrap();
    let dual_surface = Surface::new(Dual64::from(MU)).unwrap();
    let o = Options::default();
    let s = PlanarState {
        x: 3.0,
        y: -2.0,
        heading: 0.7,
        vx: 12.0,
        vy: 6.0,
        yaw_rate: -1.8,
    };
    let bump = |k: usize, h: f64| {
        let mut v = [s.x, s.y, s.heading, s.vx, s.vy, s.yaw_rate];
        v[k] += h;
        PlanarState {
            x: v[0],
            y: v[1],
            heading: v[2],
            vx: v[3],
            vy: v[4],
            yaw_rate: v[5],
        }
    };
    let out = |r: &precrash::physics::trajectory::Trajectory| {
        [r.rest.x, r.rest.y, r.rest.heading, r.time]
    };
    let h = 1e-5;
    for k in 0..6 {
        let d = simulate(&car, &mixed(), &dual_surface, &dual_state(&s, k), &o).unwrap();
        let dual = [d.rest.x.eps, d.rest.y.eps, d.rest.heading.eps, d.time.eps];
        let p = out(&simulate(&car, &mixed(), &surface, &bump(k, h), &o).unwrap());
        let m = out(&simulate(&car, &mixed(), &surface, &bump(k, -h), &o).unwrap());
        for j in 0..4 {
            let fd = (p[j] - m[j]) / (2.0 * h);
            assert!(
                (dual[j] - fd).abs() < 1e-4 * fd.abs().max(1e-2),
                "∂out{j}/∂in{k}: {} vs {fd}",
                dual[j]
            );
        }
    }
}
