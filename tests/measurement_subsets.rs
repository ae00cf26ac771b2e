//! Measurements as they come (issue 12): any subset of the post-impact
//! components, a post-impact speed magnitude, an EDR Δv with the
//! longitudinal component alone or at the module's position off the CG, and
//! a pre-impact speed both bounded and measured (`docs/case-format.md`,
//! `docs/evidence.md`).
//!
//! Round trips: the truth is the forward model's collision of
//! `cases/forward-example.toml` (or a car into a barrier worked out by
//! hand), only a subset is measured, with noise within σ from a fixed seed;
//! the reconstruction must hold the truth in its 95 % interval and say
//! honestly whether the subset decides the speeds.

use std::path::Path;

use nalgebra::Vector3;
use precrash::case;
use precrash::estimation::{Reconstruction, Settings, Status, Uncertainty, reconstruct_with};
use precrash::internals::problem::{
    DEPARTURE_SPEED_FLOOR, Observable, Problem, departure_prediction, point_delta_v,
};
use precrash::physics::{Collision, frame};
use precrash::rng::SplitMix64;

/// `cases/forward-example.toml`: a van (1) and a saloon (2), restitution
/// 0.1, θ = −3, θ_b = 0.2; true speeds 20 and 15 m/s.
const FORWARD: &str = r#"
name = "oblique-offset"
model = "rigid3d"
[impact]
normal = 10.0
restitution = 0.1
theta = -3.0
theta_b = 0.2
[[vehicles]]
label = "Van"
mass = 1800.0
inertia = [600.0, 3000.0, 3300.0]
speed = 20.0
heading = 30.0
contact = [2.0, 0.7, 0.2]
[[vehicles]]
label = "Saloon"
mass = 1300.0
inertia = [450.0, 1900.0, 2100.0]
speed = 15.0
heading = -150.0
contact = [1.9, -0.6, -0.1]
"#;

const TRUE_SPEEDS: [f64; 2] = [20.0, 15.0];

/// The recorder module of the saloon: behind and left of its CG, above it.
const MODULE: [f64; 3] = [-0.5, 0.3, 0.2];

fn truth() -> Collision {
    let fwd = case::from_str(FORWARD, Path::new("forward.toml")).unwrap();
    precrash::forward::collision(&fwd).unwrap().0
}

/// The truth's post-impact body-frame velocity, rates, and Δv of the CG
/// (pre-impact body frame) of vehicle `i`.
fn post(c: &Collision, i: usize) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let after = c.after()[i];
    let h = c.before[i].heading;
    let dv = frame::to_body(h, &(after.velocity - c.before[i].velocity));
    (
        after.velocity_body(),
        after.angular_velocity.expect("contact points given"),
        dv,
    )
}

/// Noise within ±σ, uniform, from the seeded generator.
fn noisy(g: &mut SplitMix64, x: f64, sigma: f64) -> f64 {
    x + sigma * (2.0 * g.uniform() - 1.0)
}

/// The two-vehicle case: speeds unknown in [0, 60] m/s (the saloon's as
/// `saloon_speed` where given), headings and both contact points known
/// (the saloon's `saloon_contact = false` drops it), and the given
/// measurement tables of each vehicle.
fn two_vehicles(
    van: &str,
    saloon: &str,
    saloon_speed: Option<&str>,
    saloon_contact: bool,
) -> String {
    format!(
        r#"name = "subset"
model = "rigid3d"
[impact]
normal = 10.0
[[vehicles]]
label = "Van"
mass = 1800.0
inertia = [600.0, 3000.0, 3300.0]
speed = {{ min = 0.0, max = 60.0 }}
heading = 30.0
contact = [2.0, 0.7, 0.2]
{van}
[[vehicles]]
label = "Saloon"
mass = 1300.0
inertia = [450.0, 1900.0, 2100.0]
speed = {speed}
heading = -150.0
{contact}
{saloon}
"#,
        speed = saloon_speed.unwrap_or("{ min = 0.0, max = 60.0 }"),
        contact = if saloon_contact {
            "contact = [1.9, -0.6, -0.1]"
        } else {
            ""
        },
    )
}

