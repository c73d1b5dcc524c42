//! The append-only files of a study (`runs.csv`, `retained.store`): opened
//! after their first `keep` bytes (a record cut by a kill after them is
//! dropped), appended to record by record from any thread, and replaced
//! whole through a temporary file when a folder is finished or merged.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::StudyError;

/// A file appended to by the worker threads of a study.
#[derive(Debug)]
pub struct AppendFile {
    file: Mutex<File>,
    path: PathBuf,
}

impl AppendFile {
    /// Opens `path` for appending after its first `keep` bytes; writes
    /// `header` into an empty file.
    pub fn open(path: &Path, header: &[u8], keep: u64) -> Result<Self, StudyError> {
        let io = |e: std::io::Error| StudyError::io(path, e);
        let mut file = OpenOptions::new().create(true).append(true).open(path).map_err(io)?;
        file.set_len(keep).map_err(io)?;
        if keep == 0 {
            file.write_all(header).map_err(io)?;
        }
        Ok(AppendFile {
            file: Mutex::new(file),
            path: path.to_path_buf(),
        })
    }

    /// Appends one record, whole, and flushes it.
    pub fn append(&self, bytes: &[u8]) -> Result<(), StudyError> {
        let mut file = self.file.lock().unwrap_or_else(|e| e.into_inner());
        file.write_all(bytes)
            .and_then(|()| file.flush())
            .map_err(|e| StudyError::io(&self.path, e))
    }

    /// Flushes the file to the disk.
    pub fn sync(&self) -> Result<(), StudyError> {
        let file = self.file.lock().unwrap_or_else(|e| e.into_inner());
        file.sync_data().map_err(|e| StudyError::io(&self.path, e))
    }
}

/// Writes `bytes` as the whole of `path`, through `path` with the extension
/// `tmp` renamed into place (a kill leaves the old or the new file, whole).
pub fn replace(path: &Path, tmp: &str, bytes: impl AsRef<[u8]>) -> Result<(), StudyError> {
    let tmp = path.with_extension(tmp);
    std::fs::write(&tmp, bytes).map_err(|e| StudyError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| StudyError::io(path, e))
}
