//! Bad input on the command line: each test breaks one thing in a copy of
//! `cases/seed-table1.toml` (or one option of `forward`), runs the built
//! binary, and checks that it exits with 2, names the file and the key, says
//! what was expected, does not panic and prints nothing on stdout.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SEED: &str = include_str!("../cases/seed-table1.toml");

/// The seed case as it is in the repository.
fn seed_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/seed-table1.toml")
}

/// The forward example as it is in the repository.
fn forward_example_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/forward-example.toml")
}

/// A fresh, empty directory of this test.
fn test_dir(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("precrash-bad-input-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the test directory");
    dir
}

/// The seed text with the first occurrence of each `from` replaced by `to`.
fn edit(replacements: &[(&str, &str)]) -> String {
    let mut text = SEED.to_string();
    for (from, to) in replacements {
        assert!(
            text.contains(from),
            "cases/seed-table1.toml no longer contains {from:?}"
        );
        text = text.replacen(from, to, 1);
    }
    assert_ne!(text, SEED, "the edit changed nothing");
    text
}

/// Byte offset of the first `marker` of the seed text at or after byte `after`.
fn cut_at(marker: &str, after: usize) -> usize {
    after
        + SEED[after..]
            .find(marker)
            .unwrap_or_else(|| panic!("cases/seed-table1.toml has no {marker:?}"))
}

/// Byte offset of the second vehicle's `[[vehicles]]`.
fn second_vehicle() -> usize {
    let first = cut_at("[[vehicles]]", 0);
    cut_at("[[vehicles]]", first + 1)
}

/// The seed text with `tables` (sub-tables of the truck, such as
/// `[vehicles.runout]`) added after the truck's `[vehicles.after]`.
fn truck_tables(tables: &str) -> String {
    let at = second_vehicle();
    format!("{}{tables}\n\n{}", &SEED[..at], &SEED[at..])
}

/// The seed text with the truck's `[vehicles.runout]` holding `keys`.
fn truck_runout(keys: &str) -> String {
    truck_tables(&format!("[vehicles.runout]\n{keys}"))
}

/// The seed text with `keys` (such as `departure` or `ees`) added to the
/// truck's own table.
fn truck_keys(keys: &str) -> String {
    edit(&[("label = \"Truck\"", &format!("label = \"Truck\"\n{keys}"))])
}

fn run<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    Command::new(env!("CARGO_BIN_EXE_precrash"))
        .args(args)
        .output()
        .expect("run precrash")
}

/// Checks a bad-input run: exit 2, empty stdout, no panic, and stderr naming
/// each of `needles`. Returns stderr.
fn assert_bad(out: &Output, needles: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(2),
        "expected exit code 2; stderr:\n{stderr}\nstdout:\n{stdout}"
    );
    assert!(
        !stderr.contains("panicked"),
        "the program panicked:\n{stderr}"
    );
    assert!(stdout.is_empty(), "stdout is not empty:\n{stdout}");
    for n in needles {
        assert!(
            stderr.contains(n),
            "stderr does not contain {n:?}:\n{stderr}"
        );
    }
    stderr
}

/// Writes `text` as a case file of test `test`, runs `reconstruct` on it and
/// checks that it is rejected naming the file, the key `` `key` `` and each of
/// `expected`.
fn rejected(test: &str, text: &str, key: &str, expected: &[&str]) -> String {
    rejected_by("reconstruct", test, text, &format!("`{key}`"), expected)
}

fn rejected_by(command: &str, test: &str, text: &str, key: &str, expected: &[&str]) -> String {
    let dir = test_dir(test);
    let file = dir.join("case.toml");
    std::fs::write(&file, text).expect("write the case");
    let out = run([OsStr::new(command), file.as_os_str()]);
    let file_name = file.display().to_string();
    let mut needles = vec![file_name.as_str(), key];
    needles.extend_from_slice(expected);
    let stderr = assert_bad(&out, &needles);
    let _ = std::fs::remove_dir_all(&dir);
    stderr
}