/// The van's post-impact velocity (body, 3 components, σ 0.05 m/s) and,
/// with `rates`, its rates (σ 0.05 rad/s), noisy.
fn van_after(g: &mut SplitMix64, c: &Collision, rates: bool) -> String {
    let (v, w, _) = post(c, 0);
    let mut s = format!(
        "[vehicles.after]\nframe = \"body\"\nvelocity = [{}, {}, {}]\nvelocity_sigma = 0.05\n",
        noisy(g, v.x, 0.05),
        noisy(g, v.y, 0.05),
        noisy(g, v.z, 0.05)
    );
    if rates {
        s += &format!(
            "angular_velocity = [{}, {}, {}]\nangular_velocity_sigma = 0.05\n",
            noisy(g, w.x, 0.05),
            noisy(g, w.y, 0.05),
            noisy(g, w.z, 0.05)
        );
    }
    s
}

fn read(text: &str) -> case::Case {
    case::from_str(text, Path::new("subset.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn run(text: &str) -> Reconstruction {
    let u = Uncertainty {
        profiles: true,
        ..Uncertainty::default()
    };
    reconstruct_with(&read(text), &Settings::default(), &u).unwrap()
}

/// The reported 95 % interval of vehicle `i`'s speed holds `truth`.
fn holds(r: &Reconstruction, i: usize, truth: f64) {
    let e = &r.vehicles[i].speed;
    let ci = e
        .ci95()
        .unwrap_or_else(|| panic!("speed {} has no interval: {}", i + 1, r.status_detail));
    assert!(
        ci.lo <= truth && truth <= ci.hi,
        "speed {}: truth {truth} outside [{}, {}] ({:?}); estimate {} ({})",
        i + 1,
        ci.lo,
        ci.hi,
        ci.method,
        e.value,
        r.status_detail
    );
}

/// Both speeds' intervals hold the truth.
fn holds_both(r: &Reconstruction) {
    for (i, &v) in TRUE_SPEEDS.iter().enumerate() {
        holds(r, i, v);
    }
}

fn used(r: &Reconstruction, key: &str) -> bool {
    r.residuals.iter().any(|x| x.key == key)
}

// ---- round trips ----

#[test]
fn one_velocity_component_of_the_saloon_with_the_van_measured() {
    let c = truth();
    let mut g = SplitMix64::new(12);
    let (v, _, _) = post(&c, 1);
    let saloon = format!(
        "[vehicles.after]\nframe = \"body\"\nvelocity = {{ x = {} }}\nvelocity_sigma = {{ x = 0.05 }}\n",
        noisy(&mut g, v.x, 0.05)
    );
    let r = run(&two_vehicles(
        &van_after(&mut g, &c, true),
        &saloon,
        None,
        true,
    ));
    assert_eq!(r.status, Status::Converged, "{}", r.status_detail);
    assert!(used(&r, "vehicles[1].after.velocity.x"));
    // Only x of the saloon is in the fit: 6 van rows and 1 saloon row.
    assert_eq!(r.residuals.len(), 7);
    holds_both(&r);
}

#[test]
fn a_post_impact_speed_magnitude_alone() {
    // The one nonlinear new row: five noise draws, each must hold the truth.
    let c = truth();
    for seed in 7..12 {
        let mut g = SplitMix64::new(seed);
        let v = c.after()[1].velocity;
        let speed = noisy(&mut g, v.x.hypot(v.y), 0.05);
        let saloon = format!("[vehicles.after]\nspeed = {{ value = {speed}, sigma = 0.05 }}\n");
        let r = run(&two_vehicles(
            &van_after(&mut g, &c, true),
            &saloon,
            None,
            true,
        ));
        assert_eq!(
            r.status,
            Status::Converged,
            "seed {seed}: {}",
            r.status_detail
        );
        assert!(used(&r, "vehicles[1].after.speed"));
        holds_both(&r);
    }
}

/// The saloon's yaw rate alone says nothing of its own speed: the
/// restitution bound, not the data, limits it; with its recorded pre-crash
/// speed (bounded and measured) the same data converge.
#[test]
fn a_yaw_rate_alone_leaves_the_speed_to_a_bound_until_it_is_recorded() {
    let c = truth();
    let mut g = SplitMix64::new(3);
    let (_, w, _) = post(&c, 1);
    let saloon = format!(
        "[vehicles.after]\nangular_velocity = [{}]\nangular_velocity_sigma = 0.05\n",
        noisy(&mut g, w.z, 0.05)
    );
    let van = van_after(&mut g, &c, true);
    let r = run(&two_vehicles(&van, &saloon, None, true));
    assert_eq!(r.status, Status::BoundLimited, "{}", r.status_detail);
    assert!(
        r.status_detail.contains("speed 2 (Saloon)"),
        "{}",
        r.status_detail
    );
    assert!(used(&r, "vehicles[1].after.angular_velocity[0]"));
    assert!(
        r.vehicles[1].speed.sigma.is_none(),
        "no ± where a bound decides"
    );
    holds_both(&r);

    let recorded = noisy(&mut g, 15.0, 0.5);
    let speed = format!("{{ min = 0.0, max = 60.0, value = {recorded}, sigma = 0.5 }}");
    let r = run(&two_vehicles(&van, &saloon, Some(&speed), true));
    assert_eq!(r.status, Status::Converged, "{}", r.status_detail);
    assert!(used(&r, "vehicles[1].speed"));
    holds_both(&r);
    // The yaw rate adds nothing on the saloon's speed: the recorder decides it.
    let s = r.vehicles[1].speed.sigma.unwrap();
    assert!((s - 0.5).abs() < 0.01, "σ {s}");
}

/// The saloon's longitudinal Δv alone fixes the impulse but not its speed:
/// limited by the restitution bound, the truth inside the profile range.
#[test]
fn an_edr_longitudinal_delta_v_alone_in_two_vehicles() {
    let c = truth();
    let mut g = SplitMix64::new(5);
    let (_, _, dv) = post(&c, 1);
    let saloon = format!(
        "[vehicles.edr]\ndelta_v = {{ x = {} }}\ndelta_v_sigma = 0.3\n",
        noisy(&mut g, dv.x, 0.3)
    );
    let r = run(&two_vehicles(
        &van_after(&mut g, &c, true),
        &saloon,
        None,
        true,
    ));
    assert_eq!(r.status, Status::BoundLimited, "{}", r.status_detail);
    assert!(used(&r, "vehicles[1].edr.delta_v.x"));
    holds_both(&r);
}

/// A car into a barrier, restitution 0.1 given: by hand v = −Δv_x/1.1.
fn barrier(edr: &str, extra: &str, restitution: &str) -> String {
    format!(
        r#"name = "barrier"
model = "rigid3d"
[impact]
normal = 0.0
{restitution}
[[vehicles]]
label = "Car"
mass = 1500.0
inertia = [500.0, 2400.0, 2600.0]
heading = 0.0
contact = [2.0, 0.0, 0.0]
speed = {{ min = 0.0, max = 60.0 }}
{extra}
[vehicles.edr]
{edr}
[[vehicles]]
label = "Barrier"
kind = "fixed"
width = 4.0
"#
    )
}

#[test]
fn an_edr_longitudinal_delta_v_alone_into_a_barrier() {
    // Truth: 15 m/s, e = 0.1 → Δv_x = −16.5 m/s.
    let mut g = SplitMix64::new(11);
    let dv = noisy(&mut g, -16.5, 0.3);
    let text = barrier(
        &format!("delta_v = {{ x = {dv} }}\ndelta_v_sigma = {{ x = 0.3 }}"),
        "",
        "restitution = 0.1",
    );
    let r = run(&text);
    assert_eq!(r.status, Status::Converged, "{}", r.status_detail);
    assert!((r.vehicles[0].speed.value - (-dv / 1.1)).abs() < 1e-4);
    let s = r.vehicles[0].speed.sigma.unwrap();
    assert!((s - 0.3 / 1.1).abs() < 1e-3, "σ {s}");
    holds(&r, 0, 15.0);
}

/// The saloon's recorder sits off its CG: its Δv is the CG's plus Δω × p.
/// Predicted there, the data fit; taken at the CG they would not.
#[test]
fn an_edr_off_the_cg_round_trip() {
    let c = truth();
    let mut g = SplitMix64::new(21);
    let (_, w, dv) = post(&c, 1);
    let p = Vector3::from(MODULE);
    // Δv_CG + Δω × p written out (docs/evidence.md), not through the code's helper.
    let at_module = Vector3::new(
        dv.x + w.y * p.z - w.z * p.y,
        dv.y + w.z * p.x - w.x * p.z,
        0.0,
    );
    let v = c.after()[1].velocity;
    let edr = |position: bool, g: &mut SplitMix64| {
        format!(
            "[vehicles.after]\nspeed = {{ value = {}, sigma = 0.05 }}\n[vehicles.edr]\ndelta_v = [{}, {}]\ndelta_v_sigma = 0.1\n{}",
            noisy(g, v.x.hypot(v.y), 0.05),
            noisy(g, at_module.x, 0.1),
            noisy(g, at_module.y, 0.1),
            if position {
                format!("position = [{}, {}, {}]\n", p.x, p.y, p.z)
            } else {
                String::new()
            }
        )
    };
    let van = van_after(&mut g, &c, false);
    let r = run(&two_vehicles(&van, &edr(true, &mut g.clone()), None, true));
    assert_eq!(r.status, Status::Converged, "{}", r.status_detail);
    assert!(r.chi2 < 3.0 * r.dof.max(1) as f64, "χ² {}", r.chi2);
    assert!(used(&r, "vehicles[1].edr.delta_v[0]") && used(&r, "vehicles[1].edr.delta_v[1]"));
    holds_both(&r);
    // The same numbers taken at the CG: |Δω × p| ≈ 1.4 m/s against σ 0.1.
    let off = (at_module - dv).xy().norm();
    assert!(off > 1.0, "the module's offset matters: {off}");
    let r = run(&two_vehicles(&van, &edr(false, &mut g.clone()), None, true));
    assert!(
        r.chi2 > 25.0,
        "at the CG the data cannot fit: χ² {}",
        r.chi2
    );
}

/// Without the saloon's contact point its rotation is not predicted: a
/// module off the CG is listed as not used, naming the missing key, never
/// taken at the CG instead.
#[test]
fn an_edr_off_the_cg_without_the_rotation_is_not_used() {
    let saloon = "[vehicles.after]\nspeed = { value = 9.5, sigma = 0.05 }\n[vehicles.edr]\ndelta_v = [-12.0, 4.6]\ndelta_v_sigma = 0.1\nposition = [-0.5, 0.3, 0.2]\n";
    let c = truth();
    let mut g = SplitMix64::new(1);
    let text = two_vehicles(&van_after(&mut g, &c, false), saloon, None, false);
    let p = Problem::from_case(&read(&text)).unwrap();
    for key in ["vehicles[1].edr.delta_v[0]", "vehicles[1].edr.delta_v[1]"] {
        let u = p
            .unused
            .iter()
            .find(|u| u.key == key)
            .unwrap_or_else(|| panic!("{key} not listed as unused: {:?}", p.unused));
        assert!(u.reason.contains("vehicles[1].contact"), "{}", u.reason);
        assert!(!p.measurements.iter().any(|m| m.key == key));
    }
    assert_eq!(p.edr_positions, [None, None]);
    // A module at the CG needs no rotation: used as before.
    let at_cg = saloon.replace("position = [-0.5, 0.3, 0.2]\n", "");
    let text = two_vehicles(&van_after(&mut g, &c, false), &at_cg, None, false);
    let p = Problem::from_case(&read(&text)).unwrap();
    assert!(
        p.measurements
            .iter()
            .any(|m| m.key == "vehicles[1].edr.delta_v[0]")
    );
}

/// Post-impact speed near zero (a barrier test that stops the car, e = 0):
/// the speed magnitude and the course are singular there. Truth by hand:
/// 15 m/s, Δv = −15 m/s, v' = 0.
#[test]
fn a_car_stopped_by_a_barrier_with_speed_and_course_measured() {
    let mut g = SplitMix64::new(2);
    let dv = noisy(&mut g, -15.0, 0.3);
    let speed = noisy(&mut g, 0.0, 0.2).abs();
    // A course read from marks of a car that barely moved: 90° off any rebound.
    let extra = format!(
        "departure = {{ value = 90.0, sigma = 10.0 }}\n[vehicles.after]\nspeed = {{ value = {speed}, sigma = 0.2 }}"
    );
    let text = barrier(
        &format!("delta_v = {{ x = {dv} }}\ndelta_v_sigma = 0.3"),
        &extra,
        "",
    );
    let r = run(&text);
    // The car stops (e = 0) and the noisy data push the answer onto
    // restitution ≥ 0: the answer holds it with equality, so the speed is
    // limited by that bound and its 95 % profile range is the answer, not a
    // ± (docs/inverse.md, "Statuses"). The earlier CONVERGED came from the
    // active flags of the last Gauss–Newton step's QP, not of the answer.
    assert_eq!(r.status, Status::BoundLimited, "{}", r.status_detail);
    assert!(
        r.status_detail.contains("restitution ≥ 0"),
        "{}",
        r.status_detail
    );
    assert!(r.chi2.is_finite() && r.residuals.iter().all(|x| x.normalized.is_finite()));
    holds(&r, 0, 15.0);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("not clearly above zero")),
        "{:?}",
        r.warnings
    );
    // The estimate leaves the car below the course's speed floor: said too.
    assert!(
        r.warnings.iter().any(|w| w.contains("only partly defined")),
        "{:?}",
        r.warnings
    );
}

