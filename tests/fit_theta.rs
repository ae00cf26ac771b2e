//! `fit-theta`: θ and θ_b recovered from synthetic runs (exact data to 1e-9
//! relative; noisy data within their reported σ at the Gaussian rates), the
//! shipped `cases/runs/`, the CSV reader (streaming, bad rows, round trip),
//! the pooled statistics against a second computation, and determinism.

use crate::common;

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{Setup, rel, try_synthetic};
use nalgebra::{DMatrix, DVector};
use precrash::physics::Impulse;
use precrash::protocol::batch::{self, Event, Fitted, Options};
use precrash::protocol::csv::{self, CsvRuns, Header, RawRow};
use precrash::protocol::pool::Pools;
use precrash::protocol::theta::{self, RunFit};
use precrash::protocol::{self as proto, Run, read_case};
use precrash::rng::SplitMix64;
use proptest::prelude::*;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn precrash(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_precrash"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run precrash")
}

/// A synthetic protocol run and the true impulse ratios of its forward collision.
fn synthetic_run(g: &mut SplitMix64, noise: f64) -> (Run, f64, f64) {
    loop {
        let setup = Setup {
            noise,
            free_heading_1: false,
            impulse_sigma: None,
        };
        if let Some((case, collision)) = try_synthetic(g, setup) {
            let run = proto::from_case(&case, None).expect("a synthetic case is a protocol");
            let s = collision.impulse;
            return (run, s.theta(), s.theta_b());
        }
    }
}

#[test]
fn exact_runs_give_theta_and_theta_b_to_1e_9() {
    let mut g = SplitMix64::new(11);
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let (run, theta, theta_b) = synthetic_run(&mut g, 0.0);
        let f = theta::fit(&run);
        let e = rel(f.theta.value, theta).max(rel(f.theta_b.unwrap().value, theta_b));
        worst = worst.max(e);
        // The two vehicles' momentum changes agree to round-off.
        assert!(f.impulse.chi2 < 1e-12, "χ² {}", f.impulse.chi2);
        // The truth recorded in the case is the same impulse.
        let (t, tb) = f.truth.unwrap();
        assert!(rel(t, theta) < 1e-12 && rel(tb, theta_b) < 1e-12);
    }
    eprintln!("worst relative error of θ, θ_b on exact data: {worst:.1e}");
    assert!(worst < 1e-9, "worst relative error {worst:e}");
}

/// Fraction of |x − truth| ≤ k σ.
fn coverage(z: &[f64], k: f64) -> f64 {
    z.iter().filter(|z| z.abs() <= k).count() as f64 / z.len() as f64
}

#[test]
fn noisy_runs_are_within_their_sigma_at_gaussian_rates() {
    // 0.05 m/s and rad/s of noise, as stated in the cases; 20 000 runs, so the
    // binomial standard error of a 95 % coverage is 0.15 %, of a 68 % one 0.33 %.
    let mut g = SplitMix64::new(5);
    let (mut z_theta, mut z_theta_b) = (Vec::new(), Vec::new());
    for _ in 0..20_000 {
        let (run, theta, theta_b) = synthetic_run(&mut g, 0.05);
        let f = theta::fit(&run);
        z_theta.push((f.theta.value - theta) / f.theta.determined_sigma().unwrap());
        let tb = f.theta_b.unwrap();
        z_theta_b.push((tb.value - theta_b) / tb.determined_sigma().unwrap());
    }
    for (what, z) in [("θ", &z_theta), ("θ_b", &z_theta_b)] {
        let (c1, c2, c3) = (coverage(z, 1.0), coverage(z, 2.0), coverage(z, 3.0));
        eprintln!("{what}: within 1σ {c1:.4}, 2σ {c2:.4}, 3σ {c3:.4}");
        // Reported uncertainty, as a 2σ (95.4 %) interval: at least 95 % of runs.
        assert!(c2 >= 0.95, "{what}: {c2} within 2σ");
        // And calibrated, not inflated: 1σ holds 68.3 % (±1 % is 3 binomial s.e.).
        assert!((0.673..=0.693).contains(&c1), "{what}: {c1} within 1σ");
        assert!(c3 >= 0.99, "{what}: {c3} within 3σ");
    }
}

