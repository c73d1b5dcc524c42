//! Errors of a study: bad input (the study file, the scenario it extends, an
//! output folder that is not a study's), or a failure of the machine (a
//! file of the output folder that cannot be written, the thread pool).

use crate::input_error::InputError;

/// Why a study could not be read, resumed or merged.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// An input file is unreadable, malformed or out of range (its file,
    /// and where known its field, line and column).
    #[error(transparent)]
    Input(#[from] InputError),
    /// A file of the output folder could not be read or written.
    #[error("{file}: {message}")]
    Io {
        /// The file, as given.
        file: String,
        /// The underlying error.
        message: String,
    },
    /// Anything else (the thread pool, an inconsistent output folder).
    #[error("{0}")]
    Other(String),
}

impl StudyError {
    /// A validation error.
    pub fn invalid(file: &str, field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Input(InputError::invalid(file, field, message))
    }

    /// A file error.
    pub fn io(file: &std::path::Path, err: impl std::fmt::Display) -> Self {
        Self::Io {
            file: file.display().to_string(),
            message: err.to_string(),
        }
    }

    /// The offending field of a validation error.
    pub fn field(&self) -> Option<&str> {
        match self {
            Self::Input(e) => e.field(),
            _ => None,
        }
    }
}
