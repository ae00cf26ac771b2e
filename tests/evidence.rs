//! Scene, recorder and crush evidence (`docs/evidence.md`): synthetic cases
//! whose evidence is computed from a known truth reconstruct that truth, and
//! the case file's evidence keys are read as documented.
// Vehicles 0 and 1 index parallel arrays (estimate, truth): clearer by index.
#![allow(clippy::needless_range_loop)]

use crate::common;

use std::path::Path;

use precrash::case::synthetic::{
    EvidenceKind, EvidenceOptions, SyntheticOptions, add_evidence, synthetic_case,
};
use precrash::case::{self, Case};
use precrash::estimation::{self, Settings, Status};
use precrash::forward;
use precrash::physics::Collision;
use precrash::rng::SplitMix64;

use EvidenceKind::*;

/// A random collision written as a case with `kinds` of evidence for both
/// vehicles; post-impact velocities kept only with `keep_after`.
fn evidence_case(
    g: &mut SplitMix64,
    kinds: &[EvidenceKind],
    keep_after: bool,
    noise: bool,
) -> (Case, Collision) {
    loop {
        let text = common::forward_case_text(g);
        let fwd = case::from_str(&text, Path::new("generated.toml")).unwrap();
        let Ok((collision, _)) = forward::collision(&fwd) else {
            continue;
        };
        if collision.energy_dissipated().unwrap() <= 0.0 {
            continue;
        }
        let after = collision.after();
        // Run-outs need a vehicle that still moves.
        if after.iter().any(|m| m.velocity.x.hypot(m.velocity.y) < 1.0) {
            continue;
        }
        let seeds = [g.next_u64(), g.next_u64()];
        let raw = written(
            &fwd,
            &collision,
            &Writing {
                kinds,
                keep_after,
                noise,
                impulse_sigma: None,
                grade: 0.02,
                seeds,
            },
        );
        let text = toml::to_string(&raw).unwrap();
        let case = case::from_str(&text, Path::new("evidence.toml")).unwrap();
        return (case, collision);
    }
}

/// How [`written`] writes a collision as a case with evidence.
struct Writing<'a> {
    kinds: &'a [EvidenceKind],
    /// Whether the post-impact velocities stay in the case.
    keep_after: bool,
    /// Noise σ 0.05 on the velocities and the evidence (σ 0.05 written).
    noise: bool,
    /// σ of a measured |S| (N·s), where one is written.
    impulse_sigma: Option<f64>,
    /// Grade along the run-outs.
    grade: f64,
    /// Seeds of the case's noise and of the evidence's.
    seeds: [u64; 2],
}

/// `collision` of the forward case `fwd` written as a raw case with
/// evidence (speeds within [0, 60] m/s, drag 0.7 ± 0.05).
fn written(fwd: &Case, collision: &Collision, w: &Writing) -> precrash::case::raw::RawCase {
    let opts = SyntheticOptions {
        noise: if w.noise { 0.05 } else { 0.0 },
        sigma: 0.05,
        impulse_sigma: w.impulse_sigma,
        speed_bounds: (0.0, 60.0),
        free_headings: vec![],
        heading_window_deg: 60.0,
        seed: w.seeds[0],
    };
    let mut raw = synthetic_case(fwd, collision, &opts);
    add_evidence(
        &mut raw,
        collision,
        &EvidenceOptions {
            kinds: w.kinds.to_vec(),
            keep_after: w.keep_after,
            drag: (0.7, 0.05),
            grade: w.grade,
            noise: w.noise,
            seed: w.seeds[1],
        },
    );
    raw
}

fn truth_speeds(c: &Collision) -> [f64; 2] {
    [0, 1].map(|i| c.before[i].velocity.norm())
}