/// The planar model takes the plan view of the module's position: its
/// height needs no roll or pitch rate, which that model does not predict.
#[test]
fn a_planar_edr_module_is_taken_in_plan_view() {
    let text = two_vehicles(
        "[vehicles.after]\nframe = \"body\"\nvelocity = [12.4, 6.1]\nvelocity_sigma = 0.05\n",
        "[vehicles.edr]\ndelta_v = [-12.0, 4.6]\ndelta_v_sigma = 0.1\nposition = [-0.5, 0.3, 0.2]\n",
        None,
        true,
    )
    .replace("model = \"rigid3d\"", "model = \"planar\"");
    let p = Problem::from_case(&read(&text)).unwrap();
    assert_eq!(p.edr_positions[1], Some(Vector3::new(-0.5, 0.3, 0.0)));
    assert!(
        p.unused.iter().all(|u| !u.key.contains("edr")),
        "{:?}",
        p.unused
    );
}

// ---- predictions by hand ----

/// The problem at the true state of `FORWARD`, and its predictions.
fn predictions_at_truth(text: &str) -> (Problem, Vec<(String, f64)>) {
    let c = truth();
    let p = Problem::from_case(&read(text)).unwrap();
    let mut s = p.fixed;
    s.speeds = TRUE_SPEEDS;
    s.set_impulse(c.impulse.ntb);
    let pred = p.predict(&s);
    let rows = p
        .measurements
        .iter()
        .zip(pred.iter())
        .map(|(m, &x)| (m.key.clone(), x))
        .collect();
    (p, rows)
}

