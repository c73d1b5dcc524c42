//! `spacearm merge`: combines the output folders of the shards of one
//! Monte-Carlo study (`monte-carlo --shard i/N`) into the folder the study
//! would have given on one machine: the same `runs.csv`, `summary.json` and
//! plots.

use std::path::PathBuf;

use spacearm_runtime::study::Columns;
use spacearm_runtime::study::output;

use super::CliError;
use super::monte_carlo::{finish_outputs, plot_title, report, study_error};

/// Combine the output folders of a study's shards into one study folder.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folders of the shards (or of partial runs) of one study.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// The merged study's folder.
    #[arg(long)]
    out: PathBuf,
    /// Merge even if some runs of the study are in none of the folders.
    #[arg(long)]
    allow_incomplete: bool,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let same = |a: &PathBuf| {
        a.canonicalize()
            .ok()
            .zip(args.out.canonicalize().ok())
            .is_some_and(|(a, b)| a == b)
    };
    if args.dirs.iter().any(same) {
        return Err(CliError::Input("--out: must not be one of the folders merged".into()));
    }
    let merged = output::merge(&args.dirs, &args.out, args.allow_incomplete).map_err(study_error)?;
    let (summary, rows) = output::finish(&args.out).map_err(study_error)?;
    let columns = Columns::from_header(&merged.meta.columns).map_err(CliError::Input)?;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let files = finish_outputs(
        &args.out,
        &plot_title(&merged.meta.scenario),
        &columns,
        &rows,
        &summary,
        threads,
    )?;
    let head = format!(
        "{}: merged {} runs from {} folders (seed {}, {} backend)\n",
        merged.meta.scenario,
        merged.rows,
        args.dirs.len(),
        merged.meta.seed,
        merged.meta.backend
    );
    super::write_output(&(head + &report(&summary, &args.out, &files)), None)
}
