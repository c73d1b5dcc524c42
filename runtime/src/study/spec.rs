//! The `study:` section: which scenario fields vary, and how.
//!
//! ```yaml
//! study:
//!   description: ...                       # optional
//!   seed_path: sensors.noise_seed          # optional: where each run's own seed goes
//!   limits: {wall_s: 60, steps: 100000}    # optional watchdog of every run (monte-carlo
//!                                          # --run-timeout / --max-steps override it)
//!   parameters:                            # path in the scenario -> distribution
//!     target.spin_rate_deg_s: {uniform: {min: 1.0, max: 10.0}}
//!     target.spin_axis: {cone: {axis: [0, 0, 1], max_angle_deg: 20}}
//!     target.mass: {apply: scale, normal: {mean: 1.0, std: 0.1, min: 0.7, max: 1.3}}
//!     target.inertia: {apply: scale, log_uniform: {min: 0.8, max: 1.25}}
//!     grasp.offset[0]: {apply: add, normal: {mean: 0.0, std: 0.005}}
//!     controller.impedance.damping: [5.0, 10.0, 20.0]   # a list: one of them, equally likely
//!     thrusters.force_n: 10.0                            # a number: fixed
//! ```
//!
//! Distributions: `fixed: x` (or a bare number), `uniform: {min, max}`,
//! `log_uniform: {min, max}` (0 < min; the logarithm is uniform),
//! `normal: {mean, std, min, max}` (`min`/`max` optional: a normal
//! truncated to them, by rejection; at least 0.1% of its mass must lie
//! inside), `choice: [..]` (or a bare list), and `cone: {axis, max_angle_deg}`:
//! a unit vector uniformly distributed over the spherical cap of that
//! half-angle around `axis` (for spin axes).
//!
//! `apply` says what the draw does to the scenario field: `set` (the
//! default: the field becomes the draw; missing keys are created), `scale`
//! (every number under the field is multiplied by the draw: a mass, an
//! inertia matrix, a list of gains) or `add` (the draw is added to every
//! number under the field).
//!
//! `retain:` (optional) keeps time histories of the runs: which signals, at
//! which rate, for which runs (see [`super::retain`]).
//!
//! A run past a limit of `limits` becomes a failed row with the reason
//! `timeout: ...` and the study goes on. The step limit is reproducible;
//! the wall-time limit depends on the machine, so a study that hits it may
//! not give the same rows twice.
//!
//! Columns of `runs.csv`: a `set` parameter is one column named by its path;
//! `scale` and `add` ones are `path:scale` and `path:add` (the draw: a
//! factor or an offset); a cone is `path:angle_deg` (its angle from the
//! axis) and the vector `path[0]`, `path[1]`, `path[2]`.

use std::fmt;
use std::path::Path;

use nalgebra::Vector3;
use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, Visitor};

use super::StudyError;
use super::document::{DocPath, ScenarioDocument};
use super::retain::{METRICS, RetainSection, RunsPolicy};
use super::sampling::{SampledParameters, fnv1a};
use crate::input_error::{Check, InputError};
use crate::number_or_list::{MapForm, NumberOrList, deserialize_number_or_list};
use crate::sim::Watchdog;

/// How a draw changes its scenario field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Apply {
    /// The field becomes the draw.
    Set,
    /// Every number under the field is multiplied by the draw.
    Scale,
    /// The draw is added to every number under the field.
    Add,
}

/// A distribution of one parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Always this value.
    Fixed(f64),
    /// Uniform on [min, max).
    Uniform {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// ln x uniform on [ln min, ln max).
    LogUniform {
        /// Lower bound (> 0).
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// Normal, optionally truncated to [min, max].
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        std: f64,
        /// Lower truncation bound.
        min: f64,
        /// Upper truncation bound.
        max: f64,
    },
    /// One of the values, equally likely.
    Choice(Vec<f64>),
    /// A unit vector uniform over the spherical cap around `axis`.
    Cone {
        /// Unit axis.
        axis: Vector3<f64>,
        /// Half-angle, rad.
        max_angle: f64,
    },
}

