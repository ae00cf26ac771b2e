//! Errors in a case file: each names the file, the key and what was expected.

use std::path::{Path, PathBuf};

/// A place in a case file (1-based; the column counts characters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Line.
    pub line: usize,
    /// Column.
    pub column: usize,
}

/// A case file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CaseError {
    /// The file could not be read.
    #[error("{}: cannot read the file: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The file is not UTF-8 text.
    #[error(
        "{}: not UTF-8 text: the bytes stop being valid UTF-8 at line {line}, column {column} (byte {byte}); expected a TOML file saved as UTF-8",
        file.display()
    )]
    Encoding {
        /// The file.
        file: PathBuf,
        /// Line of the first invalid byte.
        line: usize,
        /// Column (characters) of the first invalid byte.
        column: usize,
        /// Byte offset (0-based) of the first invalid byte.
        byte: usize,
    },
    /// Not valid TOML.
    #[error("{}: {message}", file.display())]
    Syntax {
        /// The file.
        file: PathBuf,
        /// What is wrong, with the line and column.
        message: String,
    },
    /// A key that is unknown, or whose value is missing, of the wrong type or
    /// not what the case format allows.
    #[error("{}: key `{key}`: {expected}{}", file.display(), at.map_or(String::new(), |l| format!(" (line {}, column {})", l.line, l.column)))]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The key, as a path (`vehicles[0].mass`), cut to 120 characters.
        key: String,
        /// What was expected, and what was found.
        expected: String,
        /// Where the key is in the file, where known.
        at: Option<Location>,
    },
}

impl CaseError {
    /// An invalid-key error.
    pub fn invalid(file: &Path, key: impl Into<String>, expected: impl Into<String>) -> Self {
        CaseError::Invalid {
            file: file.to_path_buf(),
            key: super::diagnostics::clip_key(&key.into()),
            expected: expected.into(),
            at: None,
        }
    }

    /// The same error located at `at` (an invalid-key error only).
    pub fn at(self, at: Option<Location>) -> Self {
        match self {
            CaseError::Invalid {
                file,
                key,
                expected,
                at: None,
            } => CaseError::Invalid {
                file,
                key,
                expected,
                at,
            },
            other => other,
        }
    }
}
