//! `validate` and `fit-theta` on protocols with a fixed object (issue 11):
//! runs made by `precrash forward --write-case` from the shipped pole and
//! barrier cases pass every physics check, with the vehicle's angular
//! momentum about O worked out by hand; a tampered yaw rate fails it; barrier
//! and pole runs give back their θ, from case files and from CSV rows with
//! `kind2 = fixed`.

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::process::Command;

use precrash::case;
use precrash::protocol::batch::{self, Event, Fitted, Options as BatchOptions};
use precrash::protocol::csv::{self, CsvRuns, Header, RawRow};
use precrash::protocol::pool::Pools;
use precrash::protocol::validate::{self, CheckKind, Options, Report, Verdict};
use precrash::protocol::{self as proto, Run, output, theta};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_precrash"));
    c.current_dir(root());
    c
}

fn temp_dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "precrash-validate-fixed-{test}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// `precrash forward SRC --write-case OUT --noise 0 --sigma 0.05`: the exact
/// post-impact state with σ 0.05 m/s and rad/s.
fn forward(src: &Path, out: &Path) {
    let o = bin()
        .arg("forward")
        .arg(src)
        .arg("--write-case")
        .arg(out)
        .args(["--noise", "0", "--sigma", "0.05"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A forward case made from `text` (a forward case) in `dir`, as a protocol file.
fn protocol_from(text: &str, dir: &Path, name: &str) -> PathBuf {
    let src = dir.join(format!("{name}-forward.toml"));
    std::fs::write(&src, text).unwrap();
    let out = dir.join(format!("{name}.toml"));
    forward(&src, &out);
    out
}

fn pole_text() -> String {
    std::fs::read_to_string(root().join("cases/forward-pole.toml")).unwrap()
}

fn barrier_text() -> String {
    std::fs::read_to_string(root().join("cases/forward-barrier.toml")).unwrap()
}

fn validate_text(text: &str) -> Report {
    let case = case::from_str(text, Path::new("protocol.toml")).unwrap();
    let run = proto::from_case(&case, None).unwrap();
    validate::validate(&run, &Options::default())
}

fn check<'a>(r: &'a Report, name: &str) -> &'a validate::Check {
    r.check(name).unwrap_or_else(|| panic!("no check {name}"))
}

/// The `[vehicles.after]` numbers of the written case (body frame).
fn after_of(text: &str) -> ([f64; 3], [f64; 3]) {
    let list = |key: &str| -> [f64; 3] {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{key} = [")))
            .unwrap_or_else(|| panic!("no {key}"));
        let inner = line.split('[').nth(1).unwrap().trim_end_matches(']');
        let v: Vec<f64> = inner
            .split(',')
            .map(|x| x.trim().parse().unwrap())
            .collect();
        [v[0], v[1], v[2]]
    };
    (list("velocity"), list("angular_velocity"))
}

const NOT_APPLICABLE: [&str; 5] = [
    "momentum n",
    "momentum t",
    "momentum b",
    "momentum (all components)",
    "impulse magnitude (vehicles)",
];

#[test]
fn a_pole_protocol_passes_with_its_angular_momentum_by_hand() {
    let dir = temp_dir("pole");
    forward(
        &root().join("cases/forward-pole.toml"),
        &dir.join("pole.toml"),
    );
    let text = std::fs::read_to_string(dir.join("pole.toml")).unwrap();
    let r = validate_text(&text);
    assert!(!r.physics_failed());
    for c in r.checks.iter().filter(|c| c.kind == CheckKind::Physics) {
        let expected = if c.name == "impulse magnitude (protocol)" {
            Verdict::Warn // not checked: the written case states no impulse
        } else {
            Verdict::Pass
        };
        assert_eq!(c.verdict, expected, "{c:?}");
    }
    for name in NOT_APPLICABLE {
        let c = check(&r, name);
        assert_eq!(c.name, name);
        assert!(c.value.is_none() && c.tolerance.is_none(), "{c:?}");
        assert!(
            c.explanation
                .starts_with("not applicable: vehicle 2 (Pole) is fixed"),
            "{}",
            c.explanation
        );
    }
    // The impulse is the vehicle's momentum change alone: S = −m₁Δv₁ on the
    // pole (n = +X, heading 0, so body = ground = n, t, b).
    let (v, w) = after_of(&text);
    let m = 1400.0;
    let s = r.fit.impulse.ntb;
    let by_hand = [m * (14.0 - v[0]), -m * v[1], -m * v[2]];
    for k in 0..3 {
        assert!((s[k] - by_hand[k]).abs() < 1e-9 * 14_705.0, "{s}");
    }
    // … which is the forward model's impulse ([truth] impulse, θ = 4).
    assert!(rel(s.x, 14_265.822_784_807_286) < 1e-9 && rel(s.y, 3_566.455_696_201_821) < 1e-9);
    assert!(rel(r.fit.theta.value, 4.0) < 1e-9);
    // cov S = m² σ²: 1400 · 0.05 = 70 N·s on each axis; no balance to test.
    assert!(rel(r.fit.impulse.cov_ntb[(0, 0)].sqrt(), 70.0) < 1e-12);
    assert_eq!((r.fit.impulse.dof, r.fit.momentum_p_value), (0, None));
    // Angular momentum about O, by hand: ρ = r = (2.0, −0.7, 0), v = 14 e_x,
    // H_O = −m ρ × v: H_z = −1400 (2.0·0 − (−0.7)·14) = −13 720 kg·m²/s.
    let h = r.angular_momentum.as_ref().unwrap();
    let hz = -1400.0 * (2.0 * 0.0 - (-0.7) * 14.0);
    assert!(rel(hz, -13_720.0) < 1e-12, "{hz}");
    assert!(rel(h.before.z, hz) < 1e-9, "{}", h.before);
    assert!(h.before.x.abs() < 1e-9 && h.before.y.abs() < 1e-9);
    // After: J_z ω_z − m (ρ_x v_y − ρ_y v_x), the same to round-off.
    let hz_after = 2300.0 * w[2] - m * (2.0 * v[1] - (-0.7) * v[0]);
    assert!(rel(h.after.z, hz_after) < 1e-12);
    assert!(rel(hz_after, hz) < 1e-9, "{hz_after}");
    // σ_z from ∂H_z/∂ω_z = J_z, ∂/∂v_y = −m ρ_x, ∂/∂v_x = m ρ_y:
    // 0.05 √(2300² + 2800² + 980²) = 187.686 kg·m²/s.
    let sz = 0.05 * (2300.0f64.powi(2) + 2800.0f64.powi(2) + 980.0f64.powi(2)).sqrt();
    assert!(rel(h.cov[(2, 2)].sqrt(), sz) < 1e-12);
    assert!((sz - 187.686).abs() < 1e-3);
    let z = check(&r, "angular momentum about O (1 Hatchback) Z");
    assert!(z.value.unwrap().abs() < 1e-9 * 13_720.0);
    assert!(rel(z.tolerance.unwrap(), 3.0 * sz) < 1e-12);
    assert_eq!(
        check(
            &r,
            "angular momentum about O (1 Hatchback) (all components)"
        )
        .verdict,
        Verdict::Pass
    );
    // Restitution at O from the car's contact point alone: e = 0.1, σ =
    // 0.05 √(1 + 0.7²)/14 (n_body = e_x, r × n = (0, 0, 0.7)).
    let e = r.fit.restitution.unwrap();
    assert!((e.value - 0.1).abs() < 1e-9);
    assert!(rel(e.determined_sigma().unwrap(), 0.05 * 1.49f64.sqrt() / 14.0) < 1e-12);
    // Energy: the car's only, ½ m |v|² + ½ J_z ω_z² after (ω_x = ω_y = 0 here).
    let after = 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        + 0.5 * (450.0 * w[0] * w[0] + 2000.0 * w[1] * w[1] + 2300.0 * w[2] * w[2]);
    assert_eq!(r.fit.energy.before, 0.5 * 1400.0 * 196.0);
    assert!(rel(r.fit.energy.after.value, after) < 1e-12);
    assert!(r.fit.energy.complete);
    // The hypotheses of the seed are not applicable; nothing is NaN or ∞.
    assert!(
        check(&r, "ntb-ratio (12)")
            .explanation
            .starts_with("not applicable")
    );
    let json = output::validate_json(&r).to_string();
    assert!(!json.contains("NaN") && !json.contains("inf"), "{json}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["fixed_object"]["vehicle"], 2);
    assert_eq!(v["momentum"]["chi2"], serde_json::Value::Null);
    assert!(
        rel(
            v["angular_momentum_about_contact"]["before"][2]
                .as_f64()
                .unwrap(),
            hz
        ) < 1e-9
    );
    let table = output::validate_text(&r);
    assert!(!table.contains("NaN") && !table.contains("inf"));
    assert!(
        table.contains("Pole         fixed (at rest before and after)"),
        "{table}"
    );
    // The command line: exit code 0.
    let o = bin()
        .arg("validate")
        .arg(dir.join("pole.toml"))
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_tampered_yaw_rate_fails_the_angular_momentum_check() {
    let dir = temp_dir("tampered");
    forward(
        &root().join("cases/forward-pole.toml"),
        &dir.join("pole.toml"),
    );
    let text = std::fs::read_to_string(dir.join("pole.toml")).unwrap();
    let (_, w) = after_of(&text);
    let tampered = text.replace(
        &format!("angular_velocity = [{:?}, {:?}, {:?}]", w[0], w[1], w[2]),
        &format!(
            "angular_velocity = [{:?}, {:?}, {:?}]",
            w[0],
            w[1],
            w[2] + 2.0
        ),
    );
    assert_ne!(tampered, text);
    let r = validate_text(&tampered);
    // ΔH_z = J_z Δω_z = 2300 · 2 = 4600 kg·m²/s, 24.5σ (σ 187.7).
    let z = check(&r, "angular momentum about O (1 Hatchback) Z");
    assert!(rel(z.value.unwrap(), 4600.0) < 1e-9, "{z:?}");
    assert_eq!(z.verdict, Verdict::Fail);
    assert!((z.value.unwrap() / z.sigma.unwrap() - 24.51).abs() < 0.01);
    for axis in ["X", "Y"] {
        let c = check(
            &r,
            &format!("angular momentum about O (1 Hatchback) {axis}"),
        );
        assert_eq!(c.verdict, Verdict::Pass, "{c:?}");
    }
    assert_eq!(
        check(
            &r,
            "angular momentum about O (1 Hatchback) (all components)"
        )
        .verdict,
        Verdict::Fail
    );
    assert!(r.physics_failed());
    let path = dir.join("tampered.toml");
    std::fs::write(&path, &tampered).unwrap();
    let o = bin().arg("validate").arg(&path).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("angular momentum about O"));
}

#[test]
fn a_central_barrier_run_passes_with_theta_infinite_and_nothing_printed_as_nan() {
    let dir = temp_dir("barrier");
    let path = protocol_from(&barrier_text(), &dir, "barrier");
    let text = std::fs::read_to_string(&path).unwrap();
    let r = validate_text(&text);
    assert!(!r.physics_failed(), "{:?}", r.checks);
    // Central: S_t = 0, θ = ±∞; ρ = (2.3, 0, 0) ∥ v, so H_O = 0 before and after.
    assert!(r.fit.theta.value.is_infinite());
    let h = r.angular_momentum.as_ref().unwrap();
    assert_eq!(h.before.norm(), 0.0);
    assert!(h.after.norm() < 1e-9 * 1550.0 * 15.6 * 2.3);
    // S = m (v − v') with e = 0.12: m (1 + e) v = 1550 · 1.12 · 15.6.
    assert!(rel(r.fit.impulse.ntb.x, 1550.0 * 1.12 * 15.6) < 1e-9);
    assert!(rel(r.fit.restitution.unwrap().value, 0.12) < 1e-9);
    let json = output::validate_json(&r).to_string();
    assert!(!json.contains("NaN") && !json.contains("inf"), "{json}");
    let table = output::validate_text(&r);
    assert!(!table.contains("NaN") && !table.contains("inf"), "{table}");
}

#[test]
fn a_fixed_object_may_be_vehicle_one() {
    let dir = temp_dir("first");
    let text = r#"
name = "wall-first"
model = "rigid3d"

[impact]
# n from the wall (vehicle 1) into the car (vehicle 2): −X.
normal = 180.0
restitution = 0.2
theta = 6.0
theta_b = 0.0

[[vehicles]]
label = "Wall"
kind = "fixed"
width = 10.0

[[vehicles]]
label = "Car"
mass = 1200.0
inertia = [400.0, 1800.0, 2000.0]
speed = 12.0
heading = 0.0
contact = [2.1, 0.4, 0.0]
"#;
    let path = protocol_from(text, &dir, "first");
    let written = std::fs::read_to_string(&path).unwrap();
    let r = validate_text(&written);
    assert!(!r.physics_failed(), "{:?}", r.checks);
    assert_eq!(r.run.fixed(), Some(0));
    assert!(
        check(&r, "angular momentum about O (2 Car) Z")
            .value
            .is_some()
    );
    // The car (vehicle 2) receives +S = m₂Δv₂; heading 0, n = −X.
    let (v, _) = after_of(&written);
    let s = r.fit.impulse.ground;
    assert!((s.x - 1200.0 * (v[0] - 12.0)).abs() < 1e-9 * s.norm());
    assert!((s.y - 1200.0 * v[1]).abs() < 1e-9 * s.norm());
    assert!(rel(r.fit.theta.value, 6.0) < 1e-9);
    assert!(rel(r.fit.restitution.unwrap().value, 0.2) < 1e-9);
}

#[test]
fn a_fixed_object_protocol_needs_the_vehicles_heading() {
    let dir = temp_dir("heading");
    forward(
        &root().join("cases/forward-pole.toml"),
        &dir.join("pole.toml"),
    );
    let text = std::fs::read_to_string(dir.join("pole.toml")).unwrap();
    let unknown = text
        .replace("headings = [0.0, 180.0]\n", "")
        .replace("heading = 0.0\n", "heading = { min = -10.0, max = 10.0 }\n");
    assert_ne!(unknown, text);
    let case = case::from_str(&unknown, Path::new("h.toml")).unwrap();
    let e = proto::from_case(&case, None).unwrap_err().to_string();
    assert!(
        e.contains("vehicles[0].heading") && e.contains("fixed object"),
        "{e}"
    );
}

/// Pole runs with θ = 2, 4, −3 and a barrier run (θ = ∞), written by
/// `forward`, give their θ back through `fit-theta`.
#[test]
fn fit_theta_gives_back_the_theta_of_barrier_and_pole_runs() {
    let dir = temp_dir("fit");
    let pole = pole_text();
    let mut expected = Vec::new();
    for (k, theta) in [2.0, 4.0, -3.0].into_iter().enumerate() {
        let text = pole.replace("theta = 4.0", &format!("theta = {theta:?}"));
        protocol_from(&text, &dir, &format!("pole{k}"));
        expected.push((format!("pole{k}.toml"), theta));
    }
    protocol_from(&barrier_text(), &dir, "wall");
    let runs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.to_string_lossy().ends_with("-forward.toml"))
        .collect();
    assert_eq!(runs.len(), 4);
    for p in &runs {
        let fit = theta::fit(&proto::read_case(p).unwrap().run);
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        match expected.iter().find(|(n, _)| *n == name) {
            Some((_, t)) => assert!(
                rel(fit.theta.value, *t) < 1e-9,
                "{name}: {}",
                fit.theta.value
            ),
            None => assert!(fit.theta.value.is_infinite(), "{name}"),
        }
        assert_eq!(fit.momentum_p_value, None);
        assert!(fit.warnings.iter().all(|w| !w.contains("disagree")));
    }
    // The command line over the directory: every run pooled, θ echoed.
    let only_runs = temp_dir("fit-runs");
    for p in &runs {
        std::fs::copy(p, only_runs.join(p.file_name().unwrap())).unwrap();
    }
    let o = bin()
        .args(["fit-theta", "--json", "--quiet"])
        .arg(&only_runs)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(!text.contains("NaN"));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let runs_json = v["runs"].as_array().unwrap();
    assert_eq!(runs_json.len(), 4);
    for run in runs_json {
        assert_eq!(run["momentum"]["dof"], 0);
        assert_eq!(run["momentum"]["chi2"], serde_json::Value::Null);
        match run["truth"]["theta"].as_f64() {
            Some(t) => assert!(rel(run["theta"]["value"].as_f64().unwrap(), t) < 1e-9),
            // The barrier: θ = ∞ is null, S_t = 0.
            None => assert!(run["impulse"]["t"].as_f64().unwrap().abs() < 1e-9),
        }
    }
    assert_eq!(v["pooled"]["runs"], 4);
}

/// The header of a CSV with a fixed vehicle 2.
const HEADER: &str = "run,v_sigma,w_sigma,normal_deg,theta_true,theta_b_true,label1,m1,ixx1,iyy1,izz1,heading1_deg,vx1_before,vy1_before,vx1_after,vy1_after,vz1_after,wx1_after,wy1_after,wz1_after,cx1,cy1,cz1,label2,kind2,m2,ixx2,iyy2,izz2,heading2_deg,vx2_before,vy2_before,vx2_after,vy2_after";

/// A pole run (vehicle 1 the car, heading 0, n = 0) as a CSV row.
fn csv_row(name: &str, run: &Run, theta: f64) -> String {
    let car = &run.vehicles[0];
    let b = &car.body;
    let v = car.after.velocity.map(|m| m.unwrap().value);
    let w = car.after.angular_velocity.map(|m| m.unwrap().value);
    let c = b.contact.unwrap();
    let speed = car.before.velocity.x;
    format!(
        "{name},0.05,0.05,0,{theta:?},0,{},{:?},{:?},{:?},{:?},0,{speed:?},0,{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},Pole,fixed,,,,,,,,,",
        car.label,
        b.mass,
        b.inertia.x,
        b.inertia.y,
        b.inertia.z,
        v[0],
        v[1],
        v[2],
        w[0],
        w[1],
        w[2],
        c.x,
        c.y,
        c.z
    )
}

fn fits_of_csv(text: &str) -> Vec<Fitted> {
    let mut csv = CsvRuns::from_reader(Cursor::new(text.to_string()), Path::new("t.csv")).unwrap();
    let mut pools = Pools::default();
    let mut out = Vec::new();
    batch::fit_csv(&mut csv, &BatchOptions::default(), &mut pools, &mut |e| {
        if let Event::Run(f) = e {
            out.push(f.clone());
        }
        Ok(())
    })
    .unwrap();
    out
}

#[test]
fn csv_rows_with_a_fixed_partner_fit_as_the_case_files() {
    let dir = temp_dir("csv");
    let mut text = format!("{HEADER}\n");
    let mut cases = Vec::new();
    for (k, (theta, speed)) in [(4.0, 14.0), (4.0, 10.0), (4.0, 18.0)]
        .into_iter()
        .enumerate()
    {
        let src = pole_text()
            .replace("theta = 4.0", &format!("theta = {theta:?}"))
            .replace("speed = 14.0", &format!("speed = {speed:?}"));
        let p = protocol_from(&src, &dir, &format!("p{k}"));
        let run = proto::read_case(&p).unwrap().run;
        text += &csv_row(&format!("p{k}"), &run, theta);
        text.push('\n');
        cases.push(run);
    }
    let fits = fits_of_csv(&text);
    assert_eq!(fits.len(), 3);
    let mut pools = Pools::default();
    for (f, run) in fits.iter().zip(&cases) {
        assert!(f.fit.impulse.fixed == Some(1));
        let c = theta::fit(run);
        assert!(rel(f.fit.theta.value, c.theta.value) < 1e-12);
        assert!(
            rel(
                f.fit.theta.determined_sigma().unwrap(),
                c.theta.determined_sigma().unwrap()
            ) < 1e-12
        );
        assert!(rel(f.fit.restitution.unwrap().value, 0.1) < 1e-9);
        assert!(rel(f.fit.energy.dissipated().value, c.energy.dissipated().value) < 1e-12);
        assert!(rel(f.fit.theta.value, 4.0) < 1e-9);
        pools.add(&f.fit, None);
        let line = output::csv_line(f);
        assert!(!line.contains("NaN") && !line.contains("inf"), "{line}");
    }
    // One θ at three speeds: the pool gives it back with no spread.
    let (all, _) = pools.finish();
    assert!(rel(all.theta.0, 4.0) < 1e-9, "{}", all.theta.0);
    assert!(all.azimuth.sd.unwrap() < 1e-9);
    // run_row cannot write it (its columns have no kind).
    assert!(
        csv::run_row(&cases[0])
            .unwrap_err()
            .contains("fixed object")
    );
}

#[test]
fn bad_fixed_object_rows_name_their_column() {
    let dir = temp_dir("csv-bad");
    let p = protocol_from(&pole_text(), &dir, "p");
    let run = proto::read_case(&p).unwrap().run;
    let row = csv_row("p", &run, 4.0);
    let h = Header::parse(HEADER).unwrap();
    let parse = |row: &str| csv::parse_row(&h, &RawRow::parse(2, row).unwrap(), None);
    assert!(parse(&row).unwrap().0.vehicles[1].body.fixed);
    let k = |c: &str| HEADER.split(',').position(|x| x == c).unwrap();
    let with = |c: &str, value: &str| {
        let mut f: Vec<&str> = row.split(',').collect();
        f[k(c)] = value;
        f.join(",")
    };
    for (column, value, says) in [
        ("m2", "1e7", "empty"),
        ("heading2_deg", "180", "normal_deg"),
        ("vx2_after", "0.5", "at rest"),
        ("kind2", "wall", "`fixed`"),
        ("normal_deg", "", "fixed object"),
    ] {
        let e = parse(&with(column, value)).unwrap_err();
        assert_eq!(e.column.as_deref(), Some(column), "{column}: {e}");
        assert!(e.message.contains(says), "{column}: {e}");
    }
    // A fixed object's velocities may be given as 0.
    assert!(parse(&with("vx2_after", "0")).is_ok());
}

/// The pole scene turned by 30° (heading and normal): H_O,z is the same
/// (a rotation about the vertical keeps it), X and Y turn with the scene;
/// the same data in the ground frame give the same change and σ.
#[test]
fn a_turned_scene_and_ground_frame_data_give_the_same_angular_momentum() {
    let dir = temp_dir("turned");
    let text = pole_text()
        .replace("normal = 0.0", "normal = 30.0")
        .replace("heading = 0.0", "heading = 30.0");
    let path = protocol_from(&text, &dir, "turned");
    let body = std::fs::read_to_string(&path).unwrap();
    let r = validate_text(&body);
    assert!(!r.physics_failed(), "{:?}", r.checks);
    let h = r.angular_momentum.clone().unwrap();
    assert!(rel(h.before.z, -13_720.0) < 1e-9, "{}", h.before);
    assert!(h.before.xy().norm() < 1e-9);
    let sz = 0.05 * (2300.0f64.powi(2) + 2800.0f64.powi(2) + 980.0f64.powi(2)).sqrt();
    assert!(rel(h.cov[(2, 2)].sqrt(), sz) < 1e-12);
    // Ground frame: v_G = R(30°) v_B, σ the same (isotropic in the plane).
    let (v, _) = after_of(&body);
    let (s, c) = 30f64.to_radians().sin_cos();
    let g = [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]];
    let ground = body
        .replace("frame = \"body\"", "frame = \"ground\"")
        .replace(
            &format!("velocity = [{:?}, {:?}, {:?}]", v[0], v[1], v[2]),
            &format!("velocity = [{:?}, {:?}, {:?}]", g[0], g[1], g[2]),
        );
    assert_ne!(ground, body);
    let rg = validate_text(&ground);
    assert!(!rg.physics_failed());
    let hg = rg.angular_momentum.unwrap();
    assert!((hg.change() - h.change()).norm() < 1e-9 * 13_720.0);
    assert!((hg.cov - h.cov).norm() < 1e-9 * h.cov.norm());
}
