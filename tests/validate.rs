//! `validate`: Table 1 of the seed paper against hand calculations and the
//! full inverse; seeded faults in protocols with known headings (momentum
//! broken by 5 %, kinetic energy gained, an angular velocity no point impulse
//! can give, a contact point off the line of action, a restitution that
//! disagrees); what a fitted heading absorbs; exit codes and bad input.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{Setup, try_synthetic};
use nalgebra::Vector3;
use precrash::case::{self, Case, Restitution};
use precrash::physics::{Collision, Impulse, frame};
use precrash::protocol::validate::{self, CheckKind, Options, Outline, Report, Verdict};
use precrash::protocol::{self as proto, Run, StatedRestitution, momentum};
use precrash::rng::SplitMix64;

const SEED: &str = include_str!("../cases/seed-table1.toml");

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn precrash(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_precrash"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run precrash")
}

fn table1_case() -> Case {
    case::from_str(SEED, Path::new("seed-table1.toml")).unwrap()
}

fn table1() -> Report {
    let run = proto::from_case(&table1_case(), Some(0.04)).unwrap();
    validate::validate(&run, &Options::default())
}

fn verdict(r: &Report, name: &str) -> Verdict {
    r.check(name)
        .unwrap_or_else(|| panic!("no check {name}"))
        .verdict
}

fn failed(r: &Report) -> Vec<String> {
    r.checks
        .iter()
        .filter(|c| c.kind == CheckKind::Physics && c.verdict == Verdict::Fail)
        .map(|c| c.name.clone())
        .collect()
}

#[test]
fn table1_momentum_by_hand() {
    let r = table1();
    // seed.md: |m₁Δv₁| and |m₂Δv₂| from the table.
    let p1 = 2895.0 * (11.80f64.powi(2) + 3.13f64.powi(2) + 0.40f64.powi(2)).sqrt();
    let p2 = 1125.0 * (31.33f64.powi(2) + 1.09f64.powi(2) + 1.04f64.powi(2)).sqrt();
    assert!((p1 - 35_362.0).abs() < 1.5 && (p2 - 35_288.0).abs() < 1.5);
    let m = r.fit.impulse.measured;
    assert!((m[0].value.norm() - p1).abs() < 1e-8);
    assert!((m[1].value.norm() - p2).abs() < 1e-8);
    // The truck's heading turns its momentum change onto the car's: with one
    // σ per vehicle the weighted fit is the unweighted one,
    // h = atan2(−1.09, 31.33) − atan2(3.13, 11.80) = −16.849°.
    let h = (-1.09f64).atan2(31.33) - 3.13f64.atan2(11.80);
    let fitted = &r.fitted()[0];
    assert_eq!(fitted.vehicle, 0);
    assert!(
        (fitted.value - h).abs() < 1e-9,
        "{}",
        fitted.value.to_degrees()
    );
    assert!((h.to_degrees() + 16.849).abs() < 1e-3);
    // After the fit both horizontal momentum changes point the same way (the
    // car's: azimuth atan2(−1.09, 31.33) from n = +X), so the imbalance is
    // their magnitude mismatch along that direction.
    let mismatch = 1125.0 * 31.33f64.hypot(1.09) - 2895.0 * 11.80f64.hypot(3.13);
    let az = (-1.09f64).atan2(31.33);
    let s = r.fit.magnitude.value;
    let n = r.check("momentum n").unwrap().value.unwrap() * s;
    let t = r.check("momentum t").unwrap().value.unwrap() * s;
    assert!(
        (n - mismatch * az.cos()).abs() < 1e-6,
        "{n} vs {}",
        mismatch * az.cos()
    );
    assert!((t - mismatch * az.sin()).abs() < 1e-6, "{t}");
    // Vertically +1158 N·s on the truck against −1170 N·s on the car (seed.md).
    let b = r.check("momentum b").unwrap().value.unwrap() * r.fit.magnitude.value;
    assert!((b - (1125.0 * -1.04 + 2895.0 * 0.40)).abs() < 1e-6, "{b}");
    for name in [
        "momentum n",
        "momentum t",
        "momentum b",
        "impulse magnitude (vehicles)",
        "impulse magnitude (protocol)",
    ] {
        assert_eq!(verdict(&r, name), Verdict::Pass, "{name}");
    }
}

