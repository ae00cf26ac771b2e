//! The line of action fitted from the rotations where a vehicle's contact
//! point is not given (`docs/inverse.md`, "Line of action from the
//! rotations"): Table 1 against `validate`'s lines from the momentum changes
//! alone, round trips through `forward` with the contact points removed,
//! the plan-view form, and the regions (`contact = { min, max }`, outline).

use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::Vector3;
use precrash::case;
use precrash::estimation::{Reconstruction, Settings, Status, Uncertainty, reconstruct_with};
use precrash::protocol;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_precrash"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn temp_dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("precrash-loa-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn fit(text: &str, name: &str) -> Reconstruction {
    let c = case::from_str(text, Path::new(name)).unwrap();
    reconstruct_with(&c, &Settings::default(), &Uncertainty::default()).unwrap()
}

/// The case text without its `contact = [..]` lines.
fn without_contacts(text: &str) -> String {
    text.lines()
        .filter(|l| !l.trim_start().starts_with("contact = "))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// The case text with `key = value` inserted after the first line starting
/// with `after` (a vehicle's `mass = ..`).
fn insert_after(text: &str, after: &str, line: &str) -> String {
    let mut out = String::new();
    let mut done = false;
    for l in text.lines() {
        out.push_str(l);
        out.push('\n');
        if !done && l.starts_with(after) {
            out.push_str(line);
            out.push('\n');
            done = true;
        }
    }
    assert!(done, "no line starting with {after:?}");
    out
}

/// Distance (m) of point `c` from the line through `foot` along `dir`.
fn distance_to_line(c: Vector3<f64>, foot: Vector3<f64>, dir: Vector3<f64>) -> f64 {
    let u = dir.normalize();
    let d = c - foot;
    (d - u * d.dot(&u)).norm()
}

#[test]
fn table1_uses_all_thirteen_measurements_and_agrees_with_validate() {
    let text = std::fs::read_to_string(root().join("cases/seed-table1.toml")).unwrap();
    let r = fit(&text, "seed-table1.toml");
    assert_eq!(r.status, Status::Converged, "{}", r.status_detail);
    // 6 velocities, 6 rates and |S|; none unused.
    assert_eq!(r.residuals.len(), 13, "{:?}", r.unused);
    assert!(r.unused.is_empty(), "{:?}", r.unused);
    // Unknowns: heading 1, φ, ψ, two speeds, |S|, P and Q of each vehicle.
    assert_eq!(r.dof, 3);

    // The translational answer: the same case with the rates left out.
    let translational: String = text
        .lines()
        .filter(|l| !l.starts_with("angular_velocity"))
        .map(|l| format!("{l}\n"))
        .collect();
    let t = fit(&translational, "translational.toml");
    assert_eq!(t.residuals.len(), 7);
    for i in 0..2 {
        let (a, b) = (&r.vehicles[i].speed, &t.vehicles[i].speed);
        let sigma = b.sigma.expect("determined");
        assert!(
            (a.value - b.value).abs() < sigma,
            "speed {i}: {} with the rates, {} ± {sigma} without",
            a.value,
            b.value
        );
    }

    // validate's lines from the momentum changes alone (0.139 m and 0.179 m).
    let c = case::from_str(&text, Path::new("seed-table1.toml")).unwrap();
    let run = protocol::from_case(&c, None).unwrap();
    let report = protocol::validate::validate(&run, &protocol::validate::Options::default());
    assert_eq!(r.lines_of_action.len(), 2);
    for l in &r.lines_of_action {
        let v = report.lines[l.vehicle].plan_offset.as_ref().unwrap();
        let sigma = l.plan_offset.sigma.expect("determined");
        let both = sigma.hypot(v.determined_sigma().unwrap_or(0.0));
        assert_eq!(l.form, "full");
        assert!(
            (l.plan_offset.value - v.value).abs() < 2.0 * both + 1e-3,
            "vehicle {}: fitted {} ± {sigma}, validate {} ± {:?}",
            l.vehicle,
            l.plan_offset.value,
            v.value,
            v.sigma
        );
    }
    assert!((r.lines_of_action[0].plan_offset.value - 0.139).abs() < 0.005);
    assert!((r.lines_of_action[1].plan_offset.value - 0.179).abs() < 0.002);
}

/// `forward` on cases/forward-example.toml (contact points known), the
/// written case with them removed.
/// |S| is written as a measurement, with noise of its σ (100 N·s), where
/// `noise > 0`.
fn forward_without_contacts(dir: &Path, seed: u64, noise: f64) -> (String, [Vector3<f64>; 2]) {
    let out = dir.join(format!("seed{seed}.toml"));
    let impulse: &[&str] = if noise > 0.0 {
        &["--impulse-sigma", "100"]
    } else {
        &[]
    };
    let st = bin()
        .arg("forward")
        .arg(root().join("cases/forward-example.toml"))
        .arg("--write-case")
        .arg(&out)
        .args(["--noise", &noise.to_string(), "--seed", &seed.to_string()])
        .args(impulse)
        .args(["--sigma", "0.02"])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    // The true contact points of cases/forward-example.toml.
    let contacts = [Vector3::new(2.0, 0.7, 0.2), Vector3::new(1.9, -0.6, -0.1)];
    (without_contacts(&text), contacts)
}

#[test]
fn round_trips_recover_the_speeds_and_a_line_through_the_true_contact_point() {
    let dir = temp_dir("round-trip");
    for seed in 1..=4 {
        let (text, contacts) = forward_without_contacts(&dir, seed, 0.02);
        let r = fit(&text, "round-trip.toml");
        assert_eq!(
            r.status,
            Status::Converged,
            "seed {seed}: {}",
            r.status_detail
        );
        let truth = r.truth_speeds.unwrap();
        for (i, (v, t)) in r.vehicles.iter().zip(truth).enumerate() {
            let v = &v.speed;
            let sigma = v.sigma.unwrap();
            assert!(
                (v.value - t).abs() < 3.0 * sigma,
                "seed {seed}, speed {i}: {} ± {sigma}, truth {t}",
                v.value
            );
        }
        for l in &r.lines_of_action {
            let foot = l.foot.as_ref().expect("all three rates");
            let foot = Vector3::new(foot[0].value, foot[1].value, foot[2].value);
            let d = distance_to_line(contacts[l.vehicle], foot, l.direction_body);
            assert!(d < 0.03, "seed {seed}, vehicle {}: {d} m", l.vehicle);
        }
    }
    // Without noise the line passes through the contact point to round-off.
    let (text, contacts) = forward_without_contacts(&dir, 0, 0.0);
    let r = fit(&text, "exact.toml");
    for l in &r.lines_of_action {
        let foot = l.foot.as_ref().unwrap();
        let foot = Vector3::new(foot[0].value, foot[1].value, foot[2].value);
        let d = distance_to_line(contacts[l.vehicle], foot, l.direction_body);
        assert!(d < 1e-6, "vehicle {}: {d} m", l.vehicle);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_planar_yaw_rate_alone_gives_the_plan_view_line() {
    let text = std::fs::read_to_string(root().join("cases/planar-oblique.toml")).unwrap();
    let with = fit(&text, "planar-oblique.toml");
    let r = fit(&without_contacts(&text), "planar-no-contact.toml");
    // Both yaw rates are used and fitted exactly (one unknown each).
    assert!(
        r.residuals
            .iter()
            .filter(|x| x.measurement.contains("yaw rate"))
            .all(|x| x.normalized.abs() < 1e-6),
        "{:?}",
        r.residuals
    );
    assert_eq!(r.lines_of_action.len(), 2);
    // By hand from the fit with the contact points: L_z = (r × S_i)_z in the
    // plan view, d = L_z/|S_h|, S_i the impulse the vehicle receives, body frame.
    for l in &r.lines_of_action {
        assert_eq!(l.form, "yaw");
        let c = text
            .lines()
            .filter(|x| x.starts_with("contact = "))
            .nth(l.vehicle)
            .unwrap();
        let xy: Vec<f64> = c
            .trim_start_matches("contact = [")
            .trim_end_matches(']')
            .split(',')
            .map(|x| x.trim().parse().unwrap())
            .collect();
        let h = with.vehicles[l.vehicle].heading.value;
        let g = with.vehicles[l.vehicle].impulse_received;
        // impulse_received is in n/t/b; turn it into the ground, then the body frame.
        let n = with.normal_heading;
        let ground = Vector3::new(
            g.x * n.cos() - g.y * n.sin(),
            g.x * n.sin() + g.y * n.cos(),
            0.0,
        );
        let s = Vector3::new(
            ground.x * h.cos() + ground.y * h.sin(),
            -ground.x * h.sin() + ground.y * h.cos(),
            0.0,
        );
        let lz = xy[0] * s.y - xy[1] * s.x;
        let d = lz / s.norm();
        let sigma = l.plan_offset.sigma.unwrap();
        assert!(
            (l.plan_offset.value - d).abs() < 3.0 * sigma,
            "vehicle {}: fitted {} ± {sigma}, by hand {d}",
            l.vehicle,
            l.plan_offset.value
        );
    }
    // Restitution and μ/μ₀ need the common contact point: unused, with the reason.
    assert!(
        r.unused
            .iter()
            .any(|u| u.key == "impact.restitution" && u.reason.contains("contact")),
        "{:?}",
        r.unused
    );
}

#[test]
fn a_contact_box_bounds_the_line() {
    let dir = temp_dir("box");
    let (text, _) = forward_without_contacts(&dir, 3, 0.02);
    let free = fit(&text, "free.toml");
    // A box around the true contact point (2.0, 0.7, 0.2): the same answer.
    let inside = insert_after(
        &text,
        "mass = 1800.0",
        "contact = { min = [1.5, 0.0, -0.5], max = [2.5, 1.0, 0.5] }",
    );
    let r = fit(&inside, "inside.toml");
    assert_eq!(r.status, Status::Converged, "{}", r.status_detail);
    assert!((r.vehicles[0].speed.value - free.vehicles[0].speed.value).abs() < 1e-6);
    assert!(
        r.active_constraints.is_empty(),
        "{:?}",
        r.active_constraints
    );
    assert!(r.lines_of_action[0].region.is_some());
    // A box the true line does not cross: the data cannot be fitted there.
    let outside = insert_after(
        &text,
        "mass = 1800.0",
        "contact = { min = [2.6, 0.5, -0.5], max = [3.0, 1.0, 0.5] }",
    );
    let r = fit(&outside, "outside.toml");
    assert_ne!(r.status, Status::Converged, "{}", r.status_detail);
    assert!(
        r.active_constraints
            .iter()
            .any(|c| c.contains("line of action of Van")),
        "{:?}",
        r.active_constraints
    );
    // Held at the box's edge: no ± on the line, and its interval is the
    // range of plan offsets of lines along S that cross the box (by hand
    // from the box's eight corners: offset = (c_x S_y − c_y S_x) / |S_h|).
    let l = &r.lines_of_action[0];
    assert!(
        l.plan_offset.at_bound && l.plan_offset.sigma.is_none(),
        "{l:?}"
    );
    assert!(
        l.foot
            .as_ref()
            .unwrap()
            .iter()
            .all(|f| f.sigma.is_none() && f.at_bound)
    );
    let ci = l.plan_offset.ci95().unwrap();
    assert_eq!(ci.method, precrash::estimation::result::CiMethod::Region);
    let d = l.direction_body;
    let offsets: Vec<f64> = [2.6, 3.0]
        .iter()
        .flat_map(|x| [0.5, 1.0].map(|y| (x * d.y - y * d.x) / d.x.hypot(d.y)))
        .collect();
    let lo = offsets.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = offsets.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (ci.lo - lo).abs() < 1e-9 && (ci.hi - hi).abs() < 1e-9,
        "{ci:?} vs [{lo}, {hi}]"
    );
    let v = l.plan_offset.value;
    assert!(v >= lo - 1e-6 && v <= hi + 1e-6, "{v} outside [{lo}, {hi}]");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A fit with as many unknowns as measurements is exact unless a bound holds
/// it off the data; then its χ² is tested on the number of active bounds
/// (chi-bar-square upper bound, `docs/uncertainty.md`, "At a bound"). Found by
/// the line fuzzer: an outline smaller than the true lever arm, χ² 16.9 on 0
/// degrees of freedom, once reported converged.
#[test]
fn a_fit_held_off_an_exact_fit_is_tested() {
    let path = root().join("tests/data/fuzz/outline-too-small-dof0.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let r = fit(&text, "outline-too-small-dof0.toml");
    assert_eq!(r.dof, 0);
    assert!(r.chi2 > 10.0, "{}", r.chi2);
    assert_eq!(r.status, Status::ModelRejected, "{}", r.status_detail);
    assert!(
        r.status_detail.contains("held off an exact fit by 1"),
        "{}",
        r.status_detail
    );
    // The χ² tail on one degree of freedom in closed form: erfc(√(χ²/2)).
    let p = r.p_value.unwrap();
    let expect = erfc((r.chi2 / 2.0).sqrt());
    assert!((p - expect).abs() < 1e-6 * expect, "{p} vs {expect}");
}

/// erfc by its continued fraction (Abramowitz & Stegun 7.1.14 form, Lentz),
/// accurate to ~1e-12 for x > 2; here x ≈ 2.9.
fn erfc(x: f64) -> f64 {
    assert!(x > 2.0);
    // erfc x = exp(−x²)/√π · 1/(x + 1/2/(x + 1/(x + 3/2/(x + 2/(x + …)))))
    let mut f = x;
    for k in (1..200).rev() {
        f = x + (k as f64 / 2.0) / f;
    }
    (-x * x).exp() / std::f64::consts::PI.sqrt() / f
}

#[test]
fn an_outline_bounds_the_plan_view_line() {
    let text = std::fs::read_to_string(root().join("cases/planar-oblique.toml")).unwrap();
    let free = fit(&without_contacts(&text), "free.toml");
    let d = free.lines_of_action[1].plan_offset.value;
    assert!(d.abs() > 0.5, "{d}");
    // An outline whose plan view the free line misses: 0.4 m wide, the
    // impulse along the car's length, so the line must pass within 0.2 m.
    let narrow = insert_after(
        &without_contacts(&text),
        "label = \"Saloon\"",
        "length = 0.4\nwidth = 0.4",
    );
    let r = fit(&narrow, "narrow.toml");
    let l = &r.lines_of_action[1];
    assert!(l.region.as_deref().unwrap().contains("outline"));
    assert!(
        l.plan_offset.value.abs() <= 0.5 * 0.4f64.hypot(0.4) + 1e-9,
        "{}",
        l.plan_offset.value
    );
    assert!(
        r.active_constraints
            .iter()
            .any(|c| c.contains("line of action of Saloon within its outline")),
        "{:?}",
        r.active_constraints
    );
    // Held by the outline: never converged with a ± on the line.
    assert_ne!(r.status, Status::Converged, "{}", r.status_detail);
    assert!(
        l.plan_offset.at_bound && l.plan_offset.sigma.is_none(),
        "{l:?}"
    );
}

#[test]
fn contact_bounds_are_checked() {
    let base = std::fs::read_to_string(root().join("cases/seed-table1.toml")).unwrap();
    for (bad, key, says) in [
        (
            "contact = { min = [1.0, 0.0, 0.0], max = [0.0, 1.0, 1.0] }",
            "vehicles[0].contact",
            "min ≤ max",
        ),
        (
            "contact = { min = [1.0, 0.0], max = [2.0, 1.0, 1.0] }",
            "vehicles[0].contact.min",
            "component",
        ),
        (
            "contact = { min = [1.0, 0.0, 0.0], top = [2.0, 1.0, 1.0] }",
            "vehicles[0].contact.top",
            "unknown key",
        ),
        ("contact = 2.0", "vehicles[0].contact", "[x, y, z]"),
    ] {
        let text = insert_after(&base, "mass = 2895.0", bad);
        let e = case::from_str(&text, Path::new("bad.toml")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(key) && msg.contains(says), "{bad}: {msg}");
    }
}
