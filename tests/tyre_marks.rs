//! Tyre marks as measurements of the fit (issue 13; `docs/trajectory.md`,
//! "Tyre marks"): the signed offset of a surveyed point from its wheel's
//! simulated contact path by hand on a straight slide, its `Dual64`
//! gradient against central differences, a round trip through `forward
//! --evidence rest --evidence marks`, bad input naming file and key, and a
//! mark given to the wrong wheel.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use precrash::case::{self, Marks};
use precrash::estimation::rest_model;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_precrash"))
        .args(args)
        .output()
        .expect("run precrash")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("precrash-marks-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// `cases/forward-rest.toml`'s truth written with its post-impact
/// velocities, rest poses and front-wheel marks (exact data) to `name`.
fn written(name: &str) -> PathBuf {
    written_with(name, &[])
}

/// [`written`] with `extra` arguments to `forward`.
fn written_with(name: &str, extra: &[&str]) -> PathBuf {
    let out = tmp(name);
    let mut args = vec![
        "forward",
        "cases/forward-rest.toml",
        "--write-case",
        out.to_str().unwrap(),
        "--noise",
        "0",
        "--sigma",
        "0.05",
        "--evidence",
        "rest",
        "--evidence",
        "marks",
        "--force",
    ];
    args.extend_from_slice(extra);
    let o = run(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// Reconstructs `path` without profiles: the JSON answer (also that of
/// a rejected model, exit 1).
fn reconstruct_any(path: &Path) -> serde_json::Value {
    let o = run(&[
        "reconstruct",
        path.to_str().unwrap(),
        "--no-profile",
        "--json",
    ]);
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// [`reconstruct_any`] of an answer that must be trustworthy (exit 0).
fn reconstruct(path: &Path) -> serde_json::Value {
    let r = reconstruct_any(path);
    assert_eq!(r["trustworthy"], true, "{r}");
    r
}

/// A mark of `wheel` with `points`, σ 0.05 m, no model σ.
fn mark(wheel: usize, points: Vec<[f64; 2]>) -> Marks {
    Marks {
        wheel,
        points,
        sigma: 0.05,
        model_sigma: 0.0,
    }
}

/// By hand: the van of `cases/forward-rest.toml` (all wheels locked, static
/// loads) leaving at 10 m/s along its heading h = 30° without yaw slides
/// straight (every wheel's force is −μ F_z v̂ and the loads' moments about
/// the CG cancel, b·a − a·b = 0), so the front-left wheel's contact path is
/// the line from W₀ = p₀ + R(h) r_FL along u = (cos h, sin h), to the end
/// point E = p_rest + R(h) r_FL. With n = (−sin h, cos h) its left normal:
/// W₀ + 2u + 0.30 n is +0.30 m off, W₀ + 2u − 0.30 n −0.30 m, and
/// E + 1.5u + 0.4n, beyond the end, √(1.5² + 0.4²) = 1.552417 m from E
/// (the side of the path's direction: +); behind the start,
/// W₀ − 1.2u − 0.5n is √(1.2² + 0.5²) = 1.3 m from W₀, on the right: −1.3.
#[test]
fn straight_slide_offsets_by_hand() {
    let c = case::read(Path::new("cases/forward-rest.toml")).unwrap();
    let v = &c.vehicles[0];
    let chassis = v.chassis.unwrap();
    let mut m = rest_model(chassis, c.scene.point_of_impact.unwrap());
    let h = v.heading.known().unwrap();
    let (u, n) = ([h.cos(), h.sin()], [-h.sin(), h.cos()]);
    // r_FL = (a, t/2) = (1.35, 0.825) m.
    let r = [chassis.cg_to_front_axle, 0.5 * chassis.track];
    let rot = |p: [f64; 2], psi: f64| {
        [
            p[0] + psi.cos() * r[0] - psi.sin() * r[1],
            p[1] + psi.sin() * r[0] + psi.cos() * r[1],
        ]
    };
    let input = [10.0 * u[0], 10.0 * u[1], 0.0, 0.75];
    let t = m.trajectory(&v.body, h, input).unwrap();
    assert!(t.stopped);
    assert!((t.rest.heading - h).abs() < 1e-12, "{}", t.rest.heading - h);
    let w0 = rot(m.start_position(&v.body, h), h);
    let e = rot([t.rest.x, t.rest.y], h);
    // The end lies on the line (straight slide) about v²/(2μg) = 6.8 m on.
    let along = (e[0] - w0[0]) * u[0] + (e[1] - w0[1]) * u[1];
    let across = (e[0] - w0[0]) * n[0] + (e[1] - w0[1]) * n[1];
    assert!(across.abs() < 1e-9 && along > 6.0, "{along} {across}");
    let at = |p: [f64; 2], a: f64, b: f64| [p[0] + a * u[0] + b * n[0], p[1] + a * u[1] + b * n[1]];
    let points = vec![
        at(w0, 2.0, 0.30),
        at(w0, 2.0, -0.30),
        at(e, 1.5, 0.4),
        at(w0, -1.2, -0.5),
    ];
    let want = [0.30, -0.30, 1.5f64.hypot(0.4), -1.3];
    m.marks = vec![mark(0, points)];
    let (_, offsets) = m.prediction_value(&v.body, h, input);
    for (got, want) in offsets[0].iter().zip(want) {
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    }
    // The dual runs give the same values.
    let p = m.prediction(&v.body, h, input);
    for (got, want) in p.marks[0].iter().zip(want) {
        assert!((got - want).abs() < 1e-9, "dual {got} vs {want}");
    }
    // The polyline function itself on a bent path: (0,0) → (2,0) → (2,2).
    let path = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]];
    let cases = [
        ([1.0, 0.5], 0.5),               // left of the first leg
        ([1.0, -0.5], -0.5),             // right of it
        ([3.0, -1.0], -(2.0f64.sqrt())), // outside the bend: the vertex
        ([1.5, 1.0], 0.5),               // inside the bend, nearer the 2nd leg
        ([2.0, 3.0], 1.0),               // beyond the end, on its line: +
        ([-3.0, 4.0], 5.0),              // behind the start
    ];
    for (p, want) in cases {
        let got = precrash::estimation::mark_offset(&path, p);
        assert!((got - want).abs() < 1e-12, "{p:?}: {got} vs {want}");
    }
}

/// The `Dual64` gradient of mark offsets over (v'_x, v'_y, ω'_z, μ)
/// against central differences of the real runs (relative 10⁻⁵), for
/// points beside both vehicles' front-left paths of the truth of
/// `cases/forward-rest.toml` (the van sliding locked and spinning, the
/// saloon braked in front and rolling behind, with load transfer).
#[test]
fn mark_gradient_matches_central_differences() {
    let c = case::read(&written("gradient.toml")).unwrap();
    let poi = c.scene.point_of_impact.unwrap();
    let mut checked = 0;
    for (i, v) in c.vehicles.iter().enumerate() {
        let mut m = rest_model(v.chassis.unwrap(), poi);
        // Points shifted off the written (exact) marks by 0.3 m in x and
        // −0.2 m in y: offsets of a few decimetres.
        let points: Vec<[f64; 2]> = v.marks[0]
            .points
            .iter()
            .step_by(3)
            .map(|p| [p[0] + 0.3, p[1] - 0.2])
            .collect();
        m.marks = vec![mark(0, points)];
        let h = v.heading.known().unwrap();
        let inputs = [[8.0, 3.0, 1.5, 0.75], [5.0, -6.0, -2.0, 0.6]];
        for input in inputs {
            let p = m.prediction(&v.body, h, input);
            for k in 0..4 {
                let step = 1e-6 * (1.0 + input[k].abs());
                let (mut up, mut down) = (input, input);
                up[k] += step;
                down[k] -= step;
                let (_, mu) = m.prediction_value(&v.body, h, up);
                let (_, md) = m.prediction_value(&v.body, h, down);
                for q in 0..p.marks[0].len() {
                    let fd = (mu[0][q] - md[0][q]) / (2.0 * step);
                    let dual = p.mark_jacobian[0][q][k];
                    assert!(
                        (dual - fd).abs() <= 1e-5 * fd.abs().max(1.0),
                        "vehicle {i} {input:?} point {q} ∂/∂input[{k}]: dual {dual} vs difference {fd}"
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 40, "{checked}");
}

/// Round trip: the truth of `cases/forward-rest.toml` (20 and 15 m/s)
/// with its post-impact velocities, rest poses and the front wheels'
/// marks, exact: converged, χ² ≈ 0, the speeds to 10⁻⁴ m/s; and every
/// mark row at the truth is a point on the fit's own path.
#[test]
fn exact_marks_round_trip_recovers_the_truth() {
    let path = written("round-trip.toml");
    let c = case::read(&path).unwrap();
    let points: usize = c
        .vehicles
        .iter()
        .flat_map(|v| v.marks.iter())
        .map(|m| m.points.len())
        .sum();
    assert!(
        c.vehicles.iter().all(|v| v.marks.len() == 2),
        "two marks each"
    );
    assert!(points > 40, "{points} points");
    let r = reconstruct(&path);
    assert_eq!(r["status"], "converged", "{r}");
    assert!(r["chi2"].as_f64().unwrap() < 1e-8, "{}", r["chi2"]);
    for (v, truth) in r["vehicles"].as_array().unwrap().iter().zip([20.0, 15.0]) {
        let s = v["speed"]["value"].as_f64().unwrap();
        assert!((s - truth).abs() < 1e-4, "{s} vs {truth}");
    }
}

/// Rest poses and marks alone (`--evidence-only`, no post-impact
/// velocities), exact: converged on the truth (measured: χ² 1.4·10⁻²² on 68 dof,
/// 2.4 s without profiles).
#[test]
fn rest_and_marks_alone_recover_the_truth() {
    let path = written_with("alone.toml", &["--evidence-only"]);
    let c = case::read(&path).unwrap();
    assert!(
        c.vehicles
            .iter()
            .all(|v| v.after.is_none() && !v.marks.is_empty())
    );
    let r = reconstruct(&path);
    assert_eq!(r["status"], "converged", "{r}");
    assert!(r["chi2"].as_f64().unwrap() < 1e-8, "{}", r["chi2"]);
    for (v, truth) in r["vehicles"].as_array().unwrap().iter().zip([20.0, 15.0]) {
        let s = v["speed"]["value"].as_f64().unwrap();
        assert!((s - truth).abs() < 1e-4, "{s} vs {truth}");
    }
}

/// The written case with `edit` applied to vehicle 0's TOML table, run
/// through `validate`.
fn edited(name: &str, edit: impl Fn(&mut toml::Table)) -> (PathBuf, Output) {
    let path = written(name);
    let mut doc: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    let v0 = doc["vehicles"].as_array_mut().unwrap()[0]
        .as_table_mut()
        .unwrap();
    edit(v0);
    let bad = tmp(&format!("bad-{name}"));
    std::fs::write(&bad, toml::to_string(&doc).unwrap()).unwrap();
    let o = run(&["reconstruct", bad.to_str().unwrap()]);
    (bad, o)
}

fn first_mark(v: &mut toml::Table) -> &mut toml::Table {
    v["marks"].as_array_mut().unwrap()[0]
        .as_table_mut()
        .unwrap()
}

fn assert_bad(file: &Path, out: &Output, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "accepted: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let name = file.file_name().unwrap().to_str().unwrap();
    assert!(
        stderr.contains(name),
        "stderr does not name the file {name}:\n{stderr}"
    );
    for n in needles {
        assert!(stderr.contains(n), "stderr does not name {n:?}:\n{stderr}");
    }
}

#[test]
fn bad_marks_are_refused_naming_file_and_key() {
    let (f, o) = edited("wheel.toml", |v| {
        first_mark(v).insert("wheel".into(), "middle-left".into());
    });
    assert_bad(
        &f,
        &o,
        &[
            "vehicles[0].marks[0].wheel",
            "\"front-left\"",
            "middle-left",
        ],
    );
    let (f, o) = edited("one.toml", |v| {
        let m = first_mark(v);
        let p = m["points"].as_array().unwrap()[0].clone();
        m.insert("points".into(), toml::Value::Array(vec![p]));
    });
    assert_bad(
        &f,
        &o,
        &["vehicles[0].marks[0].points", "at least two", "1 point"],
    );
    let (f, o) = edited("sigma.toml", |v| {
        first_mark(v).insert("sigma".into(), toml::Value::Float(-0.05));
    });
    assert_bad(&f, &o, &["vehicles[0].marks[0].sigma", "> 0"]);
    let (f, o) = edited("unknown.toml", |v| {
        first_mark(v).insert("colour".into(), "black".into());
    });
    assert_bad(&f, &o, &["colour"]);
    let (f, o) = edited("norest.toml", |v| {
        v.remove("rest");
    });
    assert_bad(
        &f,
        &o,
        &["vehicles[0].marks", "vehicles[0].rest", "without"],
    );
    // forward: marks without rest poses.
    let o = run(&[
        "forward",
        "cases/forward-rest.toml",
        "--write-case",
        tmp("marks-only.toml").to_str().unwrap(),
        "--evidence",
        "marks",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--evidence") && stderr.contains("rest with marks"),
        "{stderr}"
    );
}

/// A mark given to the wrong wheel: the van's front-left points labelled
/// rear-right lie a track and a wheelbase away from that wheel's path, and
/// the fit cannot put both the rear-right path through them and the rest
/// of the data where they are: χ² ≈ 10⁻²² with the right wheel, 267.6 on
/// 80 dof (measured) with the wrong one, rejected (p < 0.001, exit 1).
#[test]
fn mark_on_the_wrong_wheel_raises_chi2() {
    let right = reconstruct(&written("right.toml"));
    let path = written("wrong.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("wheel = \"front-left\""));
    let text = text.replacen("wheel = \"front-left\"", "wheel = \"rear-right\"", 1);
    std::fs::write(&path, text).unwrap();
    let wrong = reconstruct_any(&path);
    let (c_right, c_wrong) = (
        right["chi2"].as_f64().unwrap(),
        wrong["chi2"].as_f64().unwrap(),
    );
    let dof = wrong["dof"].as_f64().unwrap();
    assert!(c_right < 1e-8, "{c_right}");
    assert!(c_wrong > 2.0 * dof, "χ² {c_wrong} on {dof} dof");
    assert_eq!(wrong["status"], "model rejected", "{wrong}");
}
