//! The crate's error type.

/// What can go wrong reading, fitting or writing motion.
#[derive(Debug, thiserror::Error)]
pub enum MocapError {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What the system said.
        message: String,
    },
    /// A file's content is wrong; the message names the line or field.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong, where.
        message: String,
    },
    /// A count, rate or size past its bound.
    #[error(transparent)]
    Bounds(#[from] body::OutOfBounds),
    /// The data cannot be used as asked (no frames, unknown marker, ...).
    #[error("{0}")]
    Invalid(String),
}

impl MocapError {
    /// A format error in a file.
    pub fn format(path: &std::path::Path, message: impl Into<String>) -> Self {
        MocapError::Format { path: path.display().to_string(), message: message.into() }
    }

    /// An I/O error on a file.
    pub fn io(path: &std::path::Path, error: std::io::Error) -> Self {
        MocapError::Io { path: path.display().to_string(), message: error.to_string() }
    }
}
