//! Outputs on the command line: no command overwrites its input (by any
//! link) or an existing file without `--force`, leaves a temporary file
//! behind, or panics when stdout is a closed pipe or a full device.

use std::fs;
use std::io::Read;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const EXAMPLE: &str = include_str!("../cases/forward-example.toml");

fn seed_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/seed-table1.toml")
}

/// A fresh directory of this test holding `case.toml`, a copy of the forward example.
fn test_dir(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("precrash-cli-files-{}-{test}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).expect("create the test directory");
    fs::write(dir.join("case.toml"), EXAMPLE).unwrap();
    dir
}

fn precrash(dir: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_precrash"));
    c.current_dir(dir);
    c
}

fn run(dir: &Path, args: &[&str]) -> Output {
    precrash(dir).args(args).output().expect("run precrash")
}

/// `forward case.toml --write-case OUT` with exact data, and `extra`.
fn write_case(dir: &Path, out: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "forward",
        "case.toml",
        "--write-case",
        out,
        "--noise",
        "0",
        "--sigma",
        "0.1",
    ];
    args.extend_from_slice(extra);
    run(dir, &args)
}

/// The names in `dir`, sorted (dot files included: a temporary file shows).
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Exit 2, nothing on stdout, no panic, and stderr naming each of `needles`.
fn assert_refused(out: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        out.stdout.is_empty(),
        "stdout: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    for n in needles {
        assert!(err.contains(n), "{n:?} not in {err}");
    }
}

