//! The `validate --json` and `fit-theta --json` documents keep today's keys
//! (`docs/validate.md`, `docs/fit-theta.md`): the complete set of key
//! paths, recursively, arrays by their first element, is compared with the
//! set printed before the documents were derived with serde (the literal
//! lists below, generated once from that output). And the text the commands
//! print equals the sorted value's text, byte for byte: the documents'
//! structs declare their members in alphabetical order, the order the
//! documents had when they were assembled as sorted `serde_json` maps (as
//! `tests/json_schema.rs` checks for `reconstruct` and `forward`). A key
//! removed or renamed fails here; a key added must be added to the lists
//! (and to the docs): `schema_version` (docs/output.md) was added so.

use std::collections::BTreeSet;
use std::io::Cursor;
use std::path::Path;
use std::process::Command;

use precrash::protocol::batch::{self, Options as BatchOptions};
use precrash::protocol::csv::CsvRuns;
use precrash::protocol::pool::Pools;
use precrash::protocol::validate::{self, Options};
use precrash::protocol::{output, read_case};
use serde_json::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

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
    let out = Command::new(env!("CARGO_BIN_EXE_precrash"))
        .current_dir(root())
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

/// The key paths of `doc` that `keep` accepts, against `today`.
fn compare(what: &str, doc: &Value, today: &[&str], keep: impl Fn(&str) -> bool) {
    let mut got = BTreeSet::new();
    paths(doc, "", &mut got);
    got.retain(|p| keep(p));
    let want: BTreeSet<String> = today.iter().map(|s| s.to_string()).collect();
    let missing: Vec<_> = want.difference(&got).collect();
    let extra: Vec<_> = got.difference(&want).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "{what}: keys missing {missing:?}, keys not in the list {extra:?}"
    );
}

/// Whether `path` is `section` or under it.
fn under(path: &str, section: &str) -> bool {
    path.strip_prefix(section)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
}

#[test]
fn validate_keeps_todays_keys() {
    let doc = precrash_json(&["validate", "cases/seed-table1.toml", "--json"]);
    assert_eq!(doc["schema_version"], 1, "validate: schema_version");
    compare("validate seed-table1", &doc, VALIDATE_SEED_TABLE1, |_| true);
}

#[test]
fn validate_fixed_object_sections_keep_todays_keys() {
    let doc = precrash_json(&["validate", "cases/fixed-pole.toml", "--json"]);
    compare("validate fixed-pole", &doc, VALIDATE_FIXED_OBJECT, |p| {
        under(p, "fixed_object") || under(p, "angular_momentum_about_contact")
    });
}

#[test]
fn fit_theta_keeps_todays_keys() {
    let doc = precrash_json(&["fit-theta", "cases/runs", "--group-by", "dir", "--json"]);
    assert_eq!(doc["schema_version"], 1, "fit-theta: schema_version");
    compare("fit-theta cases/runs", &doc, FIT_THETA, |_| true);
}

fn sorted(v: &Value) -> String {
    serde_json::to_string_pretty(v).unwrap()
}

