//! Honest at bounds (`docs/uncertainty.md`, "At a bound"): where an active
//! bound or inequality, not the data, decides a speed, the status says so,
//! no ± is given, and the profile range is the answer.

use crate::common;

use std::path::Path;

use precrash::case;
use precrash::estimation::{Settings, Status, Uncertainty, reconstruct, reconstruct_with};

/// A car into an immovable wall (10⁷ kg), its recorder's Δv = −17.9 m/s
/// (σ 0.3) the only measurement of it, restitution free in [0, 1]. For a
/// central impact Δv = −(1 + e) v, so the data give v = 17.9/(1 + e): any
/// speed from 8.95 to 17.9 m/s fits exactly. By hand, the 95 % profile range
/// ends where Δχ² = 1.96²: at e = 1, 2v = 17.9 − 1.96·0.3, v = 8.656 m/s; at
/// e = 0, v = 17.9 + 1.96·0.3 = 18.488 m/s.
const WALL: &str = r#"
name = "car-into-wall-edr"
model = "rigid3d"
[impact]
normal = 0.0
[[vehicles]]
label = "Car"
mass = 1400.0
inertia = [500.0, 2200.0, 2400.0]
heading = 0.0
speed = { min = 0.0, max = 60.0 }
contact = [2.2, 0.0, 0.0]
[vehicles.edr]
delta_v = [-17.9, 0.0]
delta_v_sigma = 0.3
[[vehicles]]
label = "Wall"
mass = 1.0e7
inertia = [1.0e8, 1.0e8, 1.0e8]
heading = 180.0
speed = 0.0
contact = [0.0, 0.0, 0.0]
[vehicles.after]
frame = "ground"
velocity = [0.0, 0.0, 0.0]
velocity_sigma = 0.01
"#;

#[test]
fn a_speed_decided_by_the_restitution_bound_is_a_range() {
    let case = case::from_str(WALL, Path::new("wall.toml")).unwrap();
    // Without profiles asked for, they run all the same: the range is the answer.
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::BoundLimited, "{}", r.status_detail);
    assert!(!r.status.trustworthy());
    // Every e in [0, 1] fits exactly: which end the search stops at is not
    // the data's to decide, so either restitution bound may be named.
    assert!(
        r.status_detail.contains("restitution ≤ 1") || r.status_detail.contains("restitution ≥ 0"),
        "{}",
        r.status_detail
    );
    let speed = &r.vehicles[0].speed;
    assert!(speed.sigma.is_none(), "no ± at a bound: {:?}", speed.sigma);
    let ci = speed.ci95().expect("profile range");
    assert!((ci.lo - 8.656).abs() < 0.01, "lower end {}", ci.lo);
    assert!((ci.hi - 18.488).abs() < 0.01, "upper end {}", ci.hi);
}

/// The same wall with `restitution = 0` given as data: the speed is then
/// determined (v = 17.9 m/s by hand), no bound decides it, and it converges
/// with a ± of σ_Δv = 0.3 m/s.
#[test]
fn a_restitution_given_as_data_needs_no_warning() {
    let text = WALL.replace("normal = 0.0", "normal = 0.0\nrestitution = 0.0");
    let case = case::from_str(&text, Path::new("wall0.toml")).unwrap();
    let r = reconstruct_with(
        &case,
        &Settings::default(),
        &Uncertainty {
            profiles: true,
            ..Uncertainty::default()
        },
    )
    .unwrap();
    assert_eq!(r.status, Status::Converged, "{}", r.status_detail);
    let speed = &r.vehicles[0].speed;
    assert!((speed.value - 17.9).abs() < 0.01, "{}", speed.value);
    let sigma = speed.sigma.unwrap();
    assert!((sigma - 0.3).abs() < 0.01, "σ {sigma}");
}

/// A collinear, central collision with contact points (so 0 ≤ e ≤ 1 holds)
/// and no |S|: the speeds and |S| trade off until speed 2 reaches its bound
/// 0. That bound decides the answer; it is not a point ± σ.
#[test]
fn a_collinear_case_at_a_speed_bound_is_not_converged() {
    let text = common::COLLINEAR.replace(
        "heading = 0.0\n",
        "heading = 0.0\ncontact = [2.0, 0.0, 0.0]\n",
    );
    let text = text.replace(
        "heading = 180.0\n",
        "heading = 180.0\ncontact = [2.0, 0.0, 0.0]\n",
    );
    assert_eq!(text.matches("contact").count(), 2);
    let case = case::from_str(&text, Path::new("collinear.toml")).unwrap();
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert!(
        matches!(r.status, Status::BoundLimited | Status::NotIdentifiable),
        "{:?}: {}",
        r.status,
        r.status_detail
    );
    assert!(r.vehicles.iter().all(|v| v.speed.sigma.is_none()));
}

