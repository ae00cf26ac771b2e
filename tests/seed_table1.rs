//! The seed paper's Table 1 (cases/seed-table1.toml): the reference case.
//!
//! Hand check of what the data imply (docs/inverse.md, "Table 1"): the car's
//! momentum change m2·Δv2 = 1125·(−31.33, 1.09, −1.04) N·s and the truck's
//! 2895·(−11.80, −3.13, 0.40) have magnitudes 35 288 and 35 362 N·s, both
//! within 0.2 % of the protocol's 35 300; their directions agree when the
//! truck's heading is about −16.9°.

use std::process::Command;

use precrash::case;
use precrash::estimation::{Settings, Status, reconstruct};

const CASE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/seed-table1.toml");

#[test]
fn speeds_within_one_percent_and_three_sigma() {
    let c = case::read(std::path::Path::new(CASE)).unwrap();
    let r = reconstruct(&c, &Settings::default()).unwrap();
    assert_eq!(r.status, Status::Converged, "{}", r.status_detail);
    for (v, truth) in r.vehicles.iter().zip([19.44, 25.0]) {
        let s = &v.speed;
        let sigma = s.sigma.unwrap();
        assert!(
            (s.value - truth).abs() / truth < 0.01,
            "{}: {} vs {truth}",
            v.label,
            s.value
        );
        assert!(
            (s.value - truth).abs() < 3.0 * sigma,
            "{}: {} ± {sigma} vs {truth}",
            v.label,
            s.value
        );
        // σ is set by the 0.01 m/s rounding of the table: a few hundredths.
        assert!(sigma > 0.005 && sigma < 0.1, "σ {sigma}");
    }
    // Truck heading from the direction of the momentum exchange (hand value −16.85°).
    let h = r.vehicles[0].heading.value.to_degrees();
    assert!((h + 16.85).abs() < 0.1, "truck heading {h}");
    // The table gives no contact points: the angular velocities fit the
    // lines of action (two unknowns per vehicle), so all 13 are used.
    assert!(r.unused.is_empty(), "{:?}", r.unused);
    assert_eq!(r.dof, 3);
    // Momentum is exchanged, not created: |S| agrees with the protocol.
    assert!((r.magnitude.value - 35_300.0).abs() < 100.0);
}

#[test]
fn command_prints_speeds_and_exits_zero() {
    let out = Command::new(env!("CARGO_BIN_EXE_precrash"))
        .args(["reconstruct", CASE])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("CONVERGED"), "{text}");
    assert!(text.contains("19.4") && text.contains("25.0"), "{text}");
    assert!(text.contains("km/h"));
}

#[test]
fn json_has_the_documented_keys() {
    let out = Command::new(env!("CARGO_BIN_EXE_precrash"))
        .args(["reconstruct", CASE, "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["name"], "seed-table1");
    assert_eq!(j["model"], "rigid3d");
    assert_eq!(j["status"], "converged");
    let v = &j["vehicles"];
    assert_eq!(v[0]["label"], "Truck");
    assert!((v[0]["speed"]["value"].as_f64().unwrap() - 19.44).abs() < 0.2);
    assert!(v[0]["speed"]["sigma"].as_f64().unwrap() > 0.0);
    assert!(v[0]["heading_deg"]["sigma"].as_f64().is_some());
    // Known heading: σ null.
    assert!(v[1]["heading_deg"]["sigma"].is_null());
    assert_eq!(v[1]["heading_deg"]["value"].as_f64(), Some(180.0));
    for k in ["n", "t", "b", "magnitude"] {
        assert!(j["impulse"][k].is_f64(), "impulse.{k}");
    }
    for k in ["theta", "theta_b"] {
        assert!(j[k]["value"].is_f64() && j[k]["sigma"].is_f64(), "{k}");
    }
    assert!(j["chi2"].is_f64());
    assert_eq!(j["dof"], 3);
    let res = j["residuals"].as_array().unwrap();
    assert_eq!(res.len(), 13);
    for r in res {
        for k in ["measurement", "measured", "predicted", "normalized"] {
            assert!(!r[k].is_null(), "residual.{k}");
        }
    }
    assert_eq!(j["unused"].as_array().unwrap().len(), 0);
    let lines = j["lines_of_action"].as_array().unwrap();
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0]["form"], "full");
    assert!(lines[1]["plan_offset"]["value"].is_f64());
    assert!(j["solver"]["qp_solves"].is_u64());
}
