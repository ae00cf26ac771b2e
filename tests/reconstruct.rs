//! The inverse on synthetic cases made with `forward`: noise-free round trips
//! recover the truth, noisy ones are covered by their intervals, and the
//! statuses say when the data cannot give an answer.

use crate::common;

use common::{Setup, rel, synthetic};
use precrash::estimation::{Settings, Status, reconstruct};
use precrash::rng::SplitMix64;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    /// forward → inverse recovers the truth on noise-free data (1e-6 relative).
    #[test]
    fn noise_free_round_trip(seed in any::<u64>(), free_heading in any::<bool>()) {
        let mut g = SplitMix64::new(seed);
        let setup = Setup { noise: 0.0, free_heading_1: free_heading, impulse_sigma: None };
        let (case, truth) = synthetic(&mut g, setup);
        let r = reconstruct(&case, &Settings::default()).unwrap();
        prop_assert_eq!(r.status, Status::Converged, "{}", r.status_detail);
        for i in 0..2 {
            let v = truth.before[i].velocity.norm();
            prop_assert!(rel(r.vehicles[i].speed.value, v) < 1e-6, "speed {}: {} vs {}", i, r.vehicles[i].speed.value, v);
        }
        let dh = (r.vehicles[0].heading.value - truth.before[0].heading).sin().abs();
        prop_assert!(dh < 1e-6, "heading off by {dh}");
        prop_assert!((r.impulse - truth.impulse.ntb).norm() < 1e-6 * truth.impulse.magnitude());
        prop_assert!(rel(r.theta.value, truth.impulse.theta()) < 1e-6);
        prop_assert!(r.chi2 < 1e-12, "χ² {}", r.chi2);
    }
}

/// Noisy synthetic cases (0.05 m/s, 0.05 rad/s): speeds within 3 reported σ
/// in at least 95 % of the identifiable ones (a Gaussian gives 99.7 %).
#[test]
fn noisy_cases_are_covered_by_three_sigma() {
    let mut g = SplitMix64::new(20261215);
    let n = 120;
    let (mut identifiable, mut covered, mut covered_1sigma) = (0, 0, 0);
    let (mut bound_limited, mut ranges_covering) = (0, 0);
    for k in 0..n {
        let setup = Setup {
            noise: 0.05,
            free_heading_1: k % 2 == 1,
            impulse_sigma: None,
        };
        let (case, truth) = synthetic(&mut g, setup);
        let r = reconstruct(&case, &Settings::default()).unwrap();
        if r.status == Status::NotIdentifiable {
            continue;
        }
        identifiable += 1;
        if r.status == Status::BoundLimited {
            // A restitution bound decides (truth e near 0): the answer is
            // the profile range, which must hold the truth.
            bound_limited += 1;
            for i in 0..2 {
                let t = truth.before[i].velocity.norm();
                let ci = r.vehicles[i].speed.ci95().expect("a profile range");
                ranges_covering += (ci.lo <= t && t <= ci.hi) as usize;
            }
            continue;
        }
        for i in 0..2 {
            let s = &r.vehicles[i].speed;
            let sigma = s
                .sigma
                .unwrap_or_else(|| panic!("{:?} without σ: {}", r.status, r.status_detail));
            let z = (s.value - truth.before[i].velocity.norm()).abs() / sigma;
            covered += (z <= 3.0) as usize;
            covered_1sigma += (z <= 1.0) as usize;
        }
    }
    let total = 2 * (identifiable - bound_limited);
    assert!(
        ranges_covering as f64 >= 0.9 * (2 * bound_limited) as f64,
        "profile ranges cover {ranges_covering} of {} speeds",
        2 * bound_limited
    );
    assert!(
        bound_limited <= n / 4,
        "{bound_limited} of {n} limited by a bound"
    );
    let frac = covered as f64 / total as f64;
    let frac1 = covered_1sigma as f64 / total as f64;
    eprintln!(
        "identifiable {identifiable}/{n} ({bound_limited} limited by a bound); within 3σ {frac:.3}, within 1σ {frac1:.3}"
    );
    assert!(
        identifiable >= n * 9 / 10,
        "only {identifiable} of {n} identifiable"
    );
    assert!(frac >= 0.95, "3σ coverage {frac}");
    // A calibrated σ also covers about 68 % at 1σ; far more means σ is inflated.
    assert!((0.55..=0.80).contains(&frac1), "1σ coverage {frac1}");
}

/// A collinear, central collision without |S| measured: the impulse and the
/// speeds trade off along one direction, which the status must name.
#[test]
fn collinear_without_impulse_is_not_identifiable() {
    let text = common::COLLINEAR;
    let case = precrash::case::from_str(text, std::path::Path::new("collinear.toml")).unwrap();
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::NotIdentifiable, "{}", r.status_detail);
    let d = r.undetermined.expect("the free direction is named");
    assert!(d.contains("speed 1") && d.contains("speed 2"), "{d}");
    // The speeds have no σ: never a tight, wrong number.
    assert!(r.vehicles[0].speed.sigma.is_none());
}