/// A speed the data do not narrow within its range (recorder Δv and a yaw
/// rate of one vehicle, the other vehicle's "velocity" a placeholder with
/// σ = 700 m/s, the largest the case format accepts): its linearised σ is
/// 700 m/s against a range of 55 m/s.
/// That is no converged answer with a ±; the range decides it.
#[test]
fn a_speed_not_narrowed_within_its_range_is_limited_by_it() {
    let text = r#"
name = "edr-yaw"
model = "rigid3d"
[impact]
normal = 10.0
restitution = 0.0
[[vehicles]]
label = "Van"
mass = 1800.0
inertia = [600.0, 3000.0, 3300.0]
heading = 30.0
contact = [2.0, 0.7, 0.2]
speed = { min = 5.0, max = 60.0 }
[vehicles.edr]
delta_v = [-6.9, 5.6]
delta_v_sigma = 0.3
[vehicles.after]
frame = "ground"
velocity = [0.0, 0.0]
velocity_sigma = 700.0
angular_velocity = [8.70]
angular_velocity_sigma = 0.05
[[vehicles]]
label = "Saloon"
mass = 1300.0
inertia = [450.0, 1900.0, 2100.0]
heading = -150.0
contact = [1.9, -0.6, -0.1]
speed = { min = 5.0, max = 60.0 }
[vehicles.after]
frame = "ground"
velocity = [0.0, 0.0]
velocity_sigma = 700.0
"#;
    let case = case::from_str(text, Path::new("edr-yaw.toml")).unwrap();
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert!(
        matches!(r.status, Status::BoundLimited | Status::NotIdentifiable),
        "{:?}: {}",
        r.status,
        r.status_detail
    );
    for v in &r.vehicles {
        assert!(
            v.speed.sigma.is_none(),
            "{}: σ {:?}",
            v.label,
            v.speed.sigma
        );
        if let Some(ci) = v.speed.ci95() {
            assert!(ci.lo >= 5.0 - 1e-9 && ci.hi <= 60.0 + 1e-9, "{ci:?}");
        }
    }
}

/// Cases an independent fuzzer (tests/data/fuzz_estimator.py) found
/// converged with a tight ± and the truth 6–22 σ away: a second minimum
/// within Δχ² 3.84 that held the truth; the restitution pushed to its bound
/// 1 (true e = 0); a speed on its own bound; restitution bounds that exclude
/// the true e, with a speed 10 σ off. None may leave as converged
/// unless the truth is within 4 σ of every reported speed.
#[test]
fn fuzzed_confident_misses_are_no_longer_converged() {
    for (file, expected) in [
        ("two-minima.toml", Status::NotIdentifiable),
        ("restitution-pushed-to-1.toml", Status::BoundLimited),
        ("heading-off-at-e1.toml", Status::BoundLimited),
        ("speed-at-its-bound.toml", Status::BoundLimited),
        // Restitution bounds that exclude the true e: χ² passes (p = 0.0013)
        // but one residual of 4.18 σ among 17 does not (p = 5.0e-4).
        (
            "restitution-bounds-exclude-truth.toml",
            Status::ModelRejected,
        ),
    ] {
        let path = format!("tests/data/fuzz/{file}");
        let text = std::fs::read_to_string(&path).unwrap();
        let case = case::from_str(&text, Path::new(&path)).unwrap();
        let truth = case.truth.speeds.unwrap();
        let r = reconstruct(&case, &Settings::default()).unwrap();
        assert_eq!(r.status, expected, "{file}: {}", r.status_detail);
        // A rejected model's ± is shown for orientation only (exit 1).
        for (v, t) in r
            .vehicles
            .iter()
            .zip(truth)
            .filter(|_| expected != Status::ModelRejected)
        {
            if let Some(s) = v.speed.sigma {
                assert!(
                    (v.speed.value - t).abs() <= 4.0 * s,
                    "{file}: {} ± {s} against the truth {t}",
                    v.speed.value
                );
            }
        }
        if expected == Status::BoundLimited {
            for (v, t) in r.vehicles.iter().zip(truth) {
                if v.speed.estimated {
                    let ci = v.speed.ci95().expect("a profile range");
                    assert!(ci.lo <= t && t <= ci.hi, "{file}: {ci:?} misses {t}");
                }
            }
        }
    }
}