/// Noise-free evidence of each kind, alone and combined, without post-impact
/// velocities: the fit recovers the true speeds.
#[test]
fn noise_free_evidence_recovers_the_truth() {
    let mut g = SplitMix64::new(31);
    let sets: [&[EvidenceKind]; 3] = [
        &[Runout, Rotation, Departure],
        &[Edr, Departure],
        &[Runout, Rotation, Departure, Edr],
    ];
    for kinds in sets {
        for _ in 0..4 {
            let (case, collision) = evidence_case(&mut g, kinds, false, false);
            let r = estimation::reconstruct(&case, &Settings::default()).unwrap();
            assert_eq!(
                r.status,
                Status::Converged,
                "{kinds:?}: {}",
                r.status_detail
            );
            assert!(r.chi2 < 1e-8, "{kinds:?}: χ² {}", r.chi2);
            let t = truth_speeds(&collision);
            for i in 0..2 {
                let e = r.vehicles[i].speed.value;
                assert!(
                    common::rel(e, t[i]) < 1e-5,
                    "{kinds:?}: speed {i} {e} vs {}",
                    t[i]
                );
            }
            // A collision never gains energy, whatever the data leave free.
            assert!(
                r.energy_dissipated.unwrap() > -1e-6,
                "{:?}",
                r.energy_dissipated
            );
        }
    }
}

/// Noisy scene and recorder evidence: the 95 % intervals of the speeds
/// contain the truth about as often as they claim.
#[test]
fn noisy_evidence_intervals_cover_the_truth() {
    let mut g = SplitMix64::new(32);
    let (mut n, mut in95, mut in3) = (0, 0, 0);
    for _ in 0..30 {
        let (case, collision) =
            evidence_case(&mut g, &[Runout, Rotation, Departure, Edr], false, true);
        let r = estimation::reconstruct(&case, &Settings::default()).unwrap();
        if r.status != Status::Converged {
            continue;
        }
        let t = truth_speeds(&collision);
        for i in 0..2 {
            let e = &r.vehicles[i].speed;
            let Some(sigma) = e.sigma else { continue };
            n += 1;
            let z = ((e.value - t[i]) / sigma).abs();
            in95 += usize::from(z <= 1.96);
            in3 += usize::from(z <= 3.0);
        }
    }
    assert!(n >= 50, "only {n} intervals");
    let f95 = in95 as f64 / n as f64;
    let f3 = in3 as f64 / n as f64;
    eprintln!("evidence coverage: 95 % intervals {in95}/{n}, 3σ {in3}/{n}");
    // 95 % ± 2.5 binomial σ for n ≈ 60 (σ ≈ 2.8 %); 3σ intervals ≥ 95 %.
    assert!(
        (0.88..=1.0).contains(&f95),
        "95 % intervals hold the truth in {f95:.3} of {n}"
    );
    assert!(f3 >= 0.95, "3σ intervals hold the truth in {f3:.3} of {n}");
}

/// EES with the post-impact velocities: the crush is one more measurement,
/// used where both vehicles' contact points and crush are known.
#[test]
fn ees_enters_the_fit_as_the_dissipated_energy() {
    let mut g = SplitMix64::new(33);
    let (case, collision) = evidence_case(&mut g, &[Ees], true, false);
    let r = estimation::reconstruct(&case, &Settings::default()).unwrap();
    let row = r
        .residuals
        .iter()
        .find(|x| x.unit == "J")
        .expect("the energy row is used");
    let e = collision.energy_dissipated().unwrap();
    assert!(
        common::rel(row.measured, e) < 1e-9,
        "{} vs {e}",
        row.measured
    );
    assert!(row.normalized.abs() < 1e-4, "{row:?}");
    assert!(r.chi2 < 1e-8);
    // One vehicle's crush alone is not the dissipated energy: unused, with the reason.
    let text = toml::to_string(&{
        let mut raw: precrash::case::raw::RawCase =
            toml::from_str(&std::fs::read_to_string("cases/evidence-ees.toml").unwrap()).unwrap();
        raw.vehicles.as_mut().unwrap()[1].ees = None;
        raw
    })
    .unwrap();
    let one = case::from_str(&text, Path::new("one-ees.toml")).unwrap();
    let r = estimation::reconstruct(&one, &Settings::default()).unwrap();
    assert!(r.residuals.iter().all(|x| x.unit != "J"));
    let u = r
        .unused
        .iter()
        .find(|u| u.key.contains("ees"))
        .expect("reported unused");
    assert!(u.reason.contains("both vehicles"), "{}", u.reason);
}

