//! The output folder of a study:
//!
//! - `study.json`: which study it holds ([`StudyMeta`]);
//! - `runs.csv`: one row per run, appended as runs finish and sorted by run
//!   index when the study ends ([`table`](super::table));
//! - `summary.json`: the study-level figures ([`Summary`]);
//! - with `study.retain`: `retained.store`, every run's retained history,
//!   appended as runs finish (before the run's row, so a row always has
//!   its history), and `retained.parquet`, the histories of the runs the
//!   policy selects ([`retain`](super::retain));
//! - the plots (drawn by the CLI).
//!
//! [`prepare`] starts or resumes a folder, [`finish`] sorts the rows and
//! writes the summary, [`finish_retained`] the retained file, [`merge`]
//! gathers the folders of shards into one.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::StudyError;
use super::retain::{self, History, RetainSpec, store};
use super::summary::{StudyMeta, Summary};
use super::table::{Columns, Row, RowWriter, read_runs, write_sorted};

/// The per-run table.
pub const RUNS: &str = "runs.csv";
/// The study's identity.
pub const STUDY: &str = "study.json";
/// The study-level figures.
pub const SUMMARY: &str = "summary.json";
/// The advisory lock of a folder being written.
pub const LOCK: &str = ".spacearm.lock";
/// The most runs of one study (its plan is held in memory).
pub const MAX_RUNS: usize = 10_000_000;

/// An output folder held for writing: an advisory lock on its [`LOCK`]
/// file, released when this is dropped (or the process ends, however).
#[derive(Debug)]
pub struct FolderLock {
    _file: std::fs::File,
}

/// Takes the lock of `dir` (created if missing), or says who holds it.
pub fn lock(dir: &Path) -> Result<FolderLock, StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| StudyError::io(dir, e))?;
    let path = dir.join(LOCK);
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| StudyError::io(&path, e))?;
    match file.try_lock() {
        Ok(()) => Ok(FolderLock { _file: file }),
        Err(std::fs::TryLockError::WouldBlock) => Err(StudyError::Other(format!(
            "{} is being written by another spacearm (monte-carlo or merge; its lock {LOCK} is held): wait for it to end, or choose another --out",
            dir.display()
        ))),
        Err(std::fs::TryLockError::Error(e)) => Err(StudyError::io(&path, format!("cannot lock: {e}"))),
    }
}

impl Columns {
    /// Splits a `runs.csv` header back into parameter and metric columns.
    pub fn from_header(header: &[String]) -> Result<Self, String> {
        let at = header
            .windows(2)
            .position(|w| w[0] == "success" && w[1] == "reason")
            .filter(|_| header.first().is_some_and(|h| h == "run"))
            .ok_or_else(|| {
                format!(
                    "'{}' is not a study header (run, ..., success, reason, ...)",
                    header.join(",")
                )
            })?;
        Ok(Columns {
            parameters: header[1..at].to_vec(),
            metrics: header[at + 2..].to_vec(),
        })
    }
}

/// A folder ready to take rows, locked against a second writer.
#[derive(Debug)]
pub struct Prepared {
    /// Held until the study ends.
    pub lock: FolderLock,
    /// Appends to `runs.csv`.
    pub writer: RowWriter,
    /// Appends to `retained.store` (with `study.retain`).
    pub store: Option<store::StoreWriter>,
    /// Runs already in `runs.csv` (resumed).
    pub done: BTreeSet<usize>,
    /// Whether a cut last line was dropped (its run is done again).
    pub dropped_cut_line: bool,
}

impl Prepared {
    /// Records a finished run: its history (if retained; none, from a
    /// runner that panicked, is an empty one), then its row.
    pub fn write(&self, row: &Row, history: Option<&History>) -> Result<(), StudyError> {
        if let Some(store) = &self.store {
            match history {
                Some(h) => store.write(row.run, h)?,
                None => store.write(row.run, &store.empty())?,
            }
        }
        self.writer.write(row)
    }

    /// Flushes both files to the disk.
    pub fn sync(&self) -> Result<(), StudyError> {
        if let Some(store) = &self.store {
            store.sync()?;
        }
        self.writer.sync()
    }
}

/// Opens the store of `meta` in `dir` after its first `keep` bytes.
fn open_store(dir: &Path, meta: &StudyMeta, keep: u64) -> Result<Option<store::StoreWriter>, StudyError> {
    meta.retain
        .as_ref()
        .map(|spec| store::StoreWriter::open(&dir.join(retain::STORE), &spec.signals, keep))
        .transpose()
}