/// One varied scenario field.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The path as written in the study.
    pub name: String,
    /// The path.
    pub path: DocPath,
    /// What the draw does.
    pub apply: Apply,
    /// The draw.
    pub distribution: Distribution,
}

impl Parameter {
    /// This parameter's columns in `runs.csv`.
    pub fn columns(&self) -> Vec<String> {
        match (&self.distribution, self.apply) {
            (Distribution::Cone { .. }, _) => {
                let n = &self.name;
                vec![
                    format!("{n}:angle_deg"),
                    format!("{n}[0]"),
                    format!("{n}[1]"),
                    format!("{n}[2]"),
                ]
            }
            (_, Apply::Set) => vec![self.name.clone()],
            (_, Apply::Scale) => vec![format!("{}:scale", self.name)],
            (_, Apply::Add) => vec![format!("{}:add", self.name)],
        }
    }
}

/// A study: the scenario, what varies, and a digest of both (a resumed or
/// merged study must have the same).
#[derive(Debug, Clone)]
pub struct Study {
    /// The scenario, without `study`.
    pub document: ScenarioDocument,
    /// Free text.
    pub description: Option<String>,
    /// The varied fields, in the file's order.
    pub parameters: Vec<Parameter>,
    /// Where each run's own seed (for sensor noise, ...) is written, if anywhere.
    pub seed_path: Option<DocPath>,
    /// Limits of every run (`study.limits`): a run past one is a failed row
    /// with the reason "timeout: ...".
    pub watchdog: Watchdog,
    /// The time histories to keep (`study.retain`), if any.
    pub retain: Option<RetainSection>,
    /// FNV-1a of the scenario and the study section (canonical YAML) and
    /// of the robot file's content, hex.
    pub digest: String,
}

impl Study {
    /// Reads a study file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, StudyError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| InputError::io(&file, e))?;
        Self::from_text(&text, &file, path.parent().unwrap_or(Path::new(".")))
    }

    /// Reads a study given as text; `file` names it in errors and `dir` is its folder.
    pub fn from_text(text: &str, file: &str, dir: &Path) -> Result<Self, StudyError> {
        let (document, study) = ScenarioDocument::from_text(text, file, dir)?;
        let Some(section) = study else {
            return Err(StudyError::invalid(
                file,
                "study",
                "the scenario has no `study:` section (what varies, and how)",
            ));
        };
        let raw: Doc = crate::yaml_error::parse(text).map_err(|e| InputError::yaml(file, e))?;
        let raw = raw
            .study
            .ok_or_else(|| StudyError::invalid(file, "study", "must be a mapping with `parameters`"))?;
        let check = Check { file };
        let reader = Reader { check };
        let parameters = raw
            .parameters
            .0
            .into_iter()
            .map(|(name, p)| reader.parameter(name, p))
            .collect::<Result<Vec<_>, _>>()?;
        let seed_path = raw
            .seed_path
            .map(|p| DocPath::parse(&p).map_err(|e| check.err("study.seed_path", e)))
            .transpose()?;
        let watchdog = match raw.limits {
            None => Watchdog::default(),
            Some(l) => Watchdog {
                wall_s: l
                    .wall_s
                    .map(|w| reader.positive_number("study.limits.wall_s", w))
                    .transpose()?,
                steps: match l.steps {
                    Some(0) => return Err(check.err("study.limits.steps", "must be >= 1").into()),
                    s => s,
                },
            },
        };
        let retain = raw.retain.map(|r| reader.retain(r)).transpose()?;
        // The robot file's bytes too: a study resumed or merged after the
        // robot changed is another study. (Unreadable: the scenario check
        // below says so.)
        let robot = document
            .value
            .get("robot")
            .and_then(serde_yaml::Value::as_str)
            .and_then(|r| std::fs::read(document.dir.join(r)).ok())
            .unwrap_or_default();
        let canonical = format!(
            "{}\n---\n{}\n---\nrobot {:016x}",
            serde_yaml::to_string(&document.value).unwrap_or_default(),
            serde_yaml::to_string(&section).unwrap_or_default(),
            fnv1a(&robot)
        );
        let study = Study {
            document,
            description: raw.description,
            parameters,
            seed_path,
            watchdog,
            retain,
            digest: format!("{:016x}", fnv1a(canonical.as_bytes())),
        };
        study.check_paths()?;
        Ok(study)
    }

    /// The `runs.csv` columns of the sampled parameters.
    pub fn columns(&self) -> Vec<String> {
        self.parameters.iter().flat_map(Parameter::columns).collect()
    }

    /// Every parameter's path must take its edit (checked on one draw).
    fn check_paths(&self) -> Result<(), StudyError> {
        let sample = self.sample(0, 0);
        let check = Check {
            file: &self.document.file,
        };
        for (p, edit) in self.parameters.iter().zip(sample.edits()) {
            let mut v = self.document.value.clone();
            edit.apply(&mut v)
                .map_err(|e| check.err(format!("study.parameters.{}", p.name), e))?;
        }
        if let Some(path) = &self.seed_path {
            path.get_or_create(&mut self.document.value.clone())
                .map_err(|e| check.err("study.seed_path", e))?;
        }
        Ok(())
    }

    /// The scenario text of one run: the scenario with its sampled parameters applied.
    pub fn scenario_text(&self, params: &SampledParameters) -> Result<String, String> {
        self.document.text_with(params)
    }
}

