//! The final audit (`docs/inverse.md`, "Audit"): no answer that leaves as
//! converged breaks a constraint, on case structures the search was not
//! tuned on (speeds given, restitution fixed, recorder data only, run-outs),
//! non-finite numbers never pass, and heading windows are angles.

use crate::common;

use std::path::Path;

use precrash::case::synthetic::{EvidenceKind, EvidenceOptions, add_evidence, synthetic_case};
use precrash::case::{self, synthetic::SyntheticOptions};
use precrash::estimation::{Settings, Status, reconstruct, result};
use precrash::forward;
use precrash::internals::{audit, outer, problem::Problem};
use precrash::rng::SplitMix64;

/// The truth of `cases/evidence-edr.toml` (restitution 0.1, energy dissipated)
/// passes; the same impulse turned round (S_n < 0), or four times as large
/// (e = 4·0.1 + 3 = 3.4 > 1, since w' is affine in S), is caught and named,
/// in the Cartesian parameterisation the case gets (`docs/inverse.md`) and
/// in its angular form.
#[test]
fn the_audit_names_each_broken_constraint() {
    // The recorder's Δv alone (departures removed): linear in the impulse.
    let text = std::fs::read_to_string("cases/evidence-edr.toml").unwrap();
    let mut kept = Vec::new();
    let mut skip = false;
    for line in text.lines() {
        if line.starts_with('[') {
            skip = line == "[vehicles.departure]";
        }
        if !skip {
            kept.push(line);
        }
    }
    let case = case::from_str(&kept.join("\n"), Path::new("edr-only.toml")).unwrap();
    let p = Problem::from_case(&case).unwrap();
    assert!(p.cartesian && p.outer.is_empty(), "{:?}", p.outer);
    let s_true =
        nalgebra::Vector3::<f64>::new(16671.50069893738, -5557.166899645792, -1111.4333799291587);
    let at = |s: nalgebra::Vector3<f64>| {
        let inner = [20.0, 15.0, s.x, s.y, s.z];
        let st = p.state(&[], &inner);
        (
            audit::check(&p, &[], &inner, &st),
            p.restitution(&st).unwrap(),
        )
    };
    let (ok, e) = at(s_true);
    assert!(ok.is_empty(), "{ok:?}");
    assert!((e - 0.1).abs() < 1e-9, "truth restitution {e}");

    let (big, e4) = at(4.0 * s_true);
    let text: Vec<String> = big.iter().map(|v| v.to_string()).collect();
    assert!(
        text.iter().any(|t| t.contains("restitution ≤ 1")),
        "{text:?}"
    );
    assert!((e4 - 3.4).abs() < 1e-9, "e at 4|S|: {e4}");

    let (turned, _) = at(-s_true);
    let text: Vec<String> = turned.iter().map(|v| v.to_string()).collect();
    assert!(
        text.iter().any(|t| t.contains("compression S_n ≥ 0")),
        "{text:?}"
    );
    // S_n's own bound (≥ 0) is broken too.
    assert!(text.iter().any(|t| t.contains("impulse S_n")), "{text:?}");

    // The angular form of the same problem: (φ, ψ) outer, |S| inner.
    let a = p.angular();
    let names: Vec<_> = a.outer.iter().map(|q| q.kind).collect();
    assert_eq!(names.len(), 2, "{names:?}");
    let (phi, psi, mag) = (
        s_true.y.atan2(s_true.x),
        (s_true.z / s_true.norm()).asin(),
        s_true.norm(),
    );
    let check = |phi: f64, psi: f64, mag: f64| {
        let outer = [phi, psi];
        let inner = [20.0, 15.0, mag];
        audit::check(&a, &outer, &inner, &a.state(&outer, &inner))
    };
    assert!(check(phi, psi, mag).is_empty());
    let turned = check(phi + std::f64::consts::PI, -psi, mag);
    let text: Vec<String> = turned.iter().map(|v| v.to_string()).collect();
    assert!(
        text.iter().any(|t| t.contains("compression S_n ≥ 0")),
        "{text:?}"
    );
    // The azimuth's own bound [−90°, 90°] is broken too.
    assert!(
        text.iter().any(|t| t.contains("impulse azimuth")),
        "{text:?}"
    );
}

