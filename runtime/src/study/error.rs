//! Errors of reading a study and of its output folder: one line naming the
//! file and, where known, the field (and the line and column of the YAML).

/// Why a study could not be read, resumed or merged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// A file could not be read or written.
    #[error("{file}: {message}")]
    Io {
        /// The file, as given.
        file: String,
        /// The underlying error.
        message: String,
    },
    /// The text is not YAML of the expected shape.
    #[error("{file}{}: {message}", location(.line, .column))]
    Yaml {
        /// The file, as given.
        file: String,
        /// The parser's message, starting with the field path where it knows it.
        message: String,
        /// 1-based line, where the parser gives it.
        line: Option<usize>,
        /// 1-based column, where the parser gives it.
        column: Option<usize>,
    },
    /// A value is out of range or does not fit the scenario.
    #[error("{file}: {}{message}", field_prefix(.field))]
    Invalid {
        /// The file, as given.
        file: String,
        /// Path of the offending field, e.g. `study.parameters.target.mass.normal.std`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// Anything else (the thread pool, an inconsistent output folder).
    #[error("{0}")]
    Other(String),
}

impl StudyError {
    /// A validation error.
    pub fn invalid(file: &str, field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Invalid {
            file: file.to_string(),
            field: field.into(),
            message: message.into(),
        }
    }

    /// An input that cannot be read (bad input, like a malformed one,
    /// not a failure of the machine).
    pub fn unreadable(file: &str, err: impl std::fmt::Display) -> Self {
        Self::invalid(file, "", err.to_string())
    }

    /// A file error.
    pub fn io(file: &std::path::Path, err: impl std::fmt::Display) -> Self {
        Self::Io {
            file: file.display().to_string(),
            message: err.to_string(),
        }
    }

    /// A YAML error, with serde_yaml's " at line L column C" moved into the prefix.
    pub(crate) fn yaml(file: &str, err: crate::yaml_error::YamlProblem) -> Self {
        let crate::yaml_error::YamlProblem { message, line, column } = err;
        Self::Yaml {
            file: file.to_string(),
            message,
            line,
            column,
        }
    }

    /// The offending field of a validation error.
    pub fn field(&self) -> Option<&str> {
        match self {
            Self::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }
}

use crate::yaml_error::location;

fn field_prefix(field: &str) -> String {
    if field.is_empty() {
        String::new()
    } else {
        format!("{field}: ")
    }
}