/// The top level of a study file (only `study` is read here).
#[derive(Deserialize)]
struct Doc {
    #[serde(default)]
    study: Option<RawStudy>,
}

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a study: a mapping with `parameters` and optional `description`, `seed_path`, `limits`, `retain`"
)]
struct RawStudy {
    #[serde(default)]
    description: Option<String>,
    parameters: RawParameters,
    #[serde(default)]
    seed_path: Option<String>,
    #[serde(default)]
    limits: Option<RawLimits>,
    #[serde(default)]
    retain: Option<RawRetain>,
}

/// `retain: {signals, every_s | rate_hz, runs}`.
#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "retained histories: {signals: [...], optional every_s or rate_hz, runs: all | failed | {worst: {n, by}} | {sample: n}}"
)]
struct RawRetain {
    signals: Vec<String>,
    #[serde(default)]
    every_s: Option<f64>,
    #[serde(default)]
    rate_hz: Option<f64>,
    #[serde(default)]
    runs: Option<serde_yaml::Value>,
}

/// `{worst: {n, by}}` or `{sample: n}` (`all` and `failed` are strings).
#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "which runs: all, failed, {worst: {n, by}} or {sample: n}"
)]
struct RawRunsMap {
    #[serde(default)]
    worst: Option<RawWorst>,
    #[serde(default)]
    sample: Option<usize>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "the worst runs: {n, by: METRIC}")]
struct RawWorst {
    n: usize,
    by: String,
}

/// `limits: {wall_s, steps}` of every run.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "run limits: {wall_s, steps}, both optional")]
struct RawLimits {
    #[serde(default)]
    wall_s: Option<f64>,
    #[serde(default)]
    steps: Option<usize>,
}

/// `path: distribution` pairs, in the file's order.
struct RawParameters(Vec<(String, RawParameter)>);

impl<'de> Deserialize<'de> for RawParameters {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawParameters;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a mapping from scenario paths to distributions")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawParameters, A::Error> {
                let mut out: Vec<(String, RawParameter)> = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    if out.iter().any(|(k, _)| *k == key) {
                        return Err(de::Error::custom(format!("parameter '{key}' is given twice")));
                    }
                    let value = map.next_value()?;
                    out.push((key, value));
                }
                Ok(RawParameters(out))
            }
        }
        d.deserialize_map(V)
    }
}

/// A number (fixed), a list (choice) or a mapping.
struct RawParameter(RawParameterMap);

