//! Uncertainty a court can rely on: calibrated intervals (linear, Monte
//! Carlo), profiles, identifiability, sensitivity, uncertain inputs and priors.

use crate::common;

use common::{Setup, synthetic};
use precrash::case::{InputKey, Spread, UncertainInput};
use precrash::estimation::result::CiMethod;
use precrash::estimation::{Settings, Status, Uncertainty, reconstruct, reconstruct_with};
use precrash::rng::SplitMix64;

fn covers(ci: (f64, f64), truth: f64) -> bool {
    ci.0 <= truth && truth <= ci.1
}

/// Linearised 95 % intervals of the speeds: 93–97 % coverage over ≥ 1000.
#[test]
fn linear_intervals_are_calibrated() {
    let mut g = SplitMix64::new(2026);
    let (mut n, mut hit) = (0usize, 0usize);
    let mut cases = 0;
    while n < 1000 {
        let setup = Setup {
            noise: 0.05,
            free_heading_1: cases % 2 == 1,
            impulse_sigma: None,
        };
        let (case, truth) = synthetic(&mut g, setup);
        cases += 1;
        let r = reconstruct(&case, &Settings::default()).unwrap();
        if r.status != Status::Converged {
            continue;
        }
        for i in 0..2 {
            let e = &r.vehicles[i].speed;
            let Some(ci) = e.intervals.iter().find(|c| c.method == CiMethod::Linear) else {
                continue;
            };
            n += 1;
            hit += covers((ci.lo, ci.hi), truth.before[i].velocity.norm()) as usize;
        }
    }
    let frac = hit as f64 / n as f64;
    eprintln!("linear 95 % coverage: {hit}/{n} = {frac:.3} over {cases} cases");
    assert!((0.93..=0.97).contains(&frac), "coverage {frac}");
}

/// Monte Carlo 95 % intervals: 91–99 % coverage over ≥ 400.
#[test]
fn monte_carlo_intervals_are_calibrated() {
    let mut g = SplitMix64::new(77_777);
    let (mut n, mut hit) = (0usize, 0usize);
    let mut k = 0u64;
    while n < 400 {
        let setup = Setup {
            noise: 0.05,
            free_heading_1: k.is_multiple_of(2),
            impulse_sigma: None,
        };
        let (case, truth) = synthetic(&mut g, setup);
        k += 1;
        let u = Uncertainty {
            profiles: false,
            monte_carlo: Some((200, k)),
            progress: None,
        };
        let r = reconstruct_with(&case, &Settings::default(), &u).unwrap();
        if r.status != Status::Converged {
            continue;
        }
        for i in 0..2 {
            let ci = r.vehicles[i].speed.ci95().unwrap();
            assert_eq!(ci.method, CiMethod::MonteCarlo);
            n += 1;
            hit += covers((ci.lo, ci.hi), truth.before[i].velocity.norm()) as usize;
        }
    }
    let frac = hit as f64 / n as f64;
    eprintln!("Monte Carlo 95 % coverage: {hit}/{n} = {frac:.3}");
    assert!((0.91..=0.99).contains(&frac), "coverage {frac}");
}

const SEED_CASE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/seed-table1.toml");

/// 10 000 samples on Table 1 bracket the true speeds.
#[test]
fn seed_table1_monte_carlo_brackets_the_truth() {
    let case = precrash::case::read(std::path::Path::new(SEED_CASE)).unwrap();
    let u = Uncertainty {
        profiles: true,
        monte_carlo: Some((10_000, 1)),
        progress: None,
    };
    let r = reconstruct_with(&case, &Settings::default(), &u).unwrap();
    let mc = r.monte_carlo.as_ref().unwrap();
    assert_eq!(mc.failed, 0);
    for (i, truth) in [19.44, 25.0].iter().enumerate() {
        let ci = r.vehicles[i].speed.ci95().unwrap();
        assert!(
            covers((ci.lo, ci.hi), *truth),
            "speed {i}: [{}, {}]",
            ci.lo,
            ci.hi
        );
        // The linear and profile intervals agree with Monte Carlo within 20 % of the width here,
        // where the model is close to linear over ±σ.
        let width = ci.hi - ci.lo;
        for m in [CiMethod::Linear, CiMethod::Profile] {
            let other = r.vehicles[i]
                .speed
                .intervals
                .iter()
                .find(|c| c.method == m)
                .unwrap();
            assert!(
                (other.lo - ci.lo).abs() < 0.2 * width && (other.hi - ci.hi).abs() < 0.2 * width,
                "{m:?}"
            );
        }
    }
    let rho = mc.speed_correlation.unwrap();
    assert!(rho > 0.5, "both speeds move with |S|: correlation {rho}");
}