#[test]
fn the_seed_case_itself_is_accepted() {
    // The edits below break one thing each: the unbroken file must be good.
    let dir = test_dir("seed-accepted");
    let file = dir.join("case.toml");
    std::fs::write(&file, SEED).unwrap();
    let out = run([OsStr::new("reconstruct"), file.as_os_str()]);
    assert_ne!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- mass ----

#[test]
fn missing_mass() {
    let text = edit(&[("mass = 2895.0                          # kg\n", "")]);
    rejected(
        "missing-mass",
        &text,
        "vehicles[0].mass",
        &["missing", "expected the mass in kg"],
    );
}

#[test]
fn negative_mass() {
    let text = edit(&[("mass = 2895.0", "mass = -2895.0")]);
    rejected(
        "negative-mass",
        &text,
        "vehicles[0].mass",
        &["expected the mass in kg (> 0)", "found -2895"],
    );
}

#[test]
fn zero_mass() {
    let text = edit(&[("mass = 1125.0", "mass = 0.0")]);
    rejected(
        "zero-mass",
        &text,
        "vehicles[1].mass",
        &["expected the mass in kg (> 0)", "found 0"],
    );
}

#[test]
fn nan_mass() {
    let text = edit(&[("mass = 2895.0", "mass = nan")]);
    rejected(
        "nan-mass",
        &text,
        "vehicles[0].mass",
        &["expected the mass in kg (> 0)", "found NaN"],
    );
}

#[test]
fn string_for_mass() {
    let text = edit(&[("mass = 2895.0", "mass = \"2895.0\"")]);
    rejected(
        "string-mass",
        &text,
        "vehicles[0].mass",
        &[
            "or a string \"<number> <unit>\" with a unit of mass",
            "found the string \"2895.0\", not \"<number> <unit>\"",
            "accepted units of mass: kg, lb, slug",
            "line 25",
        ],
    );
}

// ---- unknown keys ----

#[test]
fn unknown_key_at_top_level() {
    let text = edit(&[(
        "model = \"rigid3d\"",
        "model = \"rigid3d\"\ncolour = \"red\"",
    )]);
    rejected(
        "unknown-top",
        &text,
        "colour",
        &["unknown key", "expected one of", "`vehicles`"],
    );
}

#[test]
fn unknown_table_at_top_level() {
    let text = edit(&[("[truth]", "[extra]\nx = 1\n\n[truth]")]);
    rejected(
        "unknown-top-table",
        &text,
        "extra",
        &["unknown key", "expected one of", "`truth`"],
    );
}

#[test]
fn unknown_key_in_vehicle() {
    let text = edit(&[("label = \"Truck\"", "label = \"Truck\"\ncolour = \"red\"")]);
    rejected(
        "unknown-vehicle",
        &text,
        "vehicles[0].colour",
        &["unknown key", "expected one of", "`mass`"],
    );
}

#[test]
fn unknown_key_in_second_vehicle() {
    let text = edit(&[("label = \"Car\"", "label = \"Car\"\ncolour = \"red\"")]);
    rejected(
        "unknown-vehicle-2",
        &text,
        "vehicles[1].colour",
        &["unknown key", "expected one of", "`mass`"],
    );
}

#[test]
fn unknown_key_in_after() {
    let text = edit(&[("frame = \"body\"", "frame = \"body\"\ncolour = \"red\"")]);
    rejected(
        "unknown-after",
        &text,
        "vehicles[0].after.colour",
        &["unknown key", "expected one of", "`velocity`"],
    );
}

#[test]
fn unknown_key_in_bounds() {
    let text = edit(&[(
        "speed = { min = 0.0, max = 60.0 }",
        "speed = { min = 0.0, max = 60.0, mean = 30.0 }",
    )]);
    rejected(
        "unknown-bounds",
        &text,
        "vehicles[0].speed.mean",
        &["unknown key", "expected one of", "\"min\"", "\"max\""],
    );
}

#[test]
fn unknown_key_in_impulse_measurement() {
    let text = edit(&[("sigma = 50.0 }", "sigma = 50.0, mean = 1.0 }")]);
    rejected(
        "unknown-impulse",
        &text,
        "impact.impulse.mean",
        &["unknown key", "expected one of", "\"value\"", "\"sigma\""],
    );
}

// ---- malformed TOML ----

#[test]
fn malformed_toml() {
    let text = edit(&[("mass = 2895.0", "mass = = 2895.0")]);
    // A syntax error: the key as the TOML reader shows it (its line).
    rejected_by(
        "reconstruct",
        "malformed",
        &text,
        "mass = = 2895.0",
        &["TOML parse error", "line 25", "expected"],
    );
}

#[test]
fn unclosed_array() {
    let text = edit(&[(
        "velocity = [7.64, -3.13, 0.40]",
        "velocity = [7.64, -3.13, 0.40",
    )]);
    // The TOML reader only sees the missing `]` on the next line, and
    // reports that line (with its key) rather than `velocity`.
    rejected_by(
        "reconstruct",
        "unclosed-array",
        &text,
        "velocity_sigma = 0.01",
        &[
            "TOML parse error at line 33",
            "missing comma between array elements",
            "expected `,`",
        ],
    );
}

#[test]
fn unterminated_string_names_the_line_and_column() {
    let text = edit(&[("model = \"rigid3d\"", "model = \"rigid3d")]);
    assert_eq!(
        text.lines().nth(9),
        Some("model = \"rigid3d"),
        "the edit is on line 10"
    );
    rejected_by(
        "reconstruct",
        "unterminated-string",
        &text,
        "10 | model = \"rigid3d",
        &["TOML parse error at line 10, column 17"],
    );
}

#[test]
fn syntax_error_without_a_span_is_located() {
    // toml reports its limit on the parts of a dotted key (80) without a
    // span (a longer key meets another, located limit first);
    // the line is still named (the key's first character as the column).
    let key = vec!["a"; 81].join(".");
    let text = edit(&[(
        "model = \"rigid3d\"\n",
        &format!("model = \"rigid3d\"\n{key} = 1\n"),
    )]);
    let stderr = rejected_by(
        "validate",
        "dotted-key-limit",
        &text,
        "TOML parse error at line 11, column 1",
        &["11 | a.a.a."],
    );
    assert!(!stderr.contains("position not known"), "{stderr}");
}

#[test]
fn duplicate_key() {
    let text = edit(&[("mass = 2895.0", "mass = 2895.0\nmass = 2900.0")]);
    rejected_by(
        "reconstruct",
        "duplicate-key",
        &text,
        "mass = 2900.0",
        &["TOML parse error", "duplicate key"],
    );
}

// ---- velocities and their σ ----

#[test]
fn one_component_velocity() {
    let text = edit(&[("velocity = [7.64, -3.13, 0.40]", "velocity = [7.64]")]);
    rejected(
        "one-component-velocity",
        &text,
        "vehicles[0].after.velocity",
        &["expected 2 or 3 components", "found 1 component"],
    );
}

#[test]
fn nan_velocity_component() {
    let text = edit(&[(
        "velocity = [-6.33, 1.09, -1.04]",
        "velocity = [-6.33, nan, -1.04]",
    )]);
    rejected(
        "nan-velocity",
        &text,
        "vehicles[1].after.velocity[1]",
        &["expected a finite number", "found NaN"],
    );
}

#[test]
fn string_in_velocity() {
    let text = edit(&[(
        "velocity = [7.64, -3.13, 0.40]",
        "velocity = [7.64, \"-3.13\", 0.40]",
    )]);
    rejected(
        "string-velocity",
        &text,
        "vehicles[0].after.velocity[1]",
        // A string among bare numbers: an array is all strings with units
        // or all bare numbers (docs/case-format.md, "Units").
        &["never mixed", "found the string \"-3.13\""],
    );
}

#[test]
fn number_for_velocity_list() {
    let text = edit(&[("velocity = [7.64, -3.13, 0.40]", "velocity = 7.64")]);
    rejected(
        "scalar-velocity",
        &text,
        "vehicles[0].after.velocity",
        &["expected an array", "found 7.64"],
    );
}

#[test]
fn zero_velocity_sigma() {
    let text = edit(&[("velocity_sigma = 0.01", "velocity_sigma = 0.0")]);
    rejected(
        "zero-velocity-sigma",
        &text,
        "vehicles[0].after.velocity_sigma",
        &["expected a standard deviation in m/s > 0", "found 0"],
    );
}

#[test]
fn negative_velocity_sigma() {
    let text = edit(&[("velocity_sigma = 0.01", "velocity_sigma = -0.01")]);
    rejected(
        "negative-velocity-sigma",
        &text,
        "vehicles[0].after.velocity_sigma",
        &["expected a standard deviation in m/s > 0", "found -0.01"],
    );
}

#[test]
fn zero_velocity_sigma_in_list() {
    let text = edit(&[(
        "velocity_sigma = 0.01",
        "velocity_sigma = [0.01, 0.0, 0.01]",
    )]);
    rejected(
        "zero-velocity-sigma-list",
        &text,
        "vehicles[0].after.velocity_sigma[1]",
        &["expected a standard deviation in m/s > 0", "found 0"],
    );
}

#[test]
fn negative_velocity_sigma_in_list() {
    let text = edit(&[(
        "velocity_sigma = 0.01",
        "velocity_sigma = [0.01, 0.01, -0.5]",
    )]);
    rejected(
        "negative-velocity-sigma-list",
        &text,
        "vehicles[0].after.velocity_sigma[2]",
        &["expected a standard deviation in m/s > 0", "found -0.5"],
    );
}

#[test]
fn velocity_sigma_list_of_wrong_length() {
    let text = edit(&[("velocity_sigma = 0.01", "velocity_sigma = [0.01, 0.01]")]);
    rejected(
        "velocity-sigma-length",
        &text,
        "vehicles[0].after.velocity_sigma",
        &["a list of 3", "found 2 value(s)"],
    );
}

#[test]
fn zero_angular_velocity_sigma() {
    let text = edit(&[(
        "angular_velocity_sigma = 0.01",
        "angular_velocity_sigma = 0",
    )]);
    rejected(
        "zero-angular-velocity-sigma",
        &text,
        "vehicles[0].after.angular_velocity_sigma",
        &["expected a standard deviation in rad/s > 0", "found 0"],
    );
}

#[test]
fn two_component_angular_velocity() {
    let text = edit(&[(
        "angular_velocity = [-1.10, 0.69, 0.27]",
        "angular_velocity = [-1.10, 0.69]",
    )]);
    rejected(
        "two-component-angular-velocity",
        &text,
        "vehicles[0].after.angular_velocity",
        &["expected 3 components", "found 2 component"],
    );
}

#[test]
fn wrong_frame() {
    let text = edit(&[("frame = \"body\"", "frame = \"world\"")]);
    rejected(
        "wrong-frame",
        &text,
        "vehicles[0].after.frame",
        &[
            "expected \"body\" (ISO 8855), \"sae\" (body, SAE J211 axes) or \"ground\"",
            "found \"world\"",
        ],
    );
}

// ---- speed and heading ----

#[test]
fn speed_min_above_max() {
    let text = edit(&[(
        "speed = { min = 0.0, max = 60.0 }",
        "speed = { min = 60.0, max = 0.0 }",
    )]);
    rejected(
        "speed-min-max",
        &text,
        "vehicles[0].speed",
        &["expected min ≤ max", "found min 60 > max 0"],
    );
}

#[test]
fn heading_min_above_max() {
    let text = edit(&[(
        "heading = { min = -90.0, max = 90.0 }",
        "heading = { min = 90.0, max = -90.0 }",
    )]);
    rejected(
        "heading-min-max",
        &text,
        "vehicles[0].heading",
        &["expected min ≤ max", "found min 90 > max -90"],
    );
}

#[test]
fn nan_speed_bound() {
    let text = edit(&[(
        "speed = { min = 0.0, max = 60.0 }",
        "speed = { min = 0.0, max = nan }",
    )]);
    rejected(
        "nan-speed-bound",
        &text,
        "vehicles[0].speed.max",
        &["expected a finite number (m/s)", "found NaN"],
    );
}

#[test]
fn nan_heading_bound() {
    let text = edit(&[(
        "heading = { min = -90.0, max = 90.0 }",
        "heading = { min = nan, max = 90.0 }",
    )]);
    rejected(
        "nan-heading-bound",
        &text,
        "vehicles[0].heading.min",
        &["expected a finite number (degrees)", "found NaN"],
    );
}

#[test]
fn missing_speed_bound() {
    let text = edit(&[("speed = { min = 0.0, max = 60.0 }", "speed = { min = 0.0 }")]);
    rejected(
        "missing-speed-bound",
        &text,
        "vehicles[0].speed.max",
        &["missing", "expected", "{ min, max }"],
    );
}

#[test]
fn string_for_heading() {
    let text = edit(&[("heading = 180.0", "heading = \"south\"")]);
    rejected(
        "string-heading",
        &text,
        "vehicles[1].heading",
        &["expected a number (degrees)", "found the string \"south\""],
    );
}

// ---- vehicles ----

#[test]
fn one_vehicle_only() {
    let text = &SEED[..second_vehicle()];
    rejected(
        "one-vehicle",
        text,
        "vehicles",
        &["expected exactly two [[vehicles]] tables", "found 1"],
    );
}

#[test]
fn three_vehicles() {
    let text = format!("{SEED}\n{}", &SEED[second_vehicle()..]);
    rejected(
        "three-vehicles",
        &text,
        "vehicles",
        &["expected exactly two [[vehicles]] tables", "found 3"],
    );
}

#[test]
fn missing_after_for_reconstruct() {
    // Vehicle 2's [vehicles.after] is the last table of the file.
    let after = cut_at("[vehicles.after]", second_vehicle());
    let text = &SEED[..after];
    rejected(
        "missing-after",
        text,
        "vehicles[1].after",
        &["missing", "post-impact velocity"],
    );
}

#[test]
fn inertia_with_two_components() {
    let text = edit(&[(
        "inertia = [2325.0, 14636.0, 18119.0]",
        "inertia = [2325.0, 14636.0]",
    )]);
    rejected(
        "inertia-two",
        &text,
        "vehicles[0].inertia",
        &["expected [roll, pitch, yaw] in kg·m²", "found 2 component"],
    );
}

// ---- evidence: run-out, departure, EDR, crush (docs/evidence.md) ----

/// A valid run-out of the truck (the tests below break one key of it).
const RUNOUT: &str = "distance = { value = 20.0, sigma = 0.5 }\ndrag = 0.7";

#[test]
fn the_seed_case_with_evidence_is_accepted_by_the_parser() {
    // The tests below break one thing each in these: unbroken, they must get
    // past the case file (whatever the fit makes of them).
    let text = truck_tables(&format!(
        "[vehicles.runout]\n{RUNOUT}\ngrade = {{ value = 0.02, sigma = 0.01 }}\n\
         rotation = {{ value = 90.0, sigma = 10.0 }}\n\n\
         [vehicles.edr]\ndelta_v = [-5.0, 2.0]\ndelta_v_sigma = [0.5, 0.3]"
    ))
    .replacen(
        "label = \"Truck\"",
        "label = \"Truck\"\ndeparture = { value = -20.0, sigma = 5.0 }\n\
         ees = { value = 8.0, sigma = 1.0 }",
        1,
    )
    .replacen(
        "label = \"Car\"",
        "label = \"Car\"\ndeformation_energy = { value = 40000.0, sigma = 8000.0 }",
        1,
    );
    let dir = test_dir("evidence-accepted");
    let file = dir.join("case.toml");
    std::fs::write(&file, &text).unwrap();
    let out = run([OsStr::new("reconstruct"), file.as_os_str()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn runout_without_distance() {
    rejected(
        "runout-no-distance",
        &truck_runout("drag = 0.7"),
        "vehicles[0].runout.distance",
        &["missing", "expected the CG's path", "{ value, sigma } in m"],
    );
}

#[test]
fn runout_distance_as_bare_number() {
    rejected(
        "runout-bare-distance",
        &truck_runout("distance = 20.0\ndrag = 0.7"),
        "vehicles[0].runout.distance",
        &[
            "expected a measurement { value, sigma } in m",
            "found the bare number 20",
            "evidence needs its standard deviation",
        ],
    );
}

#[test]
fn runout_negative_distance() {
    rejected(
        "runout-negative-distance",
        &truck_runout("distance = { value = -20.0, sigma = 0.5 }\ndrag = 0.7"),
        "vehicles[0].runout.distance.value",
        &["expected a run-out distance in m (> 0)", "found -20"],
    );
}

#[test]
fn runout_distance_sigma_zero() {
    rejected(
        "runout-distance-sigma-zero",
        &truck_runout("distance = { value = 20.0, sigma = 0.0 }\ndrag = 0.7"),
        "vehicles[0].runout.distance.sigma",
        &["expected a standard deviation in m > 0", "found 0"],
    );
}

#[test]
fn runout_distance_without_sigma() {
    rejected(
        "runout-distance-no-sigma",
        &truck_runout("distance = { value = 20.0 }\ndrag = 0.7"),
        "vehicles[0].runout.distance.sigma",
        &["missing", "expected a measurement { value, sigma } in m"],
    );
}

#[test]
fn runout_drag_with_friction() {
    rejected(
        "runout-drag-and-friction",
        &truck_runout(&format!("{RUNOUT}\nfriction = 0.8\nbraked = 1.0")),
        "vehicles[0].runout.drag",
        &[
            "given together with friction or braked",
            "expected either drag, or friction and braked",
        ],
    );
}

#[test]
fn runout_without_drag_or_friction() {
    rejected(
        "runout-no-drag",
        &truck_runout("distance = { value = 20.0, sigma = 0.5 }"),
        "vehicles[0].runout.drag",
        &[
            "missing",
            "expected a drag factor",
            "or friction and braked",
        ],
    );
}

#[test]
fn runout_friction_without_braked() {
    rejected(
        "runout-friction-no-braked",
        &truck_runout("distance = { value = 20.0, sigma = 0.5 }\nfriction = 0.8"),
        "vehicles[0].runout.braked",
        &[
            "missing",
            "expected the share of the weight on braked wheels",
            "drag = friction × braked",
        ],
    );
}

#[test]
fn runout_braked_above_one() {
    rejected(
        "runout-braked-above-one",
        &truck_runout("distance = { value = 20.0, sigma = 0.5 }\nfriction = 0.8\nbraked = 1.5"),
        "vehicles[0].runout.braked",
        &[
            "expected the share of the weight on braked wheels in (0, 1]",
            "found 1.5",
        ],
    );
}

#[test]
fn runout_negative_drag() {
    rejected(
        "runout-negative-drag",
        &truck_runout("distance = { value = 20.0, sigma = 0.5 }\ndrag = -0.7"),
        "vehicles[0].runout.drag",
        &["expected a drag factor (> 0)", "found -0.7"],
    );
}

#[test]
fn runout_drag_as_uniform_range() {
    rejected(
        "runout-uniform-drag",
        &truck_runout("distance = { value = 20.0, sigma = 0.5 }\ndrag = { uniform = [0.6, 0.8] }"),
        "vehicles[0].runout.drag",
        &[
            "expected a drag factor",
            "{ value, sigma }",
            "found a uniform range",
            "not accepted here",
        ],
    );
}

#[test]
fn runout_grade_above_one() {
    rejected(
        "runout-grade-1.5",
        &truck_runout(&format!("{RUNOUT}\ngrade = 1.5")),
        "vehicles[0].runout.grade",
        &["rise over run with |grade| < 1", "found 1.5"],
    );
}

#[test]
fn runout_grade_too_steep_downhill_to_stop() {
    // a = g (f cos α + sin α) with f = 0.3, G = −0.5: −1.754 m/s².
    rejected(
        "runout-grade-no-stop",
        &truck_runout("distance = { value = 20.0, sigma = 0.5 }\ndrag = 0.3\ngrade = -0.5"),
        "vehicles[0].runout.grade",
        &[
            "expected a grade the vehicle can stop on",
            "drag 0.3 on grade -0.5",
            "deceleration of -1.754 m/s² (≤ 0)",
        ],
    );
}

#[test]
fn runout_grade_sigma_zero() {
    rejected(
        "runout-grade-sigma-zero",
        &truck_runout(&format!(
            "{RUNOUT}\ngrade = {{ value = 0.05, sigma = 0.0 }}"
        )),
        "vehicles[0].runout.grade.sigma",
        &["expected a standard deviation > 0", "found 0"],
    );
}

#[test]
fn runout_rotation_as_bare_number() {
    rejected(
        "runout-bare-rotation",
        &truck_runout(&format!("{RUNOUT}\nrotation = 90.0")),
        "vehicles[0].runout.rotation",
        &[
            "expected a measurement { value, sigma } in degrees",
            "found the bare number 90",
        ],
    );
}

#[test]
fn unknown_key_in_runout() {
    rejected(
        "runout-unknown-key",
        &truck_runout(&format!("{RUNOUT}\nlength = 20.0")),
        "vehicles[0].runout.length",
        &["unknown key", "expected one of", "`distance`", "`drag`"],
    );
}

#[test]
fn departure_without_sigma() {
    rejected(
        "departure-no-sigma",
        &truck_keys("departure = { value = 30.0 }"),
        "vehicles[0].departure.sigma",
        &[
            "missing",
            "expected a measurement { value, sigma } in degrees",
        ],
    );
}

#[test]
fn departure_as_string() {
    rejected(
        "departure-string",
        &truck_keys("departure = \"north\""),
        "vehicles[0].departure",
        &[
            "expected a measurement { value, sigma } in degrees",
            "found the string \"north\"",
        ],
    );
}

#[test]
fn unknown_key_in_departure() {
    rejected(
        "departure-unknown-key",
        &truck_keys("departure = { value = 30.0, sigma = 5.0, mean = 30.0 }"),
        "vehicles[0].departure.mean",
        &[
            "unknown key",
            "expected a measurement { value, sigma } in degrees",
        ],
    );
}

#[test]
fn edr_delta_v_with_three_components() {
    rejected(
        "edr-three-components",
        &truck_tables("[vehicles.edr]\ndelta_v = [-5.0, 2.0, 0.1]\ndelta_v_sigma = 0.5"),
        "vehicles[0].edr.delta_v",
        &[
            "expected 2 components [longitudinal, lateral] in m/s",
            "found 3 component(s)",
        ],
    );
}

#[test]
fn edr_negative_delta_v_sigma() {
    rejected(
        "edr-negative-sigma",
        &truck_tables("[vehicles.edr]\ndelta_v = [-5.0, 2.0]\ndelta_v_sigma = -0.5"),
        "vehicles[0].edr.delta_v_sigma",
        &["expected a standard deviation in m/s > 0", "found -0.5"],
    );
}

#[test]
fn edr_negative_delta_v_sigma_in_list() {
    rejected(
        "edr-negative-sigma-list",
        &truck_tables("[vehicles.edr]\ndelta_v = [-5.0, 2.0]\ndelta_v_sigma = [0.5, -0.3]"),
        "vehicles[0].edr.delta_v_sigma[1]",
        &["expected a standard deviation in m/s > 0", "found -0.3"],
    );
}

#[test]
fn edr_without_delta_v_sigma() {
    rejected(
        "edr-no-sigma",
        &truck_tables("[vehicles.edr]\ndelta_v = [-5.0, 2.0]"),
        "vehicles[0].edr.delta_v_sigma",
        &[
            "missing",
            "expected a standard deviation in m/s (> 0)",
            "a list of 2",
        ],
    );
}

#[test]
fn edr_without_delta_v() {
    rejected(
        "edr-no-delta-v",
        &truck_tables("[vehicles.edr]\ndelta_v_sigma = 0.5"),
        "vehicles[0].edr.delta_v",
        &["missing", "expected [longitudinal, lateral] in m/s"],
    );
}

#[test]
fn ees_with_deformation_energy() {
    rejected(
        "ees-and-energy",
        &truck_keys(
            "ees = { value = 8.0, sigma = 1.0 }\ndeformation_energy = { value = 90000.0, sigma = 10000.0 }",
        ),
        "vehicles[0].deformation_energy",
        &["given together with ees", "expected one of them"],
    );
}

#[test]
fn ees_zero() {
    rejected(
        "ees-zero",
        &truck_keys("ees = { value = 0.0, sigma = 1.0 }"),
        "vehicles[0].ees.value",
        &[
            "expected an energy-equivalent speed in m/s (> 0)",
            "found 0",
        ],
    );
}

#[test]
fn ees_negative() {
    rejected(
        "ees-negative",
        &truck_keys("ees = { value = -8.0, sigma = 1.0 }"),
        "vehicles[0].ees.value",
        &[
            "expected an energy-equivalent speed in m/s (> 0)",
            "found -8",
        ],
    );
}

#[test]
fn negative_deformation_energy() {
    rejected(
        "energy-negative",
        &truck_keys("deformation_energy = { value = -100.0, sigma = 10.0 }"),
        "vehicles[0].deformation_energy.value",
        &["expected a deformation energy in J (≥ 0)", "found -100"],
    );
}

#[test]
fn ees_as_uniform_range() {
    rejected(
        "ees-uniform",
        &truck_keys("ees = { uniform = [6.0, 10.0] }"),
        "vehicles[0].ees",
        &[
            "expected a measurement { value, sigma } in m/s",
            "found a uniform range { uniform = [lo, hi] }",
            "not accepted here",
        ],
    );
}

#[test]
fn ees_as_bounds() {
    rejected(
        "ees-bounds",
        &truck_keys("ees = { min = 6.0, max = 10.0 }"),
        "vehicles[0].ees",
        &[
            "expected a measurement { value, sigma } in m/s",
            "found bounds { min, max }",
        ],
    );
}

#[test]
fn evidence_of_one_vehicle_does_not_stand_in_for_the_other() {
    // The truck has a run-out; the car has neither [vehicles.after] nor any
    // evidence: still the error of `missing_after_for_reconstruct`.
    let text = truck_runout(RUNOUT);
    let after = text
        .rfind("[vehicles.after]")
        .expect("the car's [vehicles.after]");
    rejected(
        "evidence-other-vehicle",
        &text[..after],
        "vehicles[1].after",
        &["missing", "post-impact velocity", "scene evidence"],
    );
}

// ---- model ----

#[test]
fn wrong_model() {
    let text = edit(&[("model = \"rigid3d\"", "model = \"rigid2d\"")]);
    rejected(
        "wrong-model",
        &text,
        "model",
        &["expected \"rigid3d\"", "found \"rigid2d\""],
    );
}

#[test]
fn number_for_model() {
    let text = edit(&[("model = \"rigid3d\"", "model = 3")]);
    rejected(
        "number-model",
        &text,
        "model",
        &["expected a string", "found 3"],
    );
}

// ---- impact ----

#[test]
fn zero_impulse_sigma() {
    let text = edit(&[("sigma = 50.0", "sigma = 0.0")]);
    rejected(
        "zero-impulse-sigma",
        &text,
        "impact.impulse.sigma",
        &["expected a standard deviation in N·s (> 0)", "found 0"],
    );
}

#[test]
fn negative_impulse_sigma() {
    let text = edit(&[("sigma = 50.0", "sigma = -50.0")]);
    rejected(
        "negative-impulse-sigma",
        &text,
        "impact.impulse.sigma",
        &["expected a standard deviation in N·s (> 0)", "found -50"],
    );
}

#[test]
fn restitution_above_one() {
    let text = edit(&[("[impact]\n", "[impact]\nrestitution = 1.5\n")]);
    rejected(
        "restitution",
        &text,
        "impact.restitution",
        &["expected a restitution within [0, 1]", "found 1.5"],
    );
}

// ---- files ----

#[test]
fn nonexistent_case_file() {
    let dir = test_dir("nonexistent");
    let file = dir.join("no-such-case.toml");
    for command in ["reconstruct", "forward"] {
        let out = run([OsStr::new(command), file.as_os_str()]);
        assert_bad(&out, &[&file.display().to_string(), "cannot read the file"]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- forward ----

#[test]
fn forward_on_unknown_speeds() {
    let file = seed_path();
    let out = run([OsStr::new("forward"), file.as_os_str()]);
    assert_bad(
        &out,
        &[
            &file.display().to_string(),
            "`vehicles[0].speed`",
            "forward needs a known speed",
        ],
    );
}

#[test]
fn forward_on_unknown_heading() {
    let text = edit(&[
        (
            "speed = { min = 0.0, max = 60.0 }      # m/s, unknown",
            "speed = 19.44",
        ),
        ("speed = { min = 0.0, max = 60.0 }", "speed = 25.0"),
    ]);
    rejected_by(
        "forward",
        "forward-unknown-heading",
        &text,
        "`vehicles[0].heading`",
        &["forward needs a known heading"],
    );
}

/// Runs `forward` on the forward example with `args`; checks that it is
/// rejected naming each of `needles` and that `OUT` was not written.
fn forward_rejected(test: &str, args: &[&str], needles: &[&str]) {
    let dir = test_dir(test);
    let out_file = dir.join("out.toml");
    let example = forward_example_path();
    let mut argv: Vec<&OsStr> = vec![OsStr::new("forward"), example.as_os_str()];
    for a in args {
        argv.push(if *a == "OUT" {
            out_file.as_os_str()
        } else {
            OsStr::new(a)
        });
    }
    let out = run(&argv);
    assert_bad(&out, needles);
    assert!(!out_file.exists(), "{} was written", out_file.display());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn forward_write_case_without_noise() {
    forward_rejected(
        "forward-no-noise",
        &["--write-case", "OUT"],
        &["--noise", "missing", "--write-case needs --noise"],
    );
}

#[test]
fn forward_zero_noise_without_sigma() {
    forward_rejected(
        "forward-no-sigma",
        &["--write-case", "OUT", "--noise", "0"],
        &[
            "--sigma",
            "expected the σ to write into the case (> 0)",
            "found 0",
        ],
    );
}

#[test]
fn forward_nan_noise() {
    forward_rejected(
        "forward-nan-noise",
        &["--write-case", "OUT", "--noise", "nan"],
        &["--noise", "expected a standard deviation ≥ 0", "found NaN"],
    );
}

#[test]
fn forward_speed_bounds_with_one_value() {
    forward_rejected(
        "forward-speed-bounds",
        &[
            "--write-case",
            "OUT",
            "--noise",
            "0.05",
            "--speed-bounds",
            "5",
        ],
        &["--speed-bounds", "expected MIN,MAX in m/s", "found \"5\""],
    );
}

#[test]
fn forward_speed_bounds_with_one_value_without_write_case() {
    forward_rejected(
        "forward-speed-bounds-alone",
        &["--speed-bounds", "5"],
        &["--speed-bounds", "expected MIN,MAX in m/s", "found \"5\""],
    );
}

#[test]
fn forward_speed_bounds_reversed() {
    forward_rejected(
        "forward-speed-bounds-reversed",
        &[
            "--write-case",
            "OUT",
            "--noise",
            "0.05",
            "--speed-bounds",
            "60,0",
        ],
        &["--speed-bounds", "expected finite MIN < MAX", "found 60,0"],
    );
}

#[test]
fn forward_write_case_into_missing_directory() {
    let dir = test_dir("forward-missing-dir");
    let out_file = dir.join("no-such-dir").join("out.toml");
    let out = run([
        OsStr::new("forward"),
        forward_example_path().as_os_str(),
        OsStr::new("--write-case"),
        out_file.as_os_str(),
        OsStr::new("--noise"),
        OsStr::new("0.05"),
    ]);
    assert_bad(
        &out,
        &[
            "--write-case",
            &out_file.display().to_string(),
            "expected a file in an existing directory",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- encoding ----

#[test]
fn file_that_is_not_utf8() {
    // A Latin-1 "é" (byte 0xE9) in the truck's label, line 24: `label = "Tru`
    // is 12 characters, so the bad byte is column 13.
    let text = edit(&[("label = \"Truck\"", "label = \"Tru\u{0}ck\"")]);
    let at = text.find('\u{0}').unwrap();
    let mut bytes = text.into_bytes();
    bytes[at] = 0xE9;
    let dir = test_dir("not-utf8");
    let file = dir.join("case.toml");
    std::fs::write(&file, &bytes).unwrap();
    let report = dir.join("report.html");
    for args in [
        vec![OsStr::new("reconstruct"), file.as_os_str()],
        vec![OsStr::new("validate"), file.as_os_str()],
        vec![
            OsStr::new("report"),
            file.as_os_str(),
            OsStr::new("-o"),
            report.as_os_str(),
        ],
    ] {
        let out = run(&args);
        assert_bad(
            &out,
            &[
                &file.display().to_string(),
                "not UTF-8",
                "line 24, column 13",
                &format!("(byte {at})"),
            ],
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- ranges: the impossible is refused naming the accepted range ----

#[test]
fn protocol_road_friction_out_of_range() {
    for (value, found) in [
        ("9223372036854775808", "found 9.223372036854776e18"),
        ("-5", "found -5"),
        ("1e18", "found 1e18"),
        ("0", "found 0"),
    ] {
        let text = edit(&[("road_friction = 0.8", &format!("road_friction = {value}"))]);
        for command in ["reconstruct", "validate"] {
            rejected_by(
                command,
                "road-friction",
                &text,
                "`protocol.road_friction`",
                &[
                    "expected a tyre–road friction coefficient within (0, 5]",
                    found,
                    "line 18, column 1",
                ],
            );
        }
    }
}

#[test]
fn protocol_values_not_finite() {
    let text = edit(&[("road_friction = 0.8", "road_friction = nan")]);
    rejected(
        "road-friction-nan",
        &text,
        "protocol.road_friction",
        &["finite number", "found NaN"],
    );
    let text = edit(&[("restitution = 0.04", "restitution = 1.5")]);
    rejected(
        "protocol-restitution",
        &text,
        "protocol.restitution",
        &["expected a restitution within [0, 1]", "found 1.5"],
    );
}

#[test]
fn absurd_runout_values() {
    for (keys, key, expected) in [
        (
            "distance = { value = 20.0, sigma = 0.5 }\ndrag = 0.7\nrotation = { value = 1e160, sigma = 10.0 }",
            "vehicles[0].runout.rotation.value",
            &["within [-7200, 7200] degrees", "found 1e160"][..],
        ),
        (
            "distance = { value = 20.0, sigma = 0.5 }\ndrag = 1e308",
            "vehicles[0].runout.drag",
            &["expected a drag factor within (0, 5]", "found 1e308"],
        ),
        (
            "distance = { value = 1e308, sigma = 0.5 }\ndrag = 0.7",
            "vehicles[0].runout.distance.value",
            &["within (0, 100000] m", "found 1e308"],
        ),
        (
            "distance = { value = 20.0, sigma = 1e308 }\ndrag = 0.7",
            "vehicles[0].runout.distance.sigma",
            &["no larger than 100000", "found 1e308"],
        ),
        (
            "distance = { value = 20.0, sigma = 0.5 }\nfriction = 1e18\nbraked = 1.0",
            "vehicles[0].runout.friction",
            &["within (0, 5]", "found 1e18"],
        ),
    ] {
        rejected("absurd-runout", &truck_runout(keys), key, expected);
    }
}

#[test]
fn absurd_vehicle_values() {
    for (from, to, key, expected) in [
        (
            "mass = 2895.0",
            "mass = 1e11",
            "vehicles[0].mass",
            &["expected a mass within (0, 1e10] kg", "found 1e11"][..],
        ),
        (
            "mass = 2895.0",
            "mass = { uniform = [2000.0, 1e11] }",
            "vehicles[0].mass.uniform[1]",
            &["within (0, 1e10] kg", "found 1e11"],
        ),
        (
            "velocity = [7.64, -3.13, 0.40]",
            "velocity = [7.64, -3.13e300, 0.40]",
            "vehicles[0].after.velocity[1]",
            &["within [-350, 350] m/s", "found -3.13e300"],
        ),
        (
            "velocity_sigma = 0.01",
            "velocity_sigma = 1e308",
            "vehicles[0].after.velocity_sigma",
            &["no larger than 700"],
        ),
        (
            "speed = { min = 0.0, max = 60.0 }",
            "speed = { min = 0.0, max = 1e308 }",
            "vehicles[0].speed.max",
            &["within [-350, 350] m/s"],
        ),
        (
            "heading = { min = -90.0, max = 90.0 }",
            "heading = { min = -1e160, max = 90.0 }",
            "vehicles[0].heading.min",
            &["within [-720, 720] degrees"],
        ),
        (
            "inertia = [2325.0, 14636.0, 18119.0]",
            "inertia = [2325.0, 14636.0, 1e300]",
            "vehicles[0].inertia[2]",
            &["within (0, 1e14] kg·m²"],
        ),
        (
            "angular_velocity = [-1.10, 0.69, 0.27]",
            "angular_velocity = [-1.10, 0.69, 1e9]",
            "vehicles[0].after.angular_velocity[2]",
            &["within [-1000, 1000] rad/s"],
        ),
        (
            "impulse = { value = 35300.0, sigma = 50.0 }",
            "impulse = { value = 1e200, sigma = 50.0 }",
            "impact.impulse.value",
            &["within (0, 1e13] N·s"],
        ),
    ] {
        rejected("absurd-vehicle", &edit(&[(from, to)]), key, expected);
    }
}

// ---- ranges: the implausible is accepted with a warning ----

/// Runs `validate` on `text`: not bad input; returns stderr.
fn accepted(test: &str, text: &str) -> String {
    let dir = test_dir(test);
    let file = dir.join("case.toml");
    std::fs::write(&file, text).unwrap();
    let out = run([OsStr::new("validate"), file.as_os_str()]);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_ne!(out.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
    stderr
}

#[test]
fn implausible_values_warn_and_are_accepted() {
    for (from, to, needles) in [
        // A fixed barrier modelled as a huge mass.
        (
            "mass = 2895.0",
            "mass = 1e7",
            &[
                "warning",
                "key `vehicles[0].mass`",
                "1e7 is outside the usual 50–60000 kg",
                "line 25, column 1",
            ][..],
        ),
        // 10⁶ t.
        (
            "mass = 2895.0",
            "mass = 1e9",
            &["warning", "`vehicles[0].mass`"],
        ),
        (
            "velocity = [7.64, -3.13, 0.40]",
            "velocity = [120.0, -3.13, 0.40]",
            &[
                "warning",
                "`vehicles[0].after.velocity[0]`",
                "outside the usual -100–100 m/s",
            ],
        ),
        (
            "road_friction = 0.8",
            "road_friction = 0.02",
            &["warning", "`protocol.road_friction`"],
        ),
    ] {
        let stderr = accepted("implausible", &edit(&[(from, to)]));
        for n in needles {
            assert!(
                stderr.contains(n),
                "stderr does not contain {n:?}:\n{stderr}"
            );
        }
    }
}

#[test]
fn plausible_values_do_not_warn() {
    // A 44 t truck on ice: nothing unusual.
    let text = edit(&[
        ("mass = 2895.0", "mass = 44000.0"),
        ("road_friction = 0.8", "road_friction = 0.05"),
    ]);
    let stderr = accepted("plausible", &text);
    assert!(!stderr.contains("warning"), "{stderr}");
    let stderr = accepted("seed-plausible", SEED);
    assert!(!stderr.contains("warning"), "{stderr}");
}

// ---- long keys and lines are shortened ----

#[test]
fn a_20000_part_dotted_key_is_not_echoed() {
    let key = format!("a{}", ".b".repeat(20_000));
    let text = format!("{key} = 1\n{SEED}");
    let stderr = rejected_by("reconstruct", "long-dotted", &text, "line 1", &["…"]);
    assert!(stderr.len() < 2_000, "{} bytes:\n{stderr}", stderr.len());
    for line in stderr.lines() {
        assert!(
            line.chars().count() <= 200,
            "a line of {} characters",
            line.chars().count()
        );
    }
}

#[test]
fn a_long_unknown_key_is_shortened() {
    let long = "k".repeat(500);
    let text = edit(&[(
        "model = \"rigid3d\"",
        &format!("model = \"rigid3d\"\n{long} = 1"),
    )]);
    let stderr = rejected_by(
        "reconstruct",
        "long-key",
        &text,
        "unknown key; expected one of",
        &["…`", "line 11, column 1"],
    );
    assert!(!stderr.contains(&long), "{stderr}");
    let key = stderr.split('`').nth(1).expect("a key in backquotes");
    assert_eq!(key.chars().count(), 120, "{key}");
}

#[test]
fn unknown_key_and_wrong_type_are_located() {
    rejected(
        "unknown-located",
        &edit(&[("label = \"Car\"", "label = \"Car\"\ncolour = \"red\"")]),
        "vehicles[1].colour",
        &[
            "unknown key; expected one of `label`, `kind`, `mass`",
            "line 39, column 1",
        ],
    );
    rejected(
        "wrong-type-located",
        &edit(&[(
            "velocity = [7.64, -3.13, 0.40]",
            "velocity = [7.64, \"x\", 0.40]",
        )]),
        "vehicles[0].after.velocity[1]",
        &[
            "expected a bare number in m/s, as `vehicles[0].after.velocity[0]`",
            "never mixed; found the string \"x\"",
            "line 32, column 19",
        ],
    );
}

#[test]
fn a_long_string_value_is_shortened() {
    let long = "x".repeat(5_000);
    let text = edit(&[("model = \"rigid3d\"", &format!("model = \"{long}\""))]);
    let stderr = rejected("long-model", &text, "model", &["expected \"rigid3d\"", "…"]);
    assert!(stderr.len() < 500, "{} bytes:\n{stderr}", stderr.len());
}

#[test]
fn an_integer_beyond_64_bits() {
    let text = edit(&[("mass = 2895.0", "mass = 9223372036854775808")]);
    rejected(
        "integer-64",
        &text,
        "vehicles[0].mass",
        &[
            "expected a number, found the integer 9223372036854775808, beyond the 64-bit range",
            "line 25, column 1",
        ],
    );
}

// ---- [scene] grade and friction zones ----

/// The seed text with a `[scene]` table holding `keys` (the seed has none).
fn with_scene(keys: &str) -> String {
    format!("{SEED}\n[scene]\n{keys}\n")
}

const SQUARE: &str = "polygon = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]";

#[test]
fn bad_grades_name_the_key_and_the_form() {
    for (keys, key, expected) in [
        (
            "grade = 0.05",
            "scene.grade",
            &[
                "expected { x = G_X, y = G_Y }",
                "rise over run",
                "a single number has no direction",
                "found 0.05",
            ][..],
        ),
        (
            "grade = \"5 %\"",
            "scene.grade",
            &[
                "expected { x = G_X, y = G_Y }",
                "a percentage",
                "is not a form of this key",
            ],
        ),
        (
            "grade = { percent = 5.0, direction = 90.0 }",
            "scene.grade.direction",
            &["unknown key", "[\"x\", \"y\"]"],
        ),
        (
            "grade = { x = 0.03 }",
            "scene.grade.y",
            &["missing", "rise over run along Y"],
        ),
        (
            "grade = { x = nan, y = 0.0 }",
            "scene.grade.x",
            &["expected a grade", "found NaN"],
        ),
        (
            "grade = { x = \"3 %\", y = 0.0 }",
            "scene.grade.x",
            &["expected a grade", "the string \"3 %\""],
        ),
        (
            "grade = { x = 1.5, y = 0.0 }",
            "scene.grade.x",
            &["within (-1, 1)", "found 1.5"],
        ),
        (
            "grade = { x = 0.7, y = 0.8 }",
            "scene.grade",
            &["the magnitude of a grade within [0, 1]", "found 1.063"],
        ),
        (
            "zone_blend = -1.0",
            "scene.zone_blend",
            &["a zone blend width within [0, 100] m", "found -1"],
        ),
    ] {
        rejected("scene-grade", &with_scene(keys), key, expected);
    }
}

#[test]
fn bad_friction_zones_name_the_key_and_the_expectation() {
    let zone = |body: &str| with_scene(&format!("[[scene.zones]]\n{body}"));
    for (body, key, expected) in [
        (
            "polygon = [[0.0, 0.0], [1.0, 0.0]]\nfriction = 0.4".to_string(),
            "scene.zones[0].polygon",
            &["at least three", "found 2 vertex(es)"][..],
        ),
        (
            "polygon = [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]\nfriction = 0.4".into(),
            "scene.zones[0].polygon",
            &["non-zero area", "found an area of 0 m²"],
        ),
        (
            // A bow tie (area 6 m², not 0): edges 0 and 2 cross at (0.8, 0.8).
            "polygon = [[0.0, 0.0], [4.0, 4.0], [4.0, 0.0], [0.0, 1.0]]\nfriction = 0.4".into(),
            "scene.zones[0].polygon",
            &["a simple polygon", "edges 0", "and 2", "crossing"],
        ),
        (
            "polygon = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]\nfriction = 0.4".into(),
            "scene.zones[0].polygon",
            &["a simple polygon", "meeting or crossing"],
        ),
        (
            "polygon = [[0.0, 0.0], [nan, 0.0], [1.0, 1.0]]\nfriction = 0.4".into(),
            "scene.zones[0].polygon[1][0]",
            &["a finite number (m)", "found NaN"],
        ),
        (
            "polygon = [[0.0, 0.0], [1.0, 0.0, 3.0], [1.0, 1.0]]\nfriction = 0.4".into(),
            "scene.zones[0].polygon[1]",
            &["a vertex [x, y] in m", "found 3 component(s)"],
        ),
        (
            "polygon = [0.0, 1.0, 2.0]\nfriction = 0.4".into(),
            "scene.zones[0].polygon[0]",
            &["a vertex [x, y] in m", "found 0"],
        ),
        (
            "friction = 0.4".into(),
            "scene.zones[0].polygon",
            &["missing", "the zone's vertices in order"],
        ),
        (
            SQUARE.into(),
            "scene.zones[0].friction",
            &["missing", "friction coefficient μ, a number"],
        ),
        (
            format!("{SQUARE}\nfriction = 0.0"),
            "scene.zones[0].friction",
            &["(> 0)", "found 0"],
        ),
        (
            format!("{SQUARE}\nfriction = -0.3"),
            "scene.zones[0].friction",
            &["(> 0)", "found -0.3"],
        ),
        (
            format!("{SQUARE}\nfriction = inf"),
            "scene.zones[0].friction",
            &["friction coefficient μ, a number (> 0)", "found inf"],
        ),
        (
            format!("{SQUARE}\nfriction = 7.0"),
            "scene.zones[0].friction",
            &["within (0, 5]", "found 7"],
        ),
        (
            format!("{SQUARE}\nfriction = {{ value = 0.4, sigma = 0.05 }}"),
            "scene.zones[0].friction",
            &["a known friction coefficient", "not fitted yet"],
        ),
    ] {
        rejected("scene-zone", &zone(&body), key, expected);
    }
    // The second zone is named by its index.
    let text = with_scene(&format!(
        "[[scene.zones]]\n{SQUARE}\nfriction = 0.4\n\n[[scene.zones]]\n{SQUARE}\nfriction = 0.0"
    ));
    rejected("scene-zone-1", &text, "scene.zones[1].friction", &["(> 0)"]);
}

#[test]
fn an_unknown_zone_key_is_refused_naming_it() {
    let text = with_scene(&format!(
        "[[scene.zones]]\n{SQUARE}\nfriction = 0.4\nblend = 1.0"
    ));
    rejected(
        "scene-zone-key",
        &text,
        "scene.zones[0].blend",
        &["unknown key", "polygon", "friction"],
    );
}

#[test]
fn grade_and_zones_without_rest_poses_warn_as_unused() {
    // The seed case has no [vehicles.rest]: the keys are valid but unused.
    let text = with_scene(&format!(
        "grade = {{ x = 0.35, y = 0.0 }}\nzone_blend = 0.5\n\n[[scene.zones]]\n{SQUARE}\nfriction = 0.4"
    ));
    let stderr = accepted("scene-unused", &text);
    for n in [
        "`scene.grade.x`",
        "0.35 is outside the usual -0.3–0.3",
        "`scene.grade`",
        "`scene.zones`",
        "given without any [vehicles.rest]",
        "not used",
    ] {
        assert!(
            stderr.contains(n),
            "stderr does not contain {n:?}:\n{stderr}"
        );
    }
    let stderr = accepted("scene-blend-unused", &with_scene("zone_blend = 0.5"));
    assert!(
        stderr.contains("`scene.zone_blend`") && stderr.contains("given without [[scene.zones]]"),
        "{stderr}"
    );
}
