//! The scenario a study varies, as a YAML tree, and the paths into it that
//! name the study's parameters.
//!
//! A study file is a scenario file with a `study:` section; instead of
//! repeating a scenario it may name one with `extends: other.yaml` and
//! override fields of it (mappings are merged key by key, anything else is
//! replaced). [`ScenarioDocument`] is the scenario without `study` and
//! `extends`: the tree the sampled parameters are applied to and the text
//! the scenario parser reads. Without `extends`, that text is the file with
//! the `study:` block blanked out, so the scenario parser's line numbers are
//! the file's.

use std::fmt;
use std::path::{Path, PathBuf};

use serde_yaml::{Mapping, Value};

use super::StudyError;
use super::sampling::SampledParameters;
use crate::input_error::InputError;
use crate::scenario::{Scenario, ScenarioError};

/// How deep `extends` chains may go (a guard against cycles).
const MAX_EXTENDS: usize = 8;

/// One step of a [`DocPath`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Step {
    /// A mapping key.
    Key(String),
    /// A sequence index.
    Index(usize),
}

/// A path into a YAML tree: keys separated by dots, sequence indices in
/// brackets, e.g. `target.spin_rate_deg_s` or `loads[0].tip.force[1]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DocPath {
    steps: Vec<Step>,
}

impl DocPath {
    /// Parses `a.b[2].c`; keys are `[A-Za-z0-9_-]+`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = |why: &str| format!("'{text}' is not a path (keys separated by '.', indices as [i]): {why}");
        let mut steps = Vec::new();
        for segment in text.split('.') {
            let (key, mut rest) = segment.split_at(segment.find('[').unwrap_or(segment.len()));
            if key.is_empty() || !key.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-') {
                return Err(bad(&format!("bad key '{key}'")));
            }
            steps.push(Step::Key(key.to_string()));
            while !rest.is_empty() {
                let close = rest.find(']').ok_or_else(|| bad("unclosed '['"))?;
                let index = rest[1..close]
                    .parse::<usize>()
                    .map_err(|_| bad(&format!("bad index '{}'", &rest[1..close])))?;
                steps.push(Step::Index(index));
                rest = &rest[close + 1..];
                if !rest.is_empty() && !rest.starts_with('[') {
                    return Err(bad(&format!("unexpected '{rest}'")));
                }
            }
        }
        Ok(DocPath { steps })
    }

    /// The steps.
    pub fn steps(&self) -> &[Step] {
        &self.steps
    }

    /// The value at this path, if there is one.
    pub fn get<'v>(&self, root: &'v Value) -> Option<&'v Value> {
        self.steps.iter().try_fold(root, |v, step| match step {
            Step::Key(k) => v.as_mapping()?.get(k.as_str()),
            Step::Index(i) => v.as_sequence()?.get(*i),
        })
    }

    /// The value at this path, creating missing mapping keys (as null) on
    /// the way; sequence indices must exist.
    pub fn get_or_create<'v>(&self, root: &'v mut Value) -> Result<&'v mut Value, String> {
        let mut v = root;
        for (n, step) in self.steps.iter().enumerate() {
            let here = || DocPath {
                steps: self.steps[..n].to_vec(),
            };
            v = match step {
                Step::Key(k) => {
                    if v.is_null() {
                        *v = Value::Mapping(Mapping::new());
                    }
                    let map = v
                        .as_mapping_mut()
                        .ok_or_else(|| format!("'{}' is not a mapping, so it has no key '{k}'", here()))?;
                    map.entry(Value::String(k.clone())).or_insert(Value::Null)
                }
                Step::Index(i) => {
                    let seq = v
                        .as_sequence_mut()
                        .ok_or_else(|| format!("'{}' is not a list", here()))?;
                    let len = seq.len();
                    seq.get_mut(*i)
                        .ok_or_else(|| format!("'{}' has {len} entries, so there is no [{i}]", here()))?
                }
            };
        }
        Ok(v)
    }
}

