//! Embedding precrash as a library: read a case file, reconstruct it, and
//! print the speeds (km/h) and the status.
//!
//!     cargo run --example embed [CASE.toml]
//!
//! The case defaults to `cases/seed-table1.toml`.

use std::path::PathBuf;
use std::process::ExitCode;

use precrash::estimation::{Settings, reconstruct};
use precrash::units;

fn main() -> ExitCode {
    let path = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/cases/seed-table1.toml"
            ))
        });
    let case = match precrash::case::read(&path) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let r = match reconstruct(&case, &Settings::default()) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    for (i, v) in r.vehicles.iter().enumerate() {
        let s = &v.speed;
        match s.sigma {
            Some(sigma) => println!(
                "speed {} ({}): {:.1} ± {:.1} km/h",
                i + 1,
                v.label,
                units::kmh(s.value),
                units::kmh(sigma)
            ),
            None => println!(
                "speed {} ({}): {:.1} km/h",
                i + 1,
                v.label,
                units::kmh(s.value)
            ),
        }
    }
    println!("status: {} ({})", r.status.name(), r.status_detail);
    if r.status.trustworthy() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