/// The generating θ printed in a shipped run's description.
fn described_theta(path: &Path) -> (f64, f64) {
    let text = std::fs::read_to_string(path).unwrap();
    let grab = |key: &str| -> f64 {
        let at = text
            .find(key)
            .unwrap_or_else(|| panic!("{key} in {path:?}"))
            + key.len();
        let rest = &text[at..];
        let end = rest.find(',').unwrap();
        rest[..end].trim().parse().unwrap()
    };
    (grab("theta = "), grab("theta_b = "))
}

fn shipped_runs() -> Vec<PathBuf> {
    let mut v = Vec::new();
    for group in ["frontal", "oblique"] {
        let dir = root().join("cases/runs").join(group);
        for e in std::fs::read_dir(dir).unwrap() {
            v.push(e.unwrap().path());
        }
    }
    v.sort();
    v
}

#[test]
fn shipped_runs_record_their_theta_and_give_it_back() {
    let runs = shipped_runs();
    assert!(runs.len() >= 30, "{} runs", runs.len());
    for p in &runs {
        let c = read_case(p).unwrap();
        let f = theta::fit(&c.run);
        let (theta, theta_b) = described_theta(p);
        let (t, tb) = f.truth.unwrap();
        // The description's generating ratios are the [truth] impulse's.
        assert!(rel(t, theta) < 1e-9 && rel(tb, theta_b) < 1e-9, "{p:?}");
        // 0.01 m/s of noise: the fitted θ within 4σ of the generating one.
        let z = (f.theta.value - theta) / f.theta.determined_sigma().unwrap();
        let zb =
            (f.theta_b.unwrap().value - theta_b) / f.theta_b.unwrap().determined_sigma().unwrap();
        assert!(z.abs() < 4.0 && zb.abs() < 4.0, "{p:?}: z {z}, {zb}");
    }
}

fn fits_of_csv(text: &str, opts: &Options) -> (Vec<Fitted>, Pools) {
    let mut csv = CsvRuns::from_reader(Cursor::new(text.to_string()), Path::new("t.csv")).unwrap();
    let mut pools = Pools::default();
    let mut out = Vec::new();
    batch::fit_csv(&mut csv, opts, &mut pools, &mut |e| {
        if let Event::Run(f) = e {
            out.push(f.clone());
        }
        Ok(())
    })
    .unwrap();
    (out, pools)
}

#[test]
fn the_shipped_csv_is_the_shipped_cases() {
    let text = std::fs::read_to_string(root().join("cases/runs/runs.csv")).unwrap();
    let (rows, _) = fits_of_csv(&text, &Options::default());
    let runs = shipped_runs();
    assert_eq!(rows.len(), runs.len());
    for (row, p) in rows.iter().zip(&runs) {
        let f = theta::fit(&read_case(p).unwrap().run);
        assert_eq!(row.fit.name, f.name);
        assert!(rel(row.fit.theta.value, f.theta.value) < 1e-12);
        assert!(rel(row.fit.theta_b.unwrap().value, f.theta_b.unwrap().value) < 1e-12);
        assert!(
            rel(
                row.fit.restitution.unwrap().value,
                f.restitution.unwrap().value
            ) < 1e-12
        );
        assert!(
            rel(
                row.fit.energy.dissipated().value,
                f.energy.dissipated().value
            ) < 1e-12
        );
    }
}

#[test]
fn chunking_does_not_change_anything() {
    let text = std::fs::read_to_string(root().join("cases/runs/runs.csv")).unwrap();
    let opts = |chunk| Options {
        group_by: Some("group".into()),
        chunk,
        ..Options::default()
    };
    let (a, pa) = fits_of_csv(&text, &opts(4096));
    let (b, pb) = fits_of_csv(&text, &opts(5));
    assert_eq!(a, b);
    let (sa, ga) = pa.finish();
    let (sb, gb) = pb.finish();
    assert_eq!(sa, sb);
    assert_eq!(ga, gb);
    assert_eq!(
        ga.iter()
            .map(|g| (g.name.as_str(), g.runs))
            .collect::<Vec<_>>(),
        [("frontal", 18), ("oblique", 18)]
    );
}

#[test]
fn the_reader_streams_in_bounded_chunks() {
    let mut g = SplitMix64::new(3);
    let (run, ..) = synthetic_run(&mut g, 0.0);
    let row = csv::run_row(&run).unwrap();
    let mut text = csv::run_columns().join(",") + "\n";
    for _ in 0..1000 {
        // `run_row` ends its line.
        text += &row;
    }
    let mut r = CsvRuns::from_reader(Cursor::new(text), Path::new("t.csv")).unwrap();
    let mut lines = Vec::new();
    loop {
        let chunk = r.next_chunk(64).unwrap();
        if chunk.is_empty() {
            break;
        }
        assert!(chunk.len() <= 64);
        lines.extend(chunk.iter().map(|c| c.line));
    }
    assert_eq!(lines, (2..=1001).collect::<Vec<_>>());
}

