//! `model = "planar"` (issue 11): Brach's planar impact mechanics in the case
//! format, the inner QP and `forward` (`docs/planar.md`, `docs/inverse.md`).

use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::{Vector2, Vector3};
use precrash::case;
use precrash::internals::problem::Problem;
use precrash::physics::planar::PlanarImpact;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_precrash"))
}

fn temp_dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("precrash-planar-inverse-{test}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn parse(text: &str) -> Result<case::Case, case::CaseError> {
    case::from_str(text, Path::new("test.toml"))
}

/// A two-car case with the post-impact data left for `after`.
fn two_cars(model: &str, contact_z: [f64; 2], after: [&str; 2]) -> String {
    format!(
        r#"
name = "t"
model = "{model}"
[impact]
normal = 10.0
[[vehicles]]
label = "A"
mass = 1800.0
inertia = [600.0, 3000.0, 3300.0]
speed = {{ min = 0, max = 60 }}
heading = 30.0
contact = [2.0, 0.7, {z1}]
[vehicles.after]
frame = "body"
{a1}
[[vehicles]]
label = "B"
mass = 1300.0
inertia = [450.0, 1900.0, 2100.0]
speed = {{ min = 0, max = 60 }}
heading = -150.0
contact = [1.9, -0.6, {z2}]
[vehicles.after]
frame = "body"
{a2}
"#,
        z1 = contact_z[0],
        z2 = contact_z[1],
        a1 = after[0],
        a2 = after[1],
    )
}

const PLANAR_AFTER: &str = "velocity = [1.0, 2.0]\nvelocity_sigma = 0.1\nangular_velocity = [0.5]\nangular_velocity_sigma = 0.05";

#[test]
fn planar_predictions_are_rigid3d_with_no_binormal_impulse_and_no_contact_height() {
    let planar = parse(&two_cars("planar", [0.4, -0.3], [PLANAR_AFTER; 2])).unwrap();
    let rigid = parse(&two_cars("rigid3d", [0.0, 0.0], [PLANAR_AFTER; 2])).unwrap();
    let (p, r) = (
        Problem::from_case(&planar).unwrap(),
        Problem::from_case(&rigid).unwrap(),
    );
    // S_b is no unknown of the planar model.
    assert!(p.inner.len() + 1 == r.inner.len());
    let mut sp = p.fixed;
    sp.speeds = [19.0, 14.0];
    sp.set_impulse(Vector3::new(16000.0, -5000.0, 0.0));
    let mut sr = r.fixed;
    sr.speeds = sp.speeds;
    sr.set_impulse(Vector3::new(16000.0, -5000.0, 0.0));
    let (op, or) = (p.outcome(&sp), r.outcome(&sr));
    for i in 0..2 {
        let (a, b) = (op.after[i].motion, or.after[i].motion);
        assert!((a.velocity - b.velocity).norm() < 1e-12 * b.velocity.norm());
        let (ya, yb) = (op.after[i].rates[2].unwrap(), or.after[i].rates[2].unwrap());
        assert!((ya - yb).abs() < 1e-12 * (1.0 + yb.abs()));
        // The planar model predicts no roll or pitch.
        assert!(op.after[i].rates[0].is_none() && op.after[i].rates[1].is_none());
    }
    let (pp, pr) = (p.predict(&sp), r.predict(&sr));
    assert!((&pp - &pr).amax() < 1e-12 * pr.amax(), "{pp} {pr}");
    // And the same as physics::planar's own equations (P3).
    let f = p.frame(&sp);
    let pi = PlanarImpact::from_rigid(&p.bodies, &op.before, &f)
        .unwrap()
        .unwrap();
    let post = pi.apply(&Vector2::new(16000.0, -5000.0));
    let back = PlanarImpact::to_rigid(&post, &op.before, &f);
    for (b, a) in back.iter().zip(&op.after) {
        assert!((b.velocity - a.motion.velocity).norm() < 1e-9);
        let y = b.angular_velocity.unwrap().z;
        assert!((y - a.rates[2].unwrap()).abs() < 1e-12);
    }
}

