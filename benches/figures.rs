//! The speed figures of `docs/inverse.md` ("Effort and speed"), printed as
//! `precrash_ms NAME VALUE` lines: each shipped case reconstructed in-process
//! without profiles (median of repeated runs), with profiles, and with Monte
//! Carlo; `benches/compare.sh` runs this and the scipy baseline in the same
//! session and prints the ratios. `cargo bench --bench figures`;
//! `cargo bench --bench figures -- --slow` adds the trajectory cases of
//! `cases/slow/` (issue 13's figures: the fit, the profiles and Monte Carlo
//! 200, which take seconds there).

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use precrash::case;
use precrash::estimation::{Settings, Uncertainty, reconstruct_with};

/// Median wall time (ms) of `f` over enough runs to fill about `budget_ms`.
fn median_ms(budget_ms: f64, mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    f();
    let first = t.elapsed().as_secs_f64() * 1e3;
    let runs = ((budget_ms / first.max(1e-3)) as usize).clamp(3, 201);
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn main() {
    // `cargo bench` passes `--bench`; a name filters the cases.
    let filter: Option<String> = std::env::args().skip(1).find(|a| !a.starts_with("--"));
    let slow = std::env::args().any(|a| a == "--slow");
    let settings = Settings::default();
    let toml_in = |dir: &str| -> Vec<std::path::PathBuf> {
        let mut paths: Vec<_> = std::fs::read_dir(dir)
            .expect("run from the repository root")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        paths.sort();
        paths
    };
    let mut paths = toml_in("cases");
    if slow {
        paths.extend(toml_in("cases/slow"));
    }
    for path in paths {
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        if filter.as_ref().is_some_and(|f| !name.contains(f.as_str())) {
            continue;
        }
        let Ok(case) = case::read(Path::new(&path)) else {
            continue;
        };
        let run = |u: &Uncertainty| reconstruct_with(black_box(&case), &settings, u).ok();
        if run(&Uncertainty::default()).is_none() {
            println!("# {name}: not a reconstruct case");
            continue;
        }
        // A trajectory case (cases/slow/) takes seconds: one timed run of
        // each, and Monte Carlo 200 (issue 13's targets) instead of 1000.
        let trajectories = path.starts_with("cases/slow");
        if trajectories {
            let once = |u: &Uncertainty| {
                let t = Instant::now();
                black_box(run(u));
                t.elapsed().as_secs_f64() * 1e3
            };
            let plain = once(&Uncertainty::default());
            println!("precrash_ms {name} {plain:.1}");
            let with = once(&Uncertainty {
                profiles: true,
                ..Uncertainty::default()
            });
            println!("precrash_profiles_ms {name} {with:.1}");
            let mc = once(&Uncertainty {
                monte_carlo: Some((200, 7)),
                ..Uncertainty::default()
            });
            println!("precrash_mc200_ms {name} {mc:.1}");
            continue;
        }
        let plain = median_ms(2000.0, || {
            black_box(run(&Uncertainty::default()));
        });
        println!("precrash_ms {name} {plain:.3}");
        let profiles = Uncertainty {
            profiles: true,
            ..Uncertainty::default()
        };
        let with = median_ms(3000.0, || {
            black_box(run(&profiles));
        });
        println!("precrash_profiles_ms {name} {with:.3}");
        for n in [1000, 10000] {
            if n == 10000 && name != "seed-table1" {
                continue;
            }
            let mc = Uncertainty {
                monte_carlo: Some((n, 7)),
                ..Uncertainty::default()
            };
            let t = median_ms(0.0, || {
                black_box(run(&mc));
            });
            println!("precrash_mc{n}_ms {name} {t:.3}");
        }
    }
}
