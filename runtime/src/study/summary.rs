//! `study.json` (what study a folder holds) and `summary.json` (what it
//! found). A summary is computed from the rows of `runs.csv` sorted by run
//! index and from `study.json` only — never from a process's memory or
//! clock — so a study merged from shards has the same summary, byte for
//! byte, as the same study run on one machine.

use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Serialize};

use super::stats::{Z95, halves, percentile, point_biserial, wilson};
use super::table::{Columns, Row};
use crate::capture::Metric;

/// How many worst runs are listed per metric.
pub const WORST: usize = 5;
/// Metrics whose worst runs are listed.
pub const WORST_BY: [&str; 2] = [Metric::PeakContactForce.name(), Metric::MaxBaseAttitudeDev.name()];
/// How many failed runs are listed.
pub const FAILED_LISTED: usize = 20;

/// The i-th of N disjoint slices of a study: the runs k with k % N == i.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// i, 0-based.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `i/N` with 0 <= i < N.
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || format!("'{text}' is not a shard: give i/N with 0 <= i < N, e.g. 0/4");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index < count {
            Ok(Shard { index, count })
        } else {
            Err(bad())
        }
    }

    /// Whether run `k` belongs to this shard.
    pub fn contains(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// The run indices of this shard among `runs`.
    pub fn runs(&self, runs: usize) -> impl Iterator<Item = usize> + '_ {
        (self.index..runs).step_by(self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The version of the random streams a run draws from, in `study.json`:
/// the same seed gives other numbers in another version, so a folder of
/// another one is neither resumed nor merged. 1: the sensor noise by the
/// ziggurat ([`crate::capture::sensor`]); 0, a folder written before the
/// field: by Box-Muller.
pub const RANDOM_STREAMS: u32 = 1;

/// `study.json`: which study an output folder holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyMeta {
    /// [`RANDOM_STREAMS`] of the spacearm that wrote the folder (0 if absent).
    #[serde(default)]
    pub random_streams: u32,
    /// The study file, as given to `monte-carlo` (used in replay commands).
    pub scenario: String,
    /// The study's digest ([`Study::digest`](super::Study::digest)).
    pub digest: String,
    /// The seed.
    pub seed: u64,
    /// Runs of the whole study.
    pub runs: usize,
    /// The slice this folder holds; none for the whole study.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// The dynamics backend.
    pub backend: String,
    /// The `runs.csv` header.
    pub columns: Vec<String>,
    /// The time histories kept (`study.retain`), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub retain: Option<super::retain::RetainSpec>,
}

impl StudyMeta {
    /// The runs this folder is to hold.
    pub fn planned(&self) -> Vec<usize> {
        self.shard.unwrap_or(Shard::ALL).runs(self.runs).collect()
    }

    /// The first difference from `other` that makes them different studies
    /// (the shard aside), if any.
    pub fn differs_from(&self, other: &StudyMeta) -> Option<String> {
        let d = |what: &str, a: &dyn fmt::Display, b: &dyn fmt::Display| Some(format!("{what} {a}, not {b}"));
        if self.random_streams != other.random_streams {
            let (a, b) = (self.random_streams, other.random_streams);
            Some(format!(
                "random streams {a}, not {b}: written by another version of spacearm, whose runs draw other \
                 numbers (the sensor noise) from the same seed; run the study into a new --out folder"
            ))
        } else if self.digest != other.digest {
            d("scenario and study digest", &self.digest, &other.digest)
        } else if self.seed != other.seed {
            d("seed", &self.seed, &other.seed)
        } else if self.runs != other.runs {
            d("runs", &self.runs, &other.runs)
        } else if self.backend != other.backend {
            d("backend", &self.backend, &other.backend)
        } else if self.columns != other.columns {
            d("columns", &self.columns.join(","), &other.columns.join(","))
        } else {
            None
        }
    }

    /// The command that replays run `k` alone.
    pub fn replay(&self, k: usize) -> String {
        let backend = if self.backend == "generated" {
            String::new()
        } else {
            format!(" --backend {}", self.backend)
        };
        format!(
            "spacearm simulate {} --run {k} --seed {}{backend}",
            shell_quote(&self.scenario),
            self.seed
        )
    }
}

fn shell_quote(s: &str) -> String {
    if !s.is_empty()
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"/._-+=:,@".contains(&b))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// Percentiles of one metric over the runs where it is finite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricSummary {
    /// Runs with a finite value.
    pub count: usize,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest value.
    pub max: f64,
}

/// How strongly one parameter goes with success.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Influence {
    /// The parameter column.
    pub parameter: String,
    /// Point-biserial correlation of the parameter with success (null when
    /// either is constant).
    pub point_biserial: Option<f64>,
    /// Success rate of the runs below the parameter's median.
    pub success_rate_below_median: Option<f64>,
    /// Success rate of the runs at or above it.
    pub success_rate_above_median: Option<f64>,
}

/// A run singled out by the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunRef {
    /// Run index.
    pub run: usize,
    /// The metric's value (worst runs) or none (failed runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// Outcome.
    pub success: bool,
    /// Why it failed.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub reason: String,
    /// The command that replays it alone.
    pub replay: String,
}