impl fmt::Display for DocPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (n, step) in self.steps.iter().enumerate() {
            match step {
                Step::Key(k) if n == 0 => write!(f, "{k}")?,
                Step::Key(k) => write!(f, ".{k}")?,
                Step::Index(i) => write!(f, "[{i}]")?,
            }
        }
        Ok(())
    }
}

/// A change to a scenario tree.
#[derive(Debug, Clone, PartialEq)]
pub enum Edit {
    /// Put a number at the path (creating missing keys).
    Set(DocPath, f64),
    /// Put a list of numbers at the path (creating missing keys).
    SetList(DocPath, Vec<f64>),
    /// Put an integer at the path (creating missing keys).
    SetInteger(DocPath, u64),
    /// Multiply every number under the path.
    Scale(DocPath, f64),
    /// Add to every number under the path.
    Add(DocPath, f64),
}

impl Edit {
    /// Applies the change to `root`.
    pub fn apply(&self, root: &mut Value) -> Result<(), String> {
        match self {
            Edit::Set(p, x) => *p.get_or_create(root)? = number(*x),
            Edit::SetList(p, xs) => *p.get_or_create(root)? = Value::Sequence(xs.iter().map(|x| number(*x)).collect()),
            Edit::SetInteger(p, n) => *p.get_or_create(root)? = Value::Number((*n).into()),
            Edit::Scale(p, f) => map_numbers(p, root, |x| x * f)?,
            Edit::Add(p, d) => map_numbers(p, root, |x| x + d)?,
        }
        Ok(())
    }
}

/// A YAML number: integral values as integers (so that integer fields such
/// as counts take them; float fields take integers too), others as floats.
fn number(x: f64) -> Value {
    const EXACT: f64 = 9_007_199_254_740_992.0; // 2^53
    if x.fract() == 0.0 && x.abs() <= EXACT {
        Value::Number((x as i64).into())
    } else {
        Value::Number(x.into())
    }
}

/// Replaces every number under `path` (which must exist) by `f(number)`.
fn map_numbers(path: &DocPath, root: &mut Value, f: impl Fn(f64) -> f64 + Copy) -> Result<(), String> {
    fn walk(v: &mut Value, f: impl Fn(f64) -> f64 + Copy) -> usize {
        match v {
            Value::Number(n) => match n.as_f64() {
                Some(x) => {
                    *v = number(f(x));
                    1
                }
                None => 0,
            },
            Value::Sequence(s) => s.iter_mut().map(|x| walk(x, f)).sum(),
            Value::Mapping(m) => m.values_mut().map(|x| walk(x, f)).sum(),
            _ => 0,
        }
    }
    if path.get(root).is_none() {
        return Err(format!("the scenario has no '{path}' to scale or shift"));
    }
    let v = path.get_or_create(root)?;
    if walk(v, f) == 0 {
        return Err(format!("'{path}' holds no number"));
    }
    Ok(())
}

/// The scenario of a study, without its `study` and `extends` keys.
#[derive(Debug, Clone)]
pub struct ScenarioDocument {
    /// The study file, as given.
    pub file: String,
    /// The folder that relative paths in the scenario (the robot) are
    /// resolved against: the folder of the file that is extended last.
    pub dir: PathBuf,
    /// The tree.
    pub value: Value,
    /// The tree as YAML text; without `extends`, the file itself with the
    /// `study:` block blanked (same line numbers).
    pub text: String,
    /// With `extends`: (file, text) of the study file and of each file it
    /// extends, in that order, to point errors at the lines users wrote.
    pub sources: Vec<(String, String)>,
}

impl ScenarioDocument {
    /// Reads a study file: its scenario, and its `study` section if any.
    pub fn read(path: &Path) -> Result<(Self, Option<Value>), StudyError> {
        let file = path.display().to_string();
        let text = read_text(path, &file)?;
        Self::from_text(&text, &file, path.parent().unwrap_or(Path::new(".")))
    }

