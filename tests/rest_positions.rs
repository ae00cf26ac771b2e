//! Rest positions from the post-impact trajectory as measurements (issue 13,
//! second part): the Jacobian of the simulated rest pose against central
//! differences, `forward --evidence rest` against the fit's own prediction
//! at the truth, bad input naming its key (exit 2), and reconstruct round
//! trips from rest poses with velocities and from rest poses alone.

use std::path::Path;
use std::process::{Command, Output};

use precrash::case;
use precrash::estimation::rest_model;
use precrash::internals::problem::{Observable, Problem};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_precrash"))
        .args(args)
        .output()
        .expect("run precrash")
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("precrash-rest-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Writes the rest case of `cases/forward-rest.toml` to `out` with
/// `--noise noise --sigma 0.05 --seed seed --evidence rest` and the extra
/// arguments.
fn write_rest_case(out: &Path, noise: &str, seed: &str, extra: &[&str]) {
    let mut args = vec![
        "forward",
        "cases/forward-rest.toml",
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
}

/// The rest case written from `cases/forward-rest.toml`, exact data.
fn written(name: &str) -> (std::path::PathBuf, case::Case) {
    let out = tmp(&format!("written-{name}"));
    write_rest_case(&out, "0", "0", &["--evidence-only"]);
    let c = case::read(&out).unwrap();
    (out, c)
}

/// Every column of the dual Jacobian of the rest pose over (v'_x, v'_y,
/// ω'_z, μ) against a central difference of the real runs, for the locked
/// van (static loads) and the saloon (front wheels braked at 60 %, rear
/// rolling, load transfer) — the latter at the state whose dual run
/// diverged before the saturated cornering force was guarded.
#[test]
fn rest_jacobian_matches_central_differences() {
    let c = case::read(Path::new("cases/forward-rest.toml")).unwrap();
    let poi = c.scene.point_of_impact.unwrap();
    let inputs = [
        [8.0, 3.0, 1.5, 0.75],
        [20.0, -10.0, 3.0, 0.75],
        [-4.0, 6.0, -2.0, 0.6],
    ];
    let mut checked = 0;
    for v in &c.vehicles {
        let m = rest_model(v.chassis.unwrap(), poi);
        let h = v.heading.known().unwrap();
        for input in inputs {
            let (pose, jac) = m.pose_and_jacobian(&v.body, h, input);
            assert!(pose.iter().all(|x| x.is_finite()), "{input:?}: {pose:?}");
            let real = m.pose(&v.body, h, input);
            for a in 0..3 {
                assert!((pose[a] - real[a]).abs() < 1e-12, "{pose:?} vs {real:?}");
            }
            for k in 0..4 {
                let step = 1e-5 * (1.0 + input[k].abs());
                let (mut up, mut down) = (input, input);
                up[k] += step;
                down[k] -= step;
                let (pu, pd) = (m.pose(&v.body, h, up), m.pose(&v.body, h, down));
                for a in 0..3 {
                    let fd = (pu[a] - pd[a]) / (2.0 * step);
                    assert!(
                        (jac[a][k] - fd).abs() <= 1e-4 * (1.0 + fd.abs()),
                        "{} {input:?} ∂pose[{a}]/∂input[{k}]: dual {} vs difference {fd}",
                        v.label,
                        jac[a][k]
                    );
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 2 * 3 * 4 * 3);
}

/// The straight-line stand-in the global scan ranks with: by hand, a CG
/// leaving at (6, 8) m/s (10 m/s) with μ = 0.5 slides d = v²/(2μg) =
/// 100/(2 · 0.5 · 9.80665) = 10.1972 m along (0.6, 0.8) and turns by
/// ω v/(2μg) = 2 · 10/9.80665 = 2.0394 rad; its Jacobian matches central
/// differences of itself at three inputs.
#[test]
fn straight_line_stand_in_is_the_runout_formula_with_its_jacobian() {
    let c = case::read(Path::new("cases/forward-rest.toml")).unwrap();
    let poi = c.scene.point_of_impact.unwrap();
    let v = &c.vehicles[0];
    let m = rest_model(v.chassis.unwrap(), poi);
    let h = v.heading.known().unwrap();
    let p0 = m.start_position(&v.body, h);
    let (pose, _) = m.straight_line(&v.body, h, [6.0, 8.0, 2.0, 0.5]);
    let d = 100.0 / (2.0 * 0.5 * 9.80665);
    assert!((pose[0] - p0[0] - 0.6 * d).abs() < 1e-9, "{pose:?}");
    assert!((pose[1] - p0[1] - 0.8 * d).abs() < 1e-9, "{pose:?}");
    assert!(
        (pose[2] - h - 2.0 * 10.0 / 9.80665).abs() < 1e-9,
        "{pose:?}"
    );
    let mut checked = 0;
    for input in [
        [6.0, 8.0, 2.0, 0.5],
        [-3.0, 0.5, -1.0, 0.8],
        [0.2, -7.0, 0.0, 0.3],
    ] {
        let (_, jac) = m.straight_line(&v.body, h, input);
        for k in 0..4 {
            let step = 1e-6 * (1.0 + input[k].abs());
            let (mut up, mut down) = (input, input);
            up[k] += step;
            down[k] -= step;
            let (pu, _) = m.straight_line(&v.body, h, up);
            let (pd, _) = m.straight_line(&v.body, h, down);
            for a in 0..3 {
                let fd = (pu[a] - pd[a]) / (2.0 * step);
                assert!(
                    (jac[a][k] - fd).abs() <= 1e-6 * (1.0 + fd.abs()),
                    "{input:?} ∂pose[{a}]/∂input[{k}]: {} vs {fd}",
                    jac[a][k]
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 36);
}

/// `forward --evidence rest --evidence-only` writes a case with rest poses
/// only (no post-impact velocities), which validates, and whose residuals
/// at the true state are zero: the forward run and the fit place the CG at
/// separation the same way (O − R(h) r) and simulate the same trajectory.
/// The σ used is the survey's and the default model error in quadrature:
/// √(0.05² + 0.5²) = 0.50249 m and √(1² + 5²) = 5.0990°.
#[test]
fn forward_rest_has_zero_residuals_at_the_truth() {
    let (_, c) = written("truth.toml");
    for v in &c.vehicles {
        assert!(v.after.is_none() && v.rest.is_some(), "{}", v.label);
    }
    let p = Problem::from_case(&c).unwrap();
    let mut s = p.fixed;
    s.speeds = [20.0, 15.0];
    s.set_impulse(c.truth.impulse.unwrap());
    s.road_friction = 0.75;
    let r = p.residuals(&s);
    let mut rest_rows = 0;
    for (m, r) in p.measurements.iter().zip(r.iter()) {
        if let Observable::Rest { axis, .. } = m.observable {
            rest_rows += 1;
            let want = if axis < 2 {
                0.05f64.hypot(0.5)
            } else {
                1.0f64.hypot(5.0).to_radians()
            };
            assert!((m.sigma - want).abs() < 1e-12, "{}: σ {}", m.label, m.sigma);
        }
        assert!(r.abs() < 1e-6, "{}: residual {r} σ at the truth", m.label);
    }
    assert_eq!(rest_rows, 6);
    // At the truth both vehicles stop well inside the fit's 30 s; on ice
    // (μ = 0.02) the van leaving at about 12 m/s would need 12/(0.02 g) ≈ 60 s,
    // so its trajectory is cut and the answer must say so.
    assert!(p.rest_not_stopped(&s).is_empty());
    s.road_friction = 0.02;
    assert!(!p.rest_not_stopped(&s).is_empty());
}

fn assert_bad(out: &Output, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for n in needles {
        assert!(stderr.contains(n), "stderr does not name {n:?}:\n{stderr}");
    }
}

/// The written rest case with `from` replaced by `to`, run through reconstruct.
fn edited(from: &str, to: &str, name: &str) -> Output {
    let (path, _) = written(name);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(from), "{from:?} not in the written case");
    let bad = tmp(name);
    std::fs::write(&bad, text.replacen(from, to, 1)).unwrap();
    run(&["reconstruct", bad.to_str().unwrap()])
}

#[test]
fn rest_with_runout_is_refused_naming_both_keys() {
    let out = edited(
        "[vehicles.rest]\n",
        "[vehicles.runout]\ndistance = { value = 12.0, sigma = 0.5 }\ndrag = 0.7\n\n[vehicles.rest]\n",
        "both.toml",
    );
    assert_bad(&out, &["vehicles[0].rest", "vehicles[0].runout", "twice"]);
}

#[test]
fn rest_without_sigma_is_refused() {
    let out = edited("position_sigma = 0.05\n", "", "nosigma.toml");
    assert_bad(&out, &["vehicles[0].rest.position_sigma", "missing"]);
}

#[test]
fn rest_non_finite_position_is_refused() {
    let out = edited("position = [", "position = [nan, ", "nan.toml");
    assert_bad(&out, &["vehicles[0].rest.position"]);
}

#[test]
fn rest_without_wheels_or_friction_is_refused() {
    let out = edited(
        "[vehicles.wheels]\nstate = \"locked\"\n",
        "",
        "nowheels.toml",
    );
    assert_bad(&out, &["vehicles[0].wheels", "missing"]);
    let out = edited(
        "[scene.friction]\nsigma = 0.05\nvalue = 0.75\n",
        "",
        "nomu.toml",
    );
    assert_bad(&out, &["scene.friction", "missing"]);
}

#[test]
fn forward_refuses_rest_with_runout() {
    let out = run(&[
        "forward",
        "cases/forward-rest.toml",
        "--write-case",
        tmp("x.toml").to_str().unwrap(),
        "--noise",
        "0",
        "--sigma",
        "0.05",
        "--evidence",
        "rest,runout",
    ]);
    assert_bad(&out, &["--evidence", "twice"]);
}

/// Writes `cases/forward-rest.toml`'s truth with its post-impact velocities
/// and rest poses (noise σ `noise`, seed `seed`) and reconstructs it
/// without profiles: the JSON answer.
/// `extra`: more `forward` flags (`--evidence-only`: rest poses alone).
fn round_trip(name: &str, noise: &str, seed: &str, extra: &[&str]) -> serde_json::Value {
    let out = tmp(&format!("round-trip-{name}"));
    write_rest_case(&out, noise, seed, extra);
    let o = run(&[
        "reconstruct",
        out.to_str().unwrap(),
        "--no-profile",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Round trip (issue 13): post-impact velocities and rest poses made from
/// the truth (20 and 15 m/s) without noise give the truth back to 10⁻⁶ m/s
/// with χ² ≈ 0; with noise (σ 0.05 m/s and rad/s on the velocities, the
/// survey's and the model's σ on the rest poses, seed 1: the data of
/// `cases/slow/evidence-rest.toml`) both 95 % intervals hold the truth.
#[test]
fn rest_and_velocities_round_trip_recovers_the_truth() {
    let exact = round_trip("exact", "0", "0", &[]);
    assert_eq!(exact["status"], "converged", "{exact}");
    assert!(exact["chi2"].as_f64().unwrap() < 1e-8, "{}", exact["chi2"]);
    for (v, truth) in exact["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .zip([20.0, 15.0])
    {
        let s = v["speed"]["value"].as_f64().unwrap();
        assert!((s - truth).abs() < 1e-6, "{s} vs {truth}");
    }
    let noisy = round_trip("noisy", "0.05", "1", &[]);
    assert_eq!(noisy["status"], "converged", "{noisy}");
    for (v, truth) in noisy["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .zip([20.0, 15.0])
    {
        let ci = v["speed"]["ci95"].as_array().unwrap();
        let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
        assert!(lo <= truth && truth <= hi, "{truth} outside [{lo}, {hi}]");
        assert!(hi - lo < 0.6, "[{lo}, {hi}] wider than the data allow");
    }
}

/// Round trip from rest poses alone (issue 13): six rows (x, y and heading
/// of two rest poses) for the two speeds and the impulse. Exact data give
/// the truth (20 and 15 m/s) back to 10⁻⁴ m/s with χ² ≈ 0 — the search must
/// find the truth's turn counts (van 9.5 rad/s, saloon 6.0 rad/s after the
/// impact: +2 and +1 turns by the rest heading's branch), not a basin of
/// another turn count; with noise (seed 1, the data of
/// `cases/slow/evidence-rest-only.toml`) the answer converges and both 95 %
/// intervals hold the truth.
#[test]
fn rest_poses_alone_round_trip_recovers_the_truth() {
    let exact = round_trip("rest-only-exact", "0", "0", &["--evidence-only"]);
    assert_eq!(exact["status"], "converged", "{exact}");
    assert!(exact["chi2"].as_f64().unwrap() < 1e-6, "{}", exact["chi2"]);
    for (v, truth) in exact["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .zip([20.0, 15.0])
    {
        let s = v["speed"]["value"].as_f64().unwrap();
        assert!((s - truth).abs() < 1e-4, "{s} vs {truth}");
    }
    // Plan-view data see nothing of the binormal impulse (a vertical
    // impulse has no yaw moment and no horizontal component): a nuisance,
    // named, counted as a degree of freedom (7 rows − 6 unknowns + 1), and
    // |S|, ψ and θ_b carry no ± (before: ± 6·10¹⁰ N·s under "converged").
    let nuisance = exact["identifiability"]["nuisance"].as_array().unwrap();
    assert_eq!(nuisance.len(), 1, "{nuisance:?}");
    assert!(
        nuisance[0].as_str().unwrap().contains("S_b"),
        "{nuisance:?}"
    );
    assert_eq!(exact["dof"], 2);
    assert!(
        exact["impulse"]["magnitude_sigma"].is_null(),
        "{}",
        exact["impulse"]
    );
    assert!(exact["impulse_elevation_deg"]["sigma"].is_null());
    assert!(exact["theta_b"]["sigma"].is_null());
    // Nor a sensitivity column for |S|: the speeds and θ only.
    let columns = exact["sensitivity"]["estimates"].as_array().unwrap();
    assert_eq!(columns.len(), 3, "{columns:?}");
    assert!(
        !columns
            .iter()
            .any(|c| c.as_str().unwrap().contains("impulse")),
        "{columns:?}"
    );
    let noisy = round_trip("rest-only-noisy", "0.05", "1", &["--evidence-only"]);
    assert_eq!(noisy["status"], "converged", "{noisy}");
    for (v, truth) in noisy["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .zip([20.0, 15.0])
    {
        let ci = v["speed"]["ci95"].as_array().unwrap();
        let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
        assert!(lo <= truth && truth <= hi, "{truth} outside [{lo}, {hi}]");
        // Six rows of survey and model σ: wider than with velocities, but
        // an answer, not a bound-to-bound range.
        assert!(hi - lo < 5.0, "[{lo}, {hi}]");
    }
}

/// The data of `cases/slow/evidence-rest-only.toml` (rest poses alone,
/// noise seed `seed`) with `line` added under `[impact]`, reconstructed
/// without profiles: the JSON answer (exit 0 asserted).
fn rest_only_with_impact_line(name: &str, seed: &str, line: &str) -> serde_json::Value {
    let out = tmp(name);
    write_rest_case(&out, "0.05", seed, &["--evidence-only"]);
    let text = std::fs::read_to_string(&out).unwrap();
    let anchor = "[impact]\nnormal = 10.0\n";
    assert!(text.contains(anchor), "{text}");
    std::fs::write(&out, text.replace(anchor, &format!("{anchor}{line}\n"))).unwrap();
    let o = run(&[
        "reconstruct",
        out.to_str().unwrap(),
        "--no-profile",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Both speeds of answer `r` within 5·10⁻³ m/s of `expected` (this build's
/// answer, pinned) and their 95 % intervals holding the truth (20, 15 m/s).
fn assert_speeds(r: &serde_json::Value, expected: [f64; 2]) {
    let vehicles = r["vehicles"].as_array().unwrap();
    for ((v, truth), expected) in vehicles.iter().zip([20.0, 15.0]).zip(expected) {
        let s = v["speed"]["value"].as_f64().unwrap();
        assert!((s - expected).abs() < 5e-3, "{s} vs {expected}");
        let ci = v["speed"]["ci95"].as_array().unwrap();
        let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
        assert!(lo <= truth && truth <= hi, "{truth} outside [{lo}, {hi}]");
    }
}

/// A restitution given as data with rest poses alone (`[impact] restitution
/// = 0.0` added to the data of `cases/slow/evidence-rest-only.toml`; the
/// truth's impulse has e ≈ 0.1, so 0 is a misspecification the data pull
/// against): the fit holds both the restitution row and the energy
/// constraint, says so, and its answer keeps them — no kinetic energy gained
/// (dissipated ≥ 0 within 10⁻⁹ of the energy before), e = 0 — while both
/// speeds' 95 % intervals still hold the truth (20.842 ± 0.667 and
/// 14.503 ± 0.816 m/s, χ² 12.76 on 2 dof). Until session 13 the same answer
/// took 44 s: the angular refinement crawled on an energy boundary that is a
/// single ray at a fixed direction (`docs/inverse.md`, "The energy
/// constraint"); now about 1 s.
#[test]
fn rest_poses_with_a_restitution_given_hold_the_energy_constraint() {
    let r = rest_only_with_impact_line("rest-only-restitution-0.toml", "1", "restitution = 0.0");
    assert_eq!(r["status"], "converged", "{r}");
    let active: Vec<&str> = r["active_constraints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap())
        .collect();
    assert!(active.contains(&"no kinetic energy gained"), "{active:?}");
    assert!(active.contains(&"restitution = 0"), "{active:?}");
    let dissipated = r["energy_dissipated"].as_f64().unwrap();
    assert!(dissipated >= -1e-9 * 6e5, "{dissipated} J gained");
    assert!(
        dissipated <= 1e-6 * 6e5,
        "{dissipated} J: not on the constraint"
    );
    let e = r["restitution"].as_f64().unwrap();
    assert!(e.abs() <= 1e-6, "{e}");
    assert_speeds(&r, [20.842, 14.503]);
}

/// A restitution measured beside rest poses alone (`restitution = { value =
/// 0.1, sigma = 0.05 }`, the truth's e being 0.1, added to the data of
/// `cases/slow/evidence-rest-only.toml`): the data agree, so the answer is
/// the one without it (χ² 6.463 on 2 dof, 20.474 and 14.362 m/s; the
/// measured e fits what the free binormal impulse leaves open), converged,
/// truth inside both intervals. Until session 13 a measured restitution
/// put the problem in the angular form, whose grid (ranked by the
/// straight-line stand-in) missed the turn counts: "model rejected",
/// χ² 387, 25.4 and 23.1 m/s, after 80–120 s.
#[test]
fn rest_poses_with_a_restitution_measured_find_the_answer() {
    let r = rest_only_with_impact_line(
        "rest-only-restitution-measured.toml",
        "1",
        "restitution = { value = 0.1, sigma = 0.05 }",
    );
    assert_eq!(r["status"], "converged", "{r}");
    let chi2 = r["chi2"].as_f64().unwrap();
    assert!((chi2 - 6.463).abs() < 0.01, "χ² {chi2}");
    assert_speeds(&r, [20.474, 14.362]);
}

/// Seed 4 of the same data with `restitution = 0.0`: the energy constraint
/// is not convex and its boundary has more than one local optimum; the
/// unconstrained answer (χ² 1.18) gains 305 kJ, and restoring it by the
/// convex restriction alone ended at χ² 3.238 (19.498 / 14.500 m/s), by the
/// SQP step at 3.184 (19.636 / 14.554 m/s). Both are run and the better kept
/// (found by fuzzing rest poses against the build before session 13, which
/// gave 3.184 after 4 s).
#[test]
fn rest_poses_with_a_restitution_given_keep_the_better_restoration() {
    let r = rest_only_with_impact_line(
        "rest-only-restitution-0-seed-4.toml",
        "4",
        "restitution = 0.0",
    );
    assert_eq!(r["status"], "converged", "{r}");
    let chi2 = r["chi2"].as_f64().unwrap();
    assert!(chi2 < 3.19, "χ² {chi2}: the worse local optimum");
    let dissipated = r["energy_dissipated"].as_f64().unwrap();
    assert!(dissipated >= -1e-9 * 6e5, "{dissipated} J gained");
    let speed = r["vehicles"][0]["speed"]["value"].as_f64().unwrap();
    assert!((speed - 19.636).abs() < 5e-3, "{speed}");
}
