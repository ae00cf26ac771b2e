//! The product search (grid, Levenberg–Marquardt, one Nelder–Mead polish)
//! against the slow oracle it replaced (grid, Nelder–Mead from every start,
//! two restarts): the same optimum on Table 1 and on synthetic cases with an
//! unknown heading (`docs/inverse.md`, "Outer search").

use crate::common;

use common::{Setup, synthetic};
use precrash::estimation::Settings;
use precrash::internals::outer::{self, Local};
use precrash::internals::problem::Problem;
use precrash::internals::problem::State;
use precrash::rng::SplitMix64;

/// The answer `fast` of problem `p` is as good as `oracle`'s of `q` (χ² no
/// higher, speeds within 1 mm/s); returns both states.
fn same_optimum(
    p: &Problem,
    fast: &outer::Search,
    q: &Problem,
    oracle: &outer::Search,
    what: &str,
) -> (State, State) {
    assert!(fast.inner.ok && oracle.inner.ok, "{what}");
    let (a, b) = (fast.inner.chi2, oracle.inner.chi2);
    assert!(
        a <= b + 1e-6 * (1.0 + b),
        "{what}: χ² {a} above the oracle's {b}"
    );
    let (sa, sb) = (
        p.state(&fast.outer, fast.inner.q.as_slice()),
        q.state(&oracle.outer, oracle.inner.q.as_slice()),
    );
    for i in 0..2 {
        assert!(
            (sa.speeds[i] - sb.speeds[i]).abs() < 1e-3,
            "{what}: speed {i} {} vs {}",
            sa.speeds[i],
            sb.speeds[i]
        );
    }
    (sa, sb)
}

fn agree(case: &precrash::case::Case, what: &str) {
    let p = Problem::from_case(case).unwrap();
    let s = Settings::default();
    let fast = outer::search(&p, &s);
    let oracle = outer::search_with(&p, &s, Local::NelderMead);
    same_optimum(&p, &fast, &p, &oracle, what);
    assert!(
        fast.counters.evaluations < oracle.counters.evaluations,
        "{what}: {} inner solves against the oracle's {}",
        fast.counters.evaluations,
        oracle.counters.evaluations
    );
}

#[test]
fn the_product_search_finds_the_oracles_optimum() {
    let table1 = precrash::case::read(std::path::Path::new("cases/seed-table1.toml")).unwrap();
    agree(&table1, "Table 1");
    let mut g = SplitMix64::new(31);
    for k in 0..4 {
        let (case, _) = synthetic(
            &mut g,
            Setup {
                noise: 0.05,
                free_heading_1: true,
                impulse_sigma: None,
            },
        );
        agree(&case, &format!("synthetic {k}"));
    }
}

/// The Cartesian parameterisation (impulse components inner, only headings
/// outer) against the angular form of the same problem searched by the slow
/// oracle: both describe the same impulses with S_n ≥ 0, so the optimum
/// must agree (`docs/inverse.md`, "Parameterisation"), with headings known
/// (no outer search at all) and unknown, |S| measured or not.
#[test]
fn the_cartesian_form_finds_the_angular_optimum() {
    let check = |case: &precrash::case::Case, what: &str| {
        let p = Problem::from_case(case).unwrap();
        assert!(p.cartesian, "{what}");
        let angular = p.angular();
        assert!(!angular.cartesian && angular.outer.len() >= p.outer.len() + 2);
        let s = Settings::default();
        let fast = outer::search(&p, &s);
        let oracle = outer::search_with(&angular, &s, Local::NelderMead);
        let (sa, sb) = same_optimum(&p, &fast, &angular, &oracle, what);
        assert!(
            (sa.impulse().ntb - sb.impulse().ntb).norm() < 1e-4 * (1.0 + sb.magnitude),
            "{what}: impulse {} vs {}",
            sa.impulse().ntb,
            sb.impulse().ntb
        );
    };
    // Table 1's translational part: with its rates, the fitted lines of
    // action need the angular form (`docs/inverse.md`).
    let text: String = std::fs::read_to_string("cases/seed-table1.toml")
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("angular_velocity"))
        .map(|l| format!("{l}\n"))
        .collect();
    let table1 = precrash::case::from_str(&text, std::path::Path::new("t.toml")).unwrap();
    check(&table1, "Table 1");
    let mut g = SplitMix64::new(1216);
    for k in 0..6 {
        let (case, _) = synthetic(
            &mut g,
            Setup {
                noise: 0.05,
                free_heading_1: k % 2 == 0,
                impulse_sigma: (k % 3 == 0).then_some(200.0),
            },
        );
        check(&case, &format!("synthetic {k}"));
    }
}

/// Table 1 and six synthetic cases (noise `noise`, seed `seed`) with
/// vehicle 1's contact point removed, vehicle 2's too in the last three,
/// vehicle 1's heading unknown in every other one and |S| measured in two
/// of three: the problems whose lines of action are fitted.
fn line_of_action_cases(seed: u64, noise: f64) -> Vec<(precrash::case::Case, String)> {
    let table1 = precrash::case::read(std::path::Path::new("cases/seed-table1.toml")).unwrap();
    let mut cases = vec![(table1, "Table 1".to_string())];
    let mut g = SplitMix64::new(seed);
    for k in 0..6 {
        let (mut case, _) = synthetic(
            &mut g,
            Setup {
                noise,
                free_heading_1: k % 2 == 0,
                impulse_sigma: (k % 3 != 2).then_some(100.0),
            },
        );
        case.vehicles[0].body.contact = None;
        if k >= 3 {
            case.vehicles[1].body.contact = None;
        }
        cases.push((case, format!("synthetic {k}")));
    }
    cases
}