/// `case` reconstructed with `u` on a rayon pool of `threads` threads.
fn reconstruct_on(
    threads: usize,
    case: &precrash::case::Case,
    u: &Uncertainty,
) -> precrash::estimation::Reconstruction {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| reconstruct_with(case, &Settings::default(), u).unwrap())
}

/// Same seed, same samples, with one thread or two.
#[test]
fn monte_carlo_is_reproducible_across_thread_counts() {
    let case = precrash::case::read(std::path::Path::new(SEED_CASE)).unwrap();
    let run = |threads: usize| {
        let u = Uncertainty {
            profiles: false,
            monte_carlo: Some((300, 42)),
            progress: None,
        };
        reconstruct_on(threads, &case, &u).monte_carlo.unwrap()
    };
    let (a, b) = (run(1), run(2));
    // Debug text compares NaN (an undefined restitution) equal to itself.
    assert_eq!(format!("{:?}", a.samples), format!("{:?}", b.samples));
    assert_eq!(a.percentiles, b.percentiles);
    let other = {
        let u = Uncertainty {
            profiles: false,
            monte_carlo: Some((300, 43)),
            progress: None,
        };
        reconstruct_with(&case, &Settings::default(), &u)
            .unwrap()
            .monte_carlo
            .unwrap()
    };
    assert_ne!(format!("{:?}", a.samples), format!("{:?}", other.samples));
}

/// The profiles (each target's, each side's walk) and the not-identifiable
/// ranges run in parallel: the same curves, intervals and statuses with one
/// thread or two, on cases of each kind (Table 1's angular fit, scene
/// evidence with nothing outer, a mass prior outer, a bound-limited and a
/// not-identifiable fuzz case whose ranges run).
#[test]
fn profiles_are_reproducible_across_thread_counts() {
    let root = env!("CARGO_MANIFEST_DIR");
    for file in [
        "cases/seed-table1.toml",
        "cases/evidence-runout.toml",
        "cases/us-units-sae.toml",
        "tests/data/fuzz/restitution-pushed-to-1.toml",
        "tests/data/fuzz/two-minima.toml",
    ] {
        let case = precrash::case::read(&std::path::Path::new(root).join(file)).unwrap();
        let u = Uncertainty {
            profiles: true,
            monte_carlo: None,
            progress: None,
        };
        let run = |threads: usize| reconstruct_on(threads, &case, &u);
        let (a, b) = (run(1), run(2));
        assert!(!a.profiles.is_empty(), "{file}: no profile ran");
        assert_eq!(a.status, b.status, "{file}");
        assert_eq!(a.status_detail, b.status_detail, "{file}");
        // Debug text compares NaN (an undefined restitution) equal to itself.
        assert_eq!(
            format!("{:?}", a.profiles),
            format!("{:?}", b.profiles),
            "{file}"
        );
        for i in 0..2 {
            assert_eq!(
                format!("{:?}", a.vehicles[i].speed),
                format!("{:?}", b.vehicles[i].speed),
                "{file}"
            );
        }
    }
}