#[derive(Deserialize, Default)]
#[serde(
    deny_unknown_fields,
    expecting = "a distribution: one of `fixed`, `uniform`, `log_uniform`, `normal`, `choice`, `cone`, and optional `apply: set | scale | add`"
)]
struct RawParameterMap {
    #[serde(default)]
    apply: Option<Apply>,
    #[serde(default)]
    fixed: Option<f64>,
    #[serde(default)]
    uniform: Option<RawRange>,
    #[serde(default)]
    log_uniform: Option<RawRange>,
    #[serde(default)]
    normal: Option<RawNormal>,
    #[serde(default)]
    choice: Option<Vec<f64>>,
    #[serde(default)]
    cone: Option<RawCone>,
}

impl<'de> Deserialize<'de> for RawParameter {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let expecting = "a number (fixed), a list of numbers (one of them) or a distribution mapping";
        Ok(RawParameter(match deserialize_number_or_list(d, expecting, None)? {
            NumberOrList::Number(x) => RawParameterMap {
                fixed: Some(x),
                ..Default::default()
            },
            NumberOrList::List(values) => RawParameterMap {
                choice: Some(values),
                ..Default::default()
            },
            NumberOrList::Map(map) => map,
        }))
    }
}

impl MapForm for RawParameterMap {
    fn from_map<'de, A: MapAccess<'de>>(map: A, _: &dyn de::Expected) -> Result<Self, A::Error> {
        Self::deserialize(de::value::MapAccessDeserializer::new(map))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a range: {min, max}")]
struct RawRange {
    min: f64,
    max: f64,
}

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a normal distribution: {mean, std} and optional truncation bounds `min`, `max`"
)]
struct RawNormal {
    mean: f64,
    std: f64,
    #[serde(default)]
    min: Option<f64>,
    #[serde(default)]
    max: Option<f64>,
}

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a cone of directions: {axis: [x, y, z], max_angle_deg}"
)]
struct RawCone {
    axis: [f64; 3],
    max_angle_deg: f64,
}

/// Validation of the `study:` section, with the study file's name for the
/// errors.
struct Reader<'a> {
    check: Check<'a>,
}

