//! The crate's error type.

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
    /// The figure file is not valid JSON for a figure.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What is wrong, with the field, line and column where known.
        message: String,
    },
}

impl BodyError {
    /// An error about one field.
    pub fn field(field: impl Into<String>, message: impl Into<String>) -> Self {
        BodyError::Field { field: field.into(), message: message.into() }
    }
}
