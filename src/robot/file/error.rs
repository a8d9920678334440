//! [`RobotFileError`]: why a robot file was refused — unreadable, not TOML or
//! not the schema, or a value out of its range, named by its field path.

/// Why a robot file was refused.
#[derive(Debug, thiserror::Error)]
pub enum RobotFileError {
    /// The file could not be read.
    #[error("cannot read robot file {path}: {source}")]
    Io {
        /// The path given.
        path: String,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML or does not match the schema.
    #[error("robot file {origin}: {message}")]
    Parse {
        /// The file's path or `<built-in>`.
        origin: String,
        /// The parser's message (names the key and position).
        message: String,
    },
    /// A value is out of its valid range.
    #[error("robot file {origin}: {field}: {message}")]
    Invalid {
        /// The file's path or `<built-in>`.
        origin: String,
        /// Path of the offending field, e.g. `link[2].mass`.
        field: String,
        /// What is wrong.
        message: String,
    },
}

impl RobotFileError {
    /// The offending field, when the error concerns one.
    pub fn field(&self) -> Option<&str> {
        match self {
            RobotFileError::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }
}
