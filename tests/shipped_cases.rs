//! Every case shipped in `cases/` runs its command as the README says: a
//! `forward-*` case through `forward` (and `--write-case` into a new file that
//! reconstructs), every other case through `reconstruct --json` with the
//! default profiles. Each must exit 0 with status `converged`, give JSON free
//! of non-finite numbers, and, where the case states a `[truth]`, hold the
//! true speeds within 3 σ of the reported 95 % intervals (fixed inputs: a
//! miss there means the answer moved, not bad luck).

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_precrash"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn shipped() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("cases"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 10, "{v:?}");
    v
}

fn is_forward(p: &Path) -> bool {
    p.file_name()
        .unwrap()
        .to_string_lossy()
        .starts_with("forward-")
}

/// The reconstruct answer of `case` as JSON, after checking exit code and
/// the absence of non-finite numbers.
fn reconstruct(case: &Path) -> serde_json::Value {
    let out = bin()
        .arg("reconstruct")
        .arg(case)
        .arg("--json")
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.code() == Some(0),
        "{}: exit {:?}\n{}\n{}",
        case.display(),
        out.status.code(),
        text,
        String::from_utf8_lossy(&out.stderr)
    );
    for bad in ["NaN", "Infinity"] {
        assert!(!text.contains(bad), "{}: {bad} in {text}", case.display());
    }
    serde_json::from_str(&text).unwrap()
}

#[test]
fn every_reconstruct_case_converges_and_holds_its_truth() {
    let (mut checked, mut hits) = (0, 0);
    for case in shipped().iter().filter(|p| !is_forward(p)) {
        let j = reconstruct(case);
        assert_eq!(
            j["status"],
            "converged",
            "{}: {}",
            case.display(),
            j["status_detail"]
        );
        assert_eq!(j["trustworthy"], true, "{}", case.display());
        let Some(truth) = j["truth"]["speeds"].as_array() else {
            continue;
        };
        for (i, t) in truth.iter().enumerate() {
            let (Some(t), speed) = (t.as_f64(), &j["vehicles"][i]["speed"]) else {
                continue;
            };
            if speed["estimated"] != true {
                continue;
            }
            let ci = speed["ci95"].as_array().unwrap();
            let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
            // A fixed noise draw may miss its 95 % interval (1 in 20:
            // `evidence-runout.toml`'s van, 17.9 ± 0.9 m/s against 20, drawn
            // with its drag factor 1.3 σ low); it must not miss the same
            // interval widened to 3 σ (1 in 370).
            let (c, h) = (0.5 * (lo + hi), 0.5 * (hi - lo) * 3.0 / 1.96);
            assert!(
                (t - c).abs() <= h,
                "{}: vehicle {} true speed {t} beyond 3 σ of its ci95 [{lo}, {hi}] ({})",
                case.display(),
                i + 1,
                speed["ci_method"]
            );
            hits += usize::from(lo <= t && t <= hi);
            checked += 1;
        }
    }
    // Nine cases state a truth; most reconstruct both speeds. Of 16 speeds
    // 15 are inside their 95 % intervals; three misses would be p ≈ 0.04.
    assert!(checked >= 9, "{checked}");
    assert!(
        hits + 2 >= checked,
        "{hits} of {checked} inside their 95 % intervals"
    );
}

#[test]
fn every_forward_case_runs_and_writes_a_case_that_reconstructs() {
    let dir = std::env::temp_dir().join(format!("precrash-shipped-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for case in shipped().iter().filter(|p| is_forward(p)) {
        let out = bin()
            .arg("forward")
            .arg(case)
            .arg("--json")
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}: {}",
            case.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(
            !text.contains("NaN") && !text.contains("Infinity"),
            "{text}"
        );
        let _: serde_json::Value = serde_json::from_str(&text).unwrap();
        let written = dir.join(case.file_name().unwrap());
        let out = bin()
            .arg("forward")
            .arg(case)
            .arg("--write-case")
            .arg(&written)
            .args(["--noise", "0.05", "--seed", "1"])
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}: {}",
            case.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        // The written case reconstructs without a usage or input error.
        let out = bin()
            .arg("reconstruct")
            .arg(&written)
            .args(["--json", "--no-profile"])
            .output()
            .unwrap();
        assert!(
            matches!(out.status.code(), Some(0) | Some(1)),
            "{}: {:?} {}",
            written.display(),
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(
            out.status.code() == Some(0),
            j["status"] == "converged",
            "{}: exit code and status disagree: {}",
            written.display(),
            j["status"]
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
