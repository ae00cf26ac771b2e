//! `precrash forward`: post-impact state from a known pre-impact state, and
//! `--write-case` synthetic cases that reconstruct.

use std::path::PathBuf;
use std::process::Command;

const EXAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/forward-example.toml");

fn precrash(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_precrash"))
        .args(args)
        .output()
        .unwrap()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("precrash-forward-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn impact_law_example_conserves_momentum_and_meets_the_law() {
    let out = precrash(&["forward", EXAMPLE, "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["impulse_source"], "impact law");
    // The law's inputs come back out: e = 0.1, θ = −3, θ_b = 0.2.
    assert!((j["restitution"].as_f64().unwrap() - 0.1).abs() < 1e-9);
    assert!((j["theta"].as_f64().unwrap() + 3.0).abs() < 1e-9);
    assert!((j["theta_b"].as_f64().unwrap() - 0.2).abs() < 1e-9);
    let p0: Vec<f64> = serde_json::from_value(j["momentum_before"].clone()).unwrap();
    let p1: Vec<f64> = serde_json::from_value(j["momentum_after"].clone()).unwrap();
    for k in 0..3 {
        assert!((p0[k] - p1[k]).abs() < 1e-8 * 3.0e4, "momentum {k}");
    }
    assert!(j["energy_dissipated"].as_f64().unwrap() > 0.0);
}

#[test]
fn written_case_reconstructs_and_is_reproducible() {
    let a = temp("a.toml");
    let b = temp("b.toml");
    for f in [&a, &b] {
        let out = precrash(&[
            "forward",
            EXAMPLE,
            "--write-case",
            f.to_str().unwrap(),
            "--noise",
            "0.02",
            "--seed",
            "42",
            "--free-heading",
            "1",
            "--heading-window",
            "45",
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let (ta, tb) = (
        std::fs::read_to_string(&a).unwrap(),
        std::fs::read_to_string(&b).unwrap(),
    );
    assert_eq!(ta, tb, "same seed, same file");
    assert!(ta.contains("[truth]"));
    let other = temp("c.toml");
    precrash(&[
        "forward",
        EXAMPLE,
        "--write-case",
        other.to_str().unwrap(),
        "--noise",
        "0.02",
        "--seed",
        "43",
    ]);
    assert_ne!(
        ta,
        std::fs::read_to_string(&other).unwrap(),
        "another seed, other noise"
    );

    let out = precrash(&["reconstruct", a.to_str().unwrap(), "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (i, truth) in [20.0, 15.0].iter().enumerate() {
        let s = &j["vehicles"][i]["speed"];
        let (v, sigma) = (s["value"].as_f64().unwrap(), s["sigma"].as_f64().unwrap());
        assert!(
            (v - truth).abs() < 4.0 * sigma,
            "speed {i}: {v} ± {sigma} vs {truth}"
        );
    }
    let h = j["vehicles"][0]["heading_deg"]["value"].as_f64().unwrap();
    assert!((h - 30.0).abs() < 1.0, "heading {h}");
}

#[test]
fn impulse_vector_case_matches_hand_values() {
    // Head-on, central: 1000 kg at 20 m/s into 1500 kg at 10 m/s, S_n = 18 000 N·s:
    // both leave at +2 m/s along ground X (hand calculation, tests/rigid3d.rs).
    let text = r#"
name = "head-on"
model = "rigid3d"
[impact]
impulse_vector = [18000.0, 0.0, 0.0]
[[vehicles]]
label = "A"
mass = 1000.0
inertia = [400.0, 1500.0, 1600.0]
speed = 20.0
heading = 0.0
[[vehicles]]
label = "B"
mass = 1500.0
inertia = [500.0, 2500.0, 2600.0]
speed = 10.0
heading = 180.0
"#;
    let f = temp("head-on.toml");
    std::fs::write(&f, text).unwrap();
    let out = precrash(&["forward", f.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(0));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let v1: Vec<f64> =
        serde_json::from_value(j["vehicles"][0]["velocity_after_ground"].clone()).unwrap();
    let v2: Vec<f64> =
        serde_json::from_value(j["vehicles"][1]["velocity_after_ground"].clone()).unwrap();
    assert!((v1[0] - 2.0).abs() < 1e-12 && (v2[0] - 2.0).abs() < 1e-12);
    // No contact points: rotation unknown, energy not computed.
    assert!(j["vehicles"][0]["angular_velocity_after"].is_null());
    assert!(j["energy_dissipated"].is_null());
}

/// An impact law that creates kinetic energy (θ = −0.2 with e = 0.1 on the
/// example: the tangential share drives the sliding instead of resisting it)
/// is printed, with a warning, but is no answer: exit 1, and no synthetic case
/// is written from it (`docs/output.md`, "Exit codes").
#[test]
fn an_impulse_that_gains_energy_exits_1_and_writes_no_case() {
    let text = std::fs::read_to_string(EXAMPLE).unwrap();
    let text = text.replace("theta = -3.0 ", "theta = -0.2 ");
    assert!(text.contains("theta = -0.2"));
    let case = temp("gains.toml");
    std::fs::write(&case, text).unwrap();
    let out = temp("gains-out.toml");
    let _ = std::fs::remove_file(&out);
    let o = precrash(&[
        "forward",
        case.to_str().unwrap(),
        "--json",
        "--write-case",
        out.to_str().unwrap(),
        "--noise",
        "0.05",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("gains") && err.contains("not writing"),
        "{err}"
    );
    assert!(!out.exists(), "a case was written from an unphysical truth");
    // The prediction is printed all the same, with its energy gain.
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let dissipated = j["energy_dissipated"].as_f64().unwrap();
    assert!(dissipated < -1e5, "{dissipated}");
    // No temporary file is left beside the output either.
    let dir = out.parent().unwrap();
    let stem = out.file_name().unwrap().to_string_lossy().to_string();
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(
            !(name.contains(&stem) && name != stem),
            "left behind: {name}"
        );
    }
    let _ = std::fs::remove_file(&case);
}