/// Per-run (φ, ψ, cov) for the second computation of the pooled values.
fn angles(f: &RunFit) -> (f64, f64, [f64; 3]) {
    let s = f.impulse.ntb;
    let c = f.impulse.cov_ntb;
    // ∇φ, ∇ψ by hand (φ = atan2(t, n), ψ = atan2(b, √(n² + t²))).
    let (n, t, b) = (s.x, s.y, s.z);
    let h2 = n * n + t * t;
    let h = h2.sqrt();
    let r2 = h2 + b * b;
    let ga = nalgebra::Vector3::new(-t / h2, n / h2, 0.0);
    let ge = nalgebra::Vector3::new(-b * n / (h * r2), -b * t / (h * r2), h / r2);
    (
        t.atan2(n),
        b.atan2(h),
        [ga.dot(&(c * ga)), ge.dot(&(c * ge)), ga.dot(&(c * ge))],
    )
}

#[test]
fn pooled_values_match_a_second_computation() {
    let text = std::fs::read_to_string(root().join("cases/runs/runs.csv")).unwrap();
    let opts = Options {
        group_by: Some("group".into()),
        ..Options::default()
    };
    let (rows, pools) = fits_of_csv(&text, &opts);
    let (_, groups) = pools.finish();
    let oblique = &groups[1];
    let mine: Vec<(f64, f64, [f64; 3])> = rows
        .iter()
        .filter(|r| r.group.as_deref() == Some("oblique"))
        .map(|r| angles(&r.fit))
        .collect();
    let n = mine.len() as f64;
    let mean = |k: usize| mine.iter().map(|a| [a.0, a.1][k]).sum::<f64>() / n;
    let (mphi, mpsi) = (mean(0), mean(1));
    let var_phi = mine.iter().map(|a| (a.0 - mphi).powi(2)).sum::<f64>() / (n - 1.0);
    let noise_phi = mine.iter().map(|a| a.2[0]).sum::<f64>() / n;
    assert!((oblique.azimuth.mean - mphi).abs() < 1e-14);
    assert!((oblique.elevation.unwrap().mean - mpsi).abs() < 1e-14);
    assert!(rel(oblique.azimuth.sd.unwrap(), var_phi.sqrt()) < 1e-12);
    let spread = (var_phi - noise_phi).sqrt();
    assert!(rel(oblique.azimuth.spread.unwrap(), spread) < 1e-12);
    // The prior: spread² + s²/n on φ, and θ = cot φ by the delta method.
    let prior = oblique.prior.unwrap();
    let sp = (spread * spread + var_phi / n).sqrt();
    assert!(rel(prior.azimuth.determined_sigma().unwrap(), sp) < 1e-12);
    assert!(rel(prior.theta.value, 1.0 / mphi.tan()) < 1e-12);
    assert!(
        rel(
            prior.theta.determined_sigma().unwrap(),
            sp / mphi.sin().powi(2)
        ) < 1e-12
    );
    // Quantiles: type 7 on the sorted φ; θ's are cot of φ's in reverse order
    // (every oblique φ is negative).
    let mut phis: Vec<f64> = mine.iter().map(|a| a.0).collect();
    phis.sort_by(f64::total_cmp);
    assert!(phis.last().unwrap() < &0.0);
    let q = |p: f64| {
        let r = p * (n - 1.0);
        let k = r.floor() as usize;
        phis[k] + r.fract() * (phis[(k + 1).min(phis.len() - 1)] - phis[k])
    };
    let aq = oblique.azimuth.quantiles.unwrap();
    assert!((aq.p25 - q(0.25)).abs() < 1e-14 && (aq.p95 - q(0.95)).abs() < 1e-14);
    let tq = oblique.theta.1.unwrap();
    assert!(rel(tq.p05, 1.0 / q(0.95).tan()) < 1e-12);
    assert!(rel(tq.max, 1.0 / phis[0].tan()) < 1e-12);
    // The common direction: generalised least squares by the normal equations.
    let mut a = DMatrix::zeros(2, 2);
    let mut rhs = DVector::zeros(2);
    for (phi, psi, c) in &mine {
        let w = nalgebra::Matrix2::new(c[0], c[2], c[2], c[1])
            .try_inverse()
            .unwrap();
        a += DMatrix::from_row_slice(2, 2, w.as_slice());
        rhs += DVector::from_row_slice((w * nalgebra::Vector2::new(*phi, *psi)).as_slice());
    }
    let beta = a.clone().lu().solve(&rhs).unwrap();
    let common = oblique.common.unwrap();
    assert!((common.azimuth.value - beta[0]).abs() < 1e-10);
    assert!((common.elevation.unwrap().value - beta[1]).abs() < 1e-10);
    let cov = a.try_inverse().unwrap();
    assert!(
        rel(
            common.azimuth.determined_sigma().unwrap(),
            cov[(0, 0)].sqrt()
        ) < 1e-8
    );
    assert_eq!(common.dof, 2 * 18 - 2);
    // These runs were generated with different θ: one direction is rejected.
    assert!(common.p_value.unwrap() < 1e-6);
}

