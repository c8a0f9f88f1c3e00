//! The crate's error type.

/// What can go wrong with cameras, images and sequences.
#[derive(Debug, thiserror::Error)]
pub enum VisionError {
    /// A file could not be read or written.
    #[error(transparent)]
    Io(body::FileError),
    /// A file's content is wrong; the message names the line or field.
    #[error(transparent)]
    Format(body::FileError),
    /// Inputs that do not fit together.
    #[error("{0}")]
    Invalid(String),
    /// A folder of frames, which has no frame rate of its own, was given none.
    #[error("{}: a folder of frames has no frame rate", recording.display())]
    NoFrameRate {
        /// The folder.
        recording: std::path::PathBuf,
    },
    /// A recording's offset against the first cannot be estimated and was not given.
    #[error("{}: its keypoints overlap the first recording's too little to estimate its offset", recording.display())]
    NoOffset {
        /// The recording.
        recording: std::path::PathBuf,
    },
    /// The floor was to be found from the feet, which no two views see together.
    #[error("the floor from the feet: the heels and toes are never seen in two views")]
    FeetNotSeen,
}

impl VisionError {
    /// A format error in a file.
    pub fn format(path: &std::path::Path, message: impl Into<String>) -> Self {
        VisionError::Format(body::FileError::new(path, message))
    }

    /// What is wrong, without the file (which the message's context names).
    pub fn message(&self) -> String {
        match self {
            VisionError::Io(file) | VisionError::Format(file) => file.message.clone(),
            VisionError::Invalid(message) => message.clone(),
            other => other.to_string(),
        }
    }

    /// An I/O error on a file.
    pub fn io(path: &std::path::Path, error: impl std::fmt::Display) -> Self {
        VisionError::Io(body::FileError::new(path, error.to_string()))
    }
}