/// `validate --json` is printed in the sorted value's key order: Table 1
/// (a fitted heading, lines of action), the pole run (a fixed object, the
/// angular momentum about O), the planar cases, and Table 1 with a faulty
/// momentum change (failed checks).
#[test]
fn validate_is_printed_in_todays_key_order() {
    let tampered = std::fs::read_to_string(root().join("cases/seed-table1.toml"))
        .unwrap()
        .replace(
            "velocity = [7.64, -3.13, 0.40]",
            "velocity = [9.64, -3.13, 0.40]",
        );
    let dir = std::env::temp_dir().join(format!("precrash-protocol-json-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tampered_path = dir.join("tampered.toml");
    std::fs::write(&tampered_path, tampered).unwrap();
    let mut seen = (false, false, false);
    for p in [
        root().join("cases/seed-table1.toml"),
        root().join("cases/fixed-pole.toml"),
        root().join("cases/planar-oblique.toml"),
        root().join("cases/planar-pole.toml"),
        tampered_path.clone(),
    ] {
        let run = read_case(&p).unwrap().run;
        let r = validate::validate(&run, &Options::default());
        seen.0 |= !r.fitted().is_empty() && !r.lines.is_empty();
        seen.1 |= r.angular_momentum.is_some();
        seen.2 |= r.physics_failed();
        assert_eq!(
            output::validate_json_text(&r),
            sorted(&output::validate_json(&r)) + "\n",
            "{p:?}"
        );
    }
    assert_eq!(seen, (true, true, true));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The `pooled` object of `fit-theta --json` is printed in the sorted
/// value's key order: the shipped runs in their two groups (restitution,
/// elevation, the common direction and the prior filled).
#[test]
fn pooled_is_printed_in_todays_key_order() {
    let text = std::fs::read_to_string(root().join("cases/runs/runs.csv")).unwrap();
    let mut csv = CsvRuns::from_reader(Cursor::new(text), Path::new("runs.csv")).unwrap();
    let opts = BatchOptions {
        group_by: Some("group".into()),
        ..BatchOptions::default()
    };
    let mut pools = Pools::default();
    batch::fit_csv(&mut csv, &opts, &mut pools, &mut |_| Ok(())).unwrap();
    let (all, groups) = pools.finish();
    assert_eq!(groups.len(), 2);
    assert!(all.restitution.is_some() && all.common.is_some() && all.prior.is_some());
    assert_eq!(
        output::pooled_json_text(&all, &groups),
        sorted(&output::pooled_json(&all, &groups))
    );
    for g in &groups {
        assert!(output::pool_json(g).get("groups").is_none());
    }
}

/// `validate cases/seed-table1.toml --json`: a fitted heading, lines of
/// action, no fixed object.
const VALIDATE_SEED_TABLE1: &[&str] = &[
    "angular_momentum_about_contact",
    "checks",
    "checks[]",
    "checks[].expected",
    "checks[].explanation",
    "checks[].kind",
    "checks[].name",
    "checks[].sigma",
    "checks[].tolerance",
    "checks[].unit",
    "checks[].value",
    "checks[].verdict",
    "energy",
    "energy.after",
    "energy.before",
    "energy.complete",
    "energy.dissipated",
    "energy.sigma",
    "fitted_headings",
    "fitted_headings[]",
    "fitted_headings[].at_bound",
    "fitted_headings[].bounds_deg",
    "fitted_headings[].bounds_deg[]",
    "fitted_headings[].heading_deg",
    "fitted_headings[].heading_deg.sigma",
    "fitted_headings[].heading_deg.value",
    "fitted_headings[].label",
    "fitted_headings[].shift_per_percent_deg",
    "fitted_headings[].vehicle",
    "fixed_object",
    "impulse",
    "impulse.b",
    "impulse.magnitude",
    "impulse.n",
    "impulse.sigma",
    "impulse.sigma.b",
    "impulse.sigma.magnitude",
    "impulse.sigma.n",
    "impulse.sigma.t",
    "impulse.t",
    "impulse_azimuth_deg",
    "impulse_azimuth_deg.sigma",
    "impulse_azimuth_deg.value",
    "impulse_elevation_deg",
    "impulse_elevation_deg.sigma",
    "impulse_elevation_deg.value",
    "lines_of_action",
    "lines_of_action[]",
    "lines_of_action[].angle_deg",
    "lines_of_action[].angular_impulse_body",
    "lines_of_action[].angular_impulse_body[]",
    "lines_of_action[].contact_distance",
    "lines_of_action[].crosses_outline",
    "lines_of_action[].direction_body",
    "lines_of_action[].direction_body[]",
    "lines_of_action[].foot_body",
    "lines_of_action[].foot_body[]",
    "lines_of_action[].impulse_body",
    "lines_of_action[].impulse_body[]",
    "lines_of_action[].label",
    "lines_of_action[].outline_distance",
    "lines_of_action[].pitch",
    "lines_of_action[].pitch.sigma",
    "lines_of_action[].pitch.value",
    "lines_of_action[].plan_offset",
    "lines_of_action[].plan_offset.sigma",
    "lines_of_action[].plan_offset.value",
    "lines_of_action[].vehicle",
    "momentum",
    "momentum.chi2",
    "momentum.dof",
    "momentum.p_value",
    "mu",
    "mu.sigma",
    "mu.value",
    "name",
    "notes",
    "notes[]",
    "pdof_deg",
    "pdof_deg[]",
    "physics_failed",
    "restitution",
    "schema_version",
    "theta",
    "theta.sigma",
    "theta.value",
    "theta_b",
    "theta_b.sigma",
    "theta_b.value",
    "truth",
    "warnings",
];

/// The sections of `validate cases/fixed-pole.toml --json` that only a run
/// with a fixed object fills.
const VALIDATE_FIXED_OBJECT: &[&str] = &[
    "angular_momentum_about_contact",
    "angular_momentum_about_contact.after",
    "angular_momentum_about_contact.after[]",
    "angular_momentum_about_contact.before",
    "angular_momentum_about_contact.before[]",
    "angular_momentum_about_contact.change",
    "angular_momentum_about_contact.change[]",
    "angular_momentum_about_contact.label",
    "angular_momentum_about_contact.sigma",
    "angular_momentum_about_contact.sigma[]",
    "angular_momentum_about_contact.vehicle",
    "fixed_object",
    "fixed_object.label",
    "fixed_object.vehicle",
];

/// `fit-theta cases/runs --group-by dir --json`: the run lines and the
/// pooled object with its groups.
const FIT_THETA: &[&str] = &[
    "schema_version",
    "pooled",
    "pooled.common",
    "pooled.common.chi2",
    "pooled.common.dof",
    "pooled.common.impulse_azimuth_deg",
    "pooled.common.impulse_azimuth_deg.sigma",
    "pooled.common.impulse_azimuth_deg.value",
    "pooled.common.impulse_elevation_deg",
    "pooled.common.impulse_elevation_deg.sigma",
    "pooled.common.impulse_elevation_deg.value",
    "pooled.common.p_value",
    "pooled.exact_quantiles",
    "pooled.excluded",
    "pooled.groups",
    "pooled.groups[]",
    "pooled.groups[].common",
    "pooled.groups[].common.chi2",
    "pooled.groups[].common.dof",
    "pooled.groups[].common.impulse_azimuth_deg",
    "pooled.groups[].common.impulse_azimuth_deg.sigma",
    "pooled.groups[].common.impulse_azimuth_deg.value",
    "pooled.groups[].common.impulse_elevation_deg",
    "pooled.groups[].common.impulse_elevation_deg.sigma",
    "pooled.groups[].common.impulse_elevation_deg.value",
    "pooled.groups[].common.p_value",
    "pooled.groups[].exact_quantiles",
    "pooled.groups[].excluded",
    "pooled.groups[].impulse_azimuth_deg",
    "pooled.groups[].impulse_azimuth_deg.mean",
    "pooled.groups[].impulse_azimuth_deg.mean_sigma",
    "pooled.groups[].impulse_azimuth_deg.quantiles",
    "pooled.groups[].impulse_azimuth_deg.quantiles.max",
    "pooled.groups[].impulse_azimuth_deg.quantiles.min",
    "pooled.groups[].impulse_azimuth_deg.quantiles.p05",
    "pooled.groups[].impulse_azimuth_deg.quantiles.p25",
    "pooled.groups[].impulse_azimuth_deg.quantiles.p50",
    "pooled.groups[].impulse_azimuth_deg.quantiles.p75",
    "pooled.groups[].impulse_azimuth_deg.quantiles.p95",
    "pooled.groups[].impulse_azimuth_deg.runs",
    "pooled.groups[].impulse_azimuth_deg.sd",
    "pooled.groups[].impulse_azimuth_deg.spread",
    "pooled.groups[].impulse_elevation_deg",
    "pooled.groups[].impulse_elevation_deg.mean",
    "pooled.groups[].impulse_elevation_deg.mean_sigma",
    "pooled.groups[].impulse_elevation_deg.quantiles",
    "pooled.groups[].impulse_elevation_deg.quantiles.max",
    "pooled.groups[].impulse_elevation_deg.quantiles.min",
    "pooled.groups[].impulse_elevation_deg.quantiles.p05",
    "pooled.groups[].impulse_elevation_deg.quantiles.p25",
    "pooled.groups[].impulse_elevation_deg.quantiles.p50",
    "pooled.groups[].impulse_elevation_deg.quantiles.p75",
    "pooled.groups[].impulse_elevation_deg.quantiles.p95",
    "pooled.groups[].impulse_elevation_deg.runs",
    "pooled.groups[].impulse_elevation_deg.sd",
    "pooled.groups[].impulse_elevation_deg.spread",
    "pooled.groups[].inconsistent",
    "pooled.groups[].mu",
    "pooled.groups[].mu.quantiles",
    "pooled.groups[].mu.quantiles.max",
    "pooled.groups[].mu.quantiles.min",
    "pooled.groups[].mu.quantiles.p05",
    "pooled.groups[].mu.quantiles.p25",
    "pooled.groups[].mu.quantiles.p50",
    "pooled.groups[].mu.quantiles.p75",
    "pooled.groups[].mu.quantiles.p95",
    "pooled.groups[].name",
    "pooled.groups[].prior",
    "pooled.groups[].prior.correlation",
    "pooled.groups[].prior.impulse_azimuth_deg",
    "pooled.groups[].prior.impulse_azimuth_deg.sigma",
    "pooled.groups[].prior.impulse_azimuth_deg.value",
    "pooled.groups[].prior.impulse_elevation_deg",
    "pooled.groups[].prior.impulse_elevation_deg.sigma",
    "pooled.groups[].prior.impulse_elevation_deg.value",
    "pooled.groups[].prior.theta",
    "pooled.groups[].prior.theta.sigma",
    "pooled.groups[].prior.theta.value",
    "pooled.groups[].prior.theta_b",
    "pooled.groups[].prior.theta_b.sigma",
    "pooled.groups[].prior.theta_b.value",
    "pooled.groups[].restitution",
    "pooled.groups[].restitution.mean",
    "pooled.groups[].restitution.quantiles",
    "pooled.groups[].restitution.quantiles.max",
    "pooled.groups[].restitution.quantiles.min",
    "pooled.groups[].restitution.quantiles.p05",
    "pooled.groups[].restitution.quantiles.p25",
    "pooled.groups[].restitution.quantiles.p50",
    "pooled.groups[].restitution.quantiles.p75",
    "pooled.groups[].restitution.quantiles.p95",
    "pooled.groups[].restitution.runs",
    "pooled.groups[].restitution.sd",
    "pooled.groups[].runs",
    "pooled.groups[].theta",
    "pooled.groups[].theta.quantiles",
    "pooled.groups[].theta.value",
    "pooled.groups[].theta_b",
    "pooled.groups[].theta_b.quantiles",
    "pooled.groups[].theta_b.value",
    "pooled.groups[].warnings",
    "pooled.groups[].warnings[]",
    "pooled.impulse_azimuth_deg",
    "pooled.impulse_azimuth_deg.mean",
    "pooled.impulse_azimuth_deg.mean_sigma",
    "pooled.impulse_azimuth_deg.quantiles",
    "pooled.impulse_azimuth_deg.quantiles.max",
    "pooled.impulse_azimuth_deg.quantiles.min",
    "pooled.impulse_azimuth_deg.quantiles.p05",
    "pooled.impulse_azimuth_deg.quantiles.p25",
    "pooled.impulse_azimuth_deg.quantiles.p50",
    "pooled.impulse_azimuth_deg.quantiles.p75",
    "pooled.impulse_azimuth_deg.quantiles.p95",
    "pooled.impulse_azimuth_deg.runs",
    "pooled.impulse_azimuth_deg.sd",
    "pooled.impulse_azimuth_deg.spread",
    "pooled.impulse_elevation_deg",
    "pooled.impulse_elevation_deg.mean",
    "pooled.impulse_elevation_deg.mean_sigma",
    "pooled.impulse_elevation_deg.quantiles",
    "pooled.impulse_elevation_deg.quantiles.max",
    "pooled.impulse_elevation_deg.quantiles.min",
    "pooled.impulse_elevation_deg.quantiles.p05",
    "pooled.impulse_elevation_deg.quantiles.p25",
    "pooled.impulse_elevation_deg.quantiles.p50",
    "pooled.impulse_elevation_deg.quantiles.p75",
    "pooled.impulse_elevation_deg.quantiles.p95",
    "pooled.impulse_elevation_deg.runs",
    "pooled.impulse_elevation_deg.sd",
    "pooled.impulse_elevation_deg.spread",
    "pooled.inconsistent",
    "pooled.mu",
    "pooled.mu.quantiles",
    "pooled.mu.quantiles.max",
    "pooled.mu.quantiles.min",
    "pooled.mu.quantiles.p05",
    "pooled.mu.quantiles.p25",
    "pooled.mu.quantiles.p50",
    "pooled.mu.quantiles.p75",
    "pooled.mu.quantiles.p95",
    "pooled.name",
    "pooled.prior",
    "pooled.prior.correlation",
    "pooled.prior.impulse_azimuth_deg",
    "pooled.prior.impulse_azimuth_deg.sigma",
    "pooled.prior.impulse_azimuth_deg.value",
    "pooled.prior.impulse_elevation_deg",
    "pooled.prior.impulse_elevation_deg.sigma",
    "pooled.prior.impulse_elevation_deg.value",
    "pooled.prior.theta",
    "pooled.prior.theta.sigma",
    "pooled.prior.theta.value",
    "pooled.prior.theta_b",
    "pooled.prior.theta_b.sigma",
    "pooled.prior.theta_b.value",
    "pooled.restitution",
    "pooled.restitution.mean",
    "pooled.restitution.quantiles",
    "pooled.restitution.quantiles.max",
    "pooled.restitution.quantiles.min",
    "pooled.restitution.quantiles.p05",
    "pooled.restitution.quantiles.p25",
    "pooled.restitution.quantiles.p50",
    "pooled.restitution.quantiles.p75",
    "pooled.restitution.quantiles.p95",
    "pooled.restitution.runs",
    "pooled.restitution.sd",
    "pooled.runs",
    "pooled.theta",
    "pooled.theta.quantiles",
    "pooled.theta.value",
    "pooled.theta_b",
    "pooled.theta_b.quantiles",
    "pooled.theta_b.value",
    "pooled.warnings",
    "pooled.warnings[]",
    "runs",
    "runs[]",
    "runs[].energy",
    "runs[].energy.after",
    "runs[].energy.before",
    "runs[].energy.complete",
    "runs[].energy.dissipated",
    "runs[].energy.sigma",
    "runs[].group",
    "runs[].impulse",
    "runs[].impulse.b",
    "runs[].impulse.magnitude",
    "runs[].impulse.n",
    "runs[].impulse.sigma",
    "runs[].impulse.sigma.b",
    "runs[].impulse.sigma.magnitude",
    "runs[].impulse.sigma.n",
    "runs[].impulse.sigma.t",
    "runs[].impulse.t",
    "runs[].impulse_azimuth_deg",
    "runs[].impulse_azimuth_deg.sigma",
    "runs[].impulse_azimuth_deg.value",
    "runs[].impulse_elevation_deg",
    "runs[].impulse_elevation_deg.sigma",
    "runs[].impulse_elevation_deg.value",
    "runs[].momentum",
    "runs[].momentum.chi2",
    "runs[].momentum.dof",
    "runs[].momentum.p_value",
    "runs[].mu",
    "runs[].mu.sigma",
    "runs[].mu.value",
    "runs[].name",
    "runs[].pdof_deg",
    "runs[].pdof_deg[]",
    "runs[].restitution",
    "runs[].restitution.sigma",
    "runs[].restitution.value",
    "runs[].source",
    "runs[].theta",
    "runs[].theta.sigma",
    "runs[].theta.value",
    "runs[].theta_b",
    "runs[].theta_b.sigma",
    "runs[].theta_b.value",
    "runs[].truth",
    "runs[].truth.theta",
    "runs[].truth.theta_b",
    "runs[].warnings",
];
