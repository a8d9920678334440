//! Why a configuration was refused: [`ConfigError`], naming the key, the
//! file, the environment variable or the override it is about
//! (`docs/design.md` §5, Configuration: a bad setting refuses to start,
//! naming the key).

/// Why a configuration was refused. Every variant names what it is about in
/// `key` (a dotted key, the file path, the environment variable or the
/// override) and displays as `"{key}: {message}"`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ConfigError {
    /// The configuration file could not be read; `key` is its path.
    #[error("{key}: {message}")]
    Read {
        /// The file path.
        key: String,
        /// What went wrong.
        message: String,
    },
    /// The configuration file is not valid TOML; `key` is its path and the
    /// message gives line and column (from 1).
    #[error("{key}: {message}")]
    Syntax {
        /// The file path.
        key: String,
        /// The TOML error, with line and column.
        message: String,
    },
    /// A key that the configuration does not have (in the file, an override,
    /// or a `REACHGUARD_` environment variable; then `key` is the variable).
    #[error("{key}: {message}")]
    UnknownKey {
        /// The dotted key, or the environment variable.
        key: String,
        /// Where it came from and what keys there are.
        message: String,
    },
    /// A value of the wrong type, or one that does not parse.
    #[error("{key}: {message}")]
    InvalidValue {
        /// The dotted key.
        key: String,
        /// What was expected and what was given.
        message: String,
    },
    /// A well-typed value outside its range, or inconsistent settings.
    #[error("{key}: {message}")]
    Invalid {
        /// The dotted key.
        key: String,
        /// The allowed range or the rule broken, and the value.
        message: String,
    },
    /// An override argument not of the form `key=value`.
    #[error("{key}: {message}")]
    BadOverride {
        /// The argument as given.
        key: String,
        /// What the form should be.
        message: String,
    },
}

impl ConfigError {
    /// The key (or file, variable, argument) the error is about.
    pub fn key(&self) -> &str {
        match self {
            ConfigError::Read { key, .. }
            | ConfigError::Syntax { key, .. }
            | ConfigError::UnknownKey { key, .. }
            | ConfigError::InvalidValue { key, .. }
            | ConfigError::Invalid { key, .. }
            | ConfigError::BadOverride { key, .. } => key,
        }
    }

    /// What is wrong, without the key.
    pub fn message(&self) -> &str {
        match self {
            ConfigError::Read { message, .. }
            | ConfigError::Syntax { message, .. }
            | ConfigError::UnknownKey { message, .. }
            | ConfigError::InvalidValue { message, .. }
            | ConfigError::Invalid { message, .. }
            | ConfigError::BadOverride { message, .. } => message,
        }
    }
}
