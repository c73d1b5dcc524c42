//! `retained.store`: every run's retained history, appended as runs finish.
//!
//! The file is a header line (`spacearm retained store v1`), a line with
//! the signals (JSON), then one binary record per run, each written with one
//! `write` call: `RUN1`, the run index (u64), the sample count (u32), the
//! signal count (u32), the times and then each signal's values (f64), all
//! little-endian, and the FNV-1a of the record's bytes (u64). A record cut
//! by a kill is the file's tail, shorter than its length says: it is
//! dropped on resume (like a cut line of `runs.csv`), and its run, which
//! has no row yet, is done again. A run that has a record but no row (a
//! kill between the two writes) is done again too; its second record is
//! the same as the first, and [`read`] keeps one.

use std::collections::BTreeMap;
use std::path::Path;

use super::History;
use crate::study::StudyError;
use crate::study::append::{AppendFile, replace};
use crate::study::sampling::fnv1a;

const MAGIC: &[u8; 4] = b"RUN1";
const HEAD: usize = 4 + 8 + 4 + 4;
const FIRST_LINE: &str = "spacearm retained store v1\n";

/// What a store holds.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StoreFile {
    /// Histories by run.
    pub runs: BTreeMap<usize, History>,
    /// Bytes of the header and of complete records.
    pub complete_len: u64,
    /// Whether the last record was cut.
    pub truncated: bool,
}

fn header(signals: &[String]) -> String {
    let list = serde_json::to_string(signals).unwrap_or_default();
    format!("{FIRST_LINE}{list}\n")
}

fn record(run: usize, h: &History) -> Vec<u8> {
    let rows = h.t.len();
    let mut b = Vec::with_capacity(HEAD + 8 * rows * (1 + h.values.len()) + 8);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&(run as u64).to_le_bytes());
    b.extend_from_slice(&(rows as u32).to_le_bytes());
    b.extend_from_slice(&(h.values.len() as u32).to_le_bytes());
    for column in std::iter::once(&h.t).chain(&h.values) {
        for i in 0..rows {
            b.extend_from_slice(&column.get(i).copied().unwrap_or(f64::NAN).to_le_bytes());
        }
    }
    let sum = fnv1a(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    b
}

/// Reads the store at `path`, which must hold `signals`.
pub fn read(path: &Path, signals: &[String]) -> Result<StoreFile, StudyError> {
    read_runs(path, signals, |_| true)
}

/// [`read`], keeping the histories of the runs `keep` accepts only.
pub fn read_runs(path: &Path, signals: &[String], keep: impl Fn(usize) -> bool) -> Result<StoreFile, StudyError> {
    let bytes = std::fs::read(path).map_err(|e| StudyError::io(path, e))?;
    let file = path.display().to_string();
    let want = header(signals);
    if bytes.len() < want.len() && want.as_bytes().starts_with(&bytes) {
        return Ok(StoreFile::default());
    }
    if !bytes.starts_with(want.as_bytes()) {
        return Err(StudyError::invalid(
            &file,
            "",
            "not a retained store of this study's signals (study.retain.signals changed?)",
        ));
    }
    let mut at = want.len();
    let mut runs = BTreeMap::new();
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap_or_default()) as usize;
    while at < bytes.len() {
        if bytes.len() - at < HEAD {
            break;
        }
        let (rows, count) = (u32_at(at + 12), u32_at(at + 16));
        let len = HEAD + 8 * rows * (1 + count) + 8;
        if bytes.len() - at < len {
            break;
        }
        let body = &bytes[at..at + len - 8];
        let sum = u64::from_le_bytes(bytes[at + len - 8..at + len].try_into().unwrap_or_default());
        if &body[..4] != MAGIC || sum != fnv1a(body) || count != signals.len() {
            return Err(StudyError::invalid(
                &file,
                format!("byte {at}"),
                "a corrupt record (was the file written by something else?)",
            ));
        }
        let run = u64::from_le_bytes(body[4..12].try_into().unwrap_or_default()) as usize;
        at += len;
        if !keep(run) {
            continue;
        }
        let column = |c: usize| {
            (0..rows)
                .map(|i| {
                    let o = HEAD + 8 * (c * rows + i);
                    f64::from_le_bytes(body[o..o + 8].try_into().unwrap_or_default())
                })
                .collect::<Vec<f64>>()
        };
        let history = History {
            t: column(0),
            values: (1..=count).map(column).collect(),
        };
        if let Some(old) = runs.get(&run)
            && !same(old, &history)
        {
            return Err(StudyError::invalid(
                &file,
                format!("byte {}", at - len),
                format!("run {run} is there twice with different samples (is one from another build?)"),
            ));
        }
        runs.insert(run, history);
    }
    Ok(StoreFile {
        runs,
        complete_len: at as u64,
        truncated: at < bytes.len(),
    })
}