#[test]
fn a_planar_case_with_vertical_data_names_the_key() {
    let three = "velocity = [1.0, 2.0, 0.1]\nvelocity_sigma = 0.1";
    let e = parse(&two_cars("planar", [0.0; 2], [PLANAR_AFTER, three]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("vehicles[1].after.velocity[2]"), "{e}");
    let rates = "velocity = [1.0, 2.0]\nvelocity_sigma = 0.1\nangular_velocity = [0.1, 0.2, 0.5]\nangular_velocity_sigma = 0.05";
    let e = parse(&two_cars("planar", [0.0; 2], [rates, PLANAR_AFTER]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("vehicles[0].after.angular_velocity"), "{e}");
    let text = two_cars("planar", [0.0; 2], [PLANAR_AFTER; 2]).replace(
        "normal = 10.0",
        "normal = 10.0\nimpulse_vector = [1000.0, 10.0, 5.0]",
    );
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("impact.impulse_vector[2]"), "{e}");
    let text = two_cars("planar", [0.0; 2], [PLANAR_AFTER; 2])
        .replace("normal = 10.0", "normal = 10.0\ntheta = 3.0\ntheta_b = 0.2");
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("impact.theta_b"), "{e}");
    let text = format!(
        "{}\n[priors]\ntheta_b = {{ value = 0, sigma = 0.1 }}\n",
        two_cars("planar", [0.0; 2], [PLANAR_AFTER; 2])
    );
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("priors.theta_b"), "{e}");
    // Through the command line, exit 2 naming the key, also with --model planar.
    let dir = temp_dir("vertical");
    let path = dir.join("c.toml");
    std::fs::write(&path, two_cars("rigid3d", [0.0; 2], [PLANAR_AFTER, three])).unwrap();
    let out = bin()
        .args(["reconstruct", path.to_str().unwrap(), "--model", "planar"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("vehicles[1].after.velocity[2]"), "{err}");
}

/// A planar forward case: van (1) and saloon (2), Brach's law with `e` and
/// μ/μ₀ = `f`; the geometry of `cases/forward-planar.toml` unless given.
fn forward_case(e: f64, f: f64, geometry: Option<&str>) -> case::Case {
    let g = geometry.unwrap_or(
        "normal = 10.0\n@1 speed = 20.0\nheading = 30.0\ncontact = [2.0, 0.7, 0.0]\n@2 speed = 15.0\nheading = -60.0\ncontact = [0.4, 0.9, 0.0]",
    );
    let (imp, rest) = g.split_once("@1").unwrap();
    let (v1, v2) = rest.split_once("@2").unwrap();
    let text = format!(
        r#"name = "f"
model = "planar"
[impact]
{imp}
restitution = {e}
impulse_ratio_of_critical = {f}
[[vehicles]]
label = "Van"
mass = 1800.0
inertia = [600.0, 3000.0, 3300.0]
{v1}
[[vehicles]]
label = "Saloon"
mass = 1300.0
inertia = [450.0, 1900.0, 2100.0]
{v2}
"#
    );
    parse(&text).unwrap()
}