impl Reader<'_> {
    /// `study.retain.runs`.
    fn runs(&self, v: serde_yaml::Value) -> Result<RunsPolicy, InputError> {
        let field = "study.retain.runs";
        let expected = "must be all, failed, {worst: {n, by}} or {sample: n}";
        match v.as_str() {
            Some("all") => return Ok(RunsPolicy::All),
            Some("failed") => return Ok(RunsPolicy::Failed),
            Some(other) => return Err(self.check.err(field, format!("'{other}': {expected}"))),
            None => {}
        }
        let map: RawRunsMap = serde_yaml::from_value(v).map_err(|e| self.check.err(field, e.to_string()))?;
        match (map.worst, map.sample) {
            (Some(RawWorst { n: 0, .. }), None) => Err(self.check.err("study.retain.runs.worst.n", "must be >= 1")),
            (Some(RawWorst { n, by }), None) if METRICS.contains(&by.as_str()) => Ok(RunsPolicy::Worst { n, by }),
            (Some(RawWorst { by, .. }), None) => Err(self.check.err(
                "study.retain.runs.worst.by",
                format!("'{by}' is not a metric; one of {}", METRICS.join(", ")),
            )),
            (None, Some(0)) => Err(self.check.err("study.retain.runs.sample", "must be >= 1")),
            (None, Some(n)) => Ok(RunsPolicy::Sample(n)),
            _ => Err(self.check.err(field, expected)),
        }
    }

    fn retain(&self, r: RawRetain) -> Result<RetainSection, InputError> {
        let field = "study.retain.signals";
        if r.signals.is_empty() {
            return Err(self.check.err(field, "must name at least one signal"));
        }
        for (i, s) in r.signals.iter().enumerate() {
            if s == "t" || s == "run" {
                return Err(self.check.err(
                    field,
                    format!("'{s}' is always a column of the file; name signals only"),
                ));
            }
            if r.signals[..i].contains(s) {
                return Err(self.check.err(field, format!("'{s}' is given twice")));
            }
        }
        let every_s = match (r.every_s, r.rate_hz) {
            (Some(_), Some(_)) => return Err(self.check.err("study.retain", "give `every_s` or `rate_hz`, not both")),
            (Some(e), None) => Some(self.positive_number("study.retain.every_s", e)?),
            (None, Some(hz)) => Some(1.0 / self.positive_number("study.retain.rate_hz", hz)?),
            (None, None) => None,
        };
        let runs = match r.runs {
            None => RunsPolicy::All,
            Some(v) => self.runs(v)?,
        };
        Ok(RetainSection {
            signals: r.signals,
            every_s,
            runs,
        })
    }

    /// `x`, if finite and > 0 (the study's wording).
    fn positive_number(&self, field: &str, x: f64) -> Result<f64, InputError> {
        if x > 0.0 && x.is_finite() {
            Ok(x)
        } else {
            Err(self.check.err(field, format!("must be a positive number, got {x:?}")))
        }
    }

    fn parameter(&self, name: String, raw: RawParameter) -> Result<Parameter, InputError> {
        let field = format!("study.parameters.{name}");
        let path = DocPath::parse(&name).map_err(|e| self.check.err(&field, e))?;
        let raw = raw.0;
        let given: Vec<&str> = [
            ("fixed", raw.fixed.is_some()),
            ("uniform", raw.uniform.is_some()),
            ("log_uniform", raw.log_uniform.is_some()),
            ("normal", raw.normal.is_some()),
            ("choice", raw.choice.is_some()),
            ("cone", raw.cone.is_some()),
        ]
        .into_iter()
        .filter_map(|(k, there)| there.then_some(k))
        .collect();
        if given.len() != 1 {
            return Err(self.check.err(
                &field,
                format!(
                    "needs exactly one distribution (fixed, uniform, log_uniform, normal, choice, cone), got {}",
                    if given.is_empty() {
                        "none".to_string()
                    } else {
                        given.join(", ")
                    }
                ),
            ));
        }
        let at = |k: &str| format!("{field}.{k}");
        let distribution = if let Some(x) = raw.fixed {
            Distribution::Fixed(self.check.finite(&at("fixed"), x)?)
        } else if let Some(r) = raw.uniform {
            let (min, max) = self.range(&at("uniform"), r)?;
            Distribution::Uniform { min, max }
        } else if let Some(r) = raw.log_uniform {
            let (min, max) = self.range(&at("log_uniform"), r)?;
            if min <= 0.0 {
                return Err(self.check.err(at("log_uniform.min"), format!("must be > 0, got {min}")));
            }
            Distribution::LogUniform { min, max }
        } else if let Some(n) = raw.normal {
            self.normal(&at("normal"), n)?
        } else if let Some(values) = raw.choice {
            if values.is_empty() {
                return Err(self.check.err(at("choice"), "must list at least one value"));
            }
            for (i, x) in values.iter().enumerate() {
                self.check.finite(&format!("{}[{i}]", at("choice")), *x)?;
            }
            Distribution::Choice(values)
        } else if let Some(c) = raw.cone {
            self.cone(&at("cone"), c)?
        } else {
            unreachable!("exactly one distribution was checked above")
        };
        let apply = raw.apply.unwrap_or(Apply::Set);
        if matches!(distribution, Distribution::Cone { .. }) && apply != Apply::Set {
            return Err(self
                .check
                .err(at("apply"), "a cone gives a direction: it can only be `set`"));
        }
        Ok(Parameter {
            name,
            path,
            apply,
            distribution,
        })
    }

    fn range(&self, field: &str, r: RawRange) -> Result<(f64, f64), InputError> {
        let min = self.check.finite(&format!("{field}.min"), r.min)?;
        let max = self.check.finite(&format!("{field}.max"), r.max)?;
        if min < max && (max - min).is_finite() {
            Ok((min, max))
        } else if min < max {
            Err(self
                .check
                .err(field, format!("the span max - min of [{min:?}, {max:?}] overflows")))
        } else {
            Err(self.check.err(
                field,
                format!("needs min < max, got min {min}, max {max} (use `fixed` for a constant)"),
            ))
        }
    }

    fn normal(&self, field: &str, n: RawNormal) -> Result<Distribution, InputError> {
        let mean = self.check.finite(&format!("{field}.mean"), n.mean)?;
        let std = self.check.finite(&format!("{field}.std"), n.std)?;
        if std <= 0.0 {
            return Err(self
                .check
                .err(format!("{field}.std"), format!("must be > 0, got {std}")));
        }
        if !(mean.abs() + 40.0 * std).is_finite() {
            return Err(self.check.err(
                format!("{field}.std"),
                format!("{std:?} is so large that draws around the mean {mean:?} overflow"),
            ));
        }
        let min = n
            .min
            .map(|x| self.check.finite(&format!("{field}.min"), x))
            .transpose()?;
        let max = n
            .max
            .map(|x| self.check.finite(&format!("{field}.max"), x))
            .transpose()?;
        let (min, max) = (min.unwrap_or(f64::NEG_INFINITY), max.unwrap_or(f64::INFINITY));
        if min >= max {
            return Err(self
                .check
                .err(field, format!("needs min < max, got min {min}, max {max}")));
        }
        let mass = normal_cdf((max - mean) / std) - normal_cdf((min - mean) / std);
        if mass < 1e-3 {
            return Err(self.check.err(
                field,
                format!("only {mass:.1e} of the normal's probability lies in [{min}, {max}]: widen the bounds or move the mean"),
            ));
        }
        Ok(Distribution::Normal { mean, std, min, max })
    }

    fn cone(&self, field: &str, c: RawCone) -> Result<Distribution, InputError> {
        let axis = Vector3::from(c.axis);
        let norm = axis.norm();
        if !norm.is_finite() || norm == 0.0 {
            return Err(self
                .check
                .err(format!("{field}.axis"), "must be a finite non-zero vector"));
        }
        let angle = self.check.finite(&format!("{field}.max_angle_deg"), c.max_angle_deg)?;
        if !(0.0..=180.0).contains(&angle) {
            return Err(self.check.err(
                format!("{field}.max_angle_deg"),
                format!("must be in [0, 180], got {angle}"),
            ));
        }
        Ok(Distribution::Cone {
            axis: axis / norm,
            max_angle: angle.to_radians(),
        })
    }
}