    /// [`read`](Self::read) for a study given as text; `file` names it in
    /// errors and `dir` is its folder.
    pub fn from_text(text: &str, file: &str, dir: &Path) -> Result<(Self, Option<Value>), StudyError> {
        let file = file.to_string();
        let mut value = parse_yaml(text, &file)?;
        let map = value
            .as_mapping_mut()
            .ok_or_else(|| StudyError::invalid(&file, "", "a scenario must be a mapping"))?;
        let study = map.remove("study");
        let dir = dir.to_path_buf();
        let mut sources = Vec::new();
        let (value, dir, text) = match map.remove("extends") {
            None => {
                let stripped = blank_top_level_key(text, "study");
                let same = stripped
                    .as_deref()
                    .and_then(|t| serde_yaml::from_str::<Value>(t).ok())
                    .as_ref()
                    == Some(&value);
                let text = match stripped {
                    Some(t) if same => t,
                    _ => to_text(&value, &file)?,
                };
                (value, dir, text)
            }
            Some(base) => {
                sources.push((file.clone(), text.to_string()));
                let (merged, dir) = extend(&file, &dir, base, value, 1, &mut sources)?;
                let text = to_text(&merged, &file)?;
                (merged, dir, text)
            }
        };
        Ok((
            ScenarioDocument {
                file,
                dir,
                value,
                text,
                sources,
            },
            study,
        ))
    }

    /// Parses `text` (this document's scenario, perhaps with a run's
    /// parameters) as a scenario. With `extends`, a YAML error's line in the
    /// merged text is moved to the file and line that hold its key (the
    /// study file first, then the files it extends).
    pub fn parse_scenario(&self, text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_yaml(text, &self.file, &self.dir).map_err(|e| match e {
            ScenarioError::Yaml {
                message,
                line: Some(line),
                file,
                column,
            } if !self.sources.is_empty() => {
                let path = path_at(text, line);
                let found = self
                    .sources
                    .iter()
                    .filter_map(|(f, t)| find_path(t, &path).map(|(depth, l, c)| (depth, f, l, c)))
                    .fold(None, |best: Option<(usize, &String, usize, usize)>, x| match best {
                        Some(b) if b.0 >= x.0 => Some(b),
                        _ => Some(x),
                    });
                match found {
                    Some((_, f, l, c)) => ScenarioError::Yaml {
                        file: f.clone(),
                        message,
                        line: Some(l),
                        column: Some(c),
                    },
                    None => ScenarioError::Yaml {
                        file,
                        message,
                        line: None,
                        column,
                    },
                }
            }
            other => other,
        })
    }

    /// The scenario text with one run's sampled parameters applied.
    pub fn text_with(&self, params: &SampledParameters) -> Result<String, String> {
        let mut value = self.value.clone();
        params.apply(&mut value)?;
        serde_yaml::to_string(&value).map_err(|e| e.to_string())
    }

    /// The scenario's `name`, if it has one.
    pub fn name(&self) -> Option<&str> {
        self.value.get("name").and_then(Value::as_str)
    }
}

fn read_text(path: &Path, file: &str) -> Result<String, StudyError> {
    Ok(std::fs::read_to_string(path).map_err(|e| InputError::io(file, e))?)
}

fn parse_yaml(text: &str, file: &str) -> Result<Value, StudyError> {
    Ok(crate::yaml_error::parse(text).map_err(|e| InputError::yaml(file, e))?)
}

fn to_text(value: &Value, file: &str) -> Result<String, StudyError> {
    serde_yaml::to_string(value).map_err(|e| StudyError::invalid(file, "", e.to_string()))
}