#[test]
fn a_central_collinear_impact_follows_momentum_and_restitution() {
    // Head-on along x, both contact points on the line of centres: K_nt = 0,
    // no slip, μ₀ = 0; v_1' = v_1 − m_2 (1 + e)(v_1 − v_2)/(m_1 + m_2).
    let geometry = "normal = 0.0\n@1 speed = 20.0\nheading = 0.0\ncontact = [2.0, 0.0, 0.0]\n@2 speed = 10.0\nheading = 180.0\ncontact = [2.2, 0.0, 0.0]";
    for e in [0.0, 0.3, 1.0] {
        let c = forward_case(e, 1.0, Some(geometry));
        let (col, _) = precrash::forward::collision(&c).unwrap();
        let after = col.after();
        let (m1, m2, v1, v2) = (1800.0, 1300.0, 20.0, -10.0);
        let v1a = v1 - m2 * (1.0 + e) * (v1 - v2) / (m1 + m2);
        let v2a = v2 + m1 * (1.0 + e) * (v1 - v2) / (m1 + m2);
        assert!((after[0].velocity.x - v1a).abs() < 1e-12 * v1.abs(), "{e}");
        assert!((after[1].velocity.x - v2a).abs() < 1e-12 * v1.abs(), "{e}");
        for a in &after {
            assert!(a.velocity.y.abs() < 1e-12 && a.angular_velocity.unwrap().norm() < 1e-12);
        }
    }
}

#[test]
fn a_sticking_impact_ends_without_tangential_slip_at_the_impact_centre() {
    for e in [0.0, 0.2, 0.6] {
        let c = forward_case(e, 1.0, None);
        let (col, _) = precrash::forward::collision(&c).unwrap();
        let after = col.after();
        let w = |m: &[precrash::physics::Motion; 2]| {
            col.bodies[1].contact_velocity(&m[1]).unwrap()
                - col.bodies[0].contact_velocity(&m[0]).unwrap()
        };
        let (wb, wa) = (w(&col.before), w(&after));
        // t component ends at zero; n component at −e w_n.
        assert!(wa.dot(&col.frame.t()).abs() < 1e-12 * wb.norm(), "{e}");
        assert!((wa.dot(&col.frame.n()) + e * wb.dot(&col.frame.n())).abs() < 1e-12 * wb.norm());
        assert!(wb.dot(&col.frame.t()).abs() > 1.0, "a real slip to stop");
    }
}

struct RoundTrip {
    restitution: Option<toml::Value>,
    critical: Option<toml::Value>,
    noise: f64,
    seed: u64,
}

fn round_trip(e: f64, f: f64, rt: &RoundTrip) -> precrash::estimation::Reconstruction {
    let c = forward_case(e, f, None);
    let (col, _) = precrash::forward::collision(&c).unwrap();
    let opts = case::synthetic::SyntheticOptions {
        noise: rt.noise,
        sigma: if rt.noise > 0.0 { rt.noise } else { 0.05 },
        impulse_sigma: None,
        speed_bounds: (0.0, 60.0),
        free_headings: vec![],
        heading_window_deg: 90.0,
        seed: rt.seed,
    };
    let mut raw = case::synthetic::synthetic_case(&c, &col, &opts);
    let imp = raw.impact.as_mut().unwrap();
    imp.restitution = rt.restitution.clone();
    imp.impulse_ratio_of_critical = rt.critical.clone();
    let text = toml::to_string(&raw).unwrap();
    let case = parse(&text).unwrap();
    assert_eq!(case.model, case::ModelKind::Planar);
    precrash::estimation::reconstruct(&case, &precrash::estimation::Settings::default()).unwrap()
}

#[test]
fn noise_free_planar_round_trips_recover_the_truth() {
    let bounds = |lo: f64, hi: f64| {
        let mut t = toml::map::Map::new();
        t.insert("min".into(), toml::Value::Float(lo));
        t.insert("max".into(), toml::Value::Float(hi));
        Some(toml::Value::Table(t))
    };
    for (e, f) in [(0.2, 0.8), (0.1, 1.0), (0.4, 0.5)] {
        for (restitution, critical) in [
            (None, None),
            (Some(toml::Value::Float(e)), Some(toml::Value::Float(f))),
            (bounds(0.0, 0.5), bounds(0.0, 1.0)),
        ] {
            let r = round_trip(
                e,
                f,
                &RoundTrip {
                    restitution: restitution.clone(),
                    critical: critical.clone(),
                    noise: 0.0,
                    seed: 0,
                },
            );
            let v = [r.vehicles[0].speed.value, r.vehicles[1].speed.value];
            assert!(
                (v[0] - 20.0).abs() < 1e-6 && (v[1] - 15.0).abs() < 1e-6,
                "e {e} f {f} {restitution:?} {critical:?}: {v:?} {}",
                r.status_detail
            );
            let c = r.planar.unwrap();
            assert!((c.restitution - e).abs() < 1e-6, "{c:?}");
            assert!((c.ratio_of_critical.unwrap() - f).abs() < 1e-6, "{c:?}");
        }
    }
}