/// Reads a folder's `study.json`.
pub fn read_meta(dir: &Path) -> Result<StudyMeta, StudyError> {
    let path = dir.join(STUDY);
    let file = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| {
        StudyError::invalid(
            &file,
            "",
            format!("cannot read: {e} (is this a study's output folder?)"),
        )
    })?;
    let meta: StudyMeta = serde_json::from_str(&text).map_err(|e| StudyError::invalid(&file, "", e.to_string()))?;
    if meta.runs > MAX_RUNS {
        return Err(StudyError::invalid(
            &file,
            "runs",
            format!("{} is more than {MAX_RUNS}", meta.runs),
        ));
    }
    Ok(meta)
}

fn write_meta(dir: &Path, meta: &StudyMeta) -> Result<(), StudyError> {
    let path = dir.join(STUDY);
    let text = serde_json::to_string_pretty(meta).map_err(|e| StudyError::Other(e.to_string()))? + "\n";
    std::fs::write(&path, text).map_err(|e| StudyError::io(&path, e))
}

/// A new study in `dir`: its `study.json` and an empty `runs.csv`.
fn fresh(
    dir: &Path,
    meta: &StudyMeta,
    runs: &Path,
    columns: &Columns,
    lock: FolderLock,
) -> Result<Prepared, StudyError> {
    write_meta(dir, meta)?;
    Ok(Prepared {
        lock,
        writer: RowWriter::open(runs, columns, 0)?,
        store: open_store(dir, meta, 0)?,
        done: BTreeSet::new(),
        dropped_cut_line: false,
    })
}

/// Starts the study `meta` in `dir`, or, with `resume`, continues the one
/// there (which must be the same study and shard): the rows it has are
/// kept and their runs are not done again; a line cut by a kill is dropped.
/// Without `resume`, a folder that has rows is refused.
pub fn prepare(dir: &Path, meta: &StudyMeta, resume: bool) -> Result<Prepared, StudyError> {
    if meta.runs > MAX_RUNS {
        return Err(StudyError::Other(format!(
            "--runs: {} is more than the {MAX_RUNS} runs a study may have; split the campaign into studies of other seeds",
            meta.runs
        )));
    }
    if meta.planned().is_empty() {
        let shard = meta.shard.map_or(String::new(), |s| format!("shard {s} of "));
        return Err(StudyError::Other(format!(
            "--shard: {shard}a study of {} runs holds no run; use fewer shards",
            meta.runs
        )));
    }
    let lock = lock(dir)?;
    let columns = Columns::from_header(&meta.columns).map_err(StudyError::Other)?;
    let runs = dir.join(RUNS);
    let has_study = dir.join(STUDY).exists();
    let old = match (has_study, runs.exists()) {
        (true, true) => Some((read_meta(dir)?, read_runs(&runs, &columns))),
        (false, true) => {
            return Err(StudyError::Other(format!(
                "{} exists without {STUDY}: not a study folder of this tool; choose another --out",
                runs.display()
            )));
        }
        _ => None,
    };
    let Some((old_meta, table)) = old else {
        return fresh(dir, meta, &runs, &columns, lock);
    };
    let existing = table.as_ref().map_or(0, |t| t.rows.len());
    if !resume {
        if existing > 0 {
            return Err(StudyError::Other(format!(
                "{} already holds {existing} runs: pass --resume to continue that study, or choose another --out",
                dir.display()
            )));
        }
        return fresh(dir, meta, &runs, &columns, lock);
    }
    let refuse = |why: String| {
        StudyError::Other(format!(
            "cannot resume {}: it holds another study ({why})",
            dir.display()
        ))
    };
    if let Some(why) = meta.differs_from(&old_meta) {
        return Err(refuse(why));
    }
    if meta.shard != old_meta.shard {
        let show = |s: Option<super::Shard>| s.map_or("the whole study".to_string(), |s| format!("shard {s}"));
        return Err(refuse(format!("{}, not {}", show(meta.shard), show(old_meta.shard))));
    }
    let table = table?;
    let planned: BTreeSet<usize> = meta.planned().into_iter().collect();
    let mut done = BTreeSet::new();
    for row in &table.rows {
        if !planned.contains(&row.run) {
            return Err(refuse(format!("run {} is not one of its runs", row.run)));
        }
        if !done.insert(row.run) {
            return Err(StudyError::Other(format!(
                "{}: run {} is there twice (two studies wrote into the folder at once?)",
                runs.display(),
                row.run
            )));
        }
    }
    let store = match &meta.retain {
        None => None,
        Some(spec) => {
            let path = dir.join(retain::STORE);
            let kept = match path.exists() {
                true => store::read(&path, &spec.signals)?,
                false if done.is_empty() => store::StoreFile::default(),
                false => {
                    return Err(StudyError::Other(format!(
                        "cannot resume {}: {} is missing, so the retained histories of its {} runs are lost; start the study again",
                        dir.display(),
                        path.display(),
                        done.len()
                    )));
                }
            };
            if let Some(k) = done.iter().find(|k| !kept.runs.contains_key(k)) {
                return Err(StudyError::Other(format!(
                    "cannot resume {}: run {k} is in {RUNS} but not in {}; start the study again",
                    dir.display(),
                    path.display()
                )));
            }
            Some(store::StoreWriter::open(&path, &spec.signals, kept.complete_len)?)
        }
    };
    let writer = RowWriter::open(&runs, &columns, table.complete_len)?;
    Ok(Prepared {
        lock,
        writer,
        store,
        done,
        dropped_cut_line: table.truncated,
    })
}