/// A speed bound inside the linear interval: the profile interval stops at
/// the bound and says so.
#[test]
fn profile_interval_stops_at_a_bound() {
    let free = precrash::case::read(std::path::Path::new(SEED_CASE)).unwrap();
    let mut case = free.clone();
    // Truck speed ≤ 19.43 m/s: the estimate (19.416 ± 0.021) is 0.7 σ below the bound.
    case.vehicles[0].speed = precrash::case::Quantity::Bounded {
        min: 0.0,
        max: 19.43,
    };
    let u = Uncertainty {
        profiles: true,
        monte_carlo: None,
        progress: None,
    };
    let reference = reconstruct_with(&free, &Settings::default(), &u).unwrap();
    let unbounded = &reference.vehicles[0].speed;
    assert!(
        unbounded.value + 1.96 * unbounded.sigma.unwrap() > 19.43,
        "the linear interval of the free fit runs past the bound: {unbounded:?}"
    );
    let r = reconstruct_with(&case, &Settings::default(), &u).unwrap();
    let s = &r.vehicles[0].speed;
    // The 95 % profile runs to the bound: the bound, not the data, decides
    // the upper end, so the answer is "limited by a bound", the range is the
    // answer and no ± is given (issue 9).
    assert_eq!(r.status, Status::BoundLimited, "{}", r.status_detail);
    assert!(
        r.status_detail.contains("its upper bound"),
        "{}",
        r.status_detail
    );
    assert!(s.sigma.is_none(), "{s:?}");
    assert!(
        s.intervals.iter().all(|c| c.method != CiMethod::Linear),
        "{s:?}"
    );
    let prof = s
        .intervals
        .iter()
        .find(|c| c.method == CiMethod::Profile)
        .unwrap();
    assert!((prof.hi - 19.43).abs() < 1e-9 && prof.open.1, "{prof:?}");
    assert_eq!(s.ci95().unwrap().method, CiMethod::Profile);
    // Its lower end is a real crossing, within 5 mm/s of the free fit's
    // profile lower end (the bound is 0.7 σ away and barely moves it).
    let free_prof = unbounded
        .intervals
        .iter()
        .find(|c| c.method == CiMethod::Profile)
        .unwrap();
    assert!(
        !prof.open.0 && (prof.lo - free_prof.lo).abs() < 0.005,
        "{prof:?} vs {free_prof:?}"
    );
}

/// Δχ² at the profile's ends is 3.84 (checked by refitting independently with
/// the speed held there via the case bounds).
#[test]
fn profile_ends_are_at_delta_chi2_3_84() {
    let case = precrash::case::read(std::path::Path::new(SEED_CASE)).unwrap();
    let u = Uncertainty {
        profiles: true,
        monte_carlo: None,
        progress: None,
    };
    let r = reconstruct_with(&case, &Settings::default(), &u).unwrap();
    let prof = r.vehicles[1]
        .speed
        .intervals
        .iter()
        .find(|c| c.method == CiMethod::Profile)
        .unwrap();
    for end in [prof.lo, prof.hi] {
        let mut held = case.clone();
        held.vehicles[1].speed = precrash::case::Quantity::Known(end);
        let h = reconstruct(&held, &Settings::default()).unwrap();
        let d = h.chi2 - r.chi2;
        assert!((d - 3.841).abs() < 0.01, "Δχ² at {end} is {d}");
    }
}

/// The sensitivity table against refits with the input moved.
#[test]
fn sensitivity_matches_refits() {
    let case = precrash::case::read(std::path::Path::new(SEED_CASE)).unwrap();
    let r = reconstruct(&case, &Settings::default()).unwrap();
    let t = r.sensitivity.as_ref().unwrap();
    let row = t.rows.iter().find(|x| x.key == "vehicles[1].mass").unwrap();
    let col = t
        .estimates
        .iter()
        .position(|e| e.starts_with("speed 2"))
        .unwrap();
    let dm = 10.0;
    let mut moved = case.clone();
    moved.vehicles[1].body.mass += dm;
    let r2 = reconstruct(&moved, &Settings::default()).unwrap();
    let refit = (r2.vehicles[1].speed.value - r.vehicles[1].speed.value) / dm;
    assert!(
        (row.derivatives[col] - refit).abs() < 0.02 * refit.abs(),
        "{} vs {refit}",
        row.derivatives[col]
    );
    // Hand check: v2 = v2' + |S|/m2 along the axis, so dv2/dm2 ≈ −31.4/1125 = −0.0279 m/s per kg.
    assert!((refit + 31.38 / 1125.0).abs() < 0.002, "{refit}");
}

