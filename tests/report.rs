//! `precrash report`: the self-contained HTML report (docs/report.md).
//!
//! The report of `cases/seed-table1.toml` is checked for its sections and
//! SVG figures, for holding nothing external, for carrying the exact input
//! file and its hash, and for showing the numbers `reconstruct` computes. The
//! χ² profile over θ is checked against the linearised σ_θ (a second method:
//! refits against the Jacobian), the sketch against the case's length and
//! width (to scale), and bad input against the usual contract (exit 2, the
//! file and key named, nothing written).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use precrash::case;
use precrash::estimation::{Settings, reconstruct};
use precrash::internals::outer;
use precrash::internals::problem::Problem;
use precrash::report::profile::{self, End, ProfileSettings};

const SEED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/seed-table1.toml");
const SEED_TEXT: &str = include_str!("../cases/seed-table1.toml");

/// A fresh, empty directory of this test.
fn test_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("precrash-report-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the test directory");
    dir
}

/// Runs `precrash` in `dir` with `args` and, where given, `RAYON_NUM_THREADS`.
fn run_in(dir: &Path, args: &[&str], threads: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_precrash"));
    c.current_dir(dir).args(args);
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t);
    }
    c.output().expect("run precrash")
}

/// The seed report, made once: `precrash report SEED -o report.html` in a
/// directory of its own.
fn seed_report() -> &'static str {
    static REPORT: OnceLock<String> = OnceLock::new();
    REPORT.get_or_init(|| {
        let dir = test_dir("seed");
        let out = run_in(&dir, &["report", SEED, "-o", "report.html"], None);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.stdout.is_empty(), "the report goes to the file only");
        assert!(String::from_utf8_lossy(&out.stderr).contains("wrote report.html"));
        std::fs::read_to_string(dir.join("report.html")).expect("the report is written")
    })
}

/// The `<svg …>…</svg>` element whose opening tag contains `class`.
fn svg_with_class<'a>(html: &'a str, class: &str) -> &'a str {
    let tag = format!("<svg class=\"{class}\"");
    let start = html
        .find(&tag)
        .unwrap_or_else(|| panic!("no SVG of class {class}"));
    let end = start + html[start..].find("</svg>").expect("closed SVG") + "</svg>".len();
    &html[start..end]
}

/// Undoes the report's HTML escaping (an independent inverse for the test).
fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&amp;", "&")
}

