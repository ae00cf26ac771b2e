//! The road keys of `[scene]` (issue 13): a grade and friction zones read
//! from the case file reach the fit's trajectory model (`RestModel` of
//! `Problem::from_case`) and `forward --evidence rest`; hand values of a
//! slide into a zone and along a fall line through the case path, the
//! horizontal survey coordinates mapped into the road plane
//! (`docs/trajectory.md`, (T16)), and a forward–reconstruct round trip on
//! a graded road with a zone. Bad keys: `tests/bad_input.rs`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use precrash::case;
use precrash::internals::problem::Problem;

const G: f64 = 9.80665;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_precrash"))
        .args(args)
        .output()
        .expect("run precrash")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("precrash-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// `forward CASE --write-case OUT --evidence rest --noise noise --seed seed`
/// (σ 0.05) with the extra arguments; the text written.
fn forward_rest(case: &Path, out: &Path, noise: &str, seed: &str, extra: &[&str]) -> String {
    let mut args = vec![
        "forward",
        case.to_str().unwrap(),
        "--write-case",
        out.to_str().unwrap(),
        "--noise",
        noise,
        "--sigma",
        "0.05",
        "--seed",
        seed,
        "--evidence",
        "rest",
        "--force",
    ];
    args.extend_from_slice(extra);
    let o = run(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out).unwrap()
}

/// The rest-only case written from `cases/forward-rest.toml` (exact), as
/// text: a valid case with `[vehicles.rest]` for both vehicles.
fn rest_case_text(name: &str) -> String {
    forward_rest(
        Path::new("cases/forward-rest.toml"),
        &tmp(name),
        "0",
        "0",
        &["--evidence-only"],
    )
}

/// Reads `text` as a case file and returns it with the fit's problem.
fn problem(text: &str, name: &str) -> (case::Case, Problem) {
    let path = tmp(name);
    std::fs::write(&path, text).unwrap();
    let c = case::read(&path).unwrap();
    let p = Problem::from_case(&c).unwrap();
    (c, p)
}

/// A locked van (vehicle 0 of `cases/forward-rest.toml`: all wheels locked,
/// static loads), no rotation, leaving at 20 m/s along its heading h = 30°
/// with μ₁ = 0.75, meets a zone of μ₂ = 0.3 whose edge lies across its path
/// 10 m ahead of the CG. Each wheel i (static share s_i, x_i ahead of the
/// CG) is on μ₁ until the CG has moved 10 − x_i, and Σ s_i x_i = 0 (the CG
/// is the load centroid), so the blend keeping ∫ μ ds (T15) gives
/// `v₀² = 2g(μ₁ d₁ + μ₂ d₂)`: d = 10 + (v₀²/(2g) − 0.75·10)/0.3 = 52.9811 m.
/// The zone comes from `[[scene.zones]]` of a case file, through
/// `Problem::from_case`'s `RestModel`.
#[test]
fn a_zone_from_the_case_file_stops_the_slide_by_the_energy_balance() {
    let text = rest_case_text("zone-base.toml");
    let (c, level) = problem(&text, "zone-level.toml");
    let body = &c.vehicles[0].body;
    let h = 30f64.to_radians();
    let level = level.rest_models[0].as_ref().unwrap();
    let p0 = level.start_position(body, h);
    let (e, n) = ([h.cos(), h.sin()], [-h.sin(), h.cos()]);
    let at = |s: f64, t: f64| [p0[0] + s * e[0] + t * n[0], p0[1] + s * e[1] + t * n[1]];
    let corners = [
        at(10.0, -50.0),
        at(500.0, -50.0),
        at(500.0, 50.0),
        at(10.0, 50.0),
    ];
    let polygon: Vec<String> = corners
        .iter()
        .map(|q| format!("[{}, {}]", q[0], q[1]))
        .collect();
    let zoned = format!(
        "{text}\n[[scene.zones]]\npolygon = [{}]\nfriction = 0.3\n",
        polygon.join(", ")
    );
    let (c, p) = problem(&zoned, "zone.toml");
    assert_eq!(c.scene.zones.len(), 1);
    let m = p.rest_models[0].as_ref().unwrap();
    let input = [20.0 * h.cos(), 20.0 * h.sin(), 0.0, 0.75];
    let pose = m.pose(body, h, input);
    let d = 10.0 + (400.0 / (2.0 * G) - 0.75 * 10.0) / 0.3;
    assert!((d - 52.9811).abs() < 1e-4, "{d}");
    // The fit's 10 ms step errs by micrometres here ("Step and error", case
    // H); the tyre law's regularisation by ~2.4 mm (as in
    // tests/trajectory_model.rs, friction_zone_by_the_piecewise_energy_balance): 5 mm.
    for a in 0..2 {
        let want = p0[a] + d * e[a];
        assert!(
            (pose[a] - want).abs() < 5e-3,
            "axis {a}: {} vs {want}",
            pose[a]
        );
    }
    assert!((pose[2] - h).abs() < 1e-6, "{}", pose[2]);
    // Without the zone the slide is 400/(2 · 0.75 g) = 27.1918 m.
    let flat = level.pose(body, h, input);
    let d = 400.0 / (2.0 * 0.75 * G);
    assert!((flat[0] - p0[0] - d * e[0]).abs() < 5e-3, "{flat:?}");
}

/// On `grade = { x = 0.06, y = 0.08 }` (|G| = 0.1 up the fall line
/// Ĝ = (0.6, 0.8), α = atan 0.1), the locked van without rotation slides
/// straight along the fall line: up from 15 m/s it stops after
/// d = v²/(2g(μ cos α + sin α)) = 225/(2g · 0.845782) = 13.5636 m along the
/// plane, down after v²/(2g(μ cos α − sin α)) = 17.7370 m. The case's
/// point of impact (10, 0) and the rest position are horizontal survey
/// coordinates: the start is `U O − R(h) r` in the plane and the rest goes
/// back by U⁻¹, `p = O + U⁻¹(−R(h) r ± d Ĝ)`, U⁻¹ shortening the part along
/// Ĝ by k = √1.01 = 1.0049876 (67 mm of the slide up).
#[test]
fn a_slide_along_the_fall_line_stops_at_the_hand_value_in_survey_coordinates() {
    let text = rest_case_text("grade-base.toml").replacen(
        "point_of_impact = [0.0, 0.0]",
        "point_of_impact = [10.0, 0.0]",
        1,
    );
    assert!(text.contains("point_of_impact = [10.0, 0.0]"));
    let graded = format!("{text}\n[scene.grade]\nx = 0.06\ny = 0.08\n");
    let (c, p) = problem(&graded, "grade.toml");
    assert_eq!(c.scene.grade, Some([0.06, 0.08]));
    let m = p.rest_models[0].as_ref().unwrap();
    let body = &c.vehicles[0].body;
    let h = 30f64.to_radians();
    let alpha = 0.1f64.atan();
    let k = 1.01f64.sqrt();
    let u = [0.6, 0.8];
    // R(h) r for the van's contact (2.0, 0.7) m.
    let r = [2.0 * h.cos() - 0.7 * h.sin(), 2.0 * h.sin() + 0.7 * h.cos()];
    let survey = |q: [f64; 2]| {
        let s = (q[0] * u[0] + q[1] * u[1]) * (1.0 / k - 1.0);
        [q[0] + s * u[0], q[1] + s * u[1]]
    };
    for (sign, d_hand) in [(1.0, 13.5636), (-1.0, 17.7370)] {
        let d = 225.0 / (2.0 * G * (0.75 * alpha.cos() + sign * alpha.sin()));
        assert!((d - d_hand).abs() < 1e-4, "{d}");
        let pose = m.pose(body, h, [sign * 15.0 * u[0], sign * 15.0 * u[1], 0.0, 0.75]);
        let off = survey([-r[0] + sign * d * u[0], -r[1] + sign * d * u[1]]);
        let want = [10.0 + off[0], off[1]];
        // The regularisation's bias, ~1 mm (tests/trajectory_model.rs,
        // uphill_stops_shorter): 2 mm, far below the 67 mm of U⁻¹.
        for a in 0..2 {
            assert!(
                (pose[a] - want[a]).abs() < 2e-3,
                "sign {sign} axis {a}: {} vs {want:?}",
                pose[a]
            );
        }
        assert!((pose[2] - h).abs() < 1e-6, "{}", pose[2]);
    }
    // The straight-line stand-in maps back alike: along Ĝ it is
    // v²/(2μg) = 15.2951 m in the plane, 15.2951/k in plan view.
    let (line, jac) = m.straight_line(body, h, [9.0, 12.0, 0.0, 0.75]);
    let d = 225.0 / (2.0 * 0.75 * G);
    let off = survey([-r[0] + d * u[0], -r[1] + d * u[1]]);
    assert!((line[0] - 10.0 - off[0]).abs() < 1e-9 && (line[1] - off[1]).abs() < 1e-9);
    // ∂/∂μ of the position: −(d/μ) U⁻¹Ĝ.
    assert!(
        (jac[0][3] + d / 0.75 * u[0] / k).abs() < 1e-9,
        "{}",
        jac[0][3]
    );
}

/// `cases/forward-rest.toml` on a 4.5 % grade (`{ x = 0.02, y = -0.04 }`)
/// with a μ = 0.4 zone over the second half of the van's path (its CG
/// leaves near (−1.4, −1.6) m and stops near (9.6, 15.2) m on the level)
/// and a 0.5 m blend.
fn graded_forward_case() -> PathBuf {
    let text = std::fs::read_to_string("cases/forward-rest.toml").unwrap();
    let line = "friction = { value = 0.75, sigma = 0.05 } # tyre–road μ\n";
    assert!(text.contains(line));
    let text = text.replacen(
        line,
        &format!("{line}grade = {{ x = 0.02, y = -0.04 }}\nzone_blend = 0.5\n"),
        1,
    ) + "\n[[scene.zones]]\npolygon = [[-5.0, 7.0], [30.0, 7.0], [30.0, 40.0], [-5.0, 40.0]]\nfriction = 0.4\n";
    let path = tmp("forward-graded.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `reconstruct --no-profile --json` of `text`: whether it exited 0 (an
/// answer it trusts), and the JSON answer (written either way).
fn reconstruct_any(text: &str, name: &str) -> (bool, serde_json::Value) {
    let path = tmp(name);
    std::fs::write(&path, text).unwrap();
    let o = run(&[
        "reconstruct",
        path.to_str().unwrap(),
        "--no-profile",
        "--json",
    ]);
    let json = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stderr)));
    (o.status.success(), json)
}