#[test]
fn noisy_planar_round_trips_cover_the_truth_at_their_rate() {
    let mut covered = [0usize; 2];
    let n = 20;
    for seed in 0..n {
        let r = round_trip(
            0.2,
            0.8,
            &RoundTrip {
                restitution: None,
                critical: None,
                noise: 0.05,
                seed: seed + 100,
            },
        );
        for (i, truth) in [20.0, 15.0].iter().enumerate() {
            let ci = r.vehicles[i].speed.ci95().expect("an interval");
            if ci.lo <= *truth && *truth <= ci.hi {
                covered[i] += 1;
            }
        }
    }
    eprintln!("covered {covered:?} of {n}");
    assert!(covered.iter().all(|&c| c >= 17), "{covered:?} of {n}");
}

#[test]
fn the_shipped_planar_case_holds_its_truth() {
    let c = case::read(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/planar-oblique.toml"
    )))
    .unwrap();
    let r =
        precrash::estimation::reconstruct(&c, &precrash::estimation::Settings::default()).unwrap();
    assert!(r.status.trustworthy(), "{}", r.status_detail);
    for (i, truth) in [20.0, 15.0].iter().enumerate() {
        let ci = r.vehicles[i].speed.ci95().unwrap();
        assert!(ci.lo <= *truth && *truth <= ci.hi, "{i}: {ci:?}");
    }
    let k = r.planar.unwrap();
    assert!(
        (k.restitution - 0.2).abs() < 0.05 && (k.ratio_of_critical.unwrap() - 0.8).abs() < 0.05
    );
}

#[test]
fn a_planar_barrier_case_reconstructs_like_rigid3d() {
    // The fixed partner's terms drop out of the plan-view compliance; the
    // barrier case has EDR Δv and a central push, so planar and rigid3d agree.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/fixed-barrier-edr.toml"
    ))
    .unwrap();
    let planar = parse(&text.replace("model = \"rigid3d\"", "model = \"planar\"")).unwrap();
    let rigid = parse(&text).unwrap();
    let s = precrash::estimation::Settings::default();
    let (p, r) = (
        precrash::estimation::reconstruct(&planar, &s).unwrap(),
        precrash::estimation::reconstruct(&rigid, &s).unwrap(),
    );
    assert_eq!(p.model, "planar");
    let (vp, vr) = (p.vehicles[0].speed.value, r.vehicles[0].speed.value);
    assert!((vp - vr).abs() < 1e-3 * vr, "{vp} {vr}");
    assert!((vp - 15.6).abs() < 0.5, "{vp}");
}

#[test]
fn impulse_ratio_of_critical_is_planar_only_and_within_zero_one() {
    let base = two_cars("rigid3d", [0.0; 2], [PLANAR_AFTER; 2]);
    let text = base.replace(
        "normal = 10.0",
        "normal = 10.0\nimpulse_ratio_of_critical = 0.5",
    );
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("impact.impulse_ratio_of_critical"), "{e}");
    let text = two_cars("planar", [0.0; 2], [PLANAR_AFTER; 2]).replace(
        "normal = 10.0",
        "normal = 10.0\nimpulse_ratio_of_critical = { min = 0.2, max = 1.5 }",
    );
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("impact.impulse_ratio_of_critical.max"), "{e}");
    // forward's planar law needs both numbers.
    let c = parse(
        &two_cars("planar", [0.0; 2], [PLANAR_AFTER; 2])
            .replace("speed = { min = 0, max = 60 }", "speed = 10.0"),
    )
    .unwrap();
    let e = precrash::forward::collision(&c).unwrap_err().to_string();
    assert!(e.contains("impact.restitution"), "{e}");
}