/// Structures of case drawn at random, none of them the generator's default:
/// vehicle 1's speed given, restitution fixed at 0 (with data made at e = 0),
/// recorder Δv only, Δv with departures, run-outs. Every converged answer
/// keeps every constraint (audit, energy balance, restitution bounds).
#[test]
fn no_converged_answer_breaks_a_constraint() {
    let mut g = SplitMix64::new(20_261_216);
    let structures = [
        vec![EvidenceKind::Edr],
        vec![EvidenceKind::Edr, EvidenceKind::Departure],
        vec![EvidenceKind::Runout, EvidenceKind::Departure],
    ];
    let (mut converged, mut tried) = (0, 0);
    while tried < 16 {
        let plastic = g.uniform() < 0.5;
        let text = common::forward_case_text_with(&mut g, plastic.then_some(0.0));
        let fwd = case::from_str(&text, Path::new("generated.toml")).unwrap();
        let Ok((collision, _)) = forward::collision(&fwd) else {
            continue;
        };
        if collision.energy_dissipated().is_none_or(|e| e < 0.0) {
            continue;
        }
        tried += 1;
        let opts = SyntheticOptions {
            noise: 0.05,
            sigma: 0.05,
            impulse_sigma: None,
            speed_bounds: (0.0, 60.0),
            free_headings: vec![],
            heading_window_deg: 60.0,
            seed: g.next_u64(),
        };
        let mut raw = synthetic_case(&fwd, &collision, &opts);
        let kinds = structures[tried % structures.len()].clone();
        let evidence_only = g.uniform() < 0.6;
        add_evidence(
            &mut raw,
            &collision,
            &EvidenceOptions {
                kinds,
                keep_after: !evidence_only,
                drag: (0.7, 0.05),
                grade: 0.0,
                noise: true,
                seed: g.next_u64(),
            },
        );
        let mut table: toml::Table = toml::from_str(&toml::to_string(&raw).unwrap()).unwrap();
        if plastic {
            table
                .entry("impact")
                .or_insert(toml::Value::Table(Default::default()))
                .as_table_mut()
                .unwrap()
                .insert("restitution".into(), toml::Value::Float(0.0));
        }
        if g.uniform() < 0.5 {
            let truth = table["truth"]["speeds"][0].as_float().unwrap();
            table["vehicles"].as_array_mut().unwrap()[0]
                .as_table_mut()
                .unwrap()
                .insert("speed".into(), toml::Value::Float(truth));
        }
        let text = toml::to_string(&table).unwrap();
        let case = case::from_str(&text, Path::new("structured.toml")).unwrap();
        // `reconstruct` without profiles, keeping the search for the audit.
        let p = Problem::from_case(&case).unwrap();
        let search = outer::search(&p, &Settings::default());
        let r = result::assemble(&case, &p, &search, &Settings::default());
        if r.status != Status::Converged {
            continue;
        }
        converged += 1;
        let s = p.state(&search.outer, search.inner.q.as_slice());
        let broken = audit::check(&p, &search.outer, search.inner.q.as_slice(), &s);
        assert!(broken.is_empty(), "{broken:?}\n{text}");
        let e = r.energy_dissipated.unwrap();
        let before = p.energy_before(&s);
        assert!(
            e >= -audit::TOLERANCE * (1.0 + before),
            "energy gained {e} J of {before} J\n{text}"
        );
        if plastic {
            let e = r.restitution.unwrap();
            assert!(e.abs() < 1e-6, "restitution {e} with e = 0 fixed\n{text}");
        }
        assert!(r.chi2.is_finite() && r.p_value.is_none_or(|p| p.is_finite()));
    }
    assert!(
        converged >= 4,
        "only {converged} of {tried} converged: the test checks too little"
    );
}

/// A measurement so large that χ² overflows is a numerical failure, never
/// converged with "χ² = inf (p = NaN)".
#[test]
fn an_overflowing_chi2_is_not_an_answer() {
    let text = std::fs::read_to_string("cases/seed-table1.toml").unwrap();
    let case = case::from_str(&text, Path::new("cases/seed-table1.toml")).unwrap();
    let mut p = Problem::from_case(&case).unwrap();
    p.measurements[0].value = 1e200;
    let s = Settings::default();
    let search = outer::search(&p, &s);
    let r = result::assemble(&case, &p, &search, &s);
    assert!(
        matches!(r.status, Status::NumericalFailure | Status::Infeasible),
        "{:?}: {}",
        r.status,
        r.status_detail
    );
    assert!(!r.status.trustworthy());
}