/// Equal bit for bit (NaN included).
pub fn same(a: &History, b: &History) -> bool {
    let bits = |h: &History| -> Vec<u64> {
        std::iter::once(&h.t)
            .chain(&h.values)
            .flatten()
            .map(|x| x.to_bits())
            .collect()
    };
    a.values.len() == b.values.len() && bits(a) == bits(b)
}

/// Writes `runs` as a fresh store at `path` (merging folders).
pub fn write_all(path: &Path, signals: &[String], runs: &BTreeMap<usize, History>) -> Result<(), StudyError> {
    let mut bytes = header(signals).into_bytes();
    for (run, h) in runs {
        bytes.extend(record(*run, h));
    }
    replace(path, "store.tmp", bytes)
}

/// Appends records as runs finish, one `write` per record, from any thread.
#[derive(Debug)]
pub struct StoreWriter {
    file: AppendFile,
    signals: usize,
}

impl StoreWriter {
    /// Opens `path` for appending after its first `keep` bytes (a cut
    /// record after them is dropped); writes the header into an empty file.
    pub fn open(path: &Path, signals: &[String], keep: u64) -> Result<Self, StudyError> {
        Ok(StoreWriter {
            file: AppendFile::open(path, header(signals).as_bytes(), keep)?,
            signals: signals.len(),
        })
    }

    /// A history without samples, of this store's signals.
    pub fn empty(&self) -> History {
        History {
            t: Vec::new(),
            values: vec![Vec::new(); self.signals],
        }
    }

    /// Appends the history of `run`.
    pub fn write(&self, run: usize, history: &History) -> Result<(), StudyError> {
        self.file.append(&record(run, history))
    }

    /// Flushes the file to the disk.
    pub fn sync(&self) -> Result<(), StudyError> {
        self.file.sync()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn history(k: usize) -> History {
        History {
            t: (0..k).map(|i| i as f64 * 0.05).collect(),
            values: vec![(0..k).map(|i| (i * k) as f64).collect(), vec![f64::NAN; k]],
        }
    }

    #[test]
    fn records_round_trip_and_a_cut_record_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("retained.store");
        let signals = vec!["a".to_string(), "b".to_string()];
        let w = StoreWriter::open(&path, &signals, 0).unwrap();
        for k in [3, 0, 5, 3] {
            w.write(k, &history(k)).unwrap();
        }
        let whole = std::fs::metadata(&path).unwrap().len();
        let mut bytes = std::fs::read(&path).unwrap();
        bytes.extend(&record(7, &history(7))[..30]);
        std::fs::write(&path, &bytes).unwrap();
        let s = read(&path, &signals).unwrap();
        assert!(s.truncated);
        assert_eq!(s.complete_len, whole);
        assert_eq!(s.runs.keys().copied().collect::<Vec<_>>(), [0, 3, 5]);
        assert!(same(&s.runs[&5], &history(5)));
        let w = StoreWriter::open(&path, &signals, s.complete_len).unwrap();
        w.write(7, &history(7)).unwrap();
        let s = read(&path, &signals).unwrap();
        assert!(!s.truncated && same(&s.runs[&7], &history(7)));
        assert!(read(&path, &signals[..1]).is_err());
        w.write(5, &history(6)).unwrap();
        assert!(read(&path, &signals).unwrap_err().to_string().contains("twice"));
    }
}