/// Where lines of action are fitted the search starts from the minima of
/// the translational twin (`docs/inverse.md`, "Starts from the momentum
/// balance"); the grid it replaces, run on its own
/// (`Settings::physics_starts = false`), finds the same optimum with more
/// inner solves: on Table 1 (the truck's heading unknown, |S| measured) and
/// on synthetic cases with one or both contact points removed, a heading
/// unknown or not, |S| measured or not.
#[test]
fn physics_starts_find_the_grids_optimum() {
    let s = Settings::default();
    let grid = Settings {
        physics_starts: false,
        ..Settings::default()
    };
    let check = |case: &precrash::case::Case, what: &str| {
        let p = Problem::from_case(case).unwrap();
        assert!(p.translational().is_some(), "{what}: no twin");
        let fast = outer::search(&p, &s);
        let slow = outer::search(&p, &grid);
        same_optimum(&p, &fast, &p, &slow, what);
        assert_eq!(fast.converged, slow.converged, "{what}");
        assert!(
            2 * fast.counters.evaluations < slow.counters.evaluations,
            "{what}: {} inner solves against the grid's {}",
            fast.counters.evaluations,
            slow.counters.evaluations
        );
    };
    for (case, what) in line_of_action_cases(47, 0.02) {
        check(&case, &what);
    }
}

/// The Gauss–Newton certificate of a smooth interior minimum
/// (`Settings::certify_smooth_minima`) against the Nelder–Mead polish it
/// replaces there: the polish finds nothing lower (by more than
/// `CONVERGED_IMPROVEMENT`), both call the answer converged, and the
/// certificate needs fewer inner solves; on Table 1 and on synthetic cases
/// with one or both contact points removed (lines of action fitted: the
/// full problem's predictions affine in the inner block).
#[test]
fn certified_minima_are_the_polished_ones() {
    let s = Settings::default();
    let polished = Settings {
        certify_smooth_minima: false,
        ..Settings::default()
    };
    let mut certified = 0;
    let mut check = |case: &precrash::case::Case, what: &str| {
        let p = Problem::from_case(case).unwrap();
        let fast = outer::search(&p, &s);
        let slow = outer::search(&p, &polished);
        same_optimum(&p, &fast, &p, &slow, what);
        let (a, b) = (fast.inner.chi2, slow.inner.chi2);
        assert!(
            a <= b + outer::CONVERGED_IMPROVEMENT * (1.0 + b),
            "{what}: the polish lowered χ² from {a} to {b}"
        );
        assert_eq!(fast.converged, slow.converged, "{what}");
        assert!(
            fast.counters.evaluations <= slow.counters.evaluations,
            "{what}: {} inner solves against the polish's {}",
            fast.counters.evaluations,
            slow.counters.evaluations
        );
        if fast.counters.evaluations < slow.counters.evaluations {
            certified += 1;
        }
    };
    for (case, what) in line_of_action_cases(53, 0.05) {
        check(&case, &what);
    }
    // The certificate is used, not only harmless: Table 1 and most cases.
    assert!(certified >= 6, "certified {certified} of 7");
}

/// Round trip of the closed form with one heading unknown
/// (`docs/inverse.md`, "Closed form with one heading unknown"): collisions
/// computed forward with random impact laws (`common::synthetic`), written
/// without noise with vehicle 1's heading unknown, |S| measured (σ 1 mN·s) and one or
/// both contact points removed; one root of `momentum::one_heading_roots`
/// is the true pre-impact state, and the search started from the roots
/// returns it.
#[test]
fn the_closed_form_recovers_forward_collisions() {
    use precrash::internals::momentum::one_heading_roots;
    let s = Settings::default();
    let mut g = SplitMix64::new(61);
    for k in 0..8 {
        let (mut case, truth) = synthetic(
            &mut g,
            Setup {
                noise: 0.0,
                free_heading_1: true,
                // The writer draws |S|'s noise from its σ: 1 mN·s.
                impulse_sigma: Some(1e-3),
            },
        );
        case.vehicles[0].body.contact = None;
        if k % 2 == 1 {
            case.vehicles[1].body.contact = None;
        }
        let p = Problem::from_case(&case).unwrap();
        let twin = p.translational().expect("lines fitted: a twin");
        let roots = one_heading_roots(&twin).expect("the closed form applies");
        let speeds = truth.before.map(|m| m.velocity.norm());
        let heading = truth.before[0].heading;
        let hit = roots.iter().any(|r| {
            // |S|'s 1 mN·s of noise moves the root by ~1e-6 m/s and ~1e-5°.
            (0..2).all(|i| (r.speeds[i] - speeds[i]).abs() <= 1e-5 * (1.0 + speeds[i]))
                && (precrash::units::normalize_deg((r.headings[0] - heading).to_degrees())).abs()
                    <= 1e-4
        });
        assert!(
            hit,
            "case {k}: truth {speeds:?} at {}°, roots {:?}",
            heading.to_degrees(),
            roots
                .iter()
                .map(|r| (r.speeds, r.headings[0].to_degrees()))
                .collect::<Vec<_>>()
        );
        let found = outer::search(&p, &s);
        let st = p.state(&found.outer, found.inner.q.as_slice());
        assert!(found.converged, "case {k}");
        for (i, (got, want)) in st.speeds.iter().zip(speeds).enumerate() {
            assert!(
                (got - want).abs() < 1e-3,
                "case {k}: speed {i} {got} against the truth {want}"
            );
        }
    }
}
