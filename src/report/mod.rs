//! Reports built from a result: human tables, machine JSON and CSV (`docs/output.md`), and the self-contained HTML report (`docs/report.md`).

/// The HTML report's computations: reconstruction, state at the answer, profile.
pub mod analysis;
/// The HTML report's charts: residuals, χ² profile.
pub mod charts;
/// Monte Carlo samples as CSV.
pub mod csv;
/// What the HTML report's figures share.
pub mod figure;
/// The self-contained HTML report.
pub mod html;
/// JSON documents.
pub mod json;
/// Markup helpers the HTML report and its figures share.
pub mod markup;
/// The χ² profile over θ.
pub mod profile;
/// The scene from impact to rest: simulated paths and measured rest poses.
pub mod scene;
/// The plan-view sketch at impact.
pub mod sketch;
/// Human-readable tables.
pub mod text;