/// A planar car-into-pole forward case: the 1400 kg car's right front corner
/// at `contact` strikes a fixed object; n at `normal_deg`; Brach's law with
/// `e` and μ/μ₀ = `f`.
fn pole_case(e: f64, f: f64, normal_deg: f64, contact: [f64; 2]) -> case::Case {
    let text = format!(
        r#"name = "pole"
model = "planar"
[impact]
normal = {normal_deg}
restitution = {e}
impulse_ratio_of_critical = {f}
[[vehicles]]
label = "Car"
mass = 1400.0
inertia = [500.0, 2200.0, 2400.0]
speed = 15.0
heading = 0.0
contact = [{}, {}, 0.0]
[[vehicles]]
label = "Pole"
kind = "fixed"
"#,
        contact[0], contact[1]
    );
    parse(&text).unwrap()
}

#[test]
fn a_central_planar_impact_on_a_fixed_object_rebounds_at_e() {
    // Contact on the car's axis, n along its motion: K = diag(1/m, 1/m + r²/I),
    // K_nt = 0, so S_n = (1 + e) m v, S_t = 0 and v' = −e v (hand calculation).
    for e in [0.0, 0.15, 0.5] {
        let c = pole_case(e, 1.0, 0.0, [2.1, 0.0]);
        let (col, _) = precrash::forward::collision(&c).unwrap();
        let s = col.impulse.ntb;
        assert!(
            (s.x - (1.0 + e) * 1400.0 * 15.0).abs() < 1e-9 * s.x,
            "{e}: {s:?}"
        );
        assert!(s.y.abs() < 1e-9 && s.z == 0.0, "{s:?}");
        let after = col.after();
        assert!((after[0].velocity.x + e * 15.0).abs() < 1e-12 * 15.0, "{e}");
        assert!(after[0].angular_velocity.unwrap().norm() < 1e-12);
        // The fixed object neither moves nor takes kinetic energy.
        assert_eq!(after[1].velocity.norm(), 0.0);
        let lost = 0.5 * 1400.0 * 15.0_f64.powi(2) * (1.0 - e * e);
        assert!((col.energy_dissipated().unwrap() - lost).abs() < 1e-9 * lost);
    }
}

#[test]
fn a_sticking_planar_impact_on_a_fixed_object_stops_the_slip_and_keeps_h_about_c() {
    for (e, normal) in [(0.0, 10.0), (0.1, 25.0), (0.3, -15.0)] {
        let c = pole_case(e, 1.0, normal, [2.1, 0.4]);
        let (col, _) = precrash::forward::collision(&c).unwrap();
        let after = col.after();
        let (b, a) = (&col.before[0], &after[0]);
        let u = |m: &precrash::physics::Motion| col.bodies[0].contact_velocity(m).unwrap();
        let (ub, ua) = (u(b), u(a));
        // The pole is at rest, so w = −u: its t component ends at zero, its n
        // component at −e w_n.
        assert!(ub.dot(&col.frame.t()).abs() > 0.5, "a slip to stop: {ub:?}");
        assert!(
            ua.dot(&col.frame.t()).abs() < 1e-9 * ub.norm(),
            "{e}: {ua:?}"
        );
        assert!((ua.dot(&col.frame.n()) + e * ub.dot(&col.frame.n())).abs() < 1e-9 * ub.norm());
        // Angular momentum about the ground point at C is conserved (the
        // impulse acts there): H = I ω + m ((G − C) × v)_z.
        let r = precrash::physics::frame::to_ground(b.heading, &col.bodies[0].contact.unwrap());
        let h = |m: &precrash::physics::Motion| {
            2400.0 * m.angular_velocity.unwrap().z + 1400.0 * (-r).cross(&m.velocity).z
        };
        assert!(
            (h(a) - h(b)).abs() < 1e-9 * h(b).abs().max(1.0),
            "{} {}",
            h(a),
            h(b)
        );
        assert!(col.energy_dissipated().unwrap() > 0.0);
    }
}