/// The scenario `base` (a path relative to `dir`) with `over` merged into it.
fn extend(
    file: &str,
    dir: &Path,
    base: Value,
    over: Value,
    depth: usize,
    sources: &mut Vec<(String, String)>,
) -> Result<(Value, PathBuf), StudyError> {
    let name = base
        .as_str()
        .ok_or_else(|| StudyError::invalid(file, "extends", "must be the path of a scenario file"))?;
    if depth > MAX_EXTENDS {
        return Err(StudyError::invalid(
            file,
            "extends",
            format!("more than {MAX_EXTENDS} files deep (a cycle?)"),
        ));
    }
    let path = dir.join(name);
    let base_file = path.display().to_string();
    let text = std::fs::read_to_string(&path)
        .map_err(|e| StudyError::invalid(file, "extends", format!("cannot read {base_file}: {e}")))?;
    let mut value = parse_yaml(&text, &base_file)?;
    sources.push((base_file.clone(), text.clone()));
    let map = value
        .as_mapping_mut()
        .ok_or_else(|| StudyError::invalid(&base_file, "", "a scenario must be a mapping"))?;
    if map.contains_key("study") {
        return Err(StudyError::invalid(
            file,
            "extends",
            format!("{base_file} is a study itself; extend a plain scenario"),
        ));
    }
    let base_dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let (mut value, base_dir) = match map.remove("extends") {
        Some(next) => extend(&base_file, &base_dir, next, value, depth + 1, sources)?,
        None => (value, base_dir),
    };
    merge(&mut value, over);
    Ok((value, base_dir))
}

/// The key of a block-YAML line and the column where it starts (a list
/// item's `- ` counts as indentation), if the line holds one.
fn line_key(line: &str) -> Option<(usize, &str)> {
    let body = line.trim_start();
    let mut indent = line.len() - body.len();
    let mut body = body;
    while let Some(rest) = body.strip_prefix("- ") {
        indent += 2;
        body = rest.trim_start();
    }
    if body.starts_with('#') {
        return None;
    }
    let key = body.split_once(':')?.0.trim().trim_matches(|c| c == '"' || c == '\'');
    (!key.is_empty() && !key.contains(['{', '[', ' '])).then_some((indent, key))
}

/// The key path of the entry at 1-based `line` of block-style YAML `text`.
fn path_at(text: &str, line: usize) -> Vec<String> {
    let lines: Vec<&str> = text.lines().take(line).collect();
    let mut path = Vec::new();
    let mut limit = usize::MAX;
    for l in lines.iter().rev() {
        if let Some((indent, key)) = line_key(l)
            && indent < limit
        {
            path.push(key.to_string());
            limit = indent;
            if indent == 0 {
                break;
            }
        }
    }
    path.reverse();
    path
}

/// Where the deepest prefix of `path` is in `text`: (keys matched, 1-based
/// line, 1-based column of the key).
fn find_path(text: &str, path: &[String]) -> Option<(usize, usize, usize)> {
    let mut stack: Vec<(usize, &str)> = Vec::new();
    let mut best: Option<(usize, usize, usize)> = None;
    for (n, l) in text.lines().enumerate() {
        let Some((indent, key)) = line_key(l) else { continue };
        while stack.last().is_some_and(|&(i, _)| i >= indent) {
            stack.pop();
        }
        stack.push((indent, key));
        let matched = stack.len();
        if matched <= path.len()
            && stack.iter().zip(path).all(|((_, k), p)| k == p)
            && best.is_none_or(|b| matched > b.0)
        {
            best = Some((matched, n + 1, indent + 1));
        }
    }
    best
}

