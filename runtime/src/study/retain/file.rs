//! `retained.parquet`: the retained histories of a study in one columnar
//! file, long format: the columns `run` (int64), `t` (double, s) and one
//! double per signal, a row per retained sample, runs in index order.
//! Parquet, snappy-compressed, one row group per about a million rows:
//! pandas (`pd.read_parquet`), polars and DuckDB read it directly and
//! select columns without reading the others. The key-value metadata holds
//! the sampling period and the run policy (`spacearm.every_s`,
//! `spacearm.runs`). The file depends on the histories only (no clock, no
//! path), so it is the same byte for byte whatever the threads, shards or
//! resumes that produced them.

use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use parquet::basic::{Compression, Repetition, Type as Physical};
use parquet::data_type::{DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::RowAccessor;
use parquet::schema::types::Type;

use super::{History, RetainSpec};
use crate::study::StudyError;

/// Rows per row group, about (whole runs).
const GROUP_ROWS: usize = 1 << 20;

fn schema(signals: &[String]) -> Result<Type, parquet::errors::ParquetError> {
    let column = |name: &str, t: Physical| {
        Type::primitive_type_builder(name, t)
            .with_repetition(Repetition::REQUIRED)
            .build()
            .map(Arc::new)
    };
    let mut fields = vec![column("run", Physical::INT64)?, column("t", Physical::DOUBLE)?];
    for s in signals {
        fields.push(column(s, Physical::DOUBLE)?);
    }
    Type::group_type_builder("retained").with_fields(fields).build()
}

/// Writes the histories `runs` (in run order) of `spec` to `path`, through
/// a temporary file renamed into place.
pub fn write(path: &Path, spec: &RetainSpec, runs: &[(usize, &History)]) -> Result<(), StudyError> {
    let tmp = path.with_extension("parquet.tmp");
    let fail = |e: parquet::errors::ParquetError| StudyError::io(&tmp, e);
    let policy = serde_json::to_string(&spec.runs).unwrap_or_default();
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_key_value_metadata(Some(vec![
            KeyValue::new("spacearm.every_s".into(), spec.every_s.to_string()),
            KeyValue::new("spacearm.runs".into(), policy),
        ]))
        .build();
    let file = File::create(&tmp).map_err(|e| StudyError::io(&tmp, e))?;
    let mut writer = SerializedFileWriter::new(file, Arc::new(schema(&spec.signals).map_err(fail)?), Arc::new(props))
        .map_err(fail)?;
    for group in row_groups(runs) {
        let mut rg = writer.next_row_group().map_err(fail)?;
        let mut column = 0;
        while let Some(mut col) = rg.next_column().map_err(fail)? {
            if column == 0 {
                let run: Vec<i64> = group
                    .iter()
                    .flat_map(|(k, h)| std::iter::repeat_n(*k as i64, h.t.len()))
                    .collect();
                col.typed::<Int64Type>().write_batch(&run, None, None).map_err(fail)?;
            } else {
                let values: Vec<f64> = group
                    .iter()
                    .flat_map(|(_, h)| if column == 1 { &h.t } else { &h.values[column - 2] }.iter().copied())
                    .collect();
                col.typed::<DoubleType>()
                    .write_batch(&values, None, None)
                    .map_err(fail)?;
            }
            col.close().map_err(fail)?;
            column += 1;
        }
        rg.close().map_err(fail)?;
    }
    writer.close().map_err(fail)?;
    std::fs::rename(&tmp, path).map_err(|e| StudyError::io(path, e))
}

/// Consecutive slices of whole runs of about [`GROUP_ROWS`] rows.
fn row_groups<'a>(runs: &'a [(usize, &'a History)]) -> Vec<&'a [(usize, &'a History)]> {
    let mut groups = Vec::new();
    let (mut start, mut rows) = (0, 0);
    for (i, (_, h)) in runs.iter().enumerate() {
        rows += h.t.len();
        if rows >= GROUP_ROWS {
            groups.push(&runs[start..=i]);
            (start, rows) = (i + 1, 0);
        }
    }
    if start < runs.len() || groups.is_empty() {
        groups.push(&runs[start..]);
    }
    groups
}

/// A retained file read back: its signal names and the histories by run.
#[derive(Debug, Clone, PartialEq)]
pub struct RetainedFile {
    /// Signal columns (after `run` and `t`).
    pub signals: Vec<String>,
    /// (run, history), in file order.
    pub runs: Vec<(usize, History)>,
}

/// Reads a retained file (for tests and tools; pandas reads it too).
pub fn read(path: &Path) -> Result<RetainedFile, StudyError> {
    let fail = |e: parquet::errors::ParquetError| StudyError::io(path, e);
    let reader = SerializedFileReader::new(File::open(path).map_err(|e| StudyError::io(path, e))?).map_err(fail)?;
    let fields = reader.metadata().file_metadata().schema().get_fields().to_vec();
    let signals: Vec<String> = fields.iter().skip(2).map(|f| f.name().to_string()).collect();
    let mut runs: Vec<(usize, History)> = Vec::new();
    for row in reader.get_row_iter(None).map_err(fail)? {
        let row = row.map_err(fail)?;
        let run = row.get_long(0).map_err(fail)? as usize;
        if runs.last().is_none_or(|(k, _)| *k != run) {
            runs.push((
                run,
                History {
                    t: Vec::new(),
                    values: vec![Vec::new(); signals.len()],
                },
            ));
        }
        let (_, h) = runs.last_mut().expect("pushed above");
        h.t.push(row.get_double(1).map_err(fail)?);
        for (i, v) in h.values.iter_mut().enumerate() {
            v.push(row.get_double(2 + i).map_err(fail)?);
        }
    }
    Ok(RetainedFile { signals, runs })
}

#[cfg(test)]
mod tests {
    use super::super::RunsPolicy;
    use super::*;

    #[test]
    fn a_file_reads_back_and_is_reproducible() {
        let dir = tempfile::tempdir().unwrap();
        let spec = RetainSpec {
            signals: vec!["a".into(), "b_deg".into()],
            every_steps: 50,
            every_s: 0.05,
            runs: RunsPolicy::Failed,
        };
        let h = |k: usize| History {
            t: (0..k).map(|i| i as f64 * 0.05).collect(),
            values: vec![(0..k).map(|i| (i as f64).sin()).collect(), vec![f64::NAN; k]],
        };
        let (h2, h5) = (h(2), h(5));
        let path = dir.path().join("r.parquet");
        write(&path, &spec, &[(2, &h2), (5, &h5)]).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back.signals, spec.signals);
        assert_eq!(back.runs.len(), 2);
        assert_eq!(back.runs[1].0, 5);
        assert!(super::super::store::same(&back.runs[1].1, &h5));
        let first = std::fs::read(&path).unwrap();
        write(&path, &spec, &[(2, &h2), (5, &h5)]).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), first);
        write(&path, &spec, &[]).unwrap();
        assert!(read(&path).unwrap().runs.is_empty());
    }
}
