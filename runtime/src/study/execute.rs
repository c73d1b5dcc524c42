//! Running the runs of a study in parallel.

use rayon::prelude::*;

use super::StudyError;
use super::outcome::{RunCapture, run_guarded};
use super::retain::History;
use super::spec::Study;
use super::table::{Columns, Row};

/// What a study does with a finished run: its row and retained samples.
pub type OnFinished<'a> = dyn Fn(&Row, Option<&History>) -> Result<(), StudyError> + Sync + 'a;

/// Runs the runs `todo` of `study` with seed `seed` on a pool of `threads`
/// threads (one task per run, so long and short runs balance), handing each
/// row, with the run's retained samples if any, to `finished` as its run
/// ends (in any order). A run that panics is a
/// failed row; only an error of `finished` (a full disk) stops the study.
pub fn execute(
    study: &Study,
    seed: u64,
    runner: &dyn RunCapture,
    columns: &Columns,
    todo: &[usize],
    threads: usize,
    finished: &OnFinished<'_>,
) -> Result<(), StudyError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .thread_name(|i| format!("study-{i}"))
        .build()
        .map_err(|e| StudyError::Other(format!("cannot start {threads} threads: {e}")))?;
    pool.install(|| {
        todo.par_iter().with_max_len(1).try_for_each(|&k| {
            let params = study.sample(seed, k);
            let outcome = run_guarded(runner, &params, &columns.metrics);
            finished(&Row::new(columns, &params, &outcome), outcome.history.as_ref())
        })
    })
}