/// A Gaussian input is fitted with a prior; a uniform one widens σ by the
/// propagated (hi − lo)²/12.
#[test]
fn uncertain_inputs_enter_the_fit() {
    let base = precrash::case::read(std::path::Path::new(SEED_CASE)).unwrap();
    let r0 = reconstruct(&base, &Settings::default()).unwrap();

    let mut normal = base.clone();
    normal.uncertain.push(UncertainInput {
        key: InputKey::Mass(1),
        nominal: 1125.0,
        spread: Spread::Normal { sigma: 30.0 },
    });
    let r1 = reconstruct(&normal, &Settings::default()).unwrap();
    assert!(r1.residuals.iter().any(|x| x.key == "vehicles[1].mass"));
    // The car's mass is barely constrained by the data: its σ nearly adds in quadrature.
    let s0 = r0.vehicles[1].speed.sigma.unwrap();
    let s1 = r1.vehicles[1].speed.sigma.unwrap();
    let d = (31.38 / 1125.0) * 30.0;
    assert!(
        s1 > s0 && s1 < (s0 * s0 + d * d).sqrt() * 1.05,
        "{s0} → {s1}"
    );

    let mut uniform = base.clone();
    uniform.uncertain.push(UncertainInput {
        key: InputKey::Mass(1),
        nominal: 1125.0,
        spread: Spread::Uniform {
            lo: 1075.0,
            hi: 1175.0,
        },
    });
    let r2 = reconstruct(&uniform, &Settings::default()).unwrap();
    let s2 = r2.vehicles[1].speed.sigma.unwrap();
    let t = r0.sensitivity.as_ref().unwrap();
    let row = t.rows.iter().find(|x| x.key == "vehicles[1].mass").unwrap();
    let col = t
        .estimates
        .iter()
        .position(|e| e.starts_with("speed 2"))
        .unwrap();
    let expected = (s0 * s0 + row.derivatives[col].powi(2) * 100.0f64.powi(2) / 12.0).sqrt();
    assert!(
        (s2 - expected).abs() < 1e-6 * expected,
        "{s2} vs {expected}"
    );
}

/// Planar data without |S|: nothing sees the binormal impulse (in the
/// angular form, elevation and magnitude trade off), but the speeds do not
/// move: a nuisance, not a failure.
#[test]
fn nuisance_direction_keeps_the_answer() {
    let text = std::fs::read_to_string(SEED_CASE).unwrap();
    let text = text
        .replace("impulse = { value = 35300.0, sigma = 50.0 }", "")
        .replace("heading = { min = -90.0, max = 90.0 }", "heading = -16.87")
        .replace("velocity = [7.64, -3.13, 0.40]", "velocity = [7.64, -3.13]")
        .replace(
            "velocity = [-6.33, 1.09, -1.04]",
            "velocity = [-6.33, 1.09]",
        );
    // Without the rates: with them the fitted lines of action see S_b.
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("angular_velocity"))
        .map(|l| format!("{l}\n"))
        .collect();
    let case = precrash::case::from_str(&text, std::path::Path::new("planar.toml")).unwrap();
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert_ne!(r.status, Status::NotIdentifiable, "{}", r.status_detail);
    assert!(!r.nuisance.is_empty(), "nuisance reported");
    assert!(
        // The angular form trades elevation against |S|; the Cartesian one
        // (docs/inverse.md) leaves the binormal component S_b free.
        r.nuisance[0].contains("elevation")
            || r.nuisance[0].contains("|S|")
            || r.nuisance[0].contains("S_b"),
        "{}",
        r.nuisance[0]
    );
    assert!(r.vehicles[0].speed.sigma.is_some() && r.vehicles[1].speed.sigma.is_some());
}

/// Without |S|, a collinear case is not identifiable, and the tool names the
/// measurement that would pin it.
#[test]
fn undetermined_direction_names_a_pinning_measurement() {
    let text = common::COLLINEAR;
    let case = precrash::case::from_str(text, std::path::Path::new("collinear.toml")).unwrap();
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::NotIdentifiable);
    assert!(
        r.pins.iter().any(|p| p.starts_with("impulse magnitude")),
        "{:?}",
        r.pins
    );
    assert!(
        r.pins.iter().any(|p| p.starts_with("speed 1")),
        "{:?}",
        r.pins
    );
}