#[test]
fn runs_of_one_direction_pool_to_it_exactly() {
    // Different geometry, one impulse direction: exact data, so the pooled
    // θ, θ_b are the generating ones, with no spread.
    let (theta, theta_b) = (-4.5, 0.12);
    let dir = Impulse::direction_from_ratios(theta, theta_b);
    let mut g = SplitMix64::new(8);
    let mut pools = Pools::default();
    let mut n = 0;
    while n < 40 {
        let (mut run, ..) = synthetic_run(&mut g, 0.0);
        // Replace the post-impact state by the one this impulse gives.
        let s = dir * 2.0e4;
        let bodies = run.bodies();
        let c = precrash::physics::Collision {
            bodies,
            before: [run.vehicles[0].before, run.vehicles[1].before],
            frame: run.frame(),
            impulse: Impulse { ntb: s },
        };
        let after = c.after();
        for (i, v) in run.vehicles.iter_mut().enumerate() {
            let vb = after[i].velocity_body();
            let w = after[i].angular_velocity.unwrap();
            for k in 0..3 {
                v.after.velocity[k].as_mut().unwrap().value = vb[k];
                v.after.angular_velocity[k].as_mut().unwrap().value = w[k];
            }
        }
        pools.add(&theta::fit(&run), None);
        n += 1;
    }
    let (all, _) = pools.finish();
    assert!(rel(all.theta.0, theta) < 1e-9, "{}", all.theta.0);
    assert!(rel(all.theta_b.unwrap().0, theta_b) < 1e-9);
    assert!(all.azimuth.sd.unwrap() < 1e-12);
    let common = all.common.unwrap();
    assert!(rel(1.0 / common.azimuth.value.tan(), theta) < 1e-9);
    assert!(common.chi2 < 1e-12);
}

fn header() -> String {
    csv::run_columns().join(",")
}

/// A row without its line end (none of its fields needs quotes).
fn one_row() -> String {
    let mut g = SplitMix64::new(21);
    let (run, ..) = synthetic_run(&mut g, 0.02);
    let row = csv::run_row(&run).unwrap();
    assert!(!row.contains('"'));
    row.trim_end_matches('\n').to_string()
}

/// A run's results are the crate's one value-with-σ type,
/// `precrash::value::Measured` (no `theta::Uncertain` beside it), and keep
/// their JSON: `{ "value", "sigma" }`, a σ that is not determined as null.
#[test]
fn run_results_are_the_shared_value_type() {
    let (run, _) = parse(&one_row()).unwrap();
    let f = theta::fit(&run);
    let theta: precrash::value::Measured = f.theta;
    let sigma = theta.determined_sigma().expect("a noisy run has a σ of θ");
    assert!(sigma > 0.0 && sigma.is_finite());
    let v = serde_json::to_value(theta).unwrap();
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(keys, ["sigma", "value"]);
    assert_eq!(v["sigma"], sigma);
    let undetermined = precrash::value::Measured::undetermined(f.theta.value);
    assert_eq!(
        serde_json::to_value(undetermined).unwrap()["sigma"],
        serde_json::Value::Null
    );
}

fn parse(text: &str) -> Result<(Run, Option<String>), csv::RowError> {
    let h = Header::parse(&header()).unwrap();
    csv::parse_row(&h, &RawRow::parse(7, text)?, None)
}

