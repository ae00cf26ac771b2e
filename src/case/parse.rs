//! Reading a case: bytes → UTF-8 text → TOML → raw case → validated [`Case`],
//! each error located in the file and each warning too.

use std::path::Path;

use super::raw::RawCase;
use super::{Case, CaseError, CaseText, diagnostics, validate};

/// Reads and validates the case file at `path`.
pub fn read(path: &Path) -> Result<Case, CaseError> {
    from_str(&read_text(path)?, path)
}

/// The text of the case file at `path`: an error naming the line and column
/// where it stops being UTF-8.
pub fn read_text(path: &Path) -> Result<String, CaseError> {
    let bytes = std::fs::read(path).map_err(|source| CaseError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    diagnostics::utf8(bytes, path)
}

/// Validates case text; `path` is only used in messages and kept in the case,
/// and so is the text ([`Case::text`]).
pub fn from_str(text: &str, path: &Path) -> Result<Case, CaseError> {
    let raw = diagnostics::deserialize(text, path)?;
    from_raw(raw, path, CaseText::Read(text.to_string()))
}

/// Validates the keys of a case; errors and warnings are located in the
/// text where the keys were read from one ([`CaseText::Read`]).
pub(super) fn from_raw(raw: RawCase, path: &Path, text: CaseText) -> Result<Case, CaseError> {
    let read = match &text {
        CaseText::Read(t) => Some(t.clone()),
        CaseText::Built(_) => None,
    };
    let located = |key: &str| read.as_deref().and_then(|t| diagnostics::locate(t, key));
    let (mut case, warnings) = validate::case(raw, path, text).map_err(|e| match &e {
        CaseError::Invalid { key, at: None, .. } => {
            let at = located(key);
            e.at(at)
        }
        _ => e,
    })?;
    case.warnings = warnings
        .into_iter()
        .map(|(key, message)| {
            let at = located(&key).map_or(String::new(), |l| {
                format!(" (line {}, column {})", l.line, l.column)
            });
            format!(
                "{}: key `{}`: {message}{at}",
                path.display(),
                diagnostics::clip_key(&key)
            )
        })
        .collect();
    Ok(case)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Protocol;

    const SEED: &str = include_str!("../../cases/seed-table1.toml");

    #[test]
    fn protocol_is_kept_and_the_seed_has_no_warnings() {
        let case = from_str(SEED, Path::new("seed.toml")).unwrap();
        assert_eq!(
            case.protocol,
            Protocol {
                software: Some("V-SIM 4.0.34".into()),
                restitution: Some(0.04),
                road_friction: Some(0.8),
            }
        );
        assert!(case.warnings.is_empty(), "{:?}", case.warnings);
    }

    #[test]
    fn a_warning_names_the_file_the_key_and_the_line() {
        let text = SEED.replacen("mass = 2895.0", "mass = 1e7", 1);
        let case = from_str(&text, Path::new("barrier.toml")).unwrap();
        assert_eq!(case.vehicles[0].body.mass, 1e7);
        assert_eq!(
            case.warnings,
            [
                "barrier.toml: key `vehicles[0].mass`: 1e7 is outside the usual 50–60000 kg \
                 for a mass; accepted, check it (line 25, column 1)"
            ]
        );
    }

    #[test]
    fn an_error_is_located_once() {
        let text = SEED.replacen("mass = 1125.0", "mass = 0.0", 1);
        let e = from_str(&text, Path::new("x.toml"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "x.toml: key `vehicles[1].mass`: expected the mass in kg (> 0), found 0 (line 39, column 1)"
        );
    }
}