/// The run-out formulas through a case file, against hand calculations
/// (docs/evidence.md): 20 m at drag 0.7 ± 0.05 on the level, 90° ± 5° of rotation.
#[test]
fn run_out_readings_match_hand_calculations() {
    let text = std::fs::read_to_string("cases/evidence-runout.toml").unwrap();
    let mut raw: precrash::case::raw::RawCase = toml::from_str(&text).unwrap();
    let table = |pairs: &[(&str, f64)]| {
        toml::Value::Table(
            pairs
                .iter()
                .map(|(k, v)| (k.to_string(), toml::Value::Float(*v)))
                .collect(),
        )
    };
    {
        let v = &mut raw.vehicles.as_mut().unwrap()[0];
        let r = v.runout.as_mut().unwrap();
        r.distance = Some(table(&[("value", 20.0), ("sigma", 0.5)]));
        r.drag = Some(table(&[("value", 0.7), ("sigma", 0.05)]));
        r.grade = None;
        r.rotation = Some(table(&[("value", 90.0), ("sigma", 5.0)]));
        // Vehicle 2: friction 0.8, half the weight braked, 5 % uphill, 12 m.
        let v = &mut raw.vehicles.as_mut().unwrap()[1];
        let r = v.runout.as_mut().unwrap();
        r.distance = Some(table(&[("value", 12.0), ("sigma", 0.3)]));
        r.drag = None;
        r.friction = Some(toml::Value::Float(0.8));
        r.braked = Some(toml::Value::Float(0.5));
        r.grade = Some(toml::Value::Float(0.05));
    }
    let case = case::from_str(&toml::to_string(&raw).unwrap(), Path::new("hand.toml")).unwrap();
    let r = estimation::reconstruct(&case, &Settings::default()).unwrap();
    let a = &r.run_outs[0];
    // a = 0.7 g = 6.864655 ± 0.490333 m/s²; v = √(2·a·20) = 16.570643 ± 0.627010 m/s;
    // ω = (π/2)√(2a/20) = 1.301455 ± 0.087480 rad/s.
    assert!((a.deceleration.value - 6.864_655).abs() < 1e-6);
    assert!((a.deceleration.sigma - 0.490_332_5).abs() < 1e-7);
    assert!((a.speed.value - 16.570_643).abs() < 1e-6, "{:?}", a.speed);
    assert!((a.speed.sigma - 0.627_010).abs() < 1e-6, "{:?}", a.speed);
    let w = a.yaw_rate.unwrap();
    assert!((w.value - 1.301_455).abs() < 1e-6, "{w:?}");
    assert!((w.sigma - 0.087_480).abs() < 1e-6, "{w:?}");
    // f = 0.8·0.5 = 0.4 on 5 %: a = g (0.4 cos α + sin α) = 4.407487 m/s², v = 10.284925 m/s.
    let b = &r.run_outs[1];
    assert!(
        (b.deceleration.value - 4.407_487).abs() < 1e-6,
        "{:?}",
        b.deceleration
    );
    assert_eq!(b.deceleration.sigma, 0.0);
    assert!((b.speed.value - 10.284_925).abs() < 1e-6, "{:?}", b.speed);
    // An exact deceleration is fixed, not fitted: no prior row for vehicle 2.
    assert_eq!(
        r.residuals
            .iter()
            .filter(|x| x.key.ends_with(".drag"))
            .count(),
        1
    );
}

/// The shipped evidence cases converge, and their 3σ intervals hold the truth.
#[test]
fn shipped_evidence_cases() {
    for name in ["runout", "edr", "ees", "runout-edr"] {
        let path = format!("cases/evidence-{name}.toml");
        let case = case::read(Path::new(&path)).unwrap();
        let r = estimation::reconstruct(&case, &Settings::default()).unwrap();
        assert_eq!(r.status, Status::Converged, "{path}: {}", r.status_detail);
        let t = case.truth.speeds.unwrap();
        for i in 0..2 {
            let e = &r.vehicles[i].speed;
            let s = e.sigma.unwrap();
            assert!(
                (e.value - t[i]).abs() < 3.0 * s,
                "{path}: speed {i} {} ± {s} vs {}",
                e.value,
                t[i]
            );
        }
    }
}