/// Sorts `runs.csv` by run index and writes `summary.json`; returns the
/// summary and the sorted rows.
pub fn finish(dir: &Path) -> Result<(Summary, Vec<Row>), StudyError> {
    let meta = read_meta(dir)?;
    let columns = Columns::from_header(&meta.columns).map_err(StudyError::Other)?;
    let runs = dir.join(RUNS);
    let table = read_runs(&runs, &columns)?;
    let mut rows = table.rows;
    let planned: BTreeSet<usize> = meta.planned().into_iter().collect();
    let mut seen = BTreeSet::new();
    for row in &rows {
        if !planned.contains(&row.run) || !seen.insert(row.run) {
            return Err(StudyError::Other(format!(
                "{}: run {} is {} (did another process write into the folder?); the summary is not written",
                runs.display(),
                row.run,
                if planned.contains(&row.run) {
                    "there twice"
                } else {
                    "not one of the study's runs"
                }
            )));
        }
    }
    write_sorted(&runs, &columns, &mut rows)?;
    let summary = Summary::new(&meta, &columns, &rows);
    let path = dir.join(SUMMARY);
    std::fs::write(&path, summary.to_json()).map_err(|e| StudyError::io(&path, e))?;
    Ok((summary, rows))
}

/// What [`merge`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// The whole study's identity.
    pub meta: StudyMeta,
    /// Rows gathered.
    pub rows: usize,
    /// Runs of the study that no folder had.
    pub missing: Vec<usize>,
}