/// The points of every `<polygon>` filled with `fill`, in pixels.
fn polygons(svg: &str, fill: &str) -> Vec<Vec<(f64, f64)>> {
    svg.split("<polygon ")
        .skip(1)
        .map(|p| p.split("/>").next().expect("a closed tag"))
        .filter(|p| p.contains(&format!("fill=\"{fill}\"")))
        .map(|p| {
            let pts = p
                .split("points=\"")
                .nth(1)
                .expect("points")
                .split('"')
                .next()
                .unwrap();
            pts.split_whitespace()
                .map(|xy| {
                    let (x, y) = xy.split_once(',').expect("x,y");
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect()
}

#[test]
fn seed_report_has_every_section_and_figure() {
    let html = seed_report();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<meta charset=\"utf-8\">"));
    for id in [
        "summary",
        "sketch",
        "inputs",
        "results",
        "residuals",
        "profile",
        "monte-carlo",
        "protocol",
        "audit",
    ] {
        assert!(html.contains(&format!("id=\"{id}\"")), "section {id}");
    }
    // Four inline SVG figures: sketch, residuals, local and global profile.
    assert_eq!(html.matches("<svg ").count(), 4);
    let sketch = svg_with_class(html, "sketch");
    // Both outlines (their fills), the CG dots and O, the arrows' heads.
    assert_eq!(polygons(sketch, "#DBE7F5").len(), 1, "vehicle 1's outline");
    assert_eq!(polygons(sketch, "#FBE6D0").len(), 1, "vehicle 2's outline");
    assert!(sketch.matches("<circle").count() >= 5);
    assert!(
        polygons(sketch, "#5A1010").len() == 1,
        "one impulse arrow head"
    );
    for label in [
        ">\nO\n<",
        ">\nS\n<",
        ">\nv1\n<",
        ">\nv2′\n<",
        ">\nn\n<",
        ">\nt\n<",
    ] {
        assert!(sketch.contains(label), "sketch label {label:?}");
    }
    // Table 1 gives no length, width or contact point: the sketch says so,
    // and places the CGs across the lines of action fitted from the rotations.
    assert!(sketch.contains("NOMINAL outline 4.5 m × 1.8 m"));
    assert_eq!(
        sketch
            .matches("placed across its fitted line of action")
            .count(),
        2
    );
    // The residual chart: one bar per used measurement (all within 2 σ, blue).
    let residuals = svg_with_class(html, "chart residuals");
    assert_eq!(residuals.matches("fill=\"#1F5FA8\"").count(), 13);
    let local = svg_with_class(html, "chart profile");
    assert!(local.contains("68.3 %") && local.contains("95 %"));
    assert!(local.matches("<circle").count() >= 30, "the local refits");
    let global = svg_with_class(html, "chart profile-global");
    assert!(
        global.matches("<circle").count() >= 37,
        "the global refits and the answer"
    );
}

/// A case built in code (`CaseBuilder`, no file) gets a report from the
/// library alone: every section, the same results as the file's report,
/// and an audit record that says the case was built in code and shows its
/// keys as TOML (a case file of the same case), hashed. Where no TOML can
/// be shown, a statement is shown and hashed instead.
#[test]
fn a_case_built_in_code_gets_a_report_from_the_library() {
    use precrash::case::{BUILT_IN_CODE, CaseBuilder, CaseText};
    use precrash::report::analysis::{self, Options};
    use precrash::report::html::{self, ReportInput};

    let raw: precrash::case::raw::RawCase = toml::from_str(SEED_TEXT).unwrap();
    let case = CaseBuilder::from_raw(raw).build().unwrap();
    let CaseText::Built(Ok(toml)) = &case.text else {
        panic!("expected the keys as TOML: {:?}", case.text);
    };
    let options = Options::default();
    let analysis = analysis::analyse(&case, &options).unwrap();
    let html = html::document(&ReportInput::new(&case, &analysis, &options.settings));
    assert_eq!(
        html,
        html::report(&case, &options).unwrap(),
        "report() is document() of analyse()"
    );
    assert!(html.starts_with("<!DOCTYPE html>") && html.ends_with("</html>\n"));
    for id in [
        "summary",
        "sketch",
        "inputs",
        "results",
        "residuals",
        "profile",
        "monte-carlo",
        "protocol",
        "audit",
    ] {
        assert!(html.contains(&format!("id=\"{id}\"")), "section {id}");
    }
    assert_eq!(html.matches("<svg ").count(), 4, "the file's four figures");
    // The results are those of the same keys read from the file: the page
    // from the summary to the audit record is the file's, byte for byte.
    fn body(h: &str) -> &str {
        let a = h.find("<h2 id=\"summary\"").unwrap();
        let b = h.find("<section class=\"audit\">").unwrap();
        &h[a..b]
    }
    assert_eq!(body(&html), body(seed_report()));
    // The audit record: built in code, its TOML shown exactly, with its size and hash.
    let open = "<pre class=\"source input\">";
    let start = html.find(open).expect("the TOML") + open.len();
    let end = start + html[start..].find("</pre>").unwrap();
    assert_eq!(&unescape(&html[start..end]), toml);
    let hash = html::sha256_hex(toml.as_bytes());
    assert!(html.contains(&format!(
        "<td>SHA-256 of its TOML (below)</td><td>{hash}</td>"
    )));
    assert!(html.contains(&format!("{} bytes", toml.len())));
    assert!(html.contains(&format!("SHA-256 of its TOML {}…", &hash[..16])));
    assert!(html.contains("The case, built in code: its keys as TOML"));
    assert!(html.contains(&format!(
        "<td>case (built in code)</td><td>{}</td>",
        precrash::report::markup::escape(BUILT_IN_CODE)
    )));
    assert!(html.contains("none: the report was made in code"));
    assert!(!html.contains("The case file, exactly as read"));
    assert!(!html.contains(&html::sha256_hex(SEED_TEXT.as_bytes())));
    // The TOML shown is a case file of the same case.
    let mut back = case::from_str(toml, Path::new(BUILT_IN_CODE)).unwrap();
    back.text = case.text.clone();
    assert_eq!(back, case);

    // Keys that could not be written as TOML: a statement, shown and hashed.
    let mut untold = case.clone();
    untold.text = CaseText::Built(Err("a value TOML cannot hold".into()));
    let html = html::document(&ReportInput::new(&untold, &analysis, &options.settings));
    assert!(!html.contains(open), "no case text to show");
    let open = "<p class=\"note\">This case was built in code";
    let start = html.find(open).expect("the statement") + "<p class=\"note\">".len();
    let end = start + html[start..].find("</p>").unwrap();
    let statement = unescape(&html[start..end]);
    assert!(
        statement.contains("a value TOML cannot hold"),
        "{statement}"
    );
    assert!(
        statement.contains("No text of the case can be shown"),
        "{statement}"
    );
    let hash = html::sha256_hex(statement.as_bytes());
    assert!(html.contains(&format!(
        "<td>SHA-256 of the statement (below)</td><td>{hash}</td>"
    )));
}

#[test]
fn seed_report_is_self_contained() {
    let html = seed_report();
    for banned in [
        "<script", "<link", "<img", "<iframe", "<object", "src=", "url(", "@import",
    ] {
        assert!(!html.contains(banned), "found {banned:?}");
    }
    // Links stay inside the page; the only URL is the SVG namespace name.
    for (k, _) in html.match_indices("href=") {
        assert!(html[k..].starts_with("href=\"#"), "{}", &html[k..k + 40]);
    }
    let ns = "xmlns=\"http://www.w3.org/2000/svg\"";
    assert_eq!(html.matches("http").count(), html.matches(ns).count());
}

#[test]
fn seed_report_carries_the_exact_input_its_hash_and_the_version() {
    let html = seed_report();
    let open = "<pre class=\"source input\">";
    let start = html.find(open).expect("the input file") + open.len();
    let end = start + html[start..].find("</pre>").unwrap();
    assert_eq!(unescape(&html[start..end]), SEED_TEXT);
    // The description's quotes are escaped, not raw.
    assert!(html[start..end].contains("&quot;35300 N&quot;"));
    let bytes = std::fs::read(SEED).unwrap();
    let hash = precrash::report::html::sha256_hex(&bytes);
    assert!(html.contains(&hash), "SHA-256 {hash}");
    assert!(html.contains(&format!("{} bytes", bytes.len())));
    assert!(html.contains(&format!("precrash {}", env!("CARGO_PKG_VERSION"))));
    assert!(html.contains(&format!("precrash report {SEED} -o report.html")));
    assert!(html.contains("grid_points"), "the solver settings");
    assert!(
        html.contains("local_half_width_sigma"),
        "the profile settings"
    );
}

#[test]
fn seed_report_shows_what_reconstruct_computes() {
    let html = seed_report();
    let c = case::read(Path::new(SEED)).unwrap();
    let r = reconstruct(&c, &Settings::default()).unwrap();
    assert!(html.contains("Status: CONVERGED"));
    for v in &r.vehicles {
        let (s, sd) = (v.speed.value, v.speed.sigma.unwrap());
        assert!(html.contains(&format!("{s:.3} ± {sd:.3}")), "{s}");
        assert!(
            html.contains(&format!("{:.1} ± {:.1}", s * 3.6, sd * 3.6)),
            "km/h"
        );
    }
    assert!(html.contains(&format!("{:.4}", r.chi2)));
    assert!(html.contains("68.3 % grid profile (this report): ["));
    // reconstruct's own intervals, each with its method.
    for (i, v) in r.vehicles.iter().enumerate() {
        let ci = v.speed.ci95().unwrap();
        assert!(
            html.contains(&format!(
                "95 % {}: [{:.3}, {:.3}]",
                ci.method.name(),
                ci.lo,
                ci.hi
            )),
            "vehicle {i}: {ci:?}"
        );
    }
    // Table 1's truth is shown beside the estimate.
    assert!(html.contains("truth 19.440 m/s"));
    // The measurements in km/h beside m/s: the car's x velocity −6.33 m/s.
    assert!(html.contains("-22.79"));
}

#[test]
fn profile_agrees_with_the_linearised_sigma_on_table1() {
    let c = case::read(Path::new(SEED)).unwrap();
    let settings = Settings::default();
    let r = reconstruct(&c, &settings).unwrap();
    let problem = Problem::from_case(&c).unwrap();
    let search = outer::search(&problem, &settings);
    let p = profile::theta_profile(
        &problem,
        &r,
        &search,
        &settings,
        &ProfileSettings::default(),
    );
    let (theta, sigma) = (r.theta.value, r.theta.sigma.unwrap());
    assert_eq!(p.local.len(), 33);
    assert!(p.local.iter().all(|q| q.excluded.is_none()));
    // The refit at θ̂ is the reconstruction itself.
    let mid = &p.local[16];
    assert_eq!(mid.theta, theta);
    assert!(
        mid.delta_chi2.abs() < 1e-6 * (1.0 + r.chi2),
        "{}",
        mid.delta_chi2
    );
    // Where the model is linear over ±σ, Δχ²(θ̂ ± σ_θ) = 1 (docs/report.md).
    for t in [theta - sigma, theta + sigma] {
        let d = p.local_delta_at(t).unwrap();
        assert!((d - 1.0).abs() < 0.1, "Δχ²({t}) = {d}");
    }
    // The profile intervals: θ̂ ± σ_θ and θ̂ ± 1.96 σ_θ, within 0.1 σ_θ.
    let at = |e: End| match e {
        End::At(x) => x,
        other => panic!("interval end {other:?}"),
    };
    for (i, k) in p.intervals.iter().zip([1.0, 1.959_964]) {
        assert!(
            (at(i.lower) - (theta - k * sigma)).abs() < 0.1 * sigma,
            "{i:?}"
        );
        assert!(
            (at(i.upper) - (theta + k * sigma)).abs() < 0.1 * sigma,
            "{i:?}"
        );
    }
    assert!(p.lower_minimum.is_none(), "{:?}", p.lower_minimum);
    // Globally, the best refit is the grid point next to φ̂ = atan(1/θ̂).
    assert_eq!(p.global.len(), 37);
    let best = p
        .global
        .iter()
        .filter(|q| q.excluded.is_none())
        .min_by(|a, b| a.chi2.total_cmp(&b.chi2))
        .unwrap();
    let phi = (1.0 / theta).atan();
    assert!(
        (best.azimuth - phi).abs() <= 2.5f64.to_radians() + 1e-12,
        "{}",
        best.azimuth
    );
    // Every refit fits at least as badly as the answer.
    assert!(p.global.iter().all(|q| q.chi2 >= r.chi2 - 1e-9));
}

#[test]
fn profile_is_the_same_on_one_and_two_threads() {
    let c = case::read(Path::new(SEED)).unwrap();
    let settings = Settings::default();
    let r = reconstruct(&c, &settings).unwrap();
    let problem = Problem::from_case(&c).unwrap();
    let search = outer::search(&problem, &settings);
    let ps = ProfileSettings {
        local_half_width_sigma: 3.0,
        local_points: 5,
        global_step_deg: 45.0,
    };
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| profile::theta_profile(&problem, &r, &search, &settings, &ps))
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one.local.len(), 5);
    assert_eq!(one.global.len(), 5);
    assert_eq!(one, two);
}