#[test]
fn table1_energy_and_point_impulse_by_hand() {
    let r = table1();
    let t = 0.5 * 2895.0 * 19.44f64.powi(2) + 0.5 * 1125.0 * 25.0f64.powi(2);
    let t_after = 0.5 * 2895.0 * (7.64f64.powi(2) + 3.13f64.powi(2) + 0.40f64.powi(2))
        + 0.5 * (2325.0 * 1.10f64.powi(2) + 14636.0 * 0.69f64.powi(2) + 18119.0 * 0.27f64.powi(2))
        + 0.5 * 1125.0 * (6.33f64.powi(2) + 1.09f64.powi(2) + 1.04f64.powi(2))
        + 0.5 * (410.0 * 0.26f64.powi(2) + 1654.0 * 1.82f64.powi(2) + 1576.0 * 4.0f64.powi(2));
    assert!((r.fit.energy.before - t).abs() < 1e-6);
    assert!((r.fit.energy.after.value - t_after).abs() < 1e-6);
    assert!(((t - t_after) - 754_962.0).abs() < 1.0);
    assert_eq!(verdict(&r, "energy"), Verdict::Pass);
    // J Δω against each vehicle's own momentum change (body frames):
    // truck L = (2325·−1.10, 14636·0.69, 18119·0.27), S = 2895·(−11.80, −3.13, 0.40).
    let angle =
        |l: Vector3<f64>, s: Vector3<f64>| (l.dot(&s) / (l.norm() * s.norm())).acos().to_degrees();
    let a1 = angle(
        Vector3::new(2325.0 * -1.10, 14636.0 * 0.69, 18119.0 * 0.27),
        Vector3::new(-11.80, -3.13, 0.40),
    );
    let a2 = angle(
        Vector3::new(410.0 * -0.26, 1654.0 * 1.82, 1576.0 * 4.00),
        Vector3::new(-31.33, 1.09, -1.04),
    );
    assert!(
        (a1 - 89.78).abs() < 0.01 && (a2 - 89.98).abs() < 0.01,
        "{a1} {a2}"
    );
    // validate uses Ŝ (both vehicles' measurements): the same to a few hundredths.
    assert!((r.lines[0].angle.unwrap().to_degrees() - a1).abs() < 0.05);
    assert!((r.lines[1].angle.unwrap().to_degrees() - a2).abs() < 0.05);
    assert_eq!(verdict(&r, "point impulse (1 Truck)"), Verdict::Pass);
    assert_eq!(verdict(&r, "point impulse (2 Car)"), Verdict::Pass);
    // No contact points: restitution cannot be checked, and says so.
    let e = r.check("restitution at O").unwrap();
    assert!(e.value.is_none() && e.verdict == Verdict::Warn);
    assert!(!r.physics_failed());
}

#[test]
fn table1_hypotheses_and_the_ratios_the_data_imply() {
    let r = table1();
    // The full inverse of the same table (docs/inverse.md): θ = −28.75 ± 0.27,
    // θ_b = 0.953 ± 0.012; from the momentum changes directly:
    assert!(
        (r.fit.theta.value + 28.75).abs() < 0.1,
        "{}",
        r.fit.theta.value
    );
    assert!((r.fit.theta_b.unwrap().value - 0.953).abs() < 0.005);
    // (13): S_b = S_n2 fails by −103 % of |S|; it is a verdict on the model only.
    let c = r.check("ntb-ratio (13) S_b").unwrap();
    assert_eq!((c.kind, c.verdict), (CheckKind::Hypothesis, Verdict::Fail));
    let s2 = Vector3::<f64>::new(31.33, -1.09, -1.04) * 1125.0;
    assert!((c.value.unwrap() - (s2.z - s2.x) / s2.norm()).abs() < 1e-9);
    // (12): both magnitudes within 0.2 % of the protocol's 35 300 N·s.
    assert_eq!(verdict(&r, "ntb-ratio (12) S_1"), Verdict::Pass);
    assert_eq!(verdict(&r, "ntb-ratio (12) S_2"), Verdict::Pass);
    assert!(!r.physics_failed());
}

