//! The self-contained HTML report (`docs/report.md`): one file with inline
//! CSS and inline SVG, no script, no network, no external asset, readable on
//! screen and on paper.
//!
//! Sections: summary, sketch at impact, the scene from impact to rest
//! (where a vehicle has a measured rest pose), inputs, results, residuals, χ²
//! profile over θ, Monte Carlo, protocol checks, and the audit record (the
//! exact input file, its SHA-256, the precrash version and the settings).
//!
//! A report needs a [`crate::case::Case`] and nothing else
//! ([`crate::report::html::report`]): its [`crate::case::Case::text`] is
//! what the audit record shows and hashes, the file's exact text or, for a
//! case built in code ([`crate::case::CaseBuilder`]), its keys written as
//! TOML.
//! The report holds no date and no path but the one given, so the same
//! file, version and settings give a byte-identical report.
//!
//! This file assembles the page; `style` holds the CSS, `doc` the writer
//! (paragraphs, tables, figures), `format` the number and interval
//! formatting, and one file per section (`summary` also writes the page
//! header; `checks` is the results section's table of physical checks).

use std::fmt::Write;

use crate::case::{Case, CaseError, CaseText, ModelKind};
use crate::estimation::Settings;

use super::analysis::{self, Analysis};

mod audit;
mod checks;
mod chi2_profile;
mod doc;
mod format;
mod impact_sketch;
mod inputs;
mod monte_carlo;
mod protocol_checks;
mod residuals;
mod results;
mod scene_paths;
mod style;
mod summary;

use doc::Doc;
use style::CSS;

/// HTML-escaping, re-exported from [`super::markup`] for callers of `html::escape`.
pub use super::markup::escape;

/// The precrash version that writes the report.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// `--model` over the case file's own model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelOverride {
    /// The model the report is computed with (`--model`).
    pub used: ModelKind,
    /// The model the case file names.
    pub case_file: ModelKind,
}

/// What the report is made of.
#[derive(Debug, Clone, Copy)]
pub struct ReportInput<'a> {
    /// The validated case (with any `--model` override applied). Its
    /// [`Case::source`] is the name the report gives it, its [`Case::text`]
    /// what the audit record shows and hashes.
    pub case: &'a Case,
    /// The reconstruction and what the report computed with it.
    pub analysis: &'a Analysis,
    /// The solver settings.
    pub settings: &'a Settings,
    /// `--model`, where it overrode the case's model.
    pub model_override: Option<ModelOverride>,
    /// The command line that makes this report again; `None` for a report
    /// made in code.
    pub command: Option<&'a str>,
    /// `--units`: US customary figures beside SI where `Us`.
    pub units: crate::units::System,
}

impl<'a> ReportInput<'a> {
    /// The report of `case` with its `analysis` (made with `settings`): no
    /// `--model` override, no command line, metric units.
    pub fn new(case: &'a Case, analysis: &'a Analysis, settings: &'a Settings) -> Self {
        Self {
            case,
            analysis,
            settings,
            model_override: None,
            command: None,
            units: crate::units::System::Metric,
        }
    }
}

/// The report of `case` alone: analysed with `options`
/// ([`analysis::analyse`]) and written as [`document`] writes it, metric,
/// with no command line. A case built in code gets its keys as TOML in the
/// audit record.
///
/// # Errors
///
/// The case's [`CaseError`] where it cannot be posed as an inverse problem.
pub fn report(case: &Case, options: &analysis::Options<'_>) -> Result<String, CaseError> {
    let analysis = analysis::analyse(case, options)?;
    Ok(document(&ReportInput::new(
        case,
        &analysis,
        &options.settings,
    )))
}

/// What the audit record shows of the case, and hashes.
pub(super) struct Shown<'a> {
    /// The name the case goes by (a path, or the builder's name).
    pub(super) name: String,
    /// The text shown: the file's, the TOML of a case built in code, or a
    /// statement that no text exists.
    pub(super) text: std::borrow::Cow<'a, str>,
    /// What the text is.
    pub(super) kind: ShownKind,
    /// Its SHA-256 ([`sha256_hex`]).
    pub(super) hash: String,
}

/// What [`Shown::text`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ShownKind {
    /// A case file's exact text.
    File,
    /// The keys of a case built in code, as TOML.
    BuiltToml,
    /// A statement: the keys of a case built in code could not be written.
    BuiltStatement,
}

