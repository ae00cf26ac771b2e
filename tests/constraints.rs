//! Physical constraints in the inverse: restitution bounds at the contact
//! point, a restitution measurement, the friction cone between the vehicles,
//! and the multi-start search that a deceptive case needs.

use crate::common;

use common::{Extra, Setup, synthetic, synthetic_with};
use precrash::case::Restitution;
use precrash::estimation::{Settings, Status, reconstruct, result};
use precrash::internals::{outer, problem::Problem};
use precrash::rng::SplitMix64;

fn unconstrained_restitution(case: &precrash::case::Case) -> f64 {
    let mut p = Problem::from_case(case).unwrap();
    p.restitution_bounds = None;
    let search = outer::search(&p, &Settings::default());
    result::assemble(case, &p, &search, &Settings::default())
        .restitution
        .unwrap()
}

/// Plastic impacts (e = 0) with noise: where the fit without the constraint
/// would leave e < 0, the constrained fit lands on e = 0 and says so.
#[test]
fn restitution_below_zero_comes_back_on_the_boundary() {
    let mut g = SplitMix64::new(404);
    let (mut outside, mut checked) = (0, 0);
    while checked < 30 {
        let setup = Setup {
            noise: 0.05,
            free_heading_1: false,
            impulse_sigma: None,
        };
        let (case, _) = synthetic_with(
            &mut g,
            setup,
            Extra {
                restitution: Some(0.0),
                ..Extra::default()
            },
        );
        checked += 1;
        if unconstrained_restitution(&case) >= 0.0 {
            continue;
        }
        outside += 1;
        let r = reconstruct(&case, &Settings::default()).unwrap();
        let e = r.restitution.unwrap();
        assert!(e.abs() < 1e-7, "restitution {e} should sit on 0");
        assert!(
            r.active_constraints.iter().any(|c| c == "restitution ≥ 0"),
            "{:?}",
            r.active_constraints
        );
        assert!(
            r.warnings
                .iter()
                .any(|w| w.contains("constraint active: restitution ≥ 0"))
        );
    }
    assert!(
        outside >= 5,
        "only {outside} of {checked} plastic cases fell outside"
    );
}

/// `restitution = { min, max }` that excludes the truth: the answer sits on
/// the nearer bound, which decides it: no σ from the constraint surface.
#[test]
fn restitution_bounds_from_the_case() {
    let mut g = SplitMix64::new(17);
    let (mut case, _) = synthetic_with(
        &mut g,
        Setup {
            noise: 0.02,
            free_heading_1: false,
            impulse_sigma: None,
        },
        Extra {
            restitution: Some(0.1),
            ..Extra::default()
        },
    );
    case.impact.restitution = Some(Restitution::Bounds { min: 0.3, max: 0.5 });
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert!(
        (r.restitution.unwrap() - 0.3).abs() < 1e-7,
        "{:?}",
        r.restitution
    );
    assert!(
        r.active_constraints
            .iter()
            .any(|c| c == "restitution ≥ 0.3")
    );
    // The bound, not the data, decides the answer (the data were made at
    // e = 0.1, far outside): no trustworthy answer (here the model is
    // rejected outright), and no ± on the constraint's surface. (Before the
    // rule at a bound this asserted a σ: a tight ± at a bound.)
    assert!(
        matches!(r.status, Status::BoundLimited | Status::ModelRejected),
        "{:?}: {}",
        r.status,
        r.status_detail
    );
    assert!(r.vehicles[0].speed.sigma.is_none());
}