/// Heading windows equal modulo 360° are one problem: same status, same answer.
#[test]
fn heading_windows_are_angles() {
    let text = std::fs::read_to_string("cases/seed-table1.toml").unwrap();
    let shifted = text.replace(
        "heading = { min = -90.0, max = 90.0 }",
        "heading = { min = -450.0, max = -270.0 }",
    );
    assert_ne!(text, shifted);
    let a = case::from_str(&text, Path::new("a.toml")).unwrap();
    let b = case::from_str(&shifted, Path::new("b.toml")).unwrap();
    let ra = reconstruct(&a, &Settings::default()).unwrap();
    let rb = reconstruct(&b, &Settings::default()).unwrap();
    assert_eq!(ra.status, rb.status);
    for i in 0..2 {
        let (x, y) = (ra.vehicles[i].speed.value, rb.vehicles[i].speed.value);
        assert!((x - y).abs() < 1e-9, "speed {i}: {x} vs {y}");
    }
    let d = (ra.vehicles[0].heading.value - rb.vehicles[0].heading.value)
        .rem_euclid(std::f64::consts::TAU);
    assert!(
        d.min(std::f64::consts::TAU - d) < 1e-9,
        "headings differ by {d}"
    );
}

/// Table 1 in the seed's separate-ratio variant treats the truck as planar
/// (the road takes the binormal reaction), so the model predicts neither
/// its roll nor its pitch rate, measured at −1.10 and 0.69 rad/s. Their
/// energy is real: by hand, ½ (2325·1.10² + 14636·0.69²) = ½ (2813.25 +
/// 6968.1996) = 4 890.7248 J, and the energy balance the audit checks counts
/// it beside the rotation the fitted lines of action predict.
#[test]
fn measured_rotation_the_model_does_not_predict_counts_in_the_energy() {
    let text = std::fs::read_to_string("cases/seed-table1.toml")
        .unwrap()
        .replace("model = \"rigid3d\"", "model = \"ntb-ratio\"")
        .replace("[impact]\n", "[impact]\nratio = \"separate\"\n");
    let case = case::from_str(&text, Path::new("separate.toml")).unwrap();
    let p = Problem::from_case(&case).unwrap();
    assert!(
        (p.unpredicted_rotation - 4_890.724_8).abs() < 1e-6,
        "{}",
        p.unpredicted_rotation
    );
    let found = outer::search(&p, &Settings::default());
    let s = p.state(&found.outer, found.inner.q.as_slice());
    let o = p.outcome(&s);
    let kinetic = |m: f64, v: nalgebra::Vector3<f64>| 0.5 * m * v.norm_squared();
    let before: f64 = (0..2)
        .map(|i| kinetic(s.bodies[i].mass, o.before[i].velocity))
        .sum();
    let after: f64 = (0..2)
        .map(|i| kinetic(s.bodies[i].mass, o.after[i].motion.velocity))
        .sum();
    // The predicted rates: the truck's yaw, the car's three.
    let predicted: f64 = (0..2)
        .map(|i| {
            (0..3)
                .map(|a| o.after[i].rates[a].map_or(0.0, |w| 0.5 * s.bodies[i].inertia[a] * w * w))
                .sum::<f64>()
        })
        .sum();
    assert!(o.after[0].rates[0].is_none() && o.after[0].rates[2].is_some());
    assert!(o.after[1].rates.iter().all(Option::is_some));
    let balance = p.energy_balance(&s).unwrap();
    let by_hand = before - after - predicted - 4_890.724_8;
    assert!(
        (balance - by_hand).abs() < 1e-6 * before,
        "{balance} vs {by_hand}"
    );
    let r = reconstruct(&case, &Settings::default()).unwrap();
    assert!(
        r.warnings.iter().any(|w| w.contains("4.9 kJ")),
        "{:?}",
        r.warnings
    );
}