/// As [`reconstruct_any`], for an answer that must be trusted.
fn reconstruct(text: &str, name: &str) -> serde_json::Value {
    let (ok, json) = reconstruct_any(text, name);
    assert!(ok, "{json}");
    json
}

fn speeds(answer: &serde_json::Value) -> Vec<f64> {
    answer["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["speed"]["value"].as_f64().unwrap())
        .collect()
}

/// Round trip on a graded road with a zone: `forward --evidence rest`
/// writes the grade, the zone and its blend back as read, and the rest
/// poses simulated on that surface; `reconstruct` of the written case
/// (post-impact velocities and rest poses) gives the truth (20 and 15 m/s)
/// back exactly without noise and within its 95 % intervals with noise.
/// The same written case without its zone fits measurably worse: the zone
/// is in the fit, not only in the file.
#[test]
fn graded_zoned_round_trip_recovers_the_truth_and_the_zone_matters() {
    let forward = graded_forward_case();
    let exact = forward_rest(&forward, &tmp("graded-exact.toml"), "0", "0", &[]);
    let c = case::read(&tmp("graded-exact.toml")).unwrap();
    assert_eq!(c.scene.grade, Some([0.02, -0.04]));
    assert_eq!(c.scene.zone_blend, Some(0.5));
    assert_eq!(c.scene.zones.len(), 1);
    assert_eq!(c.scene.zones[0].friction, 0.4);
    assert_eq!(
        c.scene.zones[0].polygon,
        vec![[-5.0, 7.0], [30.0, 7.0], [30.0, 40.0], [-5.0, 40.0]]
    );
    let a = reconstruct(&exact, "graded-exact-run.toml");
    assert_eq!(a["status"], "converged", "{a}");
    assert!(a["chi2"].as_f64().unwrap() < 1e-8, "{}", a["chi2"]);
    for (s, truth) in speeds(&a).into_iter().zip([20.0, 15.0]) {
        assert!((s - truth).abs() < 1e-6, "{s} vs {truth}");
    }
    // The same data without the zone.
    let mut t: toml::Table = exact.parse().unwrap();
    let scene = t["scene"].as_table_mut().unwrap();
    assert!(scene.remove("zones").is_some() && scene.remove("zone_blend").is_some());
    let unzoned = toml::to_string(&t).unwrap();
    let (trusted, b) = reconstruct_any(&unzoned, "graded-unzoned-run.toml");
    let chi2 = b["chi2"].as_f64().unwrap();
    assert!(
        !trusted && chi2 > CHI2_WITHOUT_ZONE,
        "χ² {chi2} without the zone; {b}"
    );
    // With noise (σ 0.05 on the velocities, survey and model σ on the rest
    // poses, seed 1).
    let noisy = forward_rest(&forward, &tmp("graded-noisy.toml"), "0.05", "1", &[]);
    let n = reconstruct(&noisy, "graded-noisy-run.toml");
    assert_eq!(n["status"], "converged", "{n}");
    for (v, truth) in n["vehicles"].as_array().unwrap().iter().zip([20.0, 15.0]) {
        let ci = v["speed"]["ci95"].as_array().unwrap();
        let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
        assert!(lo <= truth && truth <= hi, "{truth} outside [{lo}, {hi}]");
    }
}

/// The fit without the zone must be rejected by its χ² (measured 678.7 on
/// 13 degrees of freedom, the van's rest y off by 19 σ; 0 with the zone):
/// beyond 100, p < 10⁻¹⁴.
const CHI2_WITHOUT_ZONE: f64 = 100.0;