#[test]
fn write_case_onto_its_own_input_is_refused_through_any_link() {
    let dir = test_dir("own-input");
    fs::hard_link(dir.join("case.toml"), dir.join("hard.toml")).unwrap();
    std::os::unix::fs::symlink("case.toml", dir.join("soft.toml")).unwrap();
    let before = names(&dir);
    for target in ["case.toml", "./case.toml", "hard.toml", "soft.toml"] {
        for force in [&[][..], &["--force"][..]] {
            let out = write_case(&dir, target, force);
            assert_refused(&out, &["--write-case", target, "other than the input"]);
            assert_eq!(fs::read(dir.join("case.toml")).unwrap(), EXAMPLE.as_bytes());
            assert_eq!(names(&dir), before, "{target} {force:?}");
        }
    }
    assert!(
        fs::symlink_metadata(dir.join("soft.toml"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    // Nor appended to through stdout.
    let file = fs::OpenOptions::new()
        .append(true)
        .open(dir.join("case.toml"))
        .unwrap();
    let out = precrash(&dir)
        .args(["forward", "case.toml"])
        .stdout(file)
        .output()
        .unwrap();
    assert_refused(&out, &["stdout", "other than the input case.toml"]);
    assert_eq!(fs::read(dir.join("case.toml")).unwrap(), EXAMPLE.as_bytes());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn an_existing_file_is_replaced_only_with_force() {
    let dir = test_dir("force");
    let fresh = write_case(&dir, "fresh.toml", &[]);
    assert_eq!(fresh.status.code(), Some(0));
    let fresh = fs::read_to_string(dir.join("fresh.toml")).unwrap();
    assert!(fresh.contains("[truth]"), "{fresh}");

    fs::write(dir.join("out.toml"), "old").unwrap();
    let out = write_case(&dir, "out.toml", &[]);
    assert_refused(&out, &["--write-case", "out.toml", "exists", "--force"]);
    assert_eq!(fs::read_to_string(dir.join("out.toml")).unwrap(), "old");

    let out = write_case(&dir, "out.toml", &["--force"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(!out.stdout.is_empty(), "the forward report is printed");
    assert_eq!(fs::read_to_string(dir.join("out.toml")).unwrap(), fresh);
    assert_eq!(names(&dir), ["case.toml", "fresh.toml", "out.toml"]);

    // Through a symbolic link to another file: that file is replaced, the
    // link stays.
    fs::write(dir.join("target.toml"), "old").unwrap();
    std::os::unix::fs::symlink("target.toml", dir.join("link.toml")).unwrap();
    let out = write_case(&dir, "link.toml", &[]);
    assert_refused(&out, &["--force"]);
    let out = write_case(&dir, "link.toml", &["--force"]);
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(fs::read_to_string(dir.join("target.toml")).unwrap(), fresh);
    assert!(
        fs::symlink_metadata(dir.join("link.toml"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(
        names(&dir),
        [
            "case.toml",
            "fresh.toml",
            "link.toml",
            "out.toml",
            "target.toml"
        ]
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn samples_and_report_refuse_an_existing_file_before_any_work() {
    let dir = test_dir("samples");
    fs::write(dir.join("s.csv"), "old").unwrap();
    fs::write(dir.join("r.html"), "old").unwrap();
    // The case is broken: the output's refusal shows it came first.
    fs::write(dir.join("broken.toml"), "name = ").unwrap();
    let out = run(
        &dir,
        &[
            "reconstruct",
            "broken.toml",
            "--mc",
            "2",
            "--samples",
            "s.csv",
        ],
    );
    assert_refused(&out, &["--samples", "s.csv", "--force"]);
    let out = run(&dir, &["report", "broken.toml", "-o", "r.html"]);
    assert_refused(&out, &["--output", "r.html", "--force"]);
    assert_eq!(fs::read_to_string(dir.join("s.csv")).unwrap(), "old");
    assert_eq!(fs::read_to_string(dir.join("r.html")).unwrap(), "old");

    // With --force the samples are replaced: a header and two rows.
    let seed = seed_path();
    let out = run(
        &dir,
        &[
            "reconstruct",
            seed.to_str().unwrap(),
            "--mc",
            "2",
            "--no-profile",
            "--quiet",
            "--samples",
            "s.csv",
            "--force",
        ],
    );
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    assert!(matches!(out.status.code(), Some(0 | 1)), "{out:?}");
    let csv = fs::read_to_string(dir.join("s.csv")).unwrap();
    assert!(csv.starts_with("sample,ok,chi2,"), "{csv}");
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert_eq!(names(&dir), ["broken.toml", "case.toml", "r.html", "s.csv"]);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_full_device_fails_at_once_with_a_message() {
    let dir = test_dir("full");
    // The case is broken: failing on /dev/full and not on the case shows
    // that the output is checked before the case is read or anything computed.
    fs::write(dir.join("broken.toml"), "name = ").unwrap();
    let out = run(&dir, &["report", "broken.toml", "-o", "/dev/full"]);
    assert_refused(&out, &["--output", "/dev/full", "No space left"]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("broken.toml"));
    let out = write_case(&dir, "/dev/full", &[]);
    assert_refused(&out, &["--write-case", "/dev/full", "No space left"]);

    // Stdout on /dev/full, for each command that prints.
    let seed = seed_path();
    let seed = seed.to_str().unwrap();
    for args in [
        &["forward", "case.toml"][..],
        &["reconstruct", seed, "--no-profile"][..],
        &["validate", seed][..],
        &["fit-theta", seed][..],
        &["reconstruct", "broken.toml"][..],
    ] {
        let full = fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = precrash(&dir).args(args).stdout(full).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            err.contains("stdout") && err.contains("No space left"),
            "{args:?}: {err}"
        );
    }
    assert_eq!(names(&dir), ["broken.toml", "case.toml"]);
    let _ = fs::remove_dir_all(&dir);
}

/// Runs `args` with stdout a pipe whose reader is closed at once.
fn closed_pipe(dir: &Path, args: &[&str]) -> Output {
    let mut child = precrash(dir)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run precrash");
    drop(child.stdout.take());
    child.wait_with_output().expect("wait for precrash")
}

#[test]
fn a_closed_pipe_ends_quietly_with_the_answers_exit_code() {
    let dir = test_dir("pipe");
    let seed = seed_path();
    let seed = seed.to_str().unwrap();
    for args in [
        &["reconstruct", seed, "--no-profile"][..],
        &["reconstruct", seed, "--no-profile", "--json"][..],
        &["validate", seed][..],
        &["forward", "case.toml"][..],
    ] {
        let answer = run(&dir, args);
        assert!(!answer.stdout.is_empty());
        let code = answer.status.code();
        assert!(matches!(code, Some(0 | 1)), "{args:?}: {answer:?}");
        let out = closed_pipe(&dir, args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), code, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        // The same messages as with a reader: none about the pipe.
        assert_eq!(err, String::from_utf8_lossy(&answer.stderr), "{args:?}");
    }
    // The case file is written all the same.
    let out = closed_pipe(
        &dir,
        &[
            "forward",
            "case.toml",
            "--write-case",
            "out.toml",
            "--noise",
            "0",
            "--sigma",
            "0.1",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    assert!(
        fs::read_to_string(dir.join("out.toml"))
            .unwrap()
            .contains("[truth]")
    );
    assert_eq!(names(&dir), ["case.toml", "out.toml"]);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_fifo_is_written_straight_and_stays_a_fifo() {
    let dir = test_dir("fifo");
    let fifo = dir.join("pipe");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut s = String::new();
            fs::File::open(&fifo)
                .unwrap()
                .read_to_string(&mut s)
                .unwrap();
            s
        })
    };
    // No --force: a FIFO is not a file to keep.
    let out = write_case(&dir, "pipe", &[]);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let text = reader.join().unwrap();
    assert!(text.contains("[truth]"), "{text}");
    assert!(fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert_eq!(names(&dir), ["case.toml", "pipe"]);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn an_output_that_cannot_be_created_fails_at_once() {
    let dir = test_dir("where");
    fs::create_dir(dir.join("sub")).unwrap();
    let out = write_case(&dir, "sub", &["--force"]);
    assert_refused(&out, &["--write-case", "sub", "directory"]);
    let out = write_case(&dir, "no/such/out.toml", &[]);
    assert_refused(
        &out,
        &["--write-case", "no/such/out.toml", "existing directory"],
    );
    let out = write_case(&dir, "-", &[]);
    assert_refused(&out, &["--write-case", "stdout"]);
    // A file in place of a directory: no file can be created below it.
    let out = write_case(&dir, "case.toml/out.toml", &[]);
    assert_refused(&out, &["--write-case", "case.toml/out.toml"]);
    assert_eq!(names(&dir), ["case.toml", "sub"]);
    assert!(names(&dir.join("sub")).is_empty());
    let _ = fs::remove_dir_all(&dir);
}