/// The row with field `column` replaced by `value`.
fn with_field(row: &str, column: &str, value: &str) -> String {
    let k = csv::run_columns().iter().position(|c| c == column).unwrap();
    let mut f: Vec<String> = row.split(',').map(str::to_string).collect();
    f[k] = value.to_string();
    f.join(",")
}

#[test]
fn bad_rows_name_their_line_and_column() {
    let row = one_row();
    for (column, value, expected) in [
        ("m1", "-3", "expected the mass in kg (> 0), found -3"),
        (
            "vx2_after",
            "fast",
            "expected the post-impact velocity in m/s, found \"fast\"",
        ),
        ("vy1_before", "", "found an empty field"),
        ("v_sigma", "0", "(> 0), found 0"),
        (
            "heading2_deg",
            "NaN",
            "expected the heading in degrees, found \"NaN\"",
        ),
        ("cy1", "", "all three contact point coordinates or none"),
        ("w_sigma", "", "missing; expected the angular velocity σ"),
    ] {
        let e = parse(&with_field(&row, column, value)).unwrap_err();
        assert_eq!(e.line, 7);
        assert_eq!(e.column.as_deref(), Some(column), "{e}");
        assert!(e.message.contains(expected), "{column}: {}", e.message);
    }
    let short = row.rsplit_once(',').unwrap().0;
    let e = parse(short).unwrap_err();
    assert!(
        e.column.is_none() && e.message.contains("fields as in the header"),
        "{e}"
    );
    let e = parse(&with_field(&row, "m2", "\"1,5\"")).unwrap_err();
    assert_eq!(e.column.as_deref(), Some("m2"));
    // A quoted comma is one field: the row still has the header's length.
    assert!(
        e.to_string()
            .starts_with("line 7, column `m2`: expected the mass in kg, found \"1,5\""),
        "{e}"
    );
}

/// The fields of one CSV line, by the `csv` crate.
fn fields_of(line: &str) -> Vec<String> {
    let mut r = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(line.as_bytes());
    r.records()
        .next()
        .unwrap()
        .unwrap()
        .iter()
        .map(str::to_string)
        .collect()
}

/// A synthetic run named `name`, with labels `label1` and `label2`.
fn named_run(seed: u64, name: &str, label1: &str, label2: &str) -> Run {
    let mut g = SplitMix64::new(seed);
    let (mut run, ..) = synthetic_run(&mut g, 0.01);
    run.name = name.into();
    run.vehicles[0].label = label1.into();
    run.vehicles[1].label = label2.into();
    run
}

#[test]
fn quoted_fields_crlf_a_bom_and_comments_are_read_with_their_lines() {
    let runs = [
        named_run(31, "run, \"A\"", "Van, blue", "#2"),
        named_run(32, "#B", "two\nlines", "car"),
        named_run(33, "C", "1", "2"),
    ];
    let rows: Vec<String> = runs.iter().map(|r| csv::run_row(r).unwrap()).collect();
    // What the writer quotes: commas and quotes, a line break, a leading `#`.
    let f = fields_of(&rows[0]);
    assert_eq!(f[0], "run, \"A\"");
    assert!(rows[0].starts_with("\"run, \"\"A\"\"\","), "{}", rows[0]);
    assert!(rows[1].starts_with("\"#B\","), "{}", rows[1]);
    // Line 1: BOM and header; 2: a comment (with a quote, not parsed);
    // 3: blank; 4: run A; 5–6: run B (a label spans two lines); 7: run C.
    let crlf = |s: &str| s.replace('\n', "\r\n");
    let text = format!(
        "\u{feff}{}\r\n# a comment, with \"a quote\r\n\r\n{}{}{}",
        header(),
        crlf(&rows[0]),
        rows[1],
        crlf(&rows[2])
    );
    let mut r = CsvRuns::from_reader(Cursor::new(text.clone()), Path::new("t.csv")).unwrap();
    assert!(r.header().labels().is_empty());
    let chunk = r.next_chunk(10).unwrap();
    assert_eq!(chunk.iter().map(|c| c.line).collect::<Vec<_>>(), [4, 5, 7]);
    assert!(r.next_chunk(10).unwrap().is_empty());
    assert_eq!(r.bytes_read(), text.len() as u64);
    for (row, run) in chunk.iter().zip(&runs) {
        let (back, _) = csv::parse_row(r.header(), row, None).unwrap();
        assert_eq!(back.name, run.name);
        assert_eq!(back.vehicles[0].label, run.vehicles[0].label);
        assert_eq!(back.vehicles[1].label, run.vehicles[1].label);
        let (a, b) = (theta::fit(run), theta::fit(&back));
        assert!(rel(a.theta.value, b.theta.value) < 1e-12);
        assert!(rel(a.theta_b.unwrap().value, b.theta_b.unwrap().value) < 1e-12);
    }
    // A bad row after the two-line one names its own line.
    let bad = with_field(&one_row(), "izz2", "heavy");
    let text = format!("{}\n{}{bad}\n", header(), rows[1]);
    let mut r = CsvRuns::from_reader(Cursor::new(text), Path::new("t.csv")).unwrap();
    let chunk = r.next_chunk(10).unwrap();
    assert_eq!(chunk[1].line, 4);
    let e = csv::parse_row(r.header(), &chunk[1], None).unwrap_err();
    assert_eq!((e.line, e.column.as_deref()), (4, Some("izz2")));
    // A BOM is not part of the first column's name; without the fix the
    // header lacked `run`.
    let text = format!("\u{feff}{}\n{}", header(), rows[2]);
    assert!(CsvRuns::from_reader(Cursor::new(text), Path::new("t.csv")).is_ok());
}