/// A measured restitution fixes |S| where nothing else does: a central,
/// collinear impact without |S| is not identifiable; with e measured it is.
#[test]
fn measured_restitution_makes_a_collinear_case_identifiable() {
    let text = |restitution: &str| {
        format!(
            r#"
name = "collinear"
model = "rigid3d"
[impact]
{restitution}
[[vehicles]]
label = "A"
mass = 1200.0
inertia = [400.0, 1800.0, 2000.0]
speed = {{ min = 0.0, max = 60.0 }}
heading = 0.0
contact = [2.0, 0.0, 0.0]
[vehicles.after]
frame = "body"
velocity = [0.0, 0.0, 0.0]
velocity_sigma = 0.05
[[vehicles]]
label = "B"
mass = 1500.0
inertia = [500.0, 2500.0, 2600.0]
speed = {{ min = 0.0, max = 60.0 }}
heading = 180.0
contact = [2.1, 0.0, 0.0]
[vehicles.after]
frame = "body"
velocity = [-6.0, 0.0, 0.0]
velocity_sigma = 0.05
"#
        )
    };
    let path = std::path::Path::new("collinear.toml");
    let without = precrash::case::from_str(&text(""), path).unwrap();
    let r = reconstruct(&without, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::NotIdentifiable, "{}", r.status_detail);

    // Hand solution: post-impact ground velocities 0 and +6 m/s, separation
    // 6 m/s; e = 0.2 gives a closing speed of 30 m/s: v_A + v_B = 30.
    // Momentum: 1200 v_A − 1500 v_B = 1200·0 + 1500·6 = 9 000
    // → v_A = (9 000 + 45 000)/2700 = 20 m/s, v_B = 10 m/s.
    let with = precrash::case::from_str(&text("restitution = { value = 0.2, sigma = 0.01 }"), path)
        .unwrap();
    let r = reconstruct(&with, &Settings::default()).unwrap();
    assert_ne!(r.status, Status::NotIdentifiable, "{}", r.status_detail);
    assert!(
        (r.vehicles[0].speed.value - 20.0).abs() < 1e-6,
        "{}",
        r.vehicles[0].speed.value
    );
    assert!(
        (r.vehicles[1].speed.value - 10.0).abs() < 1e-6,
        "{}",
        r.vehicles[1].speed.value
    );
    assert!((r.restitution.unwrap() - 0.2).abs() < 1e-9);
}

/// Friction inside the cone, restitution inside [0, 1]: noisy synthetic cases
/// reconstruct within 3σ in ≥ 95 % with the constraints in place.
#[test]
fn constrained_cases_are_covered() {
    let mut g = SplitMix64::new(99);
    let (mut covered, mut total) = (0, 0);
    for k in 0..60 {
        let setup = Setup {
            noise: 0.05,
            free_heading_1: k % 2 == 0,
            impulse_sigma: None,
        };
        let (mut case, truth) = synthetic(&mut g, setup);
        // The generator keeps √(S_t² + S_b²)/S_n ≤ √1.16/1.5 ≈ 0.72.
        case.impact.friction = Some(0.8);
        let r = reconstruct(&case, &Settings::default()).unwrap();
        if r.status == Status::NotIdentifiable {
            continue;
        }
        for i in 0..2 {
            let s = &r.vehicles[i].speed;
            let Some(sigma) = s.sigma else { continue };
            total += 1;
            covered += ((s.value - truth.before[i].velocity.norm()).abs() <= 3.0 * sigma) as usize;
        }
    }
    let frac = covered as f64 / total as f64;
    eprintln!("constrained coverage {frac:.3} of {total}");
    assert!(total >= 100 && frac >= 0.95, "{covered}/{total}");
}

/// A friction coefficient smaller than the truth's impulse ratio: the impulse
/// comes back on the cone, reported active.
#[test]
fn friction_cone_becomes_active() {
    let mut g = SplitMix64::new(23);
    let (mut case, truth) = synthetic(
        &mut g,
        Setup {
            noise: 0.02,
            free_heading_1: false,
            impulse_sigma: None,
        },
    );
    let s = truth.impulse.ntb;
    let ratio = s.y.hypot(s.z) / s.x;
    let mu = 0.5 * ratio;
    case.impact.friction = Some(mu);
    let r = reconstruct(&case, &Settings::default()).unwrap();
    let i = r.impulse;
    assert!(
        (i.y.hypot(i.z) / i.x - mu).abs() < 1e-6 * mu.max(1.0),
        "ratio {} vs μ {mu}",
        i.y.hypot(i.z) / i.x
    );
    assert!(r.active_constraints.iter().any(|c| c == "friction cone"));
    assert_ne!(
        r.status,
        Status::Converged,
        "the data disagree with μ: {}",
        r.status_detail
    );
}

