//! Errors of reading a scenario, in the style of
//! [`DescriptionError`](crate::description::DescriptionError): one line
//! naming the file, the field and, where the YAML parser gives it, the line
//! and column, e.g.
//! `scenarios/x.yaml:7:3: controller.impedance: unknown field `stifness`, expected ...`
//! or `scenarios/x.yaml: initial.q: robot two_arm_6dof has 12 joints, got 11 values`.

use crate::description::DescriptionError;

/// Why a scenario could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {source}")]
    Io {
        /// The file, as given.
        file: String,
        /// The underlying error.
        source: std::io::Error,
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
    /// A value is out of range or does not fit the robot.
    #[error("{file}: {field}: {message}")]
    Invalid {
        /// The file, as given.
        file: String,
        /// Path of the offending field, e.g. `loads[1].tip.arm`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The robot file named by the scenario is invalid.
    #[error("{file}: robot: {source}")]
    Robot {
        /// The scenario file.
        file: String,
        /// The robot description's error (names the robot file).
        source: DescriptionError,
    },
}

impl ScenarioError {
    /// The scenario file the error is about.
    pub fn file(&self) -> &str {
        match self {
            Self::Io { file, .. } | Self::Yaml { file, .. } | Self::Invalid { file, .. } | Self::Robot { file, .. } => {
                file
            }
        }
    }

    /// The offending field of a validation error.
    pub fn field(&self) -> Option<&str> {
        match self {
            Self::Invalid { field, .. } => Some(field),
            Self::Robot { .. } => Some("robot"),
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
}

use crate::yaml_error::location;