/// Gathers the rows of the folders `dirs` (shards of one study, or partial
/// runs of it) into `out` as the whole study: `study.json` without shard,
/// `runs.csv`; then call [`finish`]. All must be the same study; a run
/// found twice must have the same row; runs no folder has are an error
/// unless `allow_incomplete`.
pub fn merge(dirs: &[PathBuf], out: &Path, allow_incomplete: bool) -> Result<Merged, StudyError> {
    let first = dirs
        .first()
        .ok_or_else(|| StudyError::Other("merge needs at least one folder".into()))?;
    let mut meta = read_meta(first)?;
    let columns = Columns::from_header(&meta.columns).map_err(StudyError::Other)?;
    let mut rows: BTreeMap<usize, Row> = BTreeMap::new();
    let mut histories: BTreeMap<usize, History> = BTreeMap::new();
    let _lock = lock(out)?;
    for dir in dirs {
        let m = read_meta(dir)?;
        let planned: BTreeSet<usize> = m.planned().into_iter().collect();
        if let Some(why) = m.differs_from(&meta) {
            return Err(StudyError::Other(format!(
                "{} holds another study than {} ({why})",
                dir.display(),
                first.display()
            )));
        }
        for row in read_runs(&dir.join(RUNS), &columns)?.rows {
            if !planned.contains(&row.run) {
                return Err(StudyError::Other(format!(
                    "{}: run {} is not one of the runs of its study.json ({} runs{})",
                    dir.join(RUNS).display(),
                    row.run,
                    m.runs,
                    m.shard.map_or(String::new(), |s| format!(", shard {s}"))
                )));
            }
            match rows.get(&row.run) {
                Some(r) if r.line() != row.line() => {
                    return Err(StudyError::Other(format!(
                        "run {} differs between the folders (is one of them from another build?)",
                        row.run
                    )));
                }
                Some(_) => {}
                None => {
                    rows.insert(row.run, row);
                }
            }
        }
        if let Some(spec) = &meta.retain {
            gather_histories(dir, spec, &planned, &mut histories)?;
        }
    }
    meta.shard = None;
    let missing: Vec<usize> = (0..meta.runs).filter(|k| !rows.contains_key(k)).collect();
    if !missing.is_empty() && !allow_incomplete {
        let shown: Vec<String> = missing.iter().take(10).map(ToString::to_string).collect();
        return Err(StudyError::Other(format!(
            "{} of the {} runs are in none of the folders (runs {}{}): finish the shards (monte-carlo --resume) or pass --allow-incomplete",
            missing.len(),
            meta.runs,
            shown.join(", "),
            if missing.len() > 10 { ", ..." } else { "" }
        )));
    }
    std::fs::create_dir_all(out).map_err(|e| StudyError::io(out, e))?;
    write_meta(out, &meta)?;
    let mut all: Vec<Row> = rows.into_values().collect();
    write_sorted(&out.join(RUNS), &columns, &mut all)?;
    if let Some(spec) = &meta.retain {
        histories.retain(|k, _| rows_have(&all, *k));
        store::write_all(&out.join(retain::STORE), &spec.signals, &histories)?;
    }
    Ok(Merged {
        meta,
        rows: all.len(),
        missing,
    })
}

fn rows_have(rows: &[Row], run: usize) -> bool {
    rows.binary_search_by_key(&run, |r| r.run).is_ok()
}

/// Adds the histories of `dir`'s store (runs of `planned` only) to `into`;
/// a run found twice must have the same samples.
fn gather_histories(
    dir: &Path,
    spec: &RetainSpec,
    planned: &BTreeSet<usize>,
    into: &mut BTreeMap<usize, History>,
) -> Result<(), StudyError> {
    let path = dir.join(retain::STORE);
    for (run, h) in store::read(&path, &spec.signals)?.runs {
        if !planned.contains(&run) {
            return Err(StudyError::Other(format!(
                "{}: run {run} is not one of the runs of its study.json",
                path.display()
            )));
        }
        match into.get(&run) {
            Some(old) if !store::same(old, &h) => {
                return Err(StudyError::Other(format!(
                    "the retained history of run {run} differs between the folders (is one of them from another build?)"
                )));
            }
            Some(_) => {}
            None => {
                into.insert(run, h);
            }
        }
    }
    Ok(())
}

/// The retained histories of a finished folder.
#[derive(Debug, Clone, PartialEq)]
pub struct Retained {
    /// What was retained.
    pub spec: RetainSpec,
    /// (run, history) of the selected runs, in run order.
    pub runs: Vec<(usize, History)>,
}

/// With `study.retain`: selects the runs of `rows` (the sorted rows of
/// [`finish`]) by the policy and writes `retained.parquet` from the store;
/// returns what it wrote (none without `study.retain`). A selected run
/// without a record (its runner panicked) has no samples.
pub fn finish_retained(dir: &Path, rows: &[Row]) -> Result<Option<Retained>, StudyError> {
    let meta = read_meta(dir)?;
    let Some(spec) = meta.retain.clone() else {
        return Ok(None);
    };
    let columns = Columns::from_header(&meta.columns).map_err(StudyError::Other)?;
    let chosen = spec
        .select(&columns, rows, meta.seed, meta.runs)
        .map_err(StudyError::Other)?;
    let path = dir.join(retain::STORE);
    let mut all = store::read_runs(&path, &spec.signals, |k| chosen.binary_search(&k).is_ok())?.runs;
    let empty = || History {
        t: Vec::new(),
        values: vec![Vec::new(); spec.signals.len()],
    };
    let runs: Vec<(usize, History)> = chosen
        .into_iter()
        .map(|k| (k, all.remove(&k).unwrap_or_else(empty)))
        .collect();
    let refs: Vec<(usize, &History)> = runs.iter().map(|(k, h)| (*k, h)).collect();
    retain::file::write(&dir.join(retain::RETAINED), &spec, &refs)?;
    Ok(Some(Retained { spec, runs }))
}