/// `cases/forward-{template}.toml`'s collision written as a case with
/// noise-free `kinds` of evidence alone (no post-impact velocities), `|S|`
/// measured where `impulse_sigma` is given; `edit` changes the raw case
/// before it is read.
fn template_evidence_case(
    template: &str,
    kinds: &[EvidenceKind],
    impulse_sigma: Option<f64>,
    edit: impl FnOnce(&mut precrash::case::raw::RawCase),
) -> (Case, Collision) {
    let fwd = case::read(Path::new(&format!("cases/forward-{template}.toml"))).unwrap();
    let (collision, _) = forward::collision(&fwd).unwrap();
    let mut raw = written(
        &fwd,
        &collision,
        &Writing {
            kinds,
            keep_after: false,
            noise: false,
            impulse_sigma,
            grade: 0.0,
            seeds: [5, 6],
        },
    );
    edit(&mut raw);
    let text = toml::to_string(&raw).unwrap();
    (
        case::from_str(&text, Path::new("template.toml")).unwrap(),
        collision,
    )
}

/// With both headings known, scene evidence is fitted in the Cartesian form
/// with nothing outer, started from the angular form's grid
/// (`docs/inverse.md`, "Unknowns and their parameterisation"). A second
/// method: the angular form of the same problem, searched over the impulse
/// direction as before, gives the same χ², speeds and 95 % speed profiles
/// on every shipped evidence case.
#[test]
fn scene_evidence_in_the_cartesian_form_agrees_with_the_angular_search() {
    use precrash::estimation::{ParamKind, Target};
    use precrash::internals::{outer, problem::Problem, profile};
    let settings = Settings::default();
    for name in ["runout", "edr", "ees", "runout-edr"] {
        let path = format!("cases/evidence-{name}.toml");
        let case = case::read(Path::new(&path)).unwrap();
        let cartesian = Problem::from_case(&case).unwrap();
        assert!(cartesian.cartesian && cartesian.outer.is_empty(), "{path}");
        let angular = cartesian.angular();
        let (c, a) = (
            outer::search(&cartesian, &settings),
            outer::search(&angular, &settings),
        );
        assert!(c.inner.ok && a.inner.ok, "{path}");
        assert!(
            (c.inner.chi2 - a.inner.chi2).abs() <= 1e-6 * (1.0 + a.inner.chi2),
            "{path}: χ² {} vs {}",
            c.inner.chi2,
            a.inner.chi2
        );
        let sc = cartesian.state(&c.outer, c.inner.q.as_slice());
        let sa = angular.state(&a.outer, a.inner.q.as_slice());
        for i in 0..2 {
            assert!(
                (sc.speeds[i] - sa.speeds[i]).abs() < 1e-4,
                "{path}: speed {i} {} vs {}",
                sc.speeds[i],
                sa.speeds[i]
            );
            let t = Target::Param(ParamKind::Speed(i));
            let pc = profile::profile(&cartesian, &c, t, Some(0.5), &settings).unwrap();
            let pa = profile::profile(&angular, &a, t, Some(0.5), &settings).unwrap();
            let (x, y) = (pc.interval.unwrap(), pa.interval.unwrap());
            assert!(
                (x.0 - y.0).abs() < 2e-3 && (x.1 - y.1).abs() < 2e-3,
                "{path}: speed {i} profile {x:?} vs {y:?}"
            );
        }
    }
}