/// Near-collinear without |S|: weakly determined, flagged, and the intervals
/// are wide rather than wrong (the profile intervals cover the truth).
#[test]
fn near_collinear_cases_are_flagged_and_wide() {
    let (mut flagged, mut covered, mut total) = (0, 0, 0);
    for k in 0..8u64 {
        // Nearly head-on (2° off), nearly central impulse, no contact points.
        let fwd = format!(
            r#"
name = "near-collinear"
model = "rigid3d"
[impact]
impulse_vector = [21000.0, {t}, 0.0]
[[vehicles]]
label = "A"
mass = 1400.0
inertia = [450.0, 2000.0, 2200.0]
speed = 20.0
heading = 0.0
[[vehicles]]
label = "B"
mass = 1300.0
inertia = [420.0, 1900.0, 2100.0]
speed = 15.0
heading = 178.0
"#,
            t = 150.0 + 40.0 * k as f64
        );
        let fwd = precrash::case::from_str(&fwd, std::path::Path::new("fwd.toml")).unwrap();
        let (collision, _) = precrash::forward::collision(&fwd).unwrap();
        let opts = precrash::case::synthetic::SyntheticOptions {
            noise: 0.02,
            sigma: 0.02,
            impulse_sigma: None,
            speed_bounds: (0.0, 60.0),
            free_headings: vec![],
            heading_window_deg: 90.0,
            seed: k,
        };
        let raw = precrash::case::synthetic::synthetic_case(&fwd, &collision, &opts);
        let case = precrash::case::from_str(
            &toml::to_string(&raw).unwrap(),
            std::path::Path::new("s.toml"),
        )
        .unwrap();
        let u = Uncertainty {
            profiles: true,
            monte_carlo: None,
            progress: None,
        };
        let r = reconstruct_with(&case, &Settings::default(), &u).unwrap();
        let weak = r.status == Status::NotIdentifiable
            || r.warnings
                .iter()
                .any(|w| w.starts_with("weakly determined"));
        flagged += weak as usize;
        if r.status != Status::NotIdentifiable {
            for (i, truth) in [20.0, 15.0].iter().enumerate() {
                if let Some(ci) = r.vehicles[i].speed.ci95() {
                    total += 1;
                    covered += covers((ci.lo, ci.hi), *truth) as usize;
                }
            }
        }
    }
    eprintln!("near-collinear: {flagged}/8 flagged, {covered}/{total} intervals cover the truth");
    assert_eq!(flagged, 8);
    assert!(covered as f64 >= 0.85 * total as f64, "{covered}/{total}");
}

/// A prior on θ pulls θ towards it.
#[test]
fn prior_on_theta_is_a_pseudo_measurement() {
    let mut case = precrash::case::read(std::path::Path::new(SEED_CASE)).unwrap();
    case.priors.theta = Some(precrash::case::Measured {
        value: -20.0,
        sigma: 0.5,
    });
    let r = reconstruct(&case, &Settings::default()).unwrap();
    let theta = r.theta.value;
    assert!(
        theta > -28.7 && theta < -20.0,
        "θ {theta} between the data's −28.75 and the prior's −20"
    );
    assert!(r.residuals.iter().any(|x| x.key == "priors.theta"));
}

/// Each Monte Carlo refit keeps the best inner solution its search found:
/// the inner block is warm-started, and a second solve at the answer's outer
/// point could land in a worse inner minimum (found on `evidence-edr`:
/// sample 362 of seed 1 ended at χ² 3306 where its search had reached 8.1,
/// and entered the percentiles). A refit can always return to the point
/// estimate, whose χ² against a sample's data is below
/// (√χ²_point + √χ²₆(1 − 10⁻⁶))² = (√2.36 + √38.26)² ≈ 59.7 but for one
/// sample in 10⁶ (6 measurements).
#[test]
fn monte_carlo_refits_keep_their_best_inner_solution() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/evidence-edr.toml");
    let case = precrash::case::read(std::path::Path::new(path)).unwrap();
    let u = Uncertainty {
        profiles: false,
        monte_carlo: Some((363, 1)),
        progress: None,
    };
    let r = reconstruct_with(&case, &Settings::default(), &u).unwrap();
    assert!((r.chi2 - 2.36).abs() < 0.01, "{}", r.chi2);
    let mc = r.monte_carlo.unwrap();
    let worst = mc
        .samples
        .iter()
        .filter(|s| s.ok)
        .max_by(|a, b| a.chi2.total_cmp(&b.chi2))
        .unwrap();
    assert!(
        worst.chi2 < 59.7,
        "sample {}: χ² {}",
        worst.index,
        worst.chi2
    );
    assert!(
        mc.samples[362].ok && mc.samples[362].chi2 < 59.7,
        "{:?}",
        mc.samples[362]
    );
}