/// Failures grouped by reason, numbers masked (`t = # s: ...`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReasonCount {
    /// The reason with every number replaced by `#`.
    pub reason: String,
    /// Failed runs with it.
    pub count: usize,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The study file.
    pub scenario: String,
    /// The seed.
    pub seed: u64,
    /// The dynamics backend.
    pub backend: String,
    /// The slice summarised, for a shard's own folder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
    /// Runs planned (of the shard, for a shard).
    pub runs_planned: usize,
    /// Runs done.
    pub runs: usize,
    /// Successful runs.
    pub successes: usize,
    /// successes / runs.
    pub success_rate: f64,
    /// 95% Wilson score interval of the success rate.
    pub success_rate_wilson_95: [f64; 2],
    /// Failures by reason, most frequent first.
    pub failures: Vec<ReasonCount>,
    /// p50/p95/p99/max of every metric, over the runs where it is finite
    /// (a JSON object in column order).
    #[serde(serialize_with = "ordered_map")]
    pub metrics: Vec<(String, MetricSummary)>,
    /// Parameters by decreasing |point-biserial correlation| with success
    /// (those with none last, in column order).
    pub influence: Vec<Influence>,
    /// The runs with the largest values of the [`WORST_BY`] metrics (a
    /// JSON object).
    #[serde(serialize_with = "ordered_map")]
    pub worst_runs: Vec<(String, Vec<RunRef>)>,
    /// The first failed runs.
    pub failed_runs: Vec<RunRef>,
}

impl Summary {
    /// The summary of `rows` (sorted by run index) of the study `meta`.
    pub fn new(meta: &StudyMeta, columns: &Columns, rows: &[Row]) -> Self {
        let successes = rows.iter().filter(|r| r.success).count();
        let n = rows.len();
        let (lo, hi) = wilson(successes, n, Z95);
        let reference = |r: &Row, value: Option<f64>| RunRef {
            run: r.run,
            value,
            success: r.success,
            reason: r.reason.clone(),
            replay: meta.replay(r.run),
        };
        let metrics = columns
            .metrics
            .iter()
            .enumerate()
            .map(|(i, name)| {
                (
                    name.clone(),
                    metric_summary(rows.iter().filter_map(|r| r.finite_metric(i))),
                )
            })
            .collect();
        let worst_runs = WORST_BY
            .iter()
            .filter_map(|m| columns.metric(m).map(|i| (m, i)))
            .map(|(m, i)| {
                let mut ranked: Vec<(&Row, f64)> =
                    rows.iter().filter_map(|r| r.finite_metric(i).map(|v| (r, v))).collect();
                ranked.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.run.cmp(&b.0.run)));
                (
                    m.to_string(),
                    ranked.iter().take(WORST).map(|(r, v)| reference(r, Some(*v))).collect(),
                )
            })
            .collect();
        Summary {
            scenario: meta.scenario.clone(),
            seed: meta.seed,
            backend: meta.backend.clone(),
            shard: meta.shard.map(|s| s.to_string()),
            runs_planned: meta.planned().len(),
            runs: n,
            successes,
            success_rate: if n == 0 { f64::NAN } else { successes as f64 / n as f64 },
            success_rate_wilson_95: [lo, hi],
            failures: failures(rows),
            metrics,
            influence: influence(columns, rows),
            worst_runs,
            failed_runs: rows
                .iter()
                .filter(|r| !r.success)
                .take(FAILED_LISTED)
                .map(|r| reference(r, None))
                .collect(),
        }
    }

    /// The `k` parameters that go most with success (fewer if the study
    /// varies fewer): ranked by |point-biserial correlation|, then in
    /// column order.
    pub fn most_influential(&self, k: usize) -> Vec<&str> {
        self.influence.iter().take(k).map(|i| i.parameter.as_str()).collect()
    }

    /// The summary of metric `name`.
    pub fn metric(&self, name: &str) -> Option<&MetricSummary> {
        self.metrics.iter().find(|(n, _)| n == name).map(|(_, m)| m)
    }

    /// The worst runs by metric `name`, if it is one of [`WORST_BY`].
    pub fn worst(&self, name: &str) -> Option<&[RunRef]> {
        self.worst_runs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, r)| r.as_slice())
    }

    /// The JSON text.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
        s.push('\n');
        s
    }
}

/// Serialises (key, value) pairs as a JSON object in their order.
fn ordered_map<S: serde::Serializer, V: Serialize>(pairs: &[(String, V)], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut map = s.serialize_map(Some(pairs.len()))?;
    for (k, v) in pairs {
        map.serialize_entry(k, v)?;
    }
    map.end()
}

fn metric_summary(values: impl Iterator<Item = f64>) -> MetricSummary {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    MetricSummary {
        count: v.len(),
        p50: percentile(&v, 0.5),
        p95: percentile(&v, 0.95),
        p99: percentile(&v, 0.99),
        max: v.last().copied().unwrap_or(f64::NAN),
    }
}