/// A symmetric point: a car into a pole with its run-out, rotation,
/// departure and crush energy alone, the crush energy 19 % below the
/// truth's (an EES 10 % low). The plan-view evidence fixes the speed and
/// S_n, S_t; the lower dissipated energy is fitted exactly by a vertical
/// impulse, which raises the post-impact energy by S_b²/2m and the pitch and
/// roll energies. At S_b = 0 the crush energy has no gradient along S_b
/// (it is even in S_b with the contact point at z = 0), so a Gauss–Newton
/// run from there stays (found by fuzzing: χ² 0.31 at S_b = 0); the
/// answer is the exact fit, with the speed the plan-view evidence gives.
#[test]
fn a_crush_energy_below_the_plan_view_fit_is_met_by_a_vertical_impulse() {
    use precrash::internals::{outer, problem::Problem};
    let (case, collision) =
        template_evidence_case("pole", &[Ees, Runout, Rotation, Departure], None, |raw| {
            let v = &mut raw.vehicles.as_mut().unwrap()[0];
            let ees = v.ees.as_mut().unwrap().as_table_mut().unwrap();
            let value = ees["value"].as_float().unwrap();
            ees.insert("value".into(), toml::Value::Float(0.9 * value));
        });
    let problem = Problem::from_case(&case).unwrap();
    let found = outer::search(&problem, &Settings::default());
    assert!(found.inner.ok);
    assert!(found.inner.chi2 < 1e-8, "χ² {}", found.inner.chi2);
    let s = problem.state(&found.outer, found.inner.q.as_slice());
    let truth = truth_speeds(&collision)[0];
    assert!(
        (s.speeds[0] - truth).abs() < 1e-3,
        "{} vs {truth}",
        s.speeds[0]
    );
    // ½ m EES² is 19 % below the truth's dissipated energy; the vertical
    // impulse carries the difference (hundreds of N·s at least).
    let sb = problem.impulse_on_vehicle2(&s).z;
    assert!(sb.abs() > 300.0, "S_b {sb}");
}

/// A barrier with crush energy and |S| alone: two measurements of the
/// speed, S_n, S_t and S_b. At S_t = S_b = 0 both are exact and S_t, S_b
/// look like nuisances that leave the speed determined, but a vertical
/// impulse moves the speed of the exact fit (its square adds to |S| and to
/// the post-impact energy): the data do not decide the speed, and the answer
/// says so instead of "converged" (found by fuzzing).
#[test]
fn crush_energy_and_impulse_magnitude_alone_do_not_fix_a_barrier_speed() {
    let (case, _) = template_evidence_case("barrier", &[Ees], Some(500.0), |_| {});
    let r = estimation::reconstruct(&case, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::NotIdentifiable, "{}", r.status_detail);
}

/// The planar model keeps the angular form with scene evidence alone (its
/// friction rows take their side of the slip from the affine measurements,
/// which evidence alone does not have: every Cartesian start ended at zero
/// speeds, found by fuzzing), and recovers the truth from noise-free
/// run-outs, rotations and departures.
#[test]
fn planar_scene_evidence_keeps_the_angular_form() {
    use precrash::internals::problem::Problem;
    let (case, collision) =
        template_evidence_case("planar", &[Runout, Rotation, Departure], None, |_| {});
    assert!(!Problem::from_case(&case).unwrap().cartesian);
    let r = estimation::reconstruct(&case, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::Converged, "{}", r.status_detail);
    let truth = truth_speeds(&collision);
    for i in 0..2 {
        let e = &r.vehicles[i].speed;
        assert!(
            (e.value - truth[i]).abs() < 1e-3,
            "speed {i} {} vs {}",
            e.value,
            truth[i]
        );
    }
}

/// A barrier with its recorder's Δv and crush energy alone: the vertical
/// impulse, which nothing in plan view sees, raises the speed of the exact
/// fit at second order (S_b² adds to the post-impact energy), so the speed
/// is not identified, and a measurement of S_b is among those named to pin
/// it (found by fuzzing; the angular form's answer at ψ = 0 said
/// "converged" on one seed of the same structure).
#[test]
fn edr_and_crush_energy_at_a_barrier_name_the_vertical_impulse() {
    let (case, _) = template_evidence_case("barrier", &[Edr, Ees], None, |_| {});
    let r = estimation::reconstruct(&case, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::NotIdentifiable, "{}", r.status_detail);
    assert!(
        r.pins
            .iter()
            .any(|p| p.starts_with("the binormal impulse S_b")),
        "{:?}",
        r.pins
    );
}

