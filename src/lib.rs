//! # precrash
//!
//! Reconstructs the state of two vehicles *before* a collision from what is
//! measured *after* it: a constrained weighted least-squares inverse of a
//! point-impulse collision model.
//!
//! ## Example
//!
//! Read a case (here the seed paper's Table 1, `cases/seed-table1.toml`),
//! reconstruct it, and read the answer:
//!
//! ```
//! use std::path::Path;
//!
//! use precrash::estimation::{Settings, Status, reconstruct};
//!
//! let text = include_str!("../cases/seed-table1.toml");
//! // The path only names the case in messages.
//! let case = precrash::case::from_str(text, Path::new("seed-table1.toml"))?;
//! let r = reconstruct(&case, &Settings::default())?;
//!
//! // A fit that fails is a status, not an error: check it before the numbers.
//! assert_eq!(r.status, Status::Converged);
//! assert!(r.status.trustworthy());
//! // Speeds in m/s; the protocol's truth is 19.44 and 25.0 m/s.
//! let speeds: Vec<f64> = r.vehicles.iter().map(|v| v.speed.value).collect();
//! assert!((speeds[0] - 19.44).abs() < 0.2, "{speeds:?}");
//! assert!((speeds[1] - 25.0).abs() < 0.2, "{speeds:?}");
//! println!("{:.1} km/h", precrash::units::kmh(speeds[0]));
//! # Ok::<(), precrash::case::CaseError>(())
//! ```
//!
//! `examples/embed.rs` does the same with a case file named on the command
//! line; [`case::read`] reads one from a path.
//!
//! ## Modules
//!
//! Data flows one way, and the modules follow it:
//!
//! - [`case`]: reading and validating a case file (the edge where input arrives);
//! - [`physics`]: frames, impulse, the forward collision models (no I/O, no fitting);
//! - [`estimation`]: the inverse problem assembled from a case, the inner convex
//!   solve (clarabel), the outer search (argmin), and the linearised uncertainty;
//! - [`report`]: human tables and machine JSON built from a result;
//! - [`protocol`]: a simulator's protocol read, checked and pooled (`validate`,
//!   `fit-theta`); it shares the χ² statistics (`stats`) with [`estimation`],
//!   not the estimator itself.
//!
//! Sign conventions are stated once, in `docs/conventions.md`.
#![deny(missing_docs)]

pub mod case;
pub(crate) mod csv_out;
pub mod estimation;
pub mod forward;
#[doc(hidden)]
pub mod internals;
pub mod physics;
pub mod protocol;
pub mod report;
pub mod rng;
pub(crate) mod stats;
pub mod units;
pub mod value;
