//! Errors of reading a robot description.
//!
//! Every variant names the file; its `Display` is one line in the style of a
//! compiler diagnostic, e.g.
//! `robots/x.yaml:12:5: arms[0].links[1]: unknown field `mas`, expected one of ...`
//! or `robots/x.yaml: arms[0].links[2].mass: must be > 0, got -1`.

/// Why a robot description could not be read.
#[derive(Debug, thiserror::Error)]
pub enum DescriptionError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {source}")]
    Io {
        /// The file, as given.
        file: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The text is not YAML of the expected shape (syntax, unknown or missing
    /// field, wrong type, malformed angle).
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
    /// A URDF could not be imported (the message names the file and the
    /// joint, link or option).
    #[error("{message}")]
    Import {
        /// The URDF file.
        file: String,
        /// The importer's one line (naming the file).
        message: String,
    },
    /// The YAML parsed but a value breaks a rule of SPEC section 2.
    #[error("{file}: {field}: {message}")]
    Invalid {
        /// The file, as given.
        file: String,
        /// Path of the offending field, e.g. `arms[1].links[0].inertia`.
        field: String,
        /// What is wrong.
        message: String,
    },
}

impl DescriptionError {
    /// The file the error is about.
    pub fn file(&self) -> &str {
        match self {
            Self::Io { file, .. }
            | Self::Yaml { file, .. }
            | Self::Invalid { file, .. }
            | Self::Import { file, .. } => file,
        }
    }

    /// The offending field of a validation error.
    pub fn field(&self) -> Option<&str> {
        match self {
            Self::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }

    /// The 1-based line of a YAML error, where the parser gives it.
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::Yaml { line, .. } => *line,
            _ => None,
        }
    }

    /// A validation error.
    pub(crate) fn invalid(file: &str, field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Invalid {
            file: file.to_string(),
            field: field.into(),
            message: message.into(),
        }
    }

    /// A YAML error, with serde_yaml's " at line L column C" moved into the
    /// `file:line:column:` prefix.
    pub(crate) fn yaml(file: &str, err: crate::yaml_error::YamlProblem) -> Self {
        let crate::yaml_error::YamlProblem { message, line, column } = err;
        Self::Yaml {
            file: file.to_string(),
            message,
            line,
            column,
        }
    }
}

use crate::yaml_error::location;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_is_one_line_with_file_and_field() {
        let err = DescriptionError::invalid("robots/x.yaml", "arms[0].links[2].mass", "must be > 0, got -1");
        assert_eq!(
            err.to_string(),
            "robots/x.yaml: arms[0].links[2].mass: must be > 0, got -1"
        );
        assert_eq!(err.file(), "robots/x.yaml");
        assert_eq!(err.field(), Some("arms[0].links[2].mass"));
    }

    #[test]
    fn yaml_puts_the_location_after_the_file() {
        let err = DescriptionError::Yaml {
            file: "r.yaml".into(),
            message: "base: missing field `mass`".into(),
            line: Some(2),
            column: Some(3),
        };
        assert_eq!(err.to_string(), "r.yaml:2:3: base: missing field `mass`");
        let err = DescriptionError::Yaml {
            file: "r.yaml".into(),
            message: "EOF while parsing a value".into(),
            line: None,
            column: None,
        };
        assert_eq!(err.to_string(), "r.yaml: EOF while parsing a value");
    }

    #[test]
    fn yaml_from_serde_yaml_strips_the_trailing_location() {
        let parse: Result<std::collections::BTreeMap<String, f64>, _> = serde_yaml::from_str("a: 1\nb: abc\n");
        let err = DescriptionError::yaml("r.yaml", parse.unwrap_err().into());
        let text = err.to_string();
        assert!(text.starts_with("r.yaml:2:4: "), "{text}");
        assert!(!text.contains("at line"), "{text}");
        assert_eq!(err.line(), Some(2));
    }

    #[test]
    fn io_names_the_file() {
        let err = DescriptionError::Io {
            file: "nowhere.yaml".into(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "not found"),
        };
        assert_eq!(err.file(), "nowhere.yaml");
        assert!(err.to_string().starts_with("nowhere.yaml: cannot read the file"));
        assert!(std::error::Error::source(&err).is_some());
    }
}
