//! Monte-Carlo studies: many runs of one scenario with sampled parameters,
//! in parallel, reproducible, resumable and shardable.
//!
//! - [`spec`]: the `study:` section of a scenario file (which fields vary
//!   and how) and [`Study`];
//! - [`document`]: the scenario as a YAML tree, `extends:`, and the paths
//!   into it that name parameters;
//! - [`sampling`]: run k of seed S draws from generators seeded from (S, k)
//!   only, into [`SampledParameters`];
//! - [`outcome`]: [`RunCapture`], the interface a study drives, and
//!   [`RunOutcome`]; [`scenario_runner`]: the runner of plain scenarios;
//! - [`execute`]: the runs on a rayon pool; [`lockstep`]: N runs per
//!   thread in lockstep on SIMD lanes (bit-identical rows); [`table`], [`output`],
//!   [`summary`], [`stats`]: `runs.csv`, the output folder, `summary.json`;
//! - [`retain`]: the time histories kept (`study.retain`), their store and
//!   `retained.parquet`.
//!
//! A study is the unit of reproducibility: the rows of `runs.csv` depend on
//! the study file, the seed, the backend and the build only — not on the
//! thread count, the shard or the order runs finish in. A run that panics,
//! diverges or stops at a singularity is a failed row with its reason; it
//! never stops the study.
//!
//! To replay run k of seed S alone (what `spacearm simulate SCENARIO --run
//! K --seed S` does), take [`Study::from_file`], [`Study::sample`] and
//! [`Study::scenario_text`]: the scenario text of that run, for the
//! scenario parser.

pub mod append;
pub mod document;
mod error;
pub mod execute;
mod lane_robot;
mod lane_world;
pub mod lockstep;
pub mod outcome;
pub mod output;
pub mod retain;
pub mod sampling;
pub mod scenario_runner;
pub mod spec;
pub mod stats;
pub mod summary;
pub mod table;

use std::path::Path;

pub use document::ScenarioDocument;
pub use error::StudyError;
pub use execute::execute;
pub use lockstep::{LaneDynamics, LaneKernels, Lockstep, execute_in_lanes};
pub use outcome::{METRICS, RunCapture, RunOutcome};
pub use sampling::SampledParameters;
pub use spec::Study;
pub use summary::{RANDOM_STREAMS, Shard, StudyMeta, Summary};
pub use table::{Columns, Row};

/// One run of a study file, ready for the scenario parser.
#[derive(Debug, Clone)]
pub struct Replay {
    /// The run's scenario as YAML text (parameters applied, no `study`).
    pub text: String,
    /// The study's scenario document (for its file, folder and error locations).
    pub document: ScenarioDocument,
    /// The sampled parameters.
    pub parameters: SampledParameters,
}

/// Run `run` of seed `seed` of the study file `path`.
pub fn replay(path: &Path, seed: u64, run: usize) -> Result<Replay, StudyError> {
    let study = Study::from_file(path)?;
    let parameters = study.sample(seed, run);
    let text = study
        .scenario_text(&parameters)
        .map_err(|e| StudyError::invalid(&study.document.file, "study", e))?;
    Ok(Replay {
        text,
        document: study.document,
        parameters,
    })
}

/// The scenario of a file that may be a study (a `study:` section,
/// `extends:`), without the study: its text (same line numbers as the file
/// when it extends nothing) and the folder its relative paths are resolved
/// against. For a plain scenario file, the file's own text.
pub fn scenario_of(path: &Path) -> Result<ScenarioDocument, StudyError> {
    ScenarioDocument::read(path).map(|(doc, _)| doc)
}

#[cfg(test)]
mod tests;