/// Two unknown headings with body-frame data only: rotating the whole scene
/// changes nothing the data see.
#[test]
fn two_unknown_headings_with_body_data_are_not_identifiable() {
    let mut g = SplitMix64::new(11);
    let (case, _) = synthetic(
        &mut g,
        Setup {
            noise: 0.0,
            free_heading_1: false,
            impulse_sigma: None,
        },
    );
    let mut case = case;
    for v in &mut case.vehicles {
        let h = v.heading.known().unwrap();
        v.heading = precrash::case::Quantity::Bounded {
            min: h - 0.5,
            max: h + 0.5,
        };
    }
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::NotIdentifiable, "{}", r.status_detail);
    let d = r.undetermined.unwrap();
    assert!(d.contains("heading 1") && d.contains("heading 2"), "{d}");
}

/// Data that break momentum conservation are rejected, naming the worst residual.
#[test]
fn inconsistent_data_are_rejected() {
    let mut g = SplitMix64::new(5);
    let (mut case, _) = synthetic(
        &mut g,
        Setup {
            noise: 0.01,
            free_heading_1: false,
            impulse_sigma: None,
        },
    );
    // Vehicle 2's lateral post-impact velocity off by 1 m/s (100 σ).
    let after = case.vehicles[1].after.as_mut().unwrap();
    after.velocity[1].value += 1.0;
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::ModelRejected, "{}", r.status_detail);
    assert!(r.p_value.unwrap() < 1e-3);
    assert!(
        r.status_detail.contains("worst residual"),
        "{}",
        r.status_detail
    );
}

/// A search cut short reports the iteration limit instead of a number (the
/// seed's printed model: its direction φ is an outer unknown beside the
/// heading, so there is a search to cut short).
#[test]
fn iteration_limit_is_a_status() {
    let mut g = SplitMix64::new(8);
    let (mut case, _) = synthetic(
        &mut g,
        Setup {
            noise: 0.05,
            free_heading_1: true,
            impulse_sigma: None,
        },
    );
    case.model = precrash::case::ModelKind::NtbRatio;
    let settings = Settings {
        iterations_per_dim: 1,
        lm_iterations: 1,
        grid_points: [3, 3, 3],
        ..Settings::default()
    };
    let r = reconstruct(&case, &settings).unwrap();
    assert_eq!(r.status, Status::IterationLimit, "{}", r.status_detail);
}

/// A speed bound that excludes the truth is reported active, and the fit fails.
#[test]
fn active_speed_bound_is_reported() {
    let mut g = SplitMix64::new(9);
    let (mut case, truth) = synthetic(
        &mut g,
        Setup {
            noise: 0.05,
            free_heading_1: false,
            impulse_sigma: None,
        },
    );
    let v = truth.before[0].velocity.norm();
    case.vehicles[0].speed = precrash::case::Quantity::Bounded {
        min: 0.0,
        max: 0.8 * v,
    };
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert!(r.vehicles[0].speed.at_bound);
    assert!((r.vehicles[0].speed.value - 0.8 * v).abs() < 1e-9);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("speed 1") && w.contains("bound"))
    );
    assert_ne!(r.status, Status::Converged);
}

/// Same input, same output: the search has no hidden randomness.
#[test]
fn reconstruction_is_deterministic() {
    let mut g = SplitMix64::new(77);
    let (case, _) = synthetic(
        &mut g,
        Setup {
            noise: 0.05,
            free_heading_1: true,
            impulse_sigma: None,
        },
    );
    let a = reconstruct(&case, &Settings::default()).unwrap();
    let b = reconstruct(&case, &Settings::default()).unwrap();
    let ja = precrash::report::json::reconstruction(&a).to_string();
    let jb = precrash::report::json::reconstruction(&b).to_string();
    assert_eq!(ja, jb);
}

/// Table 1 with the truck's speed given (its truth, 19.44 m/s): a structure
/// the search was not tuned on. The answer converges (a polish gaining 10⁻⁹
/// of χ² is round-off, not an unfinished search) and holds the car's true
/// speed within 4 of its σ.
#[test]
fn table1_with_one_speed_given_converges() {
    let text = std::fs::read_to_string("cases/seed-table1.toml").unwrap();
    let text = text.replacen(
        "speed = { min = 0.0, max = 60.0 }      # m/s, unknown",
        "speed = 19.44",
        1,
    );
    assert!(text.contains("speed = 19.44"));
    let case = precrash::case::from_str(&text, std::path::Path::new("t1-known.toml")).unwrap();
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::Converged, "{}", r.status_detail);
    let car = &r.vehicles[1].speed;
    let sigma = car.sigma.expect("a σ");
    assert!(
        (car.value - 25.0).abs() < 4.0 * sigma,
        "{} ± {sigma}",
        car.value
    );
}