/// Merges `over` into `base`: mappings key by key, anything else replaced.
pub fn merge(base: &mut Value, over: Value) {
    match (base, over) {
        (Value::Mapping(b), Value::Mapping(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// `text` with the block of the top-level key `key` replaced by empty lines
/// (same line count), or `None` if there is no such block at column 0.
fn blank_top_level_key(text: &str, key: &str) -> Option<String> {
    let starts_block = |l: &str| l.strip_prefix(key).is_some_and(|r| r.trim_start().starts_with(':'));
    let lines: Vec<&str> = text.split('\n').collect();
    let start = lines.iter().position(|l| starts_block(l))?;
    let len = lines[start + 1..]
        .iter()
        .position(|l| !(l.is_empty() || l.starts_with([' ', '\t', '#', '\r'])))
        .unwrap_or(lines.len() - start - 1);
    let out: Vec<&str> = lines
        .iter()
        .enumerate()
        .map(|(i, l)| if (start..=start + len).contains(&i) { "" } else { l })
        .collect();
    Some(out.join("\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_parse_and_print() {
        let p = DocPath::parse("loads[0].tip.force[2]").unwrap();
        assert_eq!(
            p.steps(),
            [
                Step::Key("loads".into()),
                Step::Index(0),
                Step::Key("tip".into()),
                Step::Key("force".into()),
                Step::Index(2)
            ]
        );
        assert_eq!(p.to_string(), "loads[0].tip.force[2]");
        for bad in ["", "a..b", "a[", "a[x]", "a[1]b", "a b", "a,b"] {
            assert!(DocPath::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn edits_set_scale_and_add() {
        let mut v: Value = serde_yaml::from_str("a: {b: [1.0, 2.0], c: 3}\nd: [{e: 4}]").unwrap();
        Edit::Scale(DocPath::parse("a").unwrap(), 2.0).apply(&mut v).unwrap();
        Edit::Add(DocPath::parse("d[0].e").unwrap(), 0.5).apply(&mut v).unwrap();
        Edit::Set(DocPath::parse("x.y").unwrap(), 0.1).apply(&mut v).unwrap();
        Edit::SetList(DocPath::parse("a.b").unwrap(), vec![0.0, 1.0])
            .apply(&mut v)
            .unwrap();
        let want: Value = serde_yaml::from_str("a: {b: [0, 1], c: 6}\nd: [{e: 4.5}]\nx: {y: 0.1}").unwrap();
        assert_eq!(v, want);
        assert!(Edit::Scale(DocPath::parse("nope").unwrap(), 2.0).apply(&mut v).is_err());
        assert!(Edit::Set(DocPath::parse("d[3].e").unwrap(), 2.0).apply(&mut v).is_err());
        assert!(Edit::Set(DocPath::parse("a.c.z").unwrap(), 2.0).apply(&mut v).is_err());
    }

    #[test]
    fn numbers_survive_the_text_round_trip() {
        let xs = [
            0.1,
            1.0 / 3.0,
            -2.5e-17,
            1e300,
            123_456_789.123_456_79,
            5e-324,
            3.0,
            -7.0,
            9.1e15,
        ];
        let v = Value::Sequence(xs.iter().map(|x| number(*x)).collect());
        let back: Vec<f64> = serde_yaml::from_str(&serde_yaml::to_string(&v).unwrap()).unwrap();
        assert_eq!(
            back.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            xs.map(f64::to_bits)
        );
    }

    #[test]
    fn the_study_block_is_blanked_keeping_line_numbers() {
        let text = "name: a\nstudy:\n  parameters:\n    x: 1\n\n# note\n  # more\nduration: 1\n";
        let out = blank_top_level_key(text, "study").unwrap();
        assert_eq!(out, "name: a\n\n\n\n\n\n\nduration: 1\n");
        assert_eq!(
            blank_top_level_key("name: a\nstudy: {x: 1}\n", "study").unwrap(),
            "name: a\n\n"
        );
        assert!(blank_top_level_key("name: a\nstudyx: 1\n", "study").is_none());
    }

    #[test]
    fn merging_overrides_key_by_key() {
        let mut base: Value = serde_yaml::from_str("a: {b: 1, c: [1, 2]}\nd: 1").unwrap();
        merge(&mut base, serde_yaml::from_str("a: {c: [3]}\ne: 2").unwrap());
        assert_eq!(
            base,
            serde_yaml::from_str::<Value>("a: {b: 1, c: [3]}\nd: 1\ne: 2").unwrap()
        );
    }
}
