//! What every subcommand shares: the validation error of the command line,
//! and `--units`.

use precrash::units::System;

/// `--units`: the units of the human-readable tables (JSON and CSV are SI).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Units {
    /// SI, speeds also in km/h.
    #[default]
    Metric,
    /// SI and km/h, and mph, ft, lb, lbf·s, ft·lbf beside them.
    Us,
}

impl Units {
    /// The library's unit system.
    pub fn system(self) -> System {
        match self {
            Units::Metric => System::Metric,
            Units::Us => System::Us,
        }
    }
}

/// A command-line mistake that clap cannot see.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// An option's value is out of range.
    #[error("option {option}: {expected}")]
    Option {
        /// The option.
        option: &'static str,
        /// What was expected and found.
        expected: String,
    },
}

/// An option error.
pub fn opt_err(option: &'static str, expected: impl Into<String>) -> ConfigError {
    ConfigError::Option {
        option,
        expected: expected.into(),
    }
}