#[test]
fn invalid_utf8_names_the_line_and_column() {
    let row = with_field(&one_row(), "label2", "caf\u{e9}");
    let mut bytes = format!("{}\n# ok\n{row}\n", header()).into_bytes();
    // Latin-1 é instead of UTF-8's two bytes.
    let at = bytes.len() - row.len() - 1 + row.find('\u{e9}').unwrap();
    bytes.splice(at..at + 2, [0xe9]);
    let mut r = CsvRuns::from_reader(Cursor::new(bytes), Path::new("t.csv")).unwrap();
    let e = r.next_chunk(10).unwrap_err().to_string();
    assert!(
        e.starts_with("t.csv: line 3, column `label2`: expected UTF-8 text"),
        "{e}"
    );
}

#[test]
fn what_fit_theta_writes_as_csv_reads_back() {
    let d = dir("round-trip");
    let runs = [
        named_run(41, "first, \"quoted\"", "Van", "Car"),
        named_run(42, "#second", "a", "b"),
    ];
    // A runs file as a spreadsheet might save it: BOM, CRLF, quoted fields.
    let mut text = format!("\u{feff}{}\r\n", header());
    for r in &runs {
        text += &csv::run_row(r).unwrap().replace('\n', "\r\n");
    }
    let path = d.join("runs.csv");
    std::fs::write(&path, text).unwrap();
    let out = precrash(&["fit-theta", path.to_str().unwrap(), "--csv", "--quiet"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut r = ::csv::Reader::from_reader(out.stdout.as_slice());
    let columns: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    assert_eq!(columns, precrash::protocol::output::CSV_COLUMNS);
    let k = |c: &str| columns.iter().position(|x| x == c).unwrap();
    let records: Vec<::csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert_eq!(records.len(), runs.len());
    for (rec, run) in records.iter().zip(&runs) {
        assert_eq!(rec.len(), columns.len());
        assert_eq!(&rec[k("name")], run.name);
        let f = theta::fit(run);
        let theta: f64 = rec[k("theta")].parse().unwrap();
        assert!(
            rel(theta, f.theta.value) < 1e-12,
            "{theta} vs {}",
            f.theta.value
        );
        let sigma: f64 = rec[k("theta_sigma")].parse().unwrap();
        assert!(rel(sigma, f.theta.determined_sigma().unwrap()) < 1e-12);
    }
}

#[test]
fn headers_need_the_required_columns_once() {
    let e = Header::parse(&header().replace(",m2,", ",mass2,")).unwrap_err();
    assert!(e.contains("missing the required column `m2`"), "{e}");
    let e = Header::parse(&(header() + ",run")).unwrap_err();
    assert!(e.contains("`run` appears twice"), "{e}");
    let h = Header::parse(&(header() + ",group,software")).unwrap();
    assert_eq!(h.labels(), ["group", "software"]);
}

fn dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("precrash-fit-theta-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_bad_row_stops_the_run_unless_skipped() {
    let d = dir("bad-row");
    let row = one_row();
    let text = format!(
        "{}\n{row}\n# a comment\n\n{}\n{row}\n",
        header(),
        with_field(&row, "izz2", "heavy")
    );
    let path = d.join("runs.csv");
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    let out = precrash(&["fit-theta", p, "--json"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(
            "{p}: line 5, column `izz2`: expected the yaw inertia in kg·m², found \"heavy\""
        )),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    // Nothing of the good row before it is printed: the input is checked first.
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let out = precrash(&["fit-theta", p, "--json", "--skip-bad"]);
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("skipped") && err.contains("line 5"), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["runs"].as_array().unwrap().len(), 2);
    assert_eq!(v["pooled"]["runs"], 2);
    assert_eq!(v["runs"][1]["source"], format!("{p}:6"));
}

/// Bad input after good input, in every output form and in every kind of
/// input (a row of a CSV, a case file in a directory, a CSV after good case
/// files, a CSV read through a FIFO): exit 2 with the file and the line or
/// key named, and nothing on stdout, not even the header. Every input is
/// read and checked before the first byte is written.
#[test]
fn bad_input_prints_nothing_before_its_error() {
    let d = dir("nothing-before");
    let row = one_row();
    let bad_row = with_field(&row, "izz2", "heavy");
    // 200 good rows, then the bad one (line 202).
    let good: Vec<String> = (0..200).map(|_| row.clone()).collect();
    let csv = d.join("runs.csv");
    std::fs::write(
        &csv,
        format!("{}\n{}\n{bad_row}\n{row}\n", header(), good.join("\n")),
    )
    .unwrap();
    // A directory of cases: good ones, then one that is not a protocol
    // (sorted last).
    let cases = d.join("cases");
    std::fs::create_dir_all(&cases).unwrap();
    let seed = std::fs::read_to_string(root().join("cases/seed-table1.toml")).unwrap();
    for k in 0..3 {
        std::fs::write(cases.join(format!("a{k}.toml")), &seed).unwrap();
    }
    std::fs::write(
        cases.join("z-bad.toml"),
        seed.replacen("mass = 2895.0", "mass = -2895.0", 1),
    )
    .unwrap();
    let good_csv = d.join("good.csv");
    std::fs::write(&good_csv, format!("{}\n{row}\n", header())).unwrap();
    let (c, k, g) = (
        csv.to_str().unwrap(),
        cases.to_str().unwrap(),
        good_csv.to_str().unwrap(),
    );
    let shipped = root().join("cases/runs");
    let shipped = shipped.to_str().unwrap();
    for (inputs, says) in [
        (vec![c], format!("{c}: line 202, column `izz2`")),
        (vec![k], "z-bad.toml: key `vehicles[0].mass`".to_string()),
        (vec![shipped, g, c], format!("{c}: line 202, column `izz2`")),
    ] {
        for form in [None, Some("--json"), Some("--csv")] {
            let mut args = vec!["fit-theta"];
            args.extend(&inputs);
            args.extend(form);
            let out = precrash(&args);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
            assert!(err.contains(&says), "{args:?}: {err}");
            assert!(
                out.stdout.is_empty(),
                "{args:?} printed before failing:\n{}",
                String::from_utf8_lossy(&out.stdout)
            );
        }
    }
    // With --skip-bad the same inputs are fitted without the bad row and file.
    let out = precrash(&["fit-theta", c, k, "--json", "--skip-bad"]);
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["pooled"]["runs"], 201 + 3);
    // A FIFO cannot be read twice: it is read once, held, checked and fitted.
    let fifo = d.join("fifo.csv");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        for (text, code) in [
            (format!("{}\n{row}\n{bad_row}\n", header()), 2),
            (format!("{}\n{row}\n{row}\n", header()), 0),
        ] {
            let f = fifo.clone();
            // Opening a FIFO for writing waits for the reader.
            std::thread::spawn(move || std::fs::write(f, text));
            let out = precrash(&["fit-theta", fifo.to_str().unwrap(), "--csv", "--quiet"]);
            assert_eq!(out.status.code(), Some(code));
            let lines = String::from_utf8_lossy(&out.stdout).lines().count();
            assert_eq!(
                lines,
                if code == 0 { 3 } else { 0 },
                "header and two rows, or nothing"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// An implausible but accepted value (`Case::warnings`) is a warning on
/// stderr, as `reconstruct` prints it, and the run is still fitted.
#[test]
fn case_warnings_are_printed() {
    let d = dir("case-warnings");
    let seed = std::fs::read_to_string(root().join("cases/seed-table1.toml")).unwrap();
    assert!(seed.contains("road_friction = 0.8"));
    let path = d.join("ice.toml");
    std::fs::write(
        &path,
        seed.replace("road_friction = 0.8", "road_friction = 0.02"),
    )
    .unwrap();
    let p = path.to_str().unwrap();
    let out = precrash(&["fit-theta", p, "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.lines()
            .any(|l| l.starts_with("precrash: warning: ")
                && l.contains("key `protocol.road_friction`")),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["pooled"]["runs"], 1);
    // The shipped case has nothing unusual.
    let out = precrash(&["fit-theta", "cases/seed-table1.toml", "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("warning"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn command_line_mistakes_exit_2() {
    let d = dir("mistakes");
    let junk = d.join("runs.txt");
    std::fs::write(&junk, "x").unwrap();
    for (args, says) in [
        (
            vec!["fit-theta", "cases/runs", "--group-by", "colour"],
            "--group-by",
        ),
        (
            vec!["fit-theta", junk.to_str().unwrap()],
            "expected a .toml case file, a .csv",
        ),
        (
            vec!["fit-theta", "no/such/dir"],
            "no such file or directory",
        ),
        (
            vec!["fit-theta", "cases/runs/runs.csv", "--group-by", "colour"],
            "the CSV has no column `colour`",
        ),
        (
            vec!["fit-theta", "cases/runs", "--threads", "0"],
            "--threads",
        ),
        (
            vec!["fit-theta", "cases/forward-example.toml"],
            "vehicles[0].after",
        ),
    ] {
        let out = precrash(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn output_is_the_same_on_one_and_two_threads() {
    let one = precrash(&[
        "fit-theta",
        "cases/runs",
        "cases/seed-table1.toml",
        "--json",
        "--group-by",
        "dir",
        "--threads",
        "1",
    ]);
    let two = precrash(&[
        "fit-theta",
        "cases/runs",
        "cases/seed-table1.toml",
        "--json",
        "--group-by",
        "dir",
        "--threads",
        "2",
    ]);
    assert_eq!(one.status.code(), Some(0));
    assert_eq!(one.stdout, two.stdout);
    let v: serde_json::Value = serde_json::from_slice(&one.stdout).unwrap();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 37);
    // Table 1 comes last, its heading fitted: θ = −28.74 (docs/validate.md).
    let t1 = &runs[36];
    assert_eq!(t1["name"], "seed-table1");
    assert!((t1["theta"]["value"].as_f64().unwrap() + 28.74).abs() < 0.01);
    for key in [
        "theta",
        "theta_b",
        "impulse",
        "impulse_azimuth_deg",
        "energy",
        "pdof_deg",
    ] {
        assert!(!runs[0][key].is_null(), "{key}");
    }
    let groups = v["pooled"]["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 3);
    assert!(v["pooled"]["prior"]["theta"]["sigma"].as_f64().unwrap() > 0.0);
}

#[test]
fn csv_output_has_one_row_per_run() {
    let out = precrash(&["fit-theta", "cases/runs/runs.csv", "--csv", "--quiet"]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 37);
    assert_eq!(
        lines[0],
        precrash::protocol::output::csv_header_line().trim_end()
    );
    let cols = lines[0].split(',').count();
    assert!(lines.iter().all(|l| l.split(',').count() == cols));
    assert!(lines[1].starts_with("run-00,,"));
}

fn arb_run() -> impl Strategy<Value = Run> {
    (0u64..10_000, prop::bool::ANY).prop_map(|(seed, noisy)| {
        let mut g = SplitMix64::new(seed);
        synthetic_run(&mut g, if noisy { 0.03 } else { 0.0 }).0
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn csv_rows_round_trip(run in arb_run()) {
        let row = csv::run_row(&run).unwrap();
        let (back, _) = parse(&row).unwrap();
        let (a, b) = (theta::fit(&run), theta::fit(&back));
        prop_assert_eq!(&a.name, &b.name);
        prop_assert!(rel(a.theta.value, b.theta.value) < 1e-12);
        prop_assert!(rel(a.theta_b.unwrap().value, b.theta_b.unwrap().value) < 1e-12);
        prop_assert!(rel(a.restitution.unwrap().value, b.restitution.unwrap().value) < 1e-12);
        prop_assert!(rel(a.theta.determined_sigma().unwrap(), b.theta.determined_sigma().unwrap()) < 1e-12);
    }
}