#[test]
fn the_module_delta_v_is_the_cg_delta_v_plus_the_rotation_cross_the_position() {
    // By hand: Δv_CG = (−10, 1, 0), Δω = (0.1, −0.2, 1.5), p = (0.5, 0.3, 0.2):
    // Δω × p = (−0.2·0.2 − 1.5·0.3, 1.5·0.5 − 0.1·0.2, 0.1·0.3 + 0.2·0.5)
    //        = (−0.49, 0.73, 0.13).
    let d = point_delta_v(
        &Vector3::new(-10.0, 1.0, 0.0),
        &Vector3::new(0.1, -0.2, 1.5),
        &Vector3::new(0.5, 0.3, 0.2),
    );
    assert!((d - Vector3::new(-10.49, 1.73, 0.13)).norm() < 1e-12, "{d}");

    // In the fit, against the forward model's collision, with the rates it
    // predicts: (Δω × p)_x = ω_y p_z − ω_z p_y, (Δω × p)_y = ω_z p_x − ω_x p_z.
    let c = truth();
    let (_, w, dv) = post(&c, 1);
    let p = MODULE;
    let want = [
        dv.x + w.y * p[2] - w.z * p[1],
        dv.y + w.z * p[0] - w.x * p[2],
    ];
    let saloon = "[vehicles.edr]\ndelta_v = [-12.0, 4.6]\ndelta_v_sigma = 0.1\nposition = [-0.5, 0.3, 0.2]\n";
    let (problem, rows) = predictions_at_truth(&two_vehicles(
        "[vehicles.after]\nspeed = { value = 13.8, sigma = 0.1 }\n",
        saloon,
        None,
        true,
    ));
    assert_eq!(problem.edr_positions[1], Some(Vector3::from(MODULE)));
    for (axis, key) in ["vehicles[1].edr.delta_v[0]", "vehicles[1].edr.delta_v[1]"]
        .iter()
        .enumerate()
    {
        let got = rows.iter().find(|(k, _)| k == key).unwrap().1;
        assert!(
            (got - want[axis]).abs() < 1e-9,
            "{key}: {got} vs {}",
            want[axis]
        );
    }
}