#[test]
fn planar_pole_round_trips_recover_the_truth_and_cover_it_with_noise() {
    let (e, f) = (0.1, 0.8);
    let c = pole_case(e, f, 10.0, [2.1, 0.4]);
    let (col, _) = precrash::forward::collision(&c).unwrap();
    let run = |noise: f64, seed: u64| {
        let opts = case::synthetic::SyntheticOptions {
            noise,
            sigma: if noise > 0.0 { noise } else { 0.05 },
            impulse_sigma: None,
            speed_bounds: (0.0, 60.0),
            free_headings: vec![],
            heading_window_deg: 90.0,
            seed,
        };
        let mut raw = case::synthetic::synthetic_case(&c, &col, &opts);
        // The restitution given as data (a pole test's value), μ/μ₀ free.
        raw.impact.as_mut().unwrap().restitution = Some(toml::Value::Float(e));
        let case = parse(&toml::to_string(&raw).unwrap()).unwrap();
        precrash::estimation::reconstruct(&case, &precrash::estimation::Settings::default())
            .unwrap()
    };
    let r = run(0.0, 0);
    assert!(r.status.trustworthy(), "{}", r.status_detail);
    assert!(
        (r.vehicles[0].speed.value - 15.0).abs() < 1e-6,
        "{:?}",
        r.vehicles[0].speed
    );
    let k = r
        .planar
        .expect("Brach's coefficients against a fixed object");
    assert!(
        (k.restitution - e).abs() < 1e-6 && (k.ratio_of_critical.unwrap() - f).abs() < 1e-6,
        "{k:?}"
    );
    let n = 20;
    let mut covered = 0;
    for seed in 0..n {
        let r = run(0.05, 300 + seed);
        let ci = r.vehicles[0].speed.ci95().expect("an interval");
        covered += usize::from(ci.lo <= 15.0 && 15.0 <= ci.hi);
    }
    eprintln!("covered {covered} of {n}");
    assert!(covered >= 17, "{covered} of {n}");
}

#[test]
fn planar_round_trips_with_an_uncertain_crush_plane_and_impact_centre_cover_the_truth() {
    // The crush plane's normal and the van's impact centre as uncertain
    // inputs ({ value, sigma }, drawn off the truth by their σ): the speeds'
    // intervals must widen to hold the truth at their rate.
    let c = forward_case(0.2, 0.8, None);
    let (col, _) = precrash::forward::collision(&c).unwrap();
    let n = 60;
    let mut covered = [0usize; 2];
    let mut g = precrash::rng::SplitMix64::new(77);
    for seed in 0..n {
        let opts = case::synthetic::SyntheticOptions {
            noise: 0.05,
            sigma: 0.05,
            impulse_sigma: None,
            speed_bounds: (0.0, 60.0),
            free_headings: vec![],
            heading_window_deg: 90.0,
            seed: 500 + seed,
        };
        let raw = case::synthetic::synthetic_case(&c, &col, &opts);
        let text = toml::to_string(&raw).unwrap();
        let (normal, cx, cy) = (
            10.0 + 3.0 * g.normal(),
            2.0 + 0.1 * g.normal(),
            0.7 + 0.1 * g.normal(),
        );
        let text = text
            .replacen(
                "normal = 10.0",
                &format!("normal = {{ value = {normal}, sigma = 3.0 }}"),
                1,
            )
            .replacen(
                "contact = [2.0, 0.7, 0.0]",
                &format!(
                    "contact = [{{ value = {cx}, sigma = 0.1 }}, {{ value = {cy}, sigma = 0.1 }}, 0.0]"
                ),
                1,
            );
        assert!(
            text.contains("sigma = 3.0") && text.contains("sigma = 0.1"),
            "{text}"
        );
        let case = parse(&text).unwrap();
        let r =
            precrash::estimation::reconstruct(&case, &precrash::estimation::Settings::default())
                .unwrap();
        assert!(r.status.trustworthy(), "{seed}: {}", r.status_detail);
        for (i, truth) in [20.0, 15.0].iter().enumerate() {
            let ci = r.vehicles[i].speed.ci95().expect("an interval");
            covered[i] += usize::from(ci.lo <= *truth && *truth <= ci.hi);
        }
    }
    eprintln!("covered {covered:?} of {n}");
    // 95 % intervals: at least 53 of 60 (below that, p < 0.03 under 95 %).
    assert!(covered.iter().all(|&c| c >= 53), "{covered:?} of {n}");
}

