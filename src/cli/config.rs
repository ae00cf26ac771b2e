//! What every subcommand shares: the validation error of the command line.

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
