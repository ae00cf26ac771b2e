//! The `reconstruct --json` document keeps today's keys (`docs/output.md`):
//! the complete set of key paths of two shipped cases, recursively, arrays
//! by their first element, is compared with the set printed before the
//! `schema_version` key was added (the literal lists below, generated once
//! from that output), plus `schema_version`. A key removed or renamed fails
//! here; a key added must be added to the lists (and to docs/output.md).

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

/// `precrash reconstruct CASE --json --no-profile`, parsed.
fn reconstruct_json(case: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(case);
    let out = Command::new(env!("CARGO_BIN_EXE_precrash"))
        .args(["reconstruct"])
        .arg(&path)
        .args(["--json", "--no-profile"])
        .output()
        .expect("run precrash");
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{case}: exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

fn check(case: &str, today: &[&str]) {
    let doc = reconstruct_json(case);
    assert_eq!(doc["schema_version"], 1, "{case}: schema_version");
    let mut got = BTreeSet::new();
    paths(&doc, "", &mut got);
    let mut want: BTreeSet<String> = today.iter().map(|s| s.to_string()).collect();
    want.insert("schema_version".into());
    let missing: Vec<_> = want.difference(&got).collect();
    let extra: Vec<_> = got.difference(&want).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "{case}: keys missing {missing:?}, keys not in the list {extra:?}"
    );
}

#[test]
fn seed_table1_keeps_todays_keys() {
    check("cases/seed-table1.toml", SEED_TABLE1);
}

#[test]
fn evidence_runout_keeps_todays_keys() {
    check("cases/evidence-runout.toml", EVIDENCE_RUNOUT);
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

/// `Reconstruction` serialises itself (serde), in process: the status by
/// its output name, the numbers as computed. The CLI's document is still
/// assembled by `report::json` (its keys are the ones checked above).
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
