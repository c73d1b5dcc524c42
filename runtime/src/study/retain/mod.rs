//! Retained time histories of a study (`study.retain`): which signals are
//! kept, at which rate, for which runs.
//!
//! ```yaml
//! study:
//!   retain:
//!     signals: [target_rate_deg_s, base_attitude_error_deg, tip1_force_n]
//!     every_s: 0.05        # or rate_hz: 20; default: every row of timeseries.csv
//!     runs: all            # or failed, {worst: {n: 20, by: peak_contact_force_n}}, {sample: 100}
//! ```
//!
//! A signal is a `timeseries.csv` column of the run (`spacearm simulate`
//! writes the same columns), or the norm of a group of three of them:
//! `P_position_error_m` = |P_dx, P_dy, P_dz|, `P_attitude_error_deg` and
//! `P_angle_error_deg` = |P_drx, P_dry, P_drz| in degrees, `P_force_n` =
//! |P_fx, P_fy, P_fz|, `P_torque_nm` = |P_tx, P_ty, P_tz|, for any prefix
//! `P` that has those columns (`base_attitude_error_deg`, `tip1_force_n`,
//! `fb_torque_nm`, ...).
//!
//! The period (`every_s`, or `1 / rate_hz`) must be a whole number of the
//! scenario's output period (`integrator.step` x `outputs.decimation`): the
//! retained samples are then rows of the replay's `timeseries.csv`, the
//! steps k with k a multiple of the period in steps, plus the last step.
//!
//! Runs: `all`; `failed`; `worst: {n, by}`, the n runs with the largest
//! value of metric `by` (the smallest for a `min_...` metric), ties by run
//! index; `sample: n`, n runs drawn without replacement from the study's
//! runs by a generator seeded from the study seed only. "Failed" and
//! "worst" are known when the runs have ended, so every run's history goes
//! into an append-only store beside `runs.csv` ([`store`]) and the final
//! file ([`file`]) is written from it when the study finishes.

pub mod file;
pub mod store;

use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use super::sampling::fnv1a;
use super::table::{Columns, Row};

/// The retained file of a study folder.
pub const RETAINED: &str = "retained.parquet";
/// The intermediate store of every run's history.
pub const STORE: &str = "retained.store";
/// The metric names `worst.by` may take.
pub use super::outcome::METRICS;

/// Which runs' histories go into the final file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunsPolicy {
    /// Every run.
    All,
    /// The runs that failed.
    Failed,
    /// The `n` worst runs by metric `by`.
    Worst {
        /// How many.
        n: usize,
        /// The metric.
        by: String,
    },
    /// `n` runs drawn from the study seed.
    Sample(usize),
}

/// A resolved `study.retain`: as stored in `study.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RetainSpec {
    /// The signals, in the file's order.
    pub signals: Vec<String>,
    /// The sampling period in integration steps.
    pub every_steps: usize,
    /// The sampling period, s.
    pub every_s: f64,
    /// Which runs.
    pub runs: RunsPolicy,
}

/// `study.retain` as written, before the scenario resolves it.
#[derive(Debug, Clone, PartialEq)]
pub struct RetainSection {
    /// The signals.
    pub signals: Vec<String>,
    /// The period, s, if given (`every_s` or `1 / rate_hz`).
    pub every_s: Option<f64>,
    /// Which runs.
    pub runs: RunsPolicy,
}

/// Where one signal's values come from: a column, or the norm of three.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// The column of that name.
    Column(String),
    /// sqrt(a^2 + b^2 + c^2) of the three columns, in degrees if `degrees`.
    Norm([String; 3], bool),
}

/// Derived signals: name suffix, the three source suffixes, radians to degrees.
const NORMS: [(&str, [&str; 3], bool); 5] = [
    ("_position_error_m", ["_dx", "_dy", "_dz"], false),
    ("_attitude_error_deg", ["_drx", "_dry", "_drz"], true),
    ("_angle_error_deg", ["_drx", "_dry", "_drz"], true),
    ("_force_n", ["_fx", "_fy", "_fz"], false),
    ("_torque_nm", ["_tx", "_ty", "_tz"], false),
];

impl Source {
    /// The source of `signal` among the `columns` of `timeseries.csv`.
    pub fn find(signal: &str, columns: &[String]) -> Option<Source> {
        let has = |c: &str| columns.iter().any(|x| x == c);
        if has(signal) {
            return Some(Source::Column(signal.to_string()));
        }
        NORMS.iter().find_map(|(suffix, parts, degrees)| {
            let prefix = signal.strip_suffix(suffix)?;
            let names = parts.map(|p| format!("{prefix}{p}"));
            names.iter().all(|n| has(n)).then_some(Source::Norm(names, *degrees))
        })
    }