/// Parameters that vary, by decreasing |r| with success.
fn influence(columns: &Columns, rows: &[Row]) -> Vec<Influence> {
    let success: Vec<bool> = rows.iter().map(|r| r.success).collect();
    let mut out: Vec<Influence> = columns
        .parameters
        .iter()
        .enumerate()
        .filter_map(|(i, name)| {
            let x: Vec<f64> = rows.iter().map(|r| r.parameters[i]).collect();
            let finite = x.iter().filter(|v| v.is_finite());
            let varies = finite.clone().any(|v| Some(v) != x.iter().find(|v| v.is_finite()));
            varies.then(|| {
                let (below, above) = halves(&x, &success);
                Influence {
                    parameter: name.clone(),
                    point_biserial: point_biserial(&x, &success),
                    success_rate_below_median: below,
                    success_rate_above_median: above,
                }
            })
        })
        .collect();
    let key = |i: &Influence| i.point_biserial.map_or(-1.0, f64::abs);
    out.sort_by(|a, b| key(b).total_cmp(&key(a)));
    out
}

/// Failures grouped by their reason with numbers masked.
fn failures(rows: &[Row]) -> Vec<ReasonCount> {
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for r in rows.iter().filter(|r| !r.success) {
        *counts.entry(mask_numbers(&r.reason)).or_default() += 1;
    }
    let mut out: Vec<ReasonCount> = counts
        .into_iter()
        .map(|(reason, count)| ReasonCount { reason, count })
        .collect();
    out.sort_by(|a, b| b.count.cmp(&a.count).then_with(|| a.reason.cmp(&b.reason)));
    out
}

/// `t = 1.25e-3 s: x` -> `t = # s: x`.
pub fn mask_numbers(s: &str) -> String {
    let c: Vec<char> = s.chars().collect();
    let mut out = String::new();
    let mut i = 0;
    while i < c.len() {
        let starts = c[i].is_ascii_digit() || (c[i] == '-' && c.get(i + 1).is_some_and(char::is_ascii_digit));
        let in_word = i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_');
        if !starts || in_word {
            out.push(c[i]);
            i += 1;
            continue;
        }
        i += 1;
        while i < c.len() {
            let exp = matches!(c[i], 'e' | 'E')
                && c.get(i + 1)
                    .is_some_and(|n| n.is_ascii_digit() || *n == '-' || *n == '+')
                && c.get(i + 1..i + 3).is_some_and(|w| w.iter().any(char::is_ascii_digit));
            if c[i].is_ascii_digit() || (c[i] == '.' && c.get(i + 1).is_some_and(char::is_ascii_digit)) {
                i += 1;
            } else if exp {
                i += 2;
            } else {
                break;
            }
        }
        out.push('#');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_split() {
        assert_eq!(Shard::parse("1/3").unwrap(), Shard { index: 1, count: 3 });
        for bad in ["3/3", "1", "a/2", "1/0", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let s = Shard { index: 1, count: 3 };
        assert_eq!(s.runs(8).collect::<Vec<_>>(), [1, 4, 7]);
        assert!(s.contains(4) && !s.contains(5));
    }

    #[test]
    fn reasons_are_grouped_with_numbers_masked() {
        assert_eq!(
            mask_numbers("t = 1.25e-3 s: the state became non-finite"),
            "t = # s: the state became non-finite"
        );
        assert_eq!(
            mask_numbers("arm2 sigma -0.5 < 1e-4 at run 12."),
            "arm2 sigma # < # at run #."
        );
        assert_eq!(mask_numbers("x_1 at 3e"), "x_1 at #e");
    }

    #[test]
    fn replay_commands_quote_odd_paths() {
        let mut meta = StudyMeta {
            random_streams: RANDOM_STREAMS,
            scenario: "scenarios/capture_study.yaml".into(),
            digest: String::new(),
            seed: 7,
            runs: 10,
            shard: None,
            backend: "generated".into(),
            columns: Vec::new(),
            retain: None,
        };
        assert_eq!(
            meta.replay(3),
            "spacearm simulate scenarios/capture_study.yaml --run 3 --seed 7"
        );
        meta.scenario = "my study's.yaml".into();
        meta.backend = "generic".into();
        assert_eq!(
            meta.replay(3),
            "spacearm simulate 'my study'\\''s.yaml' --run 3 --seed 7 --backend generic"
        );
    }

    /// A folder written before `random_streams` (its noise by Box-Muller)
    /// reads as streams 0 and is another study: neither resumed nor merged.
    #[test]
    fn a_folder_of_other_random_streams_is_another_study() {
        let old = r#"{"scenario": "s.yaml", "digest": "ab", "seed": 1, "runs": 4,
                      "backend": "generated", "columns": ["run"]}"#;
        let old: StudyMeta = serde_json::from_str(old).unwrap();
        assert_eq!(old.random_streams, 0);
        let now = StudyMeta {
            random_streams: RANDOM_STREAMS,
            ..old.clone()
        };
        let why = now.differs_from(&old).expect("differs");
        assert!(why.starts_with("random streams 1, not 0"), "{why}");
        assert_eq!(now.differs_from(&now.clone()), None);
        let written = serde_json::to_string(&now).unwrap();
        assert!(written.contains("\"random_streams\":1"), "{written}");
    }
}