#[test]
fn the_speed_magnitude_is_the_horizontal_speed_of_the_cg() {
    let c = truth();
    let v = c.after()[0].velocity;
    let text = two_vehicles(
        "[vehicles.after]\nspeed = { value = 13.8, sigma = 0.1 }\n",
        "[vehicles.after]\nangular_velocity = [5.9]\nangular_velocity_sigma = 0.1\n",
        None,
        true,
    );
    let (problem, rows) = predictions_at_truth(&text);
    let m = problem
        .measurements
        .iter()
        .find(|m| m.key == "vehicles[0].after.speed")
        .unwrap();
    assert_eq!(m.observable, Observable::HorizontalSpeed { vehicle: 0 });
    assert!(!m.observable.is_affine());
    let got = rows
        .iter()
        .find(|(k, _)| k == "vehicles[0].after.speed")
        .unwrap()
        .1;
    // Van: v' = (7.663166, 11.432092) m/s in the ground frame (forward).
    assert!(
        (got - v.x.hypot(v.y)).abs() < 1e-9 && (got - 13.7627).abs() < 1e-3,
        "{got}"
    );
}

#[test]
fn the_course_residual_stays_bounded_near_zero_speed() {
    let measured = 1.0;
    // Above the floor: the course itself, atan2(v_y, v_x).
    let p = departure_prediction(3.0, 4.0, measured);
    assert!((p - 4.0f64.atan2(3.0)).abs() < 1e-15);
    // Below it: measured + Δ |v| / v_f; at rest, the measurement itself.
    let (vx, vy) = (0.3 * 0.5f64.cos(), 0.3 * 0.5f64.sin());
    let p = departure_prediction(vx, vy, measured);
    assert!((p - (measured + (0.5 - 1.0) * 0.3 / DEPARTURE_SPEED_FLOOR)).abs() < 1e-15);
    assert_eq!(departure_prediction(0.0, 0.0, measured), measured);
    // Continuous at the floor.
    let a = departure_prediction(DEPARTURE_SPEED_FLOOR * (1.0 - 1e-12), 0.0, measured);
    let b = departure_prediction(DEPARTURE_SPEED_FLOOR * (1.0 + 1e-12), 0.0, measured);
    assert!((a - b).abs() < 1e-9);
}