#[test]
fn report_is_byte_identical_with_one_thread() {
    let html = seed_report();
    let dir = test_dir("one-thread");
    let out = run_in(&dir, &["report", SEED, "-o", "report.html"], Some("1"));
    assert_eq!(out.status.code(), Some(0));
    let again = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(again == html, "the report differs between runs");
}

#[test]
fn outlines_are_to_scale_with_length_and_width() {
    let text = SEED_TEXT
        .replacen(
            "heading = { min = -90.0, max = 90.0 }  # degrees, unknown",
            "heading = { min = -90.0, max = 90.0 }  # degrees, unknown\nlength = 7.5\nwidth = 2.45",
            1,
        )
        .replacen(
            "heading = 180.0",
            "heading = 180.0\nlength = 4.3\nwidth = 1.75",
            1,
        );
    assert!(text.contains("length = 7.5") && text.contains("length = 4.3"));
    let dir = test_dir("to-scale");
    std::fs::write(dir.join("sized.toml"), &text).unwrap();
    let out = run_in(&dir, &["report", "sized.toml", "-o", "sized.html"], None);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(dir.join("sized.html")).unwrap();
    let sketch = svg_with_class(&html, "sketch");
    assert!(!sketch.contains("NOMINAL"));
    assert!(sketch.contains("outline 7.50 m × 2.45 m, to scale"));
    // Pixels per metre from the scale bar: its rectangle and its label.
    let bar = sketch
        .split("<rect ")
        .map(|r| r.split("/>").next().expect("a closed tag"))
        .find(|r| r.contains("fill=\"#202020\""))
        .expect("the scale bar");
    let attr = |s: &str, k: &str| -> f64 {
        s.split(&format!(" {k}=\""))
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let bar_px = attr(&format!(" {bar}"), "width");
    let metres: f64 = sketch
        .lines()
        .find_map(|l| l.strip_suffix(" m").and_then(|x| x.parse().ok()))
        .expect("the scale bar's label");
    let ppm = bar_px / metres;
    for (fill, (l, w)) in [("#DBE7F5", (7.5, 2.45)), ("#FBE6D0", (4.3, 1.75))] {
        let poly = &polygons(sketch, fill)[0];
        assert_eq!(poly.len(), 4);
        let side = |a: usize, b: usize| {
            let (p, q) = (poly[a], poly[b]);
            (p.0 - q.0).hypot(p.1 - q.1)
        };
        // Corners front-left, rear-left, rear-right, front-right; pixel
        // coordinates are rounded to whole pixels, and so is the bar.
        let tol = 2.5 / ppm;
        assert!(
            (side(0, 1) / ppm - l).abs() < tol + 0.01 * l,
            "{fill}: {}",
            side(0, 1) / ppm
        );
        assert!(
            (side(1, 2) / ppm - w).abs() < tol + 0.01 * w,
            "{fill}: {}",
            side(1, 2) / ppm
        );
        assert!((side(2, 3) / ppm - l).abs() < tol + 0.01 * l);
    }
}

#[test]
fn untrustworthy_answer_is_reported_as_such() {
    // The seed's printed model is rejected on Table 1 (docs/inverse.md).
    let dir = test_dir("rejected");
    let out = run_in(
        &dir,
        &[
            "report",
            SEED,
            "-o",
            "rejected.html",
            "--model",
            "ntb-ratio",
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("model rejected"), "{err}");
    let html = std::fs::read_to_string(dir.join("rejected.html")).expect("written all the same");
    assert!(html.contains("Status: MODEL REJECTED"));
    assert!(html.contains("NOT a trustworthy answer"));
    assert!(html.contains("NOT conserved"));
    // The case file's own model, from the case (not re-read from its text).
    assert!(html.contains("(set by --model ntb-ratio; the case says rigid3d)"));
    assert!(html.contains("ntb-ratio (--model; the case file says rigid3d)"));
    let sketch = svg_with_class(&html, "sketch");
    assert!(sketch.contains("S on 1 (not −S)"), "both impulses drawn");
    // The car's vertical velocity, 2317 σ off, is clipped and labelled.
    let residuals = svg_with_class(&html, "chart residuals");
    assert!(residuals.contains("σ ▸"));
}

fn assert_bad_input(out: &Output, names: &[&str], not_written: &Path) {
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    for n in names {
        assert!(err.contains(n), "{n:?} not in {err}");
    }
    assert!(
        !not_written.exists(),
        "{} was written",
        not_written.display()
    );
}

#[test]
fn length_and_width_must_be_positive_numbers() {
    let dir = test_dir("dimensions");
    for (edit, key, expected) in [
        ("length = -1.0", "vehicles[0].length", "> 0"),
        ("length = 0", "vehicles[0].length", "> 0"),
        ("width = nan", "vehicles[0].width", "> 0"),
        // A string is a number with a unit ("1.8 m", "71 in"), or refused.
        (
            "width = \"wide\"",
            "vehicles[0].width",
            "found the string \"wide\", not \"<number> <unit>\"",
        ),
        (
            "width = \"1.8 kg\"",
            "vehicles[0].width",
            "accepted units of length",
        ),
    ] {
        let text = SEED_TEXT.replacen(
            "heading = { min = -90.0, max = 90.0 }  # degrees, unknown",
            &format!("heading = {{ min = -90.0, max = 90.0 }}\n{edit}"),
            1,
        );
        std::fs::write(dir.join("bad.toml"), text).unwrap();
        let out = run_in(&dir, &["report", "bad.toml", "-o", "bad.html"], None);
        assert_bad_input(&out, &["bad.toml", key, expected], &dir.join("bad.html"));
    }
}

#[test]
fn bad_options_and_files_exit_2_and_write_nothing() {
    let dir = test_dir("options");
    let out = run_in(&dir, &["report", SEED, "-o", "no/such/dir/r.html"], None);
    assert_bad_input(&out, &["--output", "no/such/dir"], &dir.join("no"));
    let out = run_in(
        &dir,
        &["report", SEED, "-o", "r.html", "--model", "rigid4d"],
        None,
    );
    assert_bad_input(&out, &["--model", "rigid4d"], &dir.join("r.html"));
    let out = run_in(&dir, &["report", SEED, "-o", "r.html", "--mc", "0"], None);
    assert_bad_input(&out, &["--mc", "≥ 1"], &dir.join("r.html"));
    let out = run_in(&dir, &["report", "missing.toml", "-o", "r.html"], None);
    assert_bad_input(&out, &["missing.toml", "cannot read"], &dir.join("r.html"));
    let out = run_in(&dir, &["report", SEED], None);
    assert_bad_input(&out, &["--output"], &dir.join("r.html"));
    // The output may not overwrite the case.
    std::fs::write(dir.join("case.toml"), SEED_TEXT).unwrap();
    let out = run_in(&dir, &["report", "case.toml", "-o", "./case.toml"], None);
    assert_bad_input(&out, &["--output", "overwrite"], &dir.join("r.html"));
    assert_eq!(
        std::fs::read_to_string(dir.join("case.toml")).unwrap(),
        SEED_TEXT
    );
}

#[test]
fn seed_report_has_the_protocol_checks_and_no_monte_carlo() {
    let html = seed_report();
    // Table 1 is a protocol (speeds from [truth]): validate's checks, passing.
    assert!(html.contains("<table class=\"protocol-checks\">"));
    for check in [
        "momentum n",
        "energy (kinetic, after ≤ before)",
        "point impulse (1 Truck)",
    ] {
        let row = html
            .find(&format!("<td>{check}</td>"))
            .unwrap_or_else(|| panic!("check {check}"));
        let end = row + html[row..].find("</tr>").unwrap();
        assert!(
            html[row..end].contains("<td>pass</td>"),
            "{}",
            &html[row..end]
        );
    }
    // The seed's hypothesis (13) fails: a verdict on the model, shown in red.
    assert!(html.contains("<td class=\"flag\">FAIL</td>"));
    assert!(html.contains("No Monte Carlo in this report"));
}

#[test]
fn monte_carlo_adds_histograms_and_is_the_same_on_any_thread_count() {
    let runs: Vec<String> = ["1", "2"]
        .iter()
        .map(|t| {
            let dir = test_dir(&format!("mc-{t}"));
            let out = run_in(
                &dir,
                &["report", SEED, "-o", "mc.html", "--mc", "30", "--seed", "7"],
                Some(t),
            );
            assert_eq!(
                out.status.code(),
                Some(0),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            std::fs::read_to_string(dir.join("mc.html")).unwrap()
        })
        .collect();
    assert!(
        runs[0] == runs[1],
        "the Monte Carlo report depends on the thread count"
    );
    let html = &runs[0];
    assert_eq!(html.matches("<svg class=\"chart histogram\"").count(), 2);
    assert!(html.contains("30 samples (seed 7)"));
    assert!(html.contains("95 % monte-carlo: ["));
    assert!(html.contains("--mc 30 --seed 7"));
    // 30 samples: ⌈2·30^⅓⌉ = 7, so 8 bins (the floor), one bar and one
    // outline each, per histogram.
    let h = svg_with_class(html, "chart histogram");
    assert_eq!(h.matches("stroke=\"#1F5FA8\"").count(), 8);
}

/// `cases/slow/evidence-rest.toml` (rest poses with the post-impact
/// velocities) searched once (about 3.5 s), assembled without profiles, as
/// an `Analysis` with an empty θ profile: the report's own profiles of
/// this case take minutes, so the figure and the page are made from this
/// analysis directly, as the report makes them.
fn rest_case() -> &'static (
    case::Case,
    precrash::report::analysis::Analysis,
    precrash::report::scene::ScenePlan,
) {
    static REST: OnceLock<(
        case::Case,
        precrash::report::analysis::Analysis,
        precrash::report::scene::ScenePlan,
    )> = OnceLock::new();
    REST.get_or_init(|| {
        let c = case::read(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/cases/slow/evidence-rest.toml"
        )))
        .unwrap();
        let settings = Settings::default();
        let problem = Problem::from_case(&c).unwrap();
        let search = precrash::internals::outer::search(&problem, &settings);
        let result = precrash::estimation::result::assemble(&c, &problem, &search, &settings);
        let profile = profile::Profile {
            settings: ProfileSettings::default(),
            chi2_min: result.chi2,
            theta_hat: result.theta.value,
            sigma_theta: result.theta.sigma,
            local: Vec::new(),
            local_note: Some("not computed in this test".into()),
            global: Vec::new(),
            intervals: Vec::new(),
            lower_minimum: None,
        };
        let analysis = precrash::report::analysis::Analysis {
            result,
            problem,
            search,
            profile,
            protocol: Err("not checked in this test".into()),
        };
        let plan =
            precrash::report::scene::plan(&c, &analysis.result).expect("a scene with rest poses");
        (c, analysis, plan)
    })
}