/// Δχ² of `case` refitted with vehicle `i`'s speed held at `v` (a second
/// method for a profile point: the case itself with `speed = v`), against
/// the answer's χ² `chi2`.
fn held_delta(case: &Case, i: usize, v: f64, chi2: f64) -> f64 {
    let mut held = case.clone();
    held.vehicles[i].speed = precrash::case::Quantity::Known(v);
    let r = estimation::reconstruct_with(
        &held,
        &Settings::default(),
        &estimation::Uncertainty {
            profiles: false,
            ..Default::default()
        },
    )
    .unwrap();
    r.chi2 - chi2
}

/// An answer that is not identifiable still headlines the set of speeds
/// that fit, its 95 % profile range (`docs/uncertainty.md`, "Not
/// identifiable: the range that fits"). A barrier with EDR Δv and crush
/// energy alone: the unseen vertical impulse leaves the speed undetermined,
/// yet the restitution's bounds e ∈ [0, 1] close the range, and it holds
/// the truth. Each closed end is checked by a second method, the case
/// refitted with the speed given: 1 % inside the end Δχ² ≤ 3.84, 1 % outside
/// above.
#[test]
fn not_identifiable_answers_headline_the_range_that_fits() {
    let (case, collision) = template_evidence_case("barrier", &[Edr, Ees], None, |_| {});
    let r = estimation::reconstruct(&case, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::NotIdentifiable, "{}", r.status_detail);
    assert!(
        r.status_detail.contains("fits within"),
        "{}",
        r.status_detail
    );
    let e = &r.vehicles[0].speed;
    assert!(e.sigma.is_none());
    let ci = *e.ci95().expect("a range");
    assert_eq!(ci.method, estimation::result::CiMethod::Profile);
    assert_eq!(ci.open, (false, false), "[{}, {}]", ci.lo, ci.hi);
    let t = truth_speeds(&collision)[0];
    assert!(ci.lo < t && t < ci.hi, "[{}, {}] against {t}", ci.lo, ci.hi);
    for (end, inward) in [(ci.lo, 1.0), (ci.hi, -1.0)] {
        let inside = held_delta(&case, 0, end * (1.0 + 0.01 * inward), r.chi2);
        let outside = held_delta(&case, 0, end * (1.0 - 0.01 * inward), r.chi2);
        assert!(
            inside <= 3.85 && outside > 3.84,
            "end {end}: Δχ² {inside} inside, {outside} outside"
        );
    }
}

/// Two run-out distances alone (both vehicles, noisy): the exact fits form
/// a set the refits from the search's minima do not cover, so the range's
/// check runs the full search (`profile::range`); found by fuzzing, where
/// the range was [51.4, 53.9] m/s and the true 20 m/s fits exactly (here,
/// seed 4: [35.9, 60] m/s without that check). Every seed's range holds the
/// truth.
#[test]
fn run_outs_alone_give_a_range_that_holds_the_truth() {
    let fwd = case::read(Path::new("cases/forward-example.toml")).unwrap();
    let (collision, _) = forward::collision(&fwd).unwrap();
    let t = truth_speeds(&collision);
    for seed in 1..=5u64 {
        let raw = written(
            &fwd,
            &collision,
            &Writing {
                kinds: &[Runout],
                keep_after: false,
                noise: true,
                impulse_sigma: None,
                grade: 0.0,
                seeds: [seed, seed + 100],
            },
        );
        let text = toml::to_string(&raw).unwrap();
        let case = case::from_str(&text, Path::new("runouts.toml")).unwrap();
        let r = estimation::reconstruct(&case, &Settings::default()).unwrap();
        assert_eq!(
            r.status,
            Status::NotIdentifiable,
            "seed {seed}: {}",
            r.status_detail
        );
        for i in 0..2 {
            let ci = r.vehicles[i].speed.ci95().expect("a range");
            assert!(
                ci.lo <= t[i] && t[i] <= ci.hi,
                "seed {seed}, speed {i}: [{}, {}] against {}",
                ci.lo,
                ci.hi,
                t[i]
            );
        }
    }
}