impl<'a> Shown<'a> {
    fn of(case: &'a Case) -> Self {
        let name = case.source.display().to_string();
        let (text, kind): (std::borrow::Cow<'a, str>, ShownKind) = match &case.text {
            CaseText::Read(t) => (t.as_str().into(), ShownKind::File),
            CaseText::Built(Ok(t)) => (t.as_str().into(), ShownKind::BuiltToml),
            CaseText::Built(Err(e)) => (
                format!(
                    "This case was built in code ({name}), not read from a file, and its keys could not be written as TOML: {e}. No text of the case can be shown; the inputs section lists the values used."
                )
                .into(),
                ShownKind::BuiltStatement,
            ),
        };
        let hash = sha256_hex(text.as_bytes());
        Self {
            name,
            text,
            kind,
            hash,
        }
    }
}

const SECTIONS: [(&str, &str); 9] = [
    ("summary", "Summary"),
    ("sketch", "Sketch at impact"),
    ("inputs", "Inputs"),
    ("results", "Results"),
    ("residuals", "Residuals"),
    ("profile", "χ² profile over θ"),
    ("monte-carlo", "Monte Carlo"),
    ("protocol", "Protocol checks"),
    ("audit", "Audit record"),
];

/// The SHA-256 digest (FIPS 180-4, by the `sha2` crate) of `bytes` as 64
/// lower-case hexadecimal digits, as `sha256sum` prints it: the audit
/// record's name for the exact bytes of the case file.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .fold(String::with_capacity(64), |mut s, b| {
            let _ = write!(s, "{b:02x}");
            s
        })
}

/// The report as one HTML document.
pub fn document(input: &ReportInput<'_>) -> String {
    let r = &input.analysis.result;
    let case = input.case;
    let shown = Shown::of(case);
    let mut d = Doc { o: String::new() };
    d.raw("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    d.raw("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    let _ = writeln!(
        d.o,
        "<meta name=\"generator\" content=\"precrash {VERSION}\">\n<title>precrash report — {}</title>",
        escape(&case.name)
    );
    let _ = writeln!(d.o, "<style>{CSS}</style>\n</head>\n<body>");

    summary::header(&mut d, input, &shown);
    summary::summary(&mut d, r, input.units);
    d.raw("<nav class=\"toc\"><strong>Contents</strong><ol>");
    let has_scene = scene_paths::plan(input).is_some();
    for (id, title) in SECTIONS.iter().skip(1) {
        let _ = write!(d.o, "<li><a href=\"#{id}\">{}</a></li>", escape(title));
        if *id == "sketch" && has_scene {
            let (id, title) = scene_paths::SECTION;
            let _ = write!(d.o, "<li><a href=\"#{id}\">{}</a></li>", escape(title));
        }
    }
    d.raw("</ol></nav>\n");
    impact_sketch::sketch_section(&mut d, input);
    scene_paths::scene_section(&mut d, input);
    inputs::inputs_section(&mut d, input);
    results::results_section(&mut d, input);
    residuals::residuals_section(&mut d, input);
    chi2_profile::profile_section(&mut d, &input.analysis.profile);
    monte_carlo::monte_carlo_section(&mut d, r);
    protocol_checks::protocol_section(&mut d, &input.analysis.protocol);
    audit::audit_section(&mut d, input, &shown);
    d.raw("</body>\n</html>\n");
    d.o
}

#[cfg(test)]
mod tests {
    use super::sha256_hex;

    // FIPS 180-4's examples (NIST, "SHA256.pdf" of the Cryptographic
    // Standards and Guidelines examples): one block, two blocks, and the
    // empty message.
    #[test]
    fn sha256_abc() {
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn sha256_empty_message() {
        assert_eq!(
            sha256_hex(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
    }

    #[test]
    fn sha256_the_448_bit_message() {
        assert_eq!(
            sha256_hex(b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
        );
    }

    #[test]
    fn sha256_the_896_bit_message_and_a_million_a() {
        assert_eq!(
            sha256_hex(b"abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu"),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1"
        );
        assert_eq!(
            sha256_hex(&vec![b'a'; 1_000_000]),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"
        );
    }

    /// The padding's edge cases: 55 bytes fit one block with the length, 56
    /// and 63 need a second, 64 is a whole block plus a padding block.
    /// Expected values from a second implementation (Python's hashlib).
    #[test]
    fn sha256_padding_boundaries() {
        for (n, expected) in [
            (
                55,
                "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318",
            ),
            (
                56,
                "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a",
            ),
            (
                63,
                "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34",
            ),
            (
                64,
                "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb",
            ),
        ] {
            assert_eq!(sha256_hex(&vec![b'a'; n]), expected, "{n} bytes of 'a'");
        }
    }
}