/// The report page of the rest case has the scene section in its
/// contents, the figure, a caption that states the 95 % rule and the
/// quadrature, and the table of rest poses with each residual in m and
/// degrees.
#[test]
fn rest_case_report_has_the_scene_section() {
    let (c, a, _) = rest_case();
    let settings = Settings::default();
    let html = precrash::report::html::document(&precrash::report::html::ReportInput::new(
        c, a, &settings,
    ));
    assert!(html.contains("<a href=\"#scene\">Scene from impact to rest</a>"));
    assert!(html.contains("<h2 id=\"scene\">"));
    let toc_sketch = html.find("<a href=\"#sketch\">").unwrap();
    let toc_scene = html.find("<a href=\"#scene\">").unwrap();
    let toc_inputs = html.find("<a href=\"#inputs\">").unwrap();
    assert!(toc_sketch < toc_scene && toc_scene < toc_inputs);
    let svg = svg_with_class(&html, "scene");
    assert_eq!(svg.matches("class=\"sim-path\"").count(), 2);
    assert_eq!(svg.matches("class=\"rest-ellipse\"").count(), 2);
    let fig = &html[html.find(svg).unwrap()..];
    let caption = &fig[..fig.find("</figcaption>").unwrap()];
    for words in [
        "95 % ellipse",
        "√5.991·σ",
        "σ = √(σ_survey² + σ_model²)",
        "Vehicle 1 (Van): σ = √(0.050² + 0.500²) = 0.502 m",
        "one scale in metres",
    ] {
        assert!(caption.contains(&escape_text(words)), "caption: {words}");
    }
    let r = &a.result;
    for t in &r.rest_trajectories {
        let s = t.drawable().unwrap();
        let cell = format!(
            "<td class=\"num\">{:.2}, {:+.1}°</td>",
            s.position_residual,
            s.heading_residual.unwrap().to_degrees()
        );
        assert!(html.contains(&cell), "residual cell {cell}");
    }
}