#[test]
fn unmeasured_components_are_not_in_the_fit() {
    let text = two_vehicles(
        "[vehicles.after]\nframe = \"ground\"\nvelocity = { x = 7.6, z = 0.6 }\nvelocity_sigma = { x = 0.05, z = 0.1 }\n",
        "[vehicles.after]\nangular_velocity = [-1.0, 0.5, 5.9]\nangular_velocity_sigma = [0.1, 0.1, 0.05]\n",
        None,
        true,
    );
    let case = read(&text);
    let after = case.vehicles[0].after.as_ref().unwrap();
    assert_eq!(after.velocity_axes, vec![0, 2]);
    assert_eq!(after.velocity[1].sigma, 0.1);
    let p = Problem::from_case(&case).unwrap();
    let keys: Vec<&str> = p.measurements.iter().map(|m| m.key.as_str()).collect();
    assert_eq!(
        keys,
        [
            "vehicles[0].after.velocity.x",
            "vehicles[0].after.velocity.z",
            "vehicles[1].after.angular_velocity[0]",
            "vehicles[1].after.angular_velocity[1]",
            "vehicles[1].after.angular_velocity[2]",
        ]
    );
    assert!(p.measurements.iter().all(|m| !matches!(
        m.observable,
        Observable::Velocity {
            vehicle: 0,
            axis: 1,
            ..
        }
    )));
}