/// The standard normal distribution function (Abramowitz and Stegun 7.1.26,
/// absolute error below 1e-7: enough to check truncation bounds).
fn normal_cdf(z: f64) -> f64 {
    if z == f64::INFINITY {
        return 1.0;
    }
    if z == f64::NEG_INFINITY {
        return 0.0;
    }
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.3275911 * x);
    let poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    let erf = 1.0 - poly * (-x * x).exp();
    if z >= 0.0 { 0.5 * (1.0 + erf) } else { 0.5 * (1.0 - erf) }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENARIO: &str = "name: s\nrobot: r.yaml\nmass: 100.0\ninertia: [[1, 0], [0, 2]]\naxis: [0, 0, 1]\nloads: [{force: [1, 2, 3]}]\n";

    fn study(section: &str) -> Result<Study, StudyError> {
        Study::from_text(&format!("{SCENARIO}study:\n{section}"), "s.yaml", Path::new("."))
    }

    #[test]
    fn every_distribution_parses_in_order() {
        let s = study(
            "  seed_path: noise.seed\n  parameters:\n    mass: {apply: scale, normal: {mean: 1, std: 0.1, min: 0.8, max: 1.2}}\n    inertia: {apply: scale, log_uniform: {min: 0.5, max: 2}}\n    axis: {cone: {axis: [0, 0, 2], max_angle_deg: 10}}\n    loads[0].force[1]: {apply: add, uniform: {min: -1, max: 1}}\n    rate: [1, 2, 3]\n    gain: 5\n",
        )
        .unwrap();
        assert_eq!(
            s.columns(),
            [
                "mass:scale",
                "inertia:scale",
                "axis:angle_deg",
                "axis[0]",
                "axis[1]",
                "axis[2]",
                "loads[0].force[1]:add",
                "rate",
                "gain"
            ]
        );
        assert_eq!(s.parameters[5].distribution, Distribution::Fixed(5.0));
        assert_eq!(s.parameters[4].distribution, Distribution::Choice(vec![1.0, 2.0, 3.0]));
        let Distribution::Cone { axis, max_angle } = s.parameters[2].distribution else {
            panic!()
        };
        assert_eq!(axis, Vector3::z());
        assert!((max_angle - 10f64.to_radians()).abs() < 1e-15);
        assert_eq!(s.seed_path.unwrap().to_string(), "noise.seed");
    }

    #[test]
    fn errors_name_the_file_and_field() {
        let cases = [
            (
                "  parameters:\n    mass: {uniform: {min: 2, max: 1}}\n",
                "s.yaml: study.parameters.mass.uniform: needs min < max",
            ),
            (
                "  parameters:\n    mass: {uniform: {min: 1, max: 2}, fixed: 1}\n",
                "study.parameters.mass: needs exactly one distribution",
            ),
            ("  parameters:\n    mass: {apply: scale}\n", "got none"),
            (
                "  parameters:\n    mass: {log_uniform: {min: 0, max: 2}}\n",
                "study.parameters.mass.log_uniform.min: must be > 0",
            ),
            (
                "  parameters:\n    mass: {normal: {mean: 0, std: 1, min: 5, max: 6}}\n",
                "of the normal's probability",
            ),
            (
                "  parameters:\n    mass: {normal: {mean: 0, std: 0}}\n",
                "normal.std: must be > 0",
            ),
            (
                "  parameters:\n    axis: {apply: add, cone: {axis: [0, 0, 1], max_angle_deg: 5}}\n",
                "can only be `set`",
            ),
            (
                "  parameters:\n    axis: {cone: {axis: [0, 0, 0], max_angle_deg: 5}}\n",
                "cone.axis: must be a finite non-zero",
            ),
            (
                "  parameters:\n    nope.x: {apply: scale, fixed: 2}\n",
                "study.parameters.nope.x: the scenario has no 'nope.x'",
            ),
            (
                "  parameters:\n    loads[3].force: 1\n",
                "has 1 entries, so there is no [3]",
            ),
            ("  parameters:\n    mass.x: 1\n", "'mass' is not a mapping"),
            ("  parameters:\n    mass: []\n", "choice: must list at least one value"),
            ("  parameters:\n    a b: 1\n", "is not a path"),
            (
                "  parameters:\n    mass: {uniform: {min: 1, max: 2, mode: 3}}\n",
                "s.yaml:",
            ),
            (
                "  parameters:\n    mass: {gaussian: {mean: 1}}\n",
                "unknown field `gaussian`",
            ),
            ("  params: {}\n", "unknown field `params`"),
        ];
        for (section, want) in cases {
            let e = study(section).unwrap_err().to_string();
            assert!(e.contains(want), "{section}: got '{e}', want '{want}'");
        }
        let e = Study::from_text(SCENARIO, "s.yaml", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("has no `study:` section"), "{e}");
    }

    #[test]
    fn yaml_errors_point_into_the_study_section() {
        let e = study("  parameters:\n    mass: {uniform: {min: 1, maks: 2}}\n").unwrap_err();
        let StudyError::Input(InputError::Yaml { line, message, .. }) = &e else {
            panic!("{e}")
        };
        assert_eq!(*line, Some(9));
        assert!(message.starts_with("study.parameters"), "{message}");
    }

    #[test]
    fn the_digest_follows_the_content_not_the_comments() {
        let a = study("  parameters:\n    mass: 1\n").unwrap();
        let b = study("  # a comment\n  parameters: {mass: 1}\n").unwrap();
        let c = study("  parameters:\n    mass: 2\n").unwrap();
        assert_eq!(a.digest, b.digest);
        assert_ne!(a.digest, c.digest);
    }

    #[test]
    fn the_normal_cdf_is_accurate() {
        for (z, p) in [
            (0.0, 0.5),
            (1.0, 0.841_344_746),
            (-1.96, 0.024_997_895),
            (3.0, 0.998_650_102),
        ] {
            assert!((normal_cdf(z) - p).abs() < 2e-7, "{z}");
        }
    }
}
