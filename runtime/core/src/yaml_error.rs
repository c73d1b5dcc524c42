//! The YAML reading and error formatting shared by robot, scenario and
//! study files: one guarded parse (a UTF-8 byte-order mark is dropped; the
//! size and the nesting of flow collections are bounded before the parser
//! sees the text, whose time grows quadratically with deep nesting), and one
//! shape of message.

use serde::de::DeserializeOwned;

/// The largest input file, bytes (a description of many arms is tens of KB).
pub const MAX_BYTES: usize = 4 << 20;
/// The deepest nesting of `[` and `{` (the schemas need three).
pub const MAX_DEPTH: usize = 64;

/// Why a YAML text was refused: the message and where, if known.
#[derive(Debug, Clone, PartialEq)]
pub struct YamlProblem {
    /// The message, starting with the field path where the parser knows it.
    pub message: String,
    /// 1-based line.
    pub line: Option<usize>,
    /// 1-based column.
    pub column: Option<usize>,
}

impl From<serde_yaml::Error> for YamlProblem {
    /// serde_yaml's message without its " at line L column C" suffix, and
    /// the location it named.
    fn from(err: serde_yaml::Error) -> Self {
        let location = err.location();
        let mut message = err.to_string();
        if let Some(loc) = &location {
            let suffix = format!(" at line {} column {}", loc.line(), loc.column());
            message = message.replacen(&suffix, "", 1);
        }
        YamlProblem {
            message,
            line: location.as_ref().map(|l| l.line()),
            column: location.as_ref().map(|l| l.column()),
        }
    }
}

/// `text` without a leading byte-order mark, if it is within the bounds.
pub fn guard(text: &str) -> Result<&str, YamlProblem> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.len() > MAX_BYTES {
        return Err(YamlProblem {
            message: format!(
                "the file has {} bytes, more than the {MAX_BYTES} a robot, scenario or study file may have",
                text.len()
            ),
            line: None,
            column: None,
        });
    }
    if let Some((line, column)) = too_deep(text) {
        return Err(YamlProblem {
            message: format!("collections nested more than {MAX_DEPTH} deep"),
            line: Some(line),
            column: Some(column),
        });
    }
    Ok(text)
}

/// Parses `text` (see [`guard`]).
pub fn parse<T: DeserializeOwned>(text: &str) -> Result<T, YamlProblem> {
    Ok(serde_yaml::from_str(guard(text)?)?)
}

/// The 1-based line and column of the first `[` or `{` nested deeper than
/// [`MAX_DEPTH`], outside quotes and comments.
fn too_deep(text: &str) -> Option<(usize, usize)> {
    let (mut depth, mut line, mut column) = (0usize, 1, 0);
    let (mut quote, mut comment, mut previous) = (None, false, '\n');
    for c in text.chars() {
        column += 1;
        match c {
            // Quoted scalars may span lines: the quote stays open.
            '\n' => (line, column, comment) = (line + 1, 0, false),
            _ if comment => {}
            '"' | '\'' if quote.is_none() && !previous.is_alphanumeric() => quote = Some(c),
            '"' | '\'' if quote == Some(c) => quote = None,
            _ if quote.is_some() => {}
            '#' if previous.is_whitespace() => comment = true,
            '[' | '{' => {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Some((line, column));
                }
            }
            ']' | '}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        previous = c;
    }
    None
}

/// `s` as echoed in a message: whole up to 60 characters, else its start
/// and its length (a message stays one readable line whatever the input).
pub fn shown(s: &str) -> String {
    const MAX: usize = 60;
    match s.char_indices().nth(MAX) {
        None => s.to_string(),
        Some((cut, _)) => format!("{}... ({} bytes)", &s[..cut], s.len()),
    }
}

/// `:line:column`, `:line` or nothing, to follow a file name.
pub fn location(line: &Option<usize>, column: &Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(":{l}:{c}"),
        (Some(l), None) => format!(":{l}"),
        _ => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deep_nesting_is_refused_at_once_with_its_location() {
        let text = format!("a: 1\nb: {}{}\n", "[".repeat(100_000), "]".repeat(100_000));
        let start = std::time::Instant::now();
        let err = parse::<serde_yaml::Value>(&text).unwrap_err();
        assert!(start.elapsed().as_secs_f64() < 1.0);
        assert_eq!((err.line, err.column), (Some(2), Some(4 + MAX_DEPTH)));
        assert!(err.message.contains("nested more than 64"), "{}", err.message);
    }

    #[test]
    fn brackets_in_quotes_and_comments_do_not_count() {
        let text = format!(
            "a: \"{}\"\nb: '{}'\n# {}\nc: [[1, 2], {{d: [3]}}]\n",
            "[".repeat(100),
            "{".repeat(100),
            "[".repeat(100)
        );
        let v: serde_yaml::Value = parse(&text).expect("valid");
        assert_eq!(v["c"][1]["d"][0].as_f64(), Some(3.0));
    }

    #[test]
    fn long_echoes_are_cut() {
        assert_eq!(shown("short"), "short");
        let long = "é".repeat(1000);
        let s = shown(&long);
        assert!(s.starts_with(&"é".repeat(60)) && s.ends_with("... (2000 bytes)"), "{s}");
    }

    #[test]
    fn a_byte_order_mark_is_dropped_and_huge_files_are_refused() {
        let v: serde_yaml::Value = parse("\u{feff}a: 1\n").expect("BOM accepted");
        assert_eq!(v["a"].as_f64(), Some(1.0));
        let big = format!("a: \"{}\"\n", "x".repeat(MAX_BYTES));
        assert!(parse::<serde_yaml::Value>(&big).unwrap_err().message.contains("bytes"));
    }
}
