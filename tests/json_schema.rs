//! The `reconstruct --json` and `forward --json` documents keep today's
//! keys (`docs/output.md`): the complete set of key paths, recursively,
//! arrays by their first element, is compared with the set printed before
//! the documents were derived with serde (the literal lists below,
//! generated once from that output), plus `schema_version`. Two shipped
//! cases are compared whole; the sections only some runs have (`planar`,
//! `monte_carlo`, `profiles`) are compared in a run that has them; and a
//! forward case. A key removed or renamed fails here; a key added must be
//! added to the lists (and to docs/output.md).

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// The key paths of `v` under `prefix`: `a.b` for an object member, `a[]`
/// for an array's first element.
fn paths(v: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                out.insert(p.clone());
                paths(x, &p, out);
            }
        }
        Value::Array(a) => {
            if let Some(x) = a.first() {
                let p = format!("{prefix}[]");
                out.insert(p.clone());
                paths(x, &p, out);
            }
        }
        _ => {}
    }
}

/// `precrash ARGS`, its stdout parsed as one JSON document.
fn precrash_json(args: &[&str]) -> Value {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(env!("CARGO_BIN_EXE_precrash"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run precrash");
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{args:?}: exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

/// `precrash reconstruct CASE --json --no-profile`, parsed.
fn reconstruct_json(case: &str) -> Value {
    precrash_json(&["reconstruct", case, "--json", "--no-profile"])
}

/// The key paths of `doc` that `keep` accepts, against `today` (plus
/// `schema_version`, where `keep` accepts it).
fn compare(what: &str, doc: &Value, today: &[&str], keep: impl Fn(&str) -> bool) {
    assert_eq!(doc["schema_version"], 1, "{what}: schema_version");
    let mut got = BTreeSet::new();
    paths(doc, "", &mut got);
    got.retain(|p| keep(p));
    let mut want: BTreeSet<String> = today.iter().map(|s| s.to_string()).collect();
    if keep("schema_version") {
        want.insert("schema_version".into());
    }
    let missing: Vec<_> = want.difference(&got).collect();
    let extra: Vec<_> = got.difference(&want).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "{what}: keys missing {missing:?}, keys not in the list {extra:?}"
    );
}

fn check(case: &str, today: &[&str]) {
    compare(case, &reconstruct_json(case), today, |_| true);
}

/// Whether `path` is `section` or under it.
fn under(path: &str, section: &str) -> bool {
    path.strip_prefix(section)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
}

#[test]
fn seed_table1_keeps_todays_keys() {
    check("cases/seed-table1.toml", SEED_TABLE1);
}

#[test]
fn evidence_runout_keeps_todays_keys() {
    check("cases/evidence-runout.toml", EVIDENCE_RUNOUT);
}

#[test]
fn planar_section_keeps_todays_keys() {
    let doc = reconstruct_json("cases/planar-oblique.toml");
    compare("planar-oblique", &doc, PLANAR, |p| under(p, "planar"));
}

#[test]
fn monte_carlo_and_profile_sections_keep_todays_keys() {
    let doc = precrash_json(&[
        "reconstruct",
        "cases/seed-table1.toml",
        "--json",
        "--mc",
        "20",
        "--seed",
        "1",
        "--quiet",
    ]);
    compare("seed-table1 --mc 20", &doc, MONTE_CARLO_AND_PROFILES, |p| {
        under(p, "monte_carlo") || under(p, "profiles")
    });
}

/// `rest_trajectories`, only where a vehicle has a measured rest pose
/// (`cases/slow/evidence-rest.toml`, about 3.5 s without profiles): every
/// key of docs/output.md, in SI or `_deg`; the other cases have none.
#[test]
fn rest_trajectories_section_has_its_keys() {
    let doc = reconstruct_json("cases/slow/evidence-rest.toml");
    compare("evidence-rest", &doc, REST_TRAJECTORIES, |p| {
        under(p, "rest_trajectories")
    });
    let t = &doc["rest_trajectories"][0];
    assert_eq!(t["vehicle"], 1);
    assert_eq!(t["note"], Value::Null);
    let s = &t["simulated"];
    assert_eq!(s["stopped"], true);
    let path = s["path"].as_array().unwrap();
    assert_eq!(path.first(), Some(&s["start"]));
    assert_eq!(path.last(), Some(&s["rest"]));
    assert_eq!(t["measured"]["sigma_model"], 0.5);
    assert_eq!(t["measured"]["heading_sigma_model_deg"], 5.0);
}

#[test]
fn forward_keeps_todays_keys() {
    let doc = precrash_json(&["forward", "cases/forward-example.toml", "--json"]);
    compare("forward-example", &doc, FORWARD, |_| true);
}

/// Key paths of `reconstruct cases/seed-table1.toml --json --no-profile` before `schema_version`.
const SEED_TABLE1: &[&str] = &[
    "active_constraints",
    "chi2",
    "dof",
    "energy_dissipated",
    "identifiability",
    "identifiability.nuisance",
    "identifiability.singular_value_ratio",
    "identifiability.undetermined",
    "identifiability.would_pin",
    "impulse",
    "impulse.b",
    "impulse.magnitude",
    "impulse.magnitude_sigma",
    "impulse.n",
    "impulse.t",
    "impulse_azimuth_deg",
    "impulse_azimuth_deg.at_bound",
    "impulse_azimuth_deg.ci95",
    "impulse_azimuth_deg.ci95[]",
    "impulse_azimuth_deg.ci_method",
    "impulse_azimuth_deg.ci_open_ends",
    "impulse_azimuth_deg.ci_open_ends[]",
    "impulse_azimuth_deg.ci_through_infinity",
    "impulse_azimuth_deg.estimated",
    "impulse_azimuth_deg.intervals",
    "impulse_azimuth_deg.intervals.linear",
    "impulse_azimuth_deg.intervals.linear[]",
    "impulse_azimuth_deg.sigma",
    "impulse_azimuth_deg.value",
    "impulse_elevation_deg",
    "impulse_elevation_deg.at_bound",
    "impulse_elevation_deg.ci95",
    "impulse_elevation_deg.ci95[]",
    "impulse_elevation_deg.ci_method",
    "impulse_elevation_deg.ci_open_ends",
    "impulse_elevation_deg.ci_open_ends[]",
    "impulse_elevation_deg.ci_through_infinity",
    "impulse_elevation_deg.estimated",
    "impulse_elevation_deg.intervals",
    "impulse_elevation_deg.intervals.linear",
    "impulse_elevation_deg.intervals.linear[]",
    "impulse_elevation_deg.sigma",
    "impulse_elevation_deg.value",
    "model",
    "momentum_imbalance",
    "monte_carlo",
    "name",
    "normal_deg",
    "p_value",
    "profiles",
    "ratio",
    "residuals",
    "residuals[]",
    "residuals[].key",
    "residuals[].measured",
    "residuals[].measurement",
    "residuals[].normalized",
    "residuals[].predicted",
    "residuals[].sigma",
    "residuals[].unit",
    "restitution",
    "run_outs",
    "sensitivity",
    "sensitivity.estimates",
    "sensitivity.estimates[]",
    "sensitivity.inputs",
    "sensitivity.inputs[]",
    "sensitivity.inputs[].derivatives",
    "sensitivity.inputs[].derivatives[]",
    "sensitivity.inputs[].elasticities",
    "sensitivity.inputs[].elasticities[]",
    "sensitivity.inputs[].input",
    "sensitivity.inputs[].key",
    "sensitivity.inputs[].value",
    "solver",
    "solver.evaluations",
    "solver.iterations",
    "solver.local_runs",
    "solver.qp_solves",
    "status",
    "status_detail",
    "theta",
    "theta.at_bound",
    "theta.ci95",
    "theta.ci95[]",
    "theta.ci_method",
    "theta.ci_open_ends",
    "theta.ci_open_ends[]",
    "theta.ci_through_infinity",
    "theta.estimated",
    "theta.intervals",
    "theta.intervals.linear",
    "theta.intervals.linear[]",
    "theta.sigma",
    "theta.value",
    "theta_b",
    "theta_b.at_bound",
    "theta_b.ci95",
    "theta_b.ci95[]",
    "theta_b.ci_method",
    "theta_b.ci_open_ends",
    "theta_b.ci_open_ends[]",
    "theta_b.ci_through_infinity",
    "theta_b.estimated",
    "theta_b.intervals",
    "theta_b.intervals.linear",
    "theta_b.intervals.linear[]",
    "theta_b.sigma",
    "theta_b.value",
    "trustworthy",
    "truth",
    "truth.speeds",
    "truth.speeds[]",
    "unused",
    "vehicles",
    "vehicles[]",
    "vehicles[].delta_v",
    "vehicles[].heading_deg",
    "vehicles[].heading_deg.at_bound",
    "vehicles[].heading_deg.ci95",
    "vehicles[].heading_deg.ci95[]",
    "vehicles[].heading_deg.ci_method",
    "vehicles[].heading_deg.ci_open_ends",
    "vehicles[].heading_deg.ci_open_ends[]",
    "vehicles[].heading_deg.ci_through_infinity",
    "vehicles[].heading_deg.estimated",
    "vehicles[].heading_deg.intervals",
    "vehicles[].heading_deg.intervals.linear",
    "vehicles[].heading_deg.intervals.linear[]",
    "vehicles[].heading_deg.sigma",
    "vehicles[].heading_deg.value",
    "vehicles[].impulse_received",
    "vehicles[].impulse_received.b",
    "vehicles[].impulse_received.n",
    "vehicles[].impulse_received.t",
    "vehicles[].kind",
    "vehicles[].label",
    "vehicles[].pdof_deg",
    "vehicles[].speed",
    "vehicles[].speed.at_bound",
    "vehicles[].speed.ci95",
    "vehicles[].speed.ci95[]",
    "vehicles[].speed.ci_method",
    "vehicles[].speed.ci_open_ends",
    "vehicles[].speed.ci_open_ends[]",
    "vehicles[].speed.ci_through_infinity",
    "vehicles[].speed.estimated",
    "vehicles[].speed.intervals",
    "vehicles[].speed.intervals.linear",
    "vehicles[].speed.intervals.linear[]",
    "vehicles[].speed.sigma",
    "vehicles[].speed.value",
    "warnings",
    "lines_of_action",
    "lines_of_action[]",
    "lines_of_action[].direction_body",
    "lines_of_action[].direction_body[]",
    "lines_of_action[].foot",
    "lines_of_action[].foot[]",
    "lines_of_action[].foot[].at_bound",
    "lines_of_action[].foot[].ci95",
    "lines_of_action[].foot[].ci95[]",
    "lines_of_action[].foot[].ci_method",
    "lines_of_action[].foot[].ci_open_ends",
    "lines_of_action[].foot[].ci_open_ends[]",
    "lines_of_action[].foot[].ci_through_infinity",
    "lines_of_action[].foot[].estimated",
    "lines_of_action[].foot[].intervals",
    "lines_of_action[].foot[].intervals.linear",
    "lines_of_action[].foot[].intervals.linear[]",
    "lines_of_action[].foot[].sigma",
    "lines_of_action[].foot[].value",
    "lines_of_action[].form",
    "lines_of_action[].label",
    "lines_of_action[].plan_offset",
    "lines_of_action[].plan_offset.at_bound",
    "lines_of_action[].plan_offset.ci95",
    "lines_of_action[].plan_offset.ci95[]",
    "lines_of_action[].plan_offset.ci_method",
    "lines_of_action[].plan_offset.ci_open_ends",
    "lines_of_action[].plan_offset.ci_open_ends[]",
    "lines_of_action[].plan_offset.ci_through_infinity",
    "lines_of_action[].plan_offset.estimated",
    "lines_of_action[].plan_offset.intervals",
    "lines_of_action[].plan_offset.intervals.linear",
    "lines_of_action[].plan_offset.intervals.linear[]",
    "lines_of_action[].plan_offset.sigma",
    "lines_of_action[].plan_offset.value",
    "lines_of_action[].region",
    "lines_of_action[].vehicle",
];

/// Key paths of `reconstruct cases/evidence-runout.toml --json --no-profile` before `schema_version`.
const EVIDENCE_RUNOUT: &[&str] = &[
    "active_constraints",
    "chi2",
    "dof",
    "energy_dissipated",
    "identifiability",
    "identifiability.nuisance",
    "identifiability.nuisance[]",
    "identifiability.singular_value_ratio",
    "identifiability.undetermined",
    "identifiability.would_pin",
    "impulse",
    "impulse.b",
    "impulse.magnitude",
    "impulse.magnitude_sigma",
    "impulse.n",
    "impulse.t",
    "impulse_azimuth_deg",
    "impulse_azimuth_deg.at_bound",
    "impulse_azimuth_deg.ci95",
    "impulse_azimuth_deg.ci95[]",
    "impulse_azimuth_deg.ci_method",
    "impulse_azimuth_deg.ci_open_ends",
    "impulse_azimuth_deg.ci_open_ends[]",
    "impulse_azimuth_deg.ci_through_infinity",
    "impulse_azimuth_deg.estimated",
    "impulse_azimuth_deg.intervals",
    "impulse_azimuth_deg.intervals.linear",
    "impulse_azimuth_deg.intervals.linear[]",
    "impulse_azimuth_deg.sigma",
    "impulse_azimuth_deg.value",
    "impulse_elevation_deg",
    "impulse_elevation_deg.at_bound",
    "impulse_elevation_deg.ci95",
    "impulse_elevation_deg.ci_method",
    "impulse_elevation_deg.ci_open_ends",
    "impulse_elevation_deg.ci_through_infinity",
    "impulse_elevation_deg.estimated",
    "impulse_elevation_deg.intervals",
    "impulse_elevation_deg.sigma",
    "impulse_elevation_deg.value",
    "model",
    "momentum_imbalance",
    "monte_carlo",
    "name",
    "normal_deg",
    "p_value",
    "profiles",
    "ratio",
    "residuals",
    "residuals[]",
    "residuals[].key",
    "residuals[].measured",
    "residuals[].measurement",
    "residuals[].normalized",
    "residuals[].predicted",
    "residuals[].sigma",
    "residuals[].unit",
    "restitution",
    "run_outs",
    "run_outs[]",
    "run_outs[].deceleration",
    "run_outs[].deceleration_sigma",
    "run_outs[].fitted_speed",
    "run_outs[].fitted_yaw_rate",
    "run_outs[].label",
    "run_outs[].speed",
    "run_outs[].speed_sigma",
    "run_outs[].vehicle",
    "run_outs[].yaw_rate",
    "run_outs[].yaw_rate_sigma",
    "sensitivity",
    "sensitivity.estimates",
    "sensitivity.estimates[]",
    "sensitivity.inputs",
    "sensitivity.inputs[]",
    "sensitivity.inputs[].derivatives",
    "sensitivity.inputs[].derivatives[]",
    "sensitivity.inputs[].elasticities",
    "sensitivity.inputs[].elasticities[]",
    "sensitivity.inputs[].input",
    "sensitivity.inputs[].key",
    "sensitivity.inputs[].value",
    "solver",
    "solver.evaluations",
    "solver.iterations",
    "solver.local_runs",
    "solver.qp_solves",
    "status",
    "status_detail",
    "theta",
    "theta.at_bound",
    "theta.ci95",
    "theta.ci95[]",
    "theta.ci_method",
    "theta.ci_open_ends",
    "theta.ci_open_ends[]",
    "theta.ci_through_infinity",
    "theta.estimated",
    "theta.intervals",
    "theta.intervals.linear",
    "theta.intervals.linear[]",
    "theta.sigma",
    "theta.value",
    "theta_b",
    "theta_b.at_bound",
    "theta_b.ci95",
    "theta_b.ci_method",
    "theta_b.ci_open_ends",
    "theta_b.ci_through_infinity",
    "theta_b.estimated",
    "theta_b.intervals",
    "theta_b.sigma",
    "theta_b.value",
    "trustworthy",
    "truth",
    "truth.speeds",
    "truth.speeds[]",
    "unused",
    "vehicles",
    "vehicles[]",
    "vehicles[].delta_v",
    "vehicles[].heading_deg",
    "vehicles[].heading_deg.at_bound",
    "vehicles[].heading_deg.ci95",
    "vehicles[].heading_deg.ci_method",
    "vehicles[].heading_deg.ci_open_ends",
    "vehicles[].heading_deg.ci_through_infinity",
    "vehicles[].heading_deg.estimated",
    "vehicles[].heading_deg.intervals",
    "vehicles[].heading_deg.sigma",
    "vehicles[].heading_deg.value",
    "vehicles[].impulse_received",
    "vehicles[].impulse_received.b",
    "vehicles[].impulse_received.n",
    "vehicles[].impulse_received.t",
    "vehicles[].kind",
    "vehicles[].label",
    "vehicles[].pdof_deg",
    "vehicles[].speed",
    "vehicles[].speed.at_bound",
    "vehicles[].speed.ci95",
    "vehicles[].speed.ci95[]",
    "vehicles[].speed.ci_method",
    "vehicles[].speed.ci_open_ends",
    "vehicles[].speed.ci_open_ends[]",
    "vehicles[].speed.ci_through_infinity",
    "vehicles[].speed.estimated",
    "vehicles[].speed.intervals",
    "vehicles[].speed.intervals.linear",
    "vehicles[].speed.intervals.linear[]",
    "vehicles[].speed.sigma",
    "vehicles[].speed.value",
    "warnings",
    "warnings[]",
];

/// The `planar` section of `reconstruct cases/planar-oblique.toml --json --no-profile`.
const PLANAR: &[&str] = &[
    "planar",
    "planar.critical_ratio",
    "planar.impulse_ratio",
    "planar.impulse_ratio_of_critical",
    "planar.restitution",
];

/// The `monte_carlo` and `profiles` sections of `reconstruct
/// cases/seed-table1.toml --json --mc 20 --seed 1`.
const MONTE_CARLO_AND_PROFILES: &[&str] = &[
    "monte_carlo",
    "monte_carlo.failed",
    "monte_carlo.percentiles",
    "monte_carlo.percentiles.heading_1_deg",
    "monte_carlo.percentiles.heading_1_deg.p2_5",
    "monte_carlo.percentiles.heading_1_deg.p50",
    "monte_carlo.percentiles.heading_1_deg.p97_5",
    "monte_carlo.percentiles.impulse_magnitude",
    "monte_carlo.percentiles.impulse_magnitude.p2_5",
    "monte_carlo.percentiles.impulse_magnitude.p50",
    "monte_carlo.percentiles.impulse_magnitude.p97_5",
    "monte_carlo.percentiles.speed_1",
    "monte_carlo.percentiles.speed_1.p2_5",
    "monte_carlo.percentiles.speed_1.p50",
    "monte_carlo.percentiles.speed_1.p97_5",
    "monte_carlo.percentiles.speed_2",
    "monte_carlo.percentiles.speed_2.p2_5",
    "monte_carlo.percentiles.speed_2.p50",
    "monte_carlo.percentiles.speed_2.p97_5",
    "monte_carlo.percentiles.theta",
    "monte_carlo.percentiles.theta.p2_5",
    "monte_carlo.percentiles.theta.p50",
    "monte_carlo.percentiles.theta.p97_5",
    "monte_carlo.percentiles.theta_b",
    "monte_carlo.percentiles.theta_b.p2_5",
    "monte_carlo.percentiles.theta_b.p50",
    "monte_carlo.percentiles.theta_b.p97_5",
    "monte_carlo.samples",
    "monte_carlo.seed",
    "monte_carlo.speed_correlation",
    "profiles",
    "profiles[]",
    "profiles[].curve",
    "profiles[].curve[]",
    "profiles[].curve[][]",
    "profiles[].delta_chi2_95",
    "profiles[].interval",
    "profiles[].interval[]",
    "profiles[].open_ends",
    "profiles[].open_ends[]",
    "profiles[].parameter",
    "profiles[].through_infinity",
    "profiles[].unit_factor_to_display",
];

/// Key paths of `forward cases/forward-example.toml --json` before `schema_version`.
const FORWARD: &[&str] = &[
    "energy_dissipated",
    "impulse",
    "impulse.b",
    "impulse.magnitude",
    "impulse.n",
    "impulse.t",
    "impulse_ground",
    "impulse_ground[]",
    "impulse_source",
    "model",
    "momentum_after",
    "momentum_after[]",
    "momentum_before",
    "momentum_before[]",
    "name",
    "normal_deg",
    "restitution",
    "theta",
    "theta_b",
    "vehicles",
    "vehicles[]",
    "vehicles[].angular_velocity_after",
    "vehicles[].angular_velocity_after[]",
    "vehicles[].delta_v",
    "vehicles[].heading_deg",
    "vehicles[].kinetic_energy_after",
    "vehicles[].kinetic_energy_before",
    "vehicles[].pdof_deg",
    "vehicles[].speed_before",
    "vehicles[].velocity_after_body",
    "vehicles[].velocity_after_body[]",
    "vehicles[].velocity_after_ground",
    "vehicles[].velocity_after_ground[]",
];

/// `Reconstruction` serialises itself (serde), in process: the status by
/// its output name, the numbers as computed. The CLI's document is the
/// `report::json` one (its keys are the ones checked above).
#[test]
fn reconstruction_serialises() {
    let text = include_str!("../cases/seed-table1.toml");
    let case = precrash::case::from_str(text, Path::new("seed-table1.toml")).unwrap();
    let r = precrash::estimation::reconstruct(&case, &precrash::estimation::Settings::default())
        .unwrap();
    let v = serde_json::to_value(&r).expect("a Reconstruction serialises");
    assert_eq!(v["status"], r.status.name());
    assert_eq!(
        v["vehicles"][0]["speed"]["value"],
        r.vehicles[0].speed.value
    );
    assert_eq!(v["impulse"].as_array().map(Vec::len), Some(3));
}

/// The documents' structs declare their members in alphabetical order,
/// the order the documents had when they were assembled as sorted
/// `serde_json` maps: the text the commands print equals the sorted value's,
/// byte for byte, at every level (here with profiles, Monte Carlo and the
/// lines of action of Table 1, and a forward case).
#[test]
fn documents_are_printed_in_todays_key_order() {
    use precrash::report::json;
    let sorted = |v: &Value| serde_json::to_string_pretty(v).unwrap() + "\n";

    let text = include_str!("../cases/seed-table1.toml");
    let case = precrash::case::from_str(text, Path::new("seed-table1.toml")).unwrap();
    let u = precrash::estimation::Uncertainty {
        profiles: true,
        monte_carlo: Some((10, 1)),
        progress: None,
    };
    let r = precrash::estimation::reconstruct_with(
        &case,
        &precrash::estimation::Settings::default(),
        &u,
    )
    .unwrap();
    assert!(!r.profiles.is_empty() && r.monte_carlo.is_some() && !r.lines_of_action.is_empty());
    assert_eq!(
        json::reconstruction_text(&r),
        sorted(&json::reconstruction(&r))
    );

    let text = include_str!("../cases/forward-example.toml");
    let case = precrash::case::from_str(text, Path::new("forward-example.toml")).unwrap();
    let (c, source) = precrash::forward::collision(&case).unwrap();
    assert_eq!(
        json::forward_text(&case.name, &c, source),
        sorted(&json::forward(&case.name, &c, source))
    );
}

/// Key paths of `rest_trajectories` in `reconstruct cases/slow/evidence-rest.toml --json --no-profile`.
const REST_TRAJECTORIES: &[&str] = &[
    "rest_trajectories",
    "rest_trajectories[]",
    "rest_trajectories[].label",
    "rest_trajectories[].measured",
    "rest_trajectories[].measured.heading_deg",
    "rest_trajectories[].measured.heading_sigma_deg",
    "rest_trajectories[].measured.heading_sigma_model_deg",
    "rest_trajectories[].measured.heading_sigma_survey_deg",
    "rest_trajectories[].measured.sigma",
    "rest_trajectories[].measured.sigma[]",
    "rest_trajectories[].measured.sigma_model",
    "rest_trajectories[].measured.sigma_survey",
    "rest_trajectories[].measured.sigma_survey[]",
    "rest_trajectories[].measured.x",
    "rest_trajectories[].measured.y",
    "rest_trajectories[].note",
    "rest_trajectories[].simulated",
    "rest_trajectories[].simulated.heading_residual_deg",
    "rest_trajectories[].simulated.path",
    "rest_trajectories[].simulated.path[]",
    "rest_trajectories[].simulated.path[].heading_deg",
    "rest_trajectories[].simulated.path[].t",
    "rest_trajectories[].simulated.path[].x",
    "rest_trajectories[].simulated.path[].y",
    "rest_trajectories[].simulated.position_residual",
    "rest_trajectories[].simulated.rest",
    "rest_trajectories[].simulated.rest.heading_deg",
    "rest_trajectories[].simulated.rest.t",
    "rest_trajectories[].simulated.rest.x",
    "rest_trajectories[].simulated.rest.y",
    "rest_trajectories[].simulated.road_friction",
    "rest_trajectories[].simulated.start",
    "rest_trajectories[].simulated.start.heading_deg",
    "rest_trajectories[].simulated.start.t",
    "rest_trajectories[].simulated.start.x",
    "rest_trajectories[].simulated.start.y",
    "rest_trajectories[].simulated.stopped",
    "rest_trajectories[].simulated.velocity",
    "rest_trajectories[].simulated.velocity[]",
    "rest_trajectories[].simulated.yaw_rate",
    "rest_trajectories[].vehicle",
];
