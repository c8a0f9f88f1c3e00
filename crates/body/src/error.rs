//! The crate's error type, and the one error about a file that every crate reading files uses.

/// A file that cannot be read or written, or whose content is wrong: the file, and what is wrong
/// (with the line, field or frame where known).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct FileError {
    /// The file.
    pub path: String,
    /// What is wrong, where.
    pub message: String,
}

impl FileError {
    /// About `path`.
    pub fn new(path: &std::path::Path, message: impl Into<String>) -> Self {
        FileError { path: path.display().to_string(), message: message.into() }
    }
}

/// What can go wrong building or reading a figure.
#[derive(Debug, thiserror::Error)]
pub enum BodyError {
    /// A field of the figure has a value it cannot take.
    #[error("field `{field}`: {message}")]
    Field {
        /// Dotted path of the field, e.g. `dimensions.mass_kg`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// The figure file cannot be read or is not valid JSON for a figure.
    #[error(transparent)]
    File(FileError),
}

impl BodyError {
    /// An error about one field.
    pub fn field(field: impl Into<String>, message: impl Into<String>) -> Self {
        BodyError::Field { field: field.into(), message: message.into() }
    }
}
