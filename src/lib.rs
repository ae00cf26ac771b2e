//! # precrash
//!
//! Reconstructs the state of two vehicles *before* a collision from what is
//! measured *after* it: a constrained weighted least-squares inverse of a
//! point-impulse collision model.
//!
//! Data flows one way, and the modules follow it:
//!
//! - [`case`]: reading and validating a case file (the edge where input arrives);
//! - [`physics`]: frames, impulse, the forward collision models (no I/O, no fitting);
//! - [`estimation`]: the inverse problem assembled from a case, the inner convex
//!   solve (clarabel), the outer search (argmin), and the linearised uncertainty;
//! - [`report`]: human tables and machine JSON built from a result.
//!
//! Sign conventions are stated once, in `docs/conventions.md`.
#![warn(missing_docs)]

pub mod case;
pub mod estimation;
pub mod forward;
pub mod physics;
pub mod protocol;
pub mod report;
pub mod rng;
pub mod units;
pub mod value;