#[test]
fn a_prior_on_mu_over_mu0_pins_what_the_data_leave_free() {
    // Only the van's plan-view velocity and the saloon's yaw rate: three
    // measurements for four unknowns (two speeds, S_n, S_t). Without more,
    // the saloon's speed is not identified (or held by e ≤ 1 alone); a
    // prior μ/μ₀ = 0.8 ± 0.05 (the truth, noise-free) is the fourth
    // measurement and gives the truth back exactly.
    let c = forward_case(0.2, 0.8, None);
    let (col, _) = precrash::forward::collision(&c).unwrap();
    let opts = case::synthetic::SyntheticOptions {
        noise: 0.0,
        sigma: 0.05,
        impulse_sigma: None,
        speed_bounds: (0.0, 60.0),
        free_headings: vec![],
        heading_window_deg: 90.0,
        seed: 0,
    };
    let raw = case::synthetic::synthetic_case(&c, &col, &opts);
    let mut t: toml::Table = toml::from_str(&toml::to_string(&raw).unwrap()).unwrap();
    let vehicles = t["vehicles"].as_array_mut().unwrap();
    let van = vehicles[0]["after"].as_table_mut().unwrap();
    van.remove("angular_velocity");
    van.remove("angular_velocity_sigma");
    let saloon = vehicles[1]["after"].as_table_mut().unwrap();
    saloon.remove("velocity");
    saloon.remove("velocity_sigma");
    saloon.remove("frame");
    let without = toml::to_string(&t).unwrap();
    let mut prior = toml::Table::new();
    prior.insert("value".into(), 0.8.into());
    prior.insert("sigma".into(), 0.05.into());
    t["impact"]
        .as_table_mut()
        .unwrap()
        .insert("impulse_ratio_of_critical".into(), prior.into());
    let with = toml::to_string(&t).unwrap();
    let s = precrash::estimation::Settings::default();
    let r0 = precrash::estimation::reconstruct(&parse(&without).unwrap(), &s).unwrap();
    use precrash::estimation::Status;
    assert!(
        matches!(r0.status, Status::BoundLimited | Status::NotIdentifiable),
        "{:?}: {}",
        r0.status,
        r0.status_detail
    );
    let r = precrash::estimation::reconstruct(&parse(&with).unwrap(), &s).unwrap();
    assert!(r.status.trustworthy(), "{}", r.status_detail);
    for (i, truth) in [20.0, 15.0].iter().enumerate() {
        let v = &r.vehicles[i].speed;
        assert!((v.value - truth).abs() < 1e-6, "{i}: {v:?}");
        assert!(v.sigma.is_some_and(|sd| sd > 0.0), "{i}: {v:?}");
    }
    let k = r.planar.unwrap();
    assert!((k.ratio_of_critical.unwrap() - 0.8).abs() < 1e-6, "{k:?}");
    // A measured μ/μ₀ is a residual of the fit.
    assert!(
        r.residuals
            .iter()
            .any(|x| x.key == "impact.impulse_ratio_of_critical")
    );
}