// ---- bad input ----

fn rejected(text: &str, key: &str, parts: &[&str]) {
    let e = case::from_str(text, Path::new("bad.toml"))
        .err()
        .unwrap_or_else(|| panic!("accepted:\n{text}"))
        .to_string();
    assert!(e.contains(&format!("key `{key}`")), "{e}");
    for p in parts {
        assert!(e.contains(p), "{e}\n  missing: {p}");
    }
}

fn saloon_with(table: &str) -> String {
    two_vehicles(
        "[vehicles.after]\nframe = \"body\"\nvelocity = [12.4, 6.1, 0.6]\nvelocity_sigma = 0.05\n",
        table,
        None,
        true,
    )
}

#[test]
fn an_empty_after_table_names_the_key() {
    rejected(
        &saloon_with("[vehicles.after]\n"),
        "vehicles[1].after",
        &["empty", "velocity", "speed", "angular_velocity"],
    );
}

#[test]
fn sigma_tables_must_match_the_components() {
    rejected(
        &saloon_with(
            "[vehicles.after]\nframe = \"body\"\nvelocity = { x = 4.4 }\nvelocity_sigma = { x = 0.05, y = 0.05 }\n",
        ),
        "vehicles[1].after.velocity_sigma.y",
        &["not a component given"],
    );
    rejected(
        &saloon_with(
            "[vehicles.after]\nframe = \"body\"\nvelocity = { x = 4.4, y = 8.4 }\nvelocity_sigma = { x = 0.05 }\n",
        ),
        "vehicles[1].after.velocity_sigma.y",
        &["missing"],
    );
    rejected(
        &saloon_with(
            "[vehicles.after]\nframe = \"body\"\nvelocity = { x = 4.4 }\nvelocity_sigma = [0.05]\n",
        ),
        "vehicles[1].after.velocity_sigma",
        &["found a list"],
    );
    rejected(
        &saloon_with(
            "[vehicles.after]\nframe = \"body\"\nvelocity = [4.4, 8.4]\nvelocity_sigma = { x = 0.05, y = 0.05 }\n",
        ),
        "vehicles[1].after.velocity_sigma",
        &["array form"],
    );
    rejected(
        &saloon_with(
            "[vehicles.after]\nangular_velocity = [5.9]\nangular_velocity_sigma = [0.05, 0.05]\n",
        ),
        "vehicles[1].after.angular_velocity_sigma",
        &["a list of 1", "found 2 value(s)"],
    );
    rejected(
        &saloon_with("[vehicles.edr]\ndelta_v = { x = -10.0 }\ndelta_v_sigma = { y = 0.3 }\n"),
        "vehicles[1].edr.delta_v_sigma.y",
        &["not a component given"],
    );
}

#[test]
fn unknown_component_names_are_refused() {
    rejected(
        &saloon_with(
            "[vehicles.after]\nframe = \"body\"\nvelocity = { vx = 4.4 }\nvelocity_sigma = 0.05\n",
        ),
        "vehicles[1].after.velocity.vx",
        &["unknown key", "\"x\", \"y\", \"z\""],
    );
    rejected(
        &saloon_with("[vehicles.edr]\ndelta_v = { z = -1.0 }\ndelta_v_sigma = 0.3\n"),
        "vehicles[1].edr.delta_v.z",
        &["unknown key", "\"x\", \"y\""],
    );
    rejected(
        &saloon_with("[vehicles.after]\nframe = \"body\"\nvelocity = {}\nvelocity_sigma = 0.05\n"),
        "vehicles[1].after.velocity",
        &["empty table"],
    );
    rejected(
        &saloon_with("[vehicles.edr]\ndelta_v = [-10.0]\ndelta_v_sigma = 0.3\n"),
        "vehicles[1].edr.delta_v",
        &["expected 2 components", "{ x, y }", "found 1 component(s)"],
    );
}