    /// The signal's values from a run's named columns (all of one length).
    pub fn values(&self, table: &[(String, Vec<f64>)]) -> Vec<f64> {
        let column = |name: &str| {
            table
                .iter()
                .find(|(n, _)| n == name)
                .map_or(&[][..], |(_, v)| v.as_slice())
        };
        match self {
            Source::Column(c) => column(c).to_vec(),
            Source::Norm([a, b, c], degrees) => {
                let (a, b, c) = (column(a), column(b), column(c));
                (0..a.len().min(b.len()).min(c.len()))
                    .map(|i| norm3(a[i], b[i], c[i], *degrees))
                    .collect()
            }
        }
    }
}

/// The norm of a derived signal (the formula its tests reproduce).
pub fn norm3(a: f64, b: f64, c: f64, degrees: bool) -> f64 {
    let n = (a * a + b * b + c * c).sqrt();
    if degrees { n.to_degrees() } else { n }
}

impl RetainSection {
    /// Resolves the section against a scenario whose output period is
    /// `decimation` steps of `step` s and whose `timeseries.csv` has
    /// `columns`; the error names the field (`study.retain.signals`, ...).
    pub fn resolve(
        &self,
        step: f64,
        decimation: usize,
        columns: &[String],
    ) -> Result<(RetainSpec, Vec<Source>), (String, String)> {
        let sources = self
            .signals
            .iter()
            .map(|s| {
                Source::find(s, columns).ok_or_else(|| {
                    (
                        "study.retain.signals".to_string(),
                        format!(
                            "'{s}' is neither a timeseries.csv column of this scenario nor the norm of one (see runtime/src/study/retain/mod.rs); its columns are {}",
                            columns.join(", ")
                        ),
                    )
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let period = step * decimation as f64;
        let every_steps = match self.every_s {
            None => decimation,
            Some(every) => {
                let rows = (every / period).round();
                if rows < 1.0 || (every / period - rows).abs() > 1e-9 * rows {
                    return Err((
                        "study.retain.every_s".to_string(),
                        format!(
                            "{every} s is not a whole number of the scenario's output period {period} s (integrator.step x outputs.decimation)"
                        ),
                    ));
                }
                rows as usize * decimation
            }
        };
        let spec = RetainSpec {
            signals: self.signals.clone(),
            every_steps,
            every_s: every_steps as f64 * step,
            runs: self.runs.clone(),
        };
        Ok((spec, sources))
    }
}

/// One run's retained samples: times and one column per signal.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct History {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Per signal, in the spec's order, a value per sample.
    pub values: Vec<Vec<f64>>,
}

impl History {
    /// The samples of `sources` from a run's named columns (`t` among them).
    pub fn from_table(table: &[(String, Vec<f64>)], sources: &[Source]) -> Self {
        History {
            t: Source::Column("t".into()).values(table),
            values: sources.iter().map(|s| s.values(table)).collect(),
        }
    }
}

impl RetainSpec {
    /// The runs among `rows` (a study's, or a shard's, finished runs) whose
    /// histories go into the file, in run order; `seed` and `runs` are the
    /// study's (a sample is drawn from the whole study, so a shard keeps
    /// its share of it).
    pub fn select(&self, columns: &Columns, rows: &[Row], seed: u64, runs: usize) -> Result<Vec<usize>, String> {
        let mut out: Vec<usize> = match &self.runs {
            RunsPolicy::All => rows.iter().map(|r| r.run).collect(),
            RunsPolicy::Failed => rows.iter().filter(|r| !r.success).map(|r| r.run).collect(),
            RunsPolicy::Worst { n, by } => {
                let i = columns
                    .metric(by)
                    .ok_or_else(|| format!("study.retain.runs.worst.by: '{by}' is not a metric of runs.csv"))?;
                let lowest = by.starts_with("min_");
                let mut ranked: Vec<(usize, f64)> = rows
                    .iter()
                    .filter_map(|r| r.finite_metric(i).map(|v| (r.run, v)))
                    .collect();
                ranked.sort_by(|a, b| {
                    let order = if lowest {
                        a.1.total_cmp(&b.1)
                    } else {
                        b.1.total_cmp(&a.1)
                    };
                    order.then(a.0.cmp(&b.0))
                });
                ranked.iter().take(*n).map(|(k, _)| *k).collect()
            }
            RunsPolicy::Sample(n) => {
                let chosen = sample(seed, runs, *n);
                rows.iter()
                    .map(|r| r.run)
                    .filter(|k| chosen.binary_search(k).is_ok())
                    .collect()
            }
        };
        out.sort_unstable();
        Ok(out)
    }
}

/// `n` of the run indices `0..runs` (all if fewer), sorted, drawn from `seed` only.
pub fn sample(seed: u64, runs: usize, n: usize) -> Vec<usize> {
    let key = fnv1a(format!("spacearm retain sample {seed}").as_bytes());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(key);
    let mut chosen = rand::seq::index::sample(&mut rng, runs, n.min(runs)).into_vec();
    chosen.sort_unstable();
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn signals_are_columns_or_norms_of_three() {
        let cols = names(&["t", "base_drx", "base_dry", "base_drz", "tip1_fx", "tip1_fy", "tip1_fz"]);
        assert_eq!(Source::find("tip1_fy", &cols), Some(Source::Column("tip1_fy".into())));
        assert!(matches!(
            Source::find("base_attitude_error_deg", &cols),
            Some(Source::Norm(_, true))
        ));
        assert!(matches!(
            Source::find("tip1_force_n", &cols),
            Some(Source::Norm(_, false))
        ));
        assert_eq!(Source::find("tip2_force_n", &cols), None);
        let table = vec![
            ("t".to_string(), vec![0.0, 1.0]),
            ("tip1_fx".to_string(), vec![3.0, 0.0]),
            ("tip1_fy".to_string(), vec![4.0, 0.0]),
            ("tip1_fz".to_string(), vec![0.0, 1.0]),
        ];
        let h = History::from_table(&table, &[Source::find("tip1_force_n", &cols).unwrap()]);
        assert_eq!(h.t, [0.0, 1.0]);
        assert_eq!(h.values, [vec![5.0, 1.0]]);
    }

    #[test]
    fn the_period_must_be_a_whole_number_of_rows() {
        let section = |every_s| RetainSection {
            signals: names(&["t"]),
            every_s,
            runs: RunsPolicy::All,
        };
        let cols = names(&["t"]);
        let (spec, _) = section(Some(0.05)).resolve(0.001, 10, &cols).unwrap();
        assert_eq!((spec.every_steps, spec.every_s), (50, 0.05));
        assert_eq!(section(None).resolve(0.001, 10, &cols).unwrap().0.every_steps, 10);
        let (field, why) = section(Some(0.015)).resolve(0.001, 10, &cols).unwrap_err();
        assert_eq!(field, "study.retain.every_s");
        assert!(why.contains("0.01 s"), "{why}");
        assert!(section(Some(0.001)).resolve(0.001, 10, &cols).is_err());
    }

    #[test]
    fn policies_select_runs_in_order() {
        let columns = Columns {
            parameters: Vec::new(),
            metrics: names(&["peak_contact_force_n", "min_singular_value_jh"]),
        };
        let row = |run: usize, success: bool, force: f64, sigma: f64| Row {
            run,
            parameters: Vec::new(),
            success,
            reason: String::new(),
            metrics: vec![force, sigma],
        };
        let rows = [
            row(0, true, 1.0, 0.3),
            row(1, false, 3.0, 0.1),
            row(2, true, f64::NAN, 0.2),
            row(3, false, 3.0, 0.4),
            row(4, true, 2.0, 0.1),
        ];
        let spec = |runs: RunsPolicy| RetainSpec {
            signals: Vec::new(),
            every_steps: 1,
            every_s: 0.001,
            runs,
        };
        let select = |runs: RunsPolicy, rows: &[Row]| spec(runs).select(&columns, rows, 7, 5).unwrap();
        let worst = |n: usize, by: &str| RunsPolicy::Worst { n, by: by.into() };
        assert_eq!(select(RunsPolicy::All, &rows), [0, 1, 2, 3, 4]);
        assert_eq!(select(RunsPolicy::Failed, &rows), [1, 3]);
        assert_eq!(select(worst(3, "peak_contact_force_n"), &rows), [1, 3, 4]);
        assert_eq!(select(worst(2, "min_singular_value_jh"), &rows), [1, 4]);
        assert_eq!(select(RunsPolicy::Sample(2), &rows), sample(7, 5, 2));
        // A shard keeps its share of the whole study's sample.
        let shard: Vec<Row> = rows.iter().filter(|r| r.run % 2 == 0).cloned().collect();
        let whole = sample(7, 5, 3);
        let part = select(RunsPolicy::Sample(3), &shard);
        assert_eq!(part, whole.iter().copied().filter(|k| k % 2 == 0).collect::<Vec<_>>());
        assert!(spec(worst(1, "fuel")).select(&columns, &rows, 7, 5).is_err());
    }

    #[test]
    fn samples_are_reproducible_and_sized() {
        assert_eq!(sample(3, 100, 10), sample(3, 100, 10));
        assert_ne!(sample(3, 100, 10), sample(4, 100, 10));
        assert_eq!(sample(3, 100, 10).len(), 10);
        assert_eq!(sample(3, 5, 10), [0, 1, 2, 3, 4]);
    }
}
