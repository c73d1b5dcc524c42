//! The one error of reading an input file (robot description, scenario,
//! study, URDF), and [`Check`], the range checks every reader shares.
//!
//! Every variant names the file; its `Display` is one line in the style of a
//! compiler diagnostic, e.g.
//! `robots/x.yaml:12:5: arms[0].links[1]: unknown field `mas`, expected one of ...`
//! or `scenarios/x.yaml: initial.q: robot two_arm_6dof has 12 joints, got 11 values`.

use nalgebra::Vector3;

use crate::yaml_error::{YamlProblem, location};

/// Why an input file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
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
    /// A value breaks a rule of its schema (SPEC section 2 for robots), or
    /// does not fit the robot or the scenario.
    #[error("{file}: {}{message}", field_prefix(.field))]
    Invalid {
        /// The file, as given.
        file: String,
        /// Path of the offending field, e.g. `arms[1].links[0].inertia`
        /// (empty when the whole file is at fault).
        field: String,
        /// What is wrong.
        message: String,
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
}

impl InputError {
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
    pub fn invalid(file: &str, field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Invalid {
            file: file.to_string(),
            field: field.into(),
            message: message.into(),
        }
    }

    /// A file that cannot be read.
    pub fn io(file: &str, source: std::io::Error) -> Self {
        Self::Io {
            file: file.to_string(),
            source,
        }
    }

    /// A YAML error, with serde_yaml's " at line L column C" moved into the
    /// `file:line:column:` prefix.
    pub fn yaml(file: &str, err: YamlProblem) -> Self {
        let YamlProblem { message, line, column } = err;
        Self::Yaml {
            file: file.to_string(),
            message,
            line,
            column,
        }
    }
}

fn field_prefix(field: &str) -> String {
    if field.is_empty() {
        String::new()
    } else {
        format!("{field}: ")
    }
}

/// Validation of the values of one input file: each check passes the value
/// through or names the file and the field.
#[derive(Debug, Clone, Copy)]
pub struct Check<'a> {
    /// The file, as given.
    pub file: &'a str,
}

impl Check<'_> {
    /// A validation error of `field`.
    pub fn err(&self, field: impl Into<String>, message: impl Into<String>) -> InputError {
        InputError::invalid(self.file, field, message)
    }

    /// `x`, if finite.
    pub fn finite(&self, field: &str, x: f64) -> Result<f64, InputError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(field, format!("must be finite, got {x}")))
        }
    }

    /// `x`, if finite and > 0.
    pub fn positive(&self, field: &str, x: f64) -> Result<f64, InputError> {
        if x > 0.0 && x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(field, format!("must be > 0, got {x}")))
        }
    }

    /// `x`, if finite and >= 0.
    pub fn non_negative(&self, field: &str, x: f64) -> Result<f64, InputError> {
        if x >= 0.0 && x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(field, format!("must be >= 0, got {x}")))
        }
    }

    /// `v`, if every component is finite (the first that is not is named
    /// `field[i]`).
    pub fn finite_vector(&self, field: &str, v: [f64; 3]) -> Result<Vector3<f64>, InputError> {
        for (i, x) in v.iter().enumerate() {
            self.finite(&format!("{field}[{i}]"), *x)?;
        }
        Ok(Vector3::from(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_is_one_line_with_file_and_field() {
        let err = InputError::invalid("robots/x.yaml", "arms[0].links[2].mass", "must be > 0, got -1");
        assert_eq!(
            err.to_string(),
            "robots/x.yaml: arms[0].links[2].mass: must be > 0, got -1"
        );
        assert_eq!(err.file(), "robots/x.yaml");
        assert_eq!(err.field(), Some("arms[0].links[2].mass"));
        let whole = InputError::invalid("runs.csv", "", "no header");
        assert_eq!(whole.to_string(), "runs.csv: no header");
    }

    #[test]
    fn yaml_puts_the_location_after_the_file() {
        let err = InputError::Yaml {
            file: "r.yaml".into(),
            message: "base: missing field `mass`".into(),
            line: Some(2),
            column: Some(3),
        };
        assert_eq!(err.to_string(), "r.yaml:2:3: base: missing field `mass`");
        let err = InputError::Yaml {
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
        let err = InputError::yaml("r.yaml", parse.unwrap_err().into());
        let text = err.to_string();
        assert!(text.starts_with("r.yaml:2:4: "), "{text}");
        assert!(!text.contains("at line"), "{text}");
        assert_eq!(err.line(), Some(2));
    }

    #[test]
    fn io_names_the_file() {
        let err = InputError::io(
            "nowhere.yaml",
            std::io::Error::new(std::io::ErrorKind::NotFound, "not found"),
        );
        assert_eq!(err.file(), "nowhere.yaml");
        assert!(err.to_string().starts_with("nowhere.yaml: cannot read the file"));
        assert!(std::error::Error::source(&err).is_some());
    }

    #[test]
    fn checks_name_the_field() {
        let c = Check { file: "s.yaml" };
        assert_eq!(c.positive("a", 2.0).unwrap(), 2.0);
        assert_eq!(
            c.positive("a", 0.0).unwrap_err().to_string(),
            "s.yaml: a: must be > 0, got 0"
        );
        assert_eq!(c.non_negative("b", 0.0).unwrap(), 0.0);
        assert_eq!(
            c.non_negative("b", f64::NAN).unwrap_err().to_string(),
            "s.yaml: b: must be >= 0, got NaN"
        );
        assert_eq!(
            c.finite_vector("v", [0.0, f64::INFINITY, 1.0]).unwrap_err().to_string(),
            "s.yaml: v[1]: must be finite, got inf"
        );
    }
}
