//! The crate's error type.

/// What can go wrong reading, fitting or writing motion.
#[derive(Debug, thiserror::Error)]
pub enum MocapError {
    /// A file could not be read or written.
    #[error(transparent)]
    Io(body::FileError),
    /// A file's content is wrong; the message names the line or field.
    #[error(transparent)]
    Format(body::FileError),
    /// A count, rate or size past its bound.
    #[error(transparent)]
    Bounds(#[from] body::OutOfBounds),
    /// The data cannot be used as asked (no frames, unknown marker, ...).
    #[error("{0}")]
    Invalid(String),
    /// An error about the file `path` (its message says what).
    #[error("{path}")]
    InFile {
        /// The file.
        path: String,
        /// What is wrong with it.
        #[source]
        source: Box<MocapError>,
    },
    /// The figure fitted or read is not a valid figure.
    #[error(transparent)]
    Figure(#[from] body::BodyError),
    /// A motion file's companion (an AMC's ASF skeleton, a DeepMimic motion's character file) was
    /// not given and is not where it is looked for.
    #[error("{}: no {what} given, and none at {}", motion.display(), expected.display())]
    NoCompanion {
        /// The motion file.
        motion: std::path::PathBuf,
        /// What it needs: `skeleton` or `character`.
        what: &'static str,
        /// Where it was looked for.
        expected: std::path::PathBuf,
    },
    /// A joint the figure needs has no joint of the file's skeleton under any of its usual names.
    #[error("no source joint for `{target}` (tried {tried}); name it in a mapping file")]
    NoSourceJoint {
        /// The figure's joint.
        target: String,
        /// The names tried, comma-separated.
        tried: String,
    },
    /// The length unit of a file cannot be told from its skeleton's height.
    #[error("{}: cannot tell the length unit from a skeleton {height_file_units:.3} units tall; give it (m, cm, mm, in or cmu)", path.display())]
    UnknownUnit {
        /// The file.
        path: std::path::PathBuf,
        /// The rest pose's height in the file's units.
        height_file_units: f64,
    },
}

impl MocapError {
    /// A format error in a file.
    pub fn format(path: &std::path::Path, message: impl Into<String>) -> Self {
        MocapError::Format(body::FileError::new(path, message))
    }

    /// An I/O error on a file.
    pub fn io(path: &std::path::Path, error: std::io::Error) -> Self {
        MocapError::Io(body::FileError::new(path, error.to_string()))
    }
}