/// An unknown heading over the full circle has a second basin: one start from
/// the middle of the box lands in it, the deterministic multi-start does not.
#[test]
fn multi_start_escapes_a_deceptive_local_minimum() {
    let single = Settings {
        grid_points: [1, 1, 1],
        starts: 1,
        ..Settings::default()
    };
    // A physical collision (it dissipates energy: an energy-gaining truth is
    // excluded by the fit's energy constraint) that deceives a single start
    // from the middle of a heading window that holds the truth off-centre.
    let mut g = SplitMix64::new(14);
    let (case, collision, one) = (0..40)
        .find_map(|_| {
            let text = common::forward_case_text(&mut g);
            let fwd = precrash::case::from_str(&text, std::path::Path::new("g.toml")).unwrap();
            let (collision, _) = precrash::forward::collision(&fwd).ok()?;
            if collision.energy_dissipated()? <= 0.0 {
                return None;
            }
            let opts = precrash::case::synthetic::SyntheticOptions {
                noise: 0.0,
                sigma: 0.05,
                impulse_sigma: None,
                speed_bounds: (0.0, 60.0),
                free_headings: vec![0],
                heading_window_deg: 180.0,
                seed: 1,
            };
            let mut raw = precrash::case::synthetic::synthetic_case(&fwd, &collision, &opts);
            // The window's centre, where a single start begins, 150° from the truth.
            let h = collision.before[0].heading.to_degrees();
            let mut window = toml::Table::new();
            window.insert("min".into(), toml::Value::Float(h - 30.0));
            window.insert("max".into(), toml::Value::Float(h + 330.0));
            raw.vehicles.as_mut().unwrap()[0].heading = Some(toml::Value::Table(window));
            let case = precrash::case::from_str(
                &toml::to_string(&raw).unwrap(),
                std::path::Path::new("s.toml"),
            )
            .unwrap();
            let one = reconstruct(&case, &single).unwrap();
            (one.chi2 > 1.0).then_some((case, collision, one))
        })
        .expect("a deceptive physical case among 40 draws");
    assert!(
        one.chi2 > 1.0,
        "the single start should be deceived (χ² {})",
        one.chi2
    );
    assert_ne!(one.status, Status::Converged);

    let many = reconstruct(&case, &Settings::default()).unwrap();
    assert_eq!(many.status, Status::Converged, "{}", many.status_detail);
    assert!(many.chi2 < 1e-9, "χ² {} {:?}", many.chi2, many.counters);
    let dh = (many.vehicles[0].heading.value - collision.before[0].heading)
        .sin()
        .abs();
    assert!(dh < 1e-6);
    assert!(many.counters.local_runs > one.counters.local_runs);
}

/// With the restitution fixed (data made at e = 0.2, `restitution = 0.2`
/// given), the χ² profile of each speed re-optimises the impulse direction
/// along the constraint: where the model is close to linear over ±2σ, the
/// profile interval matches the linearised one, value ± 1.96 σ (Wilks), to
/// 15 % in width. (The profile refit once moved nothing along an active
/// restitution row and gave intervals down to 0.75 of the linear width.)
#[test]
fn profiles_with_a_fixed_restitution_move_the_impulse_direction() {
    use precrash::estimation::{Uncertainty, reconstruct_with, result::CiMethod};
    let mut g = SplitMix64::new(77);
    let mut checked = 0;
    while checked < 6 {
        let setup = Setup {
            noise: 0.05,
            free_heading_1: true,
            impulse_sigma: None,
        };
        let (mut case, _) = synthetic_with(
            &mut g,
            setup,
            Extra {
                restitution: Some(0.2),
                ..Extra::default()
            },
        );
        case.impact.restitution = Some(Restitution::Known(0.2));
        let u = Uncertainty {
            profiles: true,
            ..Uncertainty::default()
        };
        let r = reconstruct_with(&case, &Settings::default(), &u).unwrap();
        if r.status != Status::Converged {
            continue;
        }
        checked += 1;
        for v in &r.vehicles {
            let sigma = v.speed.sigma.expect("a determined speed has σ");
            let prof = v
                .speed
                .intervals
                .iter()
                .find(|i| i.method == CiMethod::Profile)
                .expect("profile interval");
            let ratio = (prof.hi - prof.lo) / (2.0 * 1.96 * sigma);
            assert!(
                (0.85..=1.18).contains(&ratio),
                "{}: profile [{}, {}] vs linear {} ± {}: width ratio {ratio}",
                v.label,
                prof.lo,
                prof.hi,
                v.speed.value,
                1.96 * sigma
            );
        }
    }
}