/// The report's escaping of `s` (`&`, `<`, `>`, quotes), for comparing
/// text with the page.
fn escape_text(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&#39;")
}

/// The numbers of a `points="x,y x,y …"` attribute of the polyline of
/// vehicle `n` with class `class`.
fn polyline_points(svg: &str, class: &str, n: usize) -> Vec<(f64, f64)> {
    let start = format!("<polyline class=\"{class}\" data-vehicle=\"{n}\"");
    let at = svg
        .find(&start)
        .unwrap_or_else(|| panic!("no {class} of {n}"));
    let tag = &svg[at..at + svg[at..].find("/>").unwrap()];
    let p = tag.find("points=\"").unwrap() + 8;
    tag[p..p + tag[p..].find('"').unwrap()]
        .split(' ')
        .map(|xy| {
            let (x, y) = xy.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

/// Attribute `name` of the first element starting with `start`.
fn svg_attr(svg: &str, start: &str, name: &str) -> f64 {
    let at = svg
        .find(start)
        .unwrap_or_else(|| panic!("no element {start}"));
    let tag = &svg[at..at + svg[at..].find('>').unwrap()];
    let p = tag.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
    tag[p..p + tag[p..].find('"').unwrap()].parse().unwrap()
}

/// Each vehicle's drawn path starts at the CG at separation, `O − R(h) r`
/// worked out here from the case's contact point and the fitted heading,
/// and ends at the simulated rest pose, which is the pose the fit compared
/// with the survey (the predicted rest rows of the residuals); in the SVG
/// both ends sit at those ground points on the figure's scale.
#[test]
fn scene_path_runs_from_separation_to_the_fitted_rest() {
    let (c, a, plan) = rest_case();
    let r = &a.result;
    assert_eq!(r.rest_trajectories.len(), 2);
    let svg = precrash::report::scene::svg(plan);
    let poi = c.scene.point_of_impact.unwrap();
    for (i, t) in r.rest_trajectories.iter().enumerate() {
        assert_eq!(t.vehicle, i);
        let s = t.drawable().expect("both trajectories stop");
        let h = r.vehicles[i].heading.value;
        let k = c.vehicles[i].body.contact.unwrap();
        let start = [
            poi[0] - (h.cos() * k.x - h.sin() * k.y),
            poi[1] - (h.sin() * k.x + h.cos() * k.y),
        ];
        assert!(
            (s.start[0] - start[0]).abs() < 1e-9 && (s.start[1] - start[1]).abs() < 1e-9,
            "{:?} {start:?}",
            s.start
        );
        let (first, last) = (s.path[0], *s.path.last().unwrap());
        assert_eq!([first.x, first.y], s.start);
        assert_eq!([last.x, last.y, last.heading], s.rest);
        assert_eq!(last.t, s.time);
        // Finer than the fit's one sample a second: every 50 ms.
        assert!((s.path[1].t - 0.05).abs() < 1e-9, "{}", s.path[1].t);
        assert!(s.path.len() as f64 >= s.time / 0.05);
        // The rest the fit used: its predicted x and y rows, to the bit.
        for (axis, key) in [(0, "position[0]"), (1, "position[1]")] {
            let row = r
                .residuals
                .iter()
                .find(|x| x.key == format!("vehicles[{i}].rest.{key}"))
                .unwrap();
            assert_eq!(row.predicted, s.rest[axis], "{}", row.key);
        }
        let m = &t.measured;
        let d = (s.rest[0] - m.x).hypot(s.rest[1] - m.y);
        assert!((s.position_residual - d).abs() < 1e-12);
        // In the SVG, to 0.01 px.
        let px = polyline_points(&svg, "sim-path", i + 1);
        let (a, b) = (
            plan.layout.to_px(start[0], start[1]),
            plan.layout.to_px(s.rest[0], s.rest[1]),
        );
        for (got, want) in [(px[0], a), (*px.last().unwrap(), b)] {
            assert!(
                (got.0 - want.0).abs() < 0.006 && (got.1 - want.1).abs() < 0.006,
                "vehicle {}: {got:?} against {want:?}",
                i + 1
            );
        }
    }
}

/// The 95 % ellipse of a measured rest position: semi-axes
/// √5.991 · √(σ_survey² + σ_model²) on the figure's scale. The case's
/// survey σ is 0.05 m and the default model σ 0.5 m, so by hand
/// √5.991 · 0.502494 = 1.22993 m.
#[test]
fn scene_ellipse_is_the_95_percent_region_of_the_fit_sigma() {
    let (_, a, plan) = rest_case();
    let r = &a.result;
    let svg = precrash::report::scene::svg(plan);
    let ppm = plan.layout.pixels_per_metre();
    assert_eq!(
        svg_attr(&svg, "<svg class=\"scene\"", "data-pixels-per-metre"),
        ppm
    );
    for t in &r.rest_trajectories {
        assert_eq!(t.measured.sigma_survey, [0.05, 0.05]);
        assert_eq!(t.measured.sigma_model, 0.5);
        let start = format!(
            "<ellipse class=\"rest-ellipse\" data-vehicle=\"{}\"",
            t.vehicle + 1
        );
        for axis in ["rx", "ry"] {
            let px = svg_attr(&svg, &start, axis);
            assert!(
                (px - 1.22993 * ppm).abs() < 1e-3 * px,
                "{axis} {px} px, want {} px",
                1.22993 * ppm
            );
        }
    }
}

/// The scale bar is as long in pixels as its metres times the figure's
/// pixels per metre, and that scale is the one the plot draws with: the
/// drawn distance from separation to rest is the simulated one.
#[test]
fn scene_scale_bar_and_plot_share_one_scale() {
    let (_, a, plan) = rest_case();
    let r = &a.result;
    let svg = precrash::report::scene::svg(plan);
    let ppm = svg_attr(&svg, "<svg class=\"scene\"", "data-pixels-per-metre");
    let metres = svg_attr(&svg, "<rect class=\"scale-bar\"", "data-metres");
    let width = svg_attr(&svg, "<rect class=\"scale-bar\"", "width");
    assert!(
        (width - metres * ppm).abs() < 1e-3,
        "{width} px for {metres} m"
    );
    assert!(svg.contains(&format!(">{metres} m<")), "the bar's label");
    for t in &r.rest_trajectories {
        let s = t.drawable().unwrap();
        let px = polyline_points(&svg, "sim-path", t.vehicle + 1);
        let (a, b) = (px[0], *px.last().unwrap());
        let drawn = (b.0 - a.0).hypot(b.1 - a.1) / ppm;
        let true_m = (s.rest[0] - s.start[0]).hypot(s.rest[1] - s.start[1]);
        assert!((drawn - true_m).abs() < 0.02, "{drawn} m drawn, {true_m} m");
        // Y up: a rest north of the start (larger Y) is higher on the page.
        assert_eq!(b.1 < a.1, s.rest[1] > s.start[1]);
    }
    // Nothing of the paths off the plot.
    let w: f64 = svg_attr(&svg, "<svg class=\"scene\"", "width");
    for t in &r.rest_trajectories {
        for (x, y) in polyline_points(&svg, "sim-path", t.vehicle + 1) {
            assert!(x > 0.0 && x < w && y > 0.0, "({x}, {y})");
        }
    }
}

/// A case without rest poses has no scene figure, no scene section and
/// no `rest_trajectories`.
#[test]
fn seed_report_has_no_scene_figure() {
    let html = seed_report();
    assert!(!html.contains("<svg class=\"scene\""));
    assert!(!html.contains("id=\"scene\""));
    assert!(!html.contains("Scene from impact to rest"));
    let c = case::read(Path::new(SEED)).unwrap();
    let r = reconstruct(&c, &Settings::default()).unwrap();
    assert!(r.rest_trajectories.is_empty());
    assert!(precrash::report::scene::plan(&c, &r).is_none());
}