#[test]
fn a_velocity_needs_its_frame_and_a_speed_is_a_magnitude() {
    rejected(
        &saloon_with("[vehicles.after]\nvelocity = { x = 4.4 }\nvelocity_sigma = 0.05\n"),
        "vehicles[1].after.frame",
        &["missing"],
    );
    rejected(
        &saloon_with("[vehicles.after]\nframe = \"body\"\nspeed = { value = 9.5, sigma = 0.1 }\n"),
        "vehicles[1].after.frame",
        &["given without velocity"],
    );
    rejected(
        &saloon_with("[vehicles.after]\nspeed = { value = -9.5, sigma = 0.1 }\n"),
        "vehicles[1].after.speed.value",
        &["≥ 0"],
    );
    rejected(
        &saloon_with("[vehicles.after]\nspeed = 9.5\n"),
        "vehicles[1].after.speed",
        &["standard deviation"],
    );
    rejected(
        &saloon_with(
            "[vehicles.edr]\ndelta_v = { x = -10.0 }\ndelta_v_sigma = 0.3\nposition = [0.1, 0.2]\n",
        ),
        "vehicles[1].edr.position",
        &["[x, y, z]", "found 2 component(s)"],
    );
}

#[test]
fn a_bounded_and_measured_speed_is_checked() {
    let with = |speed: &str| {
        two_vehicles(
            "[vehicles.after]\nframe = \"body\"\nvelocity = [12.4, 6.1, 0.6]\nvelocity_sigma = 0.05\n",
            "[vehicles.after]\nspeed = { value = 9.5, sigma = 0.1 }\n",
            Some(speed),
            true,
        )
    };
    rejected(
        &with("{ min = 30.0, max = 10.0, value = 15.0, sigma = 0.5 }"),
        "vehicles[1].speed",
        &["min ≤ max", "found min 30 > max 10"],
    );
    rejected(
        &with("{ min = 0.0, max = 10.0, value = 15.0, sigma = 0.5 }"),
        "vehicles[1].speed.value",
        &["within [min, max]", "found 15"],
    );
    rejected(
        &with("{ min = 0.0, max = 30.0, value = 15.0 }"),
        "vehicles[1].speed.sigma",
        &["missing"],
    );
    rejected(
        &with("{ min = 0.0, value = 15.0, sigma = 0.5 }"),
        "vehicles[1].speed.max",
        &["missing"],
    );
    rejected(
        &with("{ min = 0.0, max = 30.0, value = 15.0, sigma = 0.0 }"),
        "vehicles[1].speed.sigma",
        &["> 0"],
    );
    rejected(
        &with("{ min = 0.0, max = 30.0, value = 15.0, sigma = 0.5, mode = 1 }"),
        "vehicles[1].speed.mode",
        &["unknown key"],
    );
    // Accepted: the unknown within its bounds and one more measurement.
    let case = read(&with(
        "{ min = 10.0, max = 30.0, value = 15.0, sigma = 0.5 }",
    ));
    let v = &case.vehicles[1];
    assert_eq!(
        v.speed,
        case::Quantity::Bounded {
            min: 10.0,
            max: 30.0
        }
    );
    assert_eq!(
        v.evidence.recorded_speed,
        Some(case::Measured {
            value: 15.0,
            sigma: 0.5
        })
    );
    let p = Problem::from_case(&case).unwrap();
    let s = p.param(precrash::estimation::ParamKind::Speed(1)).unwrap();
    assert_eq!((s.lower, s.upper), (10.0, 30.0));
    assert!(
        p.measurements
            .iter()
            .any(|m| m.key == "vehicles[1].speed" && m.value == 15.0)
    );
}