#[test]
fn table1_on_the_command_line() {
    let out = precrash(&["validate", "cases/seed-table1.toml", "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let checks = v["checks"].as_array().unwrap();
    for prefix in [
        "momentum",
        "impulse magnitude",
        "point impulse",
        "energy",
        "restitution",
        "ntb-ratio (12)",
        "ntb-ratio (13)",
    ] {
        assert!(
            checks
                .iter()
                .any(|c| c["name"].as_str().unwrap().starts_with(prefix)),
            "{prefix}"
        );
    }
    for c in checks {
        for key in ["name", "value", "tolerance", "verdict", "explanation"] {
            assert!(c.get(key).is_some(), "{key} in {c}");
        }
        assert!(["pass", "warn", "fail"].contains(&c["verdict"].as_str().unwrap()));
    }
    let h = &v["fitted_headings"][0];
    assert!((h["heading_deg"]["value"].as_f64().unwrap() + 16.849).abs() < 1e-3);
    // A thin outline for the car: its line of action passes 0.18 m beside the
    // CG and misses a body 0.2 m wide; no point of it could take the impulse.
    let out = precrash(&[
        "validate",
        "cases/seed-table1.toml",
        "--outline",
        "2:2.0,2.2,0.1,0.1",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("point impulse (2 Car) outline"));
    let out = precrash(&[
        "validate",
        "cases/seed-table1.toml",
        "--outline",
        "2:2.0,2.2,0.9,0.9",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["lines_of_action"][1]["crosses_outline"], true);
}

/// Table 1 with the truck's post-impact velocity change turned by α in its
/// body plane: a momentum fault of 2 sin(α/2)|m₁Δv₁| perpendicular to it.
fn table1_turned(alpha: f64, heading_known: Option<f64>) -> Report {
    let mut c = table1_case();
    let after = c.vehicles[0].after.as_mut().unwrap();
    let (dx, dy) = (after.velocity[0].value - 19.44, after.velocity[1].value);
    let (s, co) = alpha.sin_cos();
    after.velocity[0].value = 19.44 + co * dx - s * dy;
    after.velocity[1].value = s * dx + co * dy;
    if let Some(h) = heading_known {
        c.vehicles[0].heading = case::Quantity::Known(h);
    }
    validate::validate(&proto::from_case(&c, None).unwrap(), &Options::default())
}

#[test]
fn a_fitted_heading_absorbs_a_perpendicular_fault() {
    let clean = table1();
    let s = clean.fit.magnitude.value;
    let p1h = 2895.0 * 11.80f64.hypot(3.13);
    // A fault of 5 % of |S| in the truck's horizontal momentum, perpendicular to it.
    let alpha = 2.0 * (0.025 * s / p1h).asin();
    let turned = table1_turned(alpha, None);
    // The heading takes it all: turned by −α, and no momentum check moves.
    let (h0, h1) = (clean.fitted()[0].value, turned.fitted()[0].value);
    assert!((h1 - (h0 - alpha)).abs() < 1e-9, "{} vs {}", h1, h0 - alpha);
    for name in [
        "momentum n",
        "momentum t",
        "momentum b",
        "impulse magnitude (vehicles)",
    ] {
        let (a, b) = (clean.check(name).unwrap(), turned.check(name).unwrap());
        assert!((a.value.unwrap() - b.value.unwrap()).abs() < 1e-9, "{name}");
        assert_eq!(b.verdict, Verdict::Pass, "{name}");
    }
    // The reported rate: about α/5 per percent (atan vs the chord: within 1 %).
    let per = clean.fitted()[0].shift_per_percent_deg;
    assert!((5.0 * per / alpha.to_degrees() - 1.0).abs() < 0.01, "{per}");
    // With the heading known, the same fault fails along t.
    let known = table1_turned(alpha, Some(h0));
    assert_eq!(verdict(&known, "momentum t"), Verdict::Fail);
    assert!(known.physics_failed());
    // A fault along the momentum change (5 % more of it) is not absorbed.
    let mut c = table1_case();
    let after = c.vehicles[0].after.as_mut().unwrap();
    after.velocity[0].value = 19.44 + 1.05 * (after.velocity[0].value - 19.44);
    after.velocity[1].value *= 1.05;
    let r = validate::validate(&proto::from_case(&c, None).unwrap(), &Options::default());
    assert_eq!(verdict(&r, "impulse magnitude (vehicles)"), Verdict::Fail);
    assert_eq!(verdict(&r, "momentum n"), Verdict::Fail);
}

/// A synthetic protocol with known headings, its collision and noise σ.
/// `tests/common` draws θ's sign independently of the sliding at O, so some
/// of its collisions gain kinetic energy; those are not clean protocols and
/// are drawn again.
fn protocol(g: &mut SplitMix64, noise: f64) -> (Run, Collision) {
    loop {
        let setup = Setup {
            noise,
            free_heading_1: false,
            impulse_sigma: Some(30.0),
        };
        if let Some((case, collision)) = try_synthetic(g, setup)
            && collision.energy_dissipated().unwrap() > 0.0
        {
            return (proto::from_case(&case, None).unwrap(), collision);
        }
    }
}

#[test]
fn clean_protocols_pass() {
    let mut g = SplitMix64::new(1);
    for _ in 0..150 {
        let (run, _) = protocol(&mut g, 0.02);
        let r = validate::validate(&run, &Options::default());
        assert!(!r.physics_failed(), "{}: {:?}", run.name, failed(&r));
        assert!(r.fitted().is_empty());
    }
}

#[test]
fn momentum_broken_by_5_percent_is_caught() {
    // 0.01 m/s of noise, a simulator protocol's rounding.
    let mut g = SplitMix64::new(2);
    let (mut tested, mut weak) = (0, 0);
    for _ in 0..80 {
        let (run, _) = protocol(&mut g, 0.01);
        let est = momentum::estimate(&run);
        let s = est.ground.norm();
        // σ of one component of Δp₁ + Δp₂: √((m₁σ)² + (m₂σ)²).
        let sigma = 0.01 * run.vehicles[0].body.mass.hypot(run.vehicles[1].body.mass);
        let h = run.vehicles[1].before.heading;
        let u = frame::to_body(h, &est.ground).normalize();
        let across = Vector3::new(-u.y, u.x, 0.0).normalize();
        for dir in [u, across, Vector3::z()] {
            let mut bad = run.clone();
            let dv = dir * (0.05 * s / bad.vehicles[1].body.mass);
            for k in 0..3 {
                bad.vehicles[1].after.velocity[k].as_mut().unwrap().value += dv[k];
            }
            let r = validate::validate(&bad, &Options::default());
            // A fault of 5 % of |S| well beyond the noise (8σ of a component) must fail.
            if 0.05 * s < 8.0 * sigma {
                weak += 1;
                continue;
            }
            tested += 1;
            let f = failed(&r);
            assert!(
                f.iter().any(|n| n.starts_with("momentum")),
                "{}: {f:?} {:#?} dir {dir:?}",
                run.name,
                r.checks
            );
        }
    }
    eprintln!("momentum faults: {tested} caught, {weak} within 8σ of the noise (not asserted)");
    assert!(tested >= 200, "{tested}");
}

#[test]
fn kinetic_energy_gained_is_caught() {
    let mut g = SplitMix64::new(3);
    for _ in 0..40 {
        let (run, collision) = protocol(&mut g, 0.0);
        // The same impulse direction, larger, until the collision gains 5 %
        // of the energy: still one point impulse, momentum still conserved.
        let mut c = collision.clone();
        let t = c
            .outcomes()
            .iter()
            .map(|o| o.energy_before.unwrap())
            .sum::<f64>();
        let mut k = 1.0;
        while c.energy_dissipated().unwrap() > -0.05 * t {
            k += 0.25;
            c.impulse = Impulse {
                ntb: collision.impulse.ntb * k,
            };
        }
        let mut bad = run.clone();
        let after = c.after();
        for (i, v) in bad.vehicles.iter_mut().enumerate() {
            let vb = after[i].velocity_body();
            let w = after[i].angular_velocity.unwrap();
            for j in 0..3 {
                v.after.velocity[j].as_mut().unwrap().value = vb[j];
                v.after.angular_velocity[j].as_mut().unwrap().value = w[j];
            }
        }
        bad.impulse = None;
        let r = validate::validate(&bad, &Options::default());
        assert_eq!(verdict(&r, "energy"), Verdict::Fail, "{}", bad.name);
        for name in [
            "momentum n",
            "momentum t",
            "momentum b",
            "point impulse (1",
            "point impulse (2",
        ] {
            assert_eq!(verdict(&r, name), Verdict::Pass, "{name}");
        }
    }
}

#[test]
fn an_angular_velocity_no_point_impulse_gives_is_caught() {
    let mut g = SplitMix64::new(4);
    for _ in 0..40 {
        let (run, _) = protocol(&mut g, 0.02);
        let est = momentum::estimate(&run);
        let v = &run.vehicles[1];
        let s_body = frame::to_body(v.before.heading, &est.ground);
        let l = v.angular_impulse();
        // Add an angular impulse along S of 30 % of |J Δω|: a screw, not a point impulse.
        let extra = s_body.normalize() * (0.3 * l.norm());
        let mut bad = run.clone();
        for k in 0..3 {
            bad.vehicles[1].after.angular_velocity[k]
                .as_mut()
                .unwrap()
                .value += extra[k] / v.body.inertia[k];
        }
        let r = validate::validate(&bad, &Options::default());
        let name = format!("point impulse (2 {})", v.label);
        assert_eq!(verdict(&r, &name), Verdict::Fail, "{}", run.name);
        let c = r.check(&name).unwrap();
        // The pitch is 0.3 |L| / |S|.
        let expected = 0.3 * l.norm() / s_body.norm();
        assert!(
            (c.value.unwrap() - expected).abs() < 5.0 * c.sigma.unwrap(),
            "{c:?}"
        );
        assert_eq!(verdict(&r, "point impulse (1"), Verdict::Pass);
    }
}

#[test]
fn a_contact_point_off_the_line_of_action_is_caught() {
    let mut g = SplitMix64::new(6);
    for _ in 0..30 {
        let (run, _) = protocol(&mut g, 0.02);
        let r = validate::validate(&run, &Options::default());
        let name = format!("point impulse (1 {}) contact point", run.vehicles[0].label);
        assert_eq!(verdict(&r, &name), Verdict::Pass);
        // Move the contact point 0.4 m off the line of action, at right
        // angles to S (a shift along S would not move it off the line).
        let est = momentum::estimate(&run);
        let s_body = frame::to_body(run.vehicles[0].before.heading, &est.ground);
        let off = s_body.cross(&Vector3::z()).normalize() * 0.4;
        let mut bad = run.clone();
        let c = bad.vehicles[0].body.contact.as_mut().unwrap();
        *c += off;
        let r = validate::validate(&bad, &Options::default());
        let check = r.check(&name).unwrap();
        assert_eq!(check.verdict, Verdict::Fail, "{check:?}");
        assert!(
            (check.value.unwrap() - 0.4).abs() < 4.0 * check.sigma.unwrap() + 0.05,
            "{check:?}"
        );
    }
}

#[test]
fn restitution_at_o_against_the_protocol() {
    let mut g = SplitMix64::new(7);
    for _ in 0..30 {
        let (run, collision) = protocol(&mut g, 0.005);
        let e_true = collision.restitution().unwrap();
        let r = validate::validate(&run, &Options::default());
        let c = r.check("restitution at O").unwrap();
        assert!(
            (c.value.unwrap() - e_true).abs() < 4.0 * c.sigma.unwrap(),
            "{c:?} vs {e_true}"
        );
        // Stated at O (our definition) and 0.2 off: a physics failure.
        let mut stated = run.clone();
        stated.restitution = Some(StatedRestitution::AtContact(Restitution::Known(
            e_true + 0.2,
        )));
        let r = validate::validate(&stated, &Options::default());
        assert_eq!(verdict(&r, "restitution (protocol)"), Verdict::Fail);
        assert!(r.physics_failed());
        // Stated by a simulator (definition unknown): a warning only.
        stated.restitution = Some(StatedRestitution::Simulator(e_true + 0.2));
        let r = validate::validate(&stated, &Options::default());
        let c = r.check("restitution (protocol)").unwrap();
        assert_eq!((c.kind, c.verdict), (CheckKind::Comparison, Verdict::Warn));
        assert!(!r.physics_failed());
    }
}

#[test]
fn an_outline_the_line_misses_fails() {
    let run = proto::from_case(&table1_case(), None).unwrap();
    let thin = Outline {
        front: 2.0,
        rear: 2.2,
        left: 0.1,
        right: 0.1,
    };
    let r = validate::validate(
        &run,
        &Options {
            outlines: [None, Some(thin)],
        },
    );
    let c = r.check("point impulse (2 Car) outline").unwrap();
    // Distance of the nearest corner to the plan-view line x S_y − y S_x = L_z.
    let (s, l) = (r.lines[1].impulse_body, r.lines[1].angular_impulse);
    let d = [(2.0, 0.1), (2.0, -0.1), (-2.2, -0.1), (-2.2, 0.1)]
        .iter()
        .map(|(x, y)| (x * s.y - y * s.x - l.z).abs() / s.xy().norm())
        .fold(f64::INFINITY, f64::min);
    assert!(d > 0.005 && (c.value.unwrap() - d).abs() < 1e-12, "{d}");
    assert_eq!(c.verdict, Verdict::Fail);
}

#[test]
fn the_case_length_and_width_give_an_outline() {
    // The case format's reading: length × width centred on the CG.
    let with = |width: &str| {
        let text = SEED.replacen(
            "heading = 180.0",
            &format!("heading = 180.0\nlength = 4.3\nwidth = {width}"),
            1,
        );
        let c = case::from_str(&text, Path::new("t.toml")).unwrap();
        validate::validate(&proto::from_case(&c, None).unwrap(), &Options::default())
    };
    let r = with("1.7");
    let c = r.check("point impulse (2 Car) outline").unwrap();
    assert_eq!((c.value, c.verdict), (Some(0.0), Verdict::Pass));
    assert!(
        c.explanation.contains("length × width"),
        "{}",
        c.explanation
    );
    let r = with("0.2");
    assert_eq!(verdict(&r, "point impulse (2 Car) outline"), Verdict::Fail);
    // --outline replaces it.
    let wide = Outline {
        front: 2.0,
        rear: 2.3,
        left: 0.9,
        right: 0.9,
    };
    let run = proto::from_case(
        &case::from_str(
            &SEED.replacen(
                "heading = 180.0",
                "heading = 180.0\nlength = 4.3\nwidth = 0.2",
                1,
            ),
            Path::new("t.toml"),
        )
        .unwrap(),
        None,
    )
    .unwrap();
    let r = validate::validate(
        &run,
        &Options {
            outlines: [None, Some(wide)],
        },
    );
    assert_eq!(verdict(&r, "point impulse (2 Car) outline"), Verdict::Pass);
}

fn temp(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("precrash-validate-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn exit_codes_and_bad_input() {
    let d = temp("exit");
    let write = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    // The car's forward velocity after changed from −6.33 to −4.5 m/s: 2 kN·s of momentum.
    let broken = write(
        "broken.toml",
        &SEED.replacen(
            "velocity = [-6.33, 1.09, -1.04]",
            "velocity = [-4.5, 1.09, -1.04]",
            1,
        ),
    );
    let out = precrash(&["validate", &broken]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("physics check failed"));
    for (text, key) in [
        (
            SEED.replacen("speeds = [19.44, 25.0]", "", 1),
            "vehicles[0].speed",
        ),
        (
            SEED.replacen(
                "heading = 180.0",
                "heading = { min = 150.0, max = 210.0 }",
                1,
            ),
            "vehicles[1].heading",
        ),
        (
            SEED.replacen("[vehicles.after]", "[vehicles.later]", 1),
            "vehicles",
        ),
    ] {
        let p = write("bad.toml", &text);
        let out = precrash(&["validate", &p]);
        assert_eq!(out.status.code(), Some(2), "{key}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&p) && err.contains(key), "{err}");
        assert!(out.stdout.is_empty());
    }
    for bad in ["3:1,1,1,1", "1:1,1,1", "1:1,-1,1,1", "x"] {
        let out = precrash(&["validate", "cases/seed-table1.toml", "--outline", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--outline"));
        assert!(out.stdout.is_empty());
    }
}

/// The protocol results are `Serialize` (issue 10, library front): a
/// validation report of the seed's Table 1 serialises, and its numbers are
/// the ones the checks hold (the impulse magnitude and θ of its fit, each
/// check's name and verdict).
#[test]
fn protocol_results_serialize() {
    use precrash::protocol::{read_case, validate};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/seed-table1.toml");
    let run = read_case(&path).expect("Table 1 reads").run;
    let report = validate::validate(&run, &validate::Options::default());
    let v = serde_json::to_value(&report).expect("a report serialises");
    let theta = v["fit"]["theta"]["value"].as_f64().expect("θ");
    assert_eq!(theta, report.fit.theta.value);
    let magnitude = v["fit"]["magnitude"]["value"].as_f64().expect("|S|");
    assert_eq!(magnitude, report.fit.magnitude.value);
    let checks = v["checks"].as_array().expect("checks");
    assert_eq!(checks.len(), report.checks.len());
    assert!(
        checks.iter().all(|c| c["verdict"].is_string()),
        "{checks:?}"
    );
    // The run's vehicles with their masses, as read.
    assert_eq!(
        v["run"]["vehicles"][0]["body"]["mass"].as_f64(),
        Some(run.vehicles[0].body.mass)
    );
}
