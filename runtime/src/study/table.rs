//! `runs.csv`: one row per run — `run`, the sampled parameters, `success`,
//! `reason`, the metrics.
//!
//! Numbers are written in their shortest form that reads back to the same
//! bits (plain decimals for 1e-5 <= |x| < 1e16, exponent form otherwise),
//! NaN as an empty cell, so a table read back and written again is
//! byte-identical and summaries computed from a merged table equal those of
//! a single-machine run. Reasons are one line (line breaks become spaces),
//! quoted when needed; every row is therefore one line of the file, written
//! with one `write` call, which is what lets `--resume` drop a line cut by
//! a kill.

use crate::yaml_error::shown;
use std::path::Path;

use super::StudyError;
use super::append::{AppendFile, replace};
use super::outcome::RunOutcome;
use super::sampling::SampledParameters;

/// The columns of a study's `runs.csv`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Columns {
    /// Sampled-parameter columns.
    pub parameters: Vec<String>,
    /// Metric columns.
    pub metrics: Vec<String>,
}

impl Columns {
    /// The header: `run`, parameters, `success`, `reason`, metrics.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["run".to_string()];
        h.extend(self.parameters.iter().cloned());
        h.push("success".into());
        h.push("reason".into());
        h.extend(self.metrics.iter().cloned());
        h
    }

    /// The header line, with its line break.
    pub fn header_line(&self) -> String {
        let cells: Vec<String> = self.header().iter().map(|c| quote(c)).collect();
        format!("{}\n", cells.join(","))
    }

    /// Position of metric `name`.
    pub fn metric(&self, name: &str) -> Option<usize> {
        self.metrics.iter().position(|m| m == name)
    }
}

/// One run.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Run index.
    pub run: usize,
    /// Sampled parameters, in column order.
    pub parameters: Vec<f64>,
    /// Outcome.
    pub success: bool,
    /// Why it failed (empty for a success without note).
    pub reason: String,
    /// Metrics in column order (NaN: not reported).
    pub metrics: Vec<f64>,
}

impl Row {
    /// The row of a finished run.
    pub fn new(columns: &Columns, params: &SampledParameters, outcome: &RunOutcome) -> Self {
        let parameters = columns
            .parameters
            .iter()
            .map(|c| params.get(c).unwrap_or(f64::NAN))
            .collect();
        let metrics = columns
            .metrics
            .iter()
            .map(|m| outcome.metric(m).unwrap_or(f64::NAN))
            .collect();
        let reason = outcome.reason.as_deref().unwrap_or("").replace(['\n', '\r'], " ");
        Row {
            run: params.run(),
            parameters,
            success: outcome.success,
            reason,
            metrics,
        }
    }

    /// The CSV line, with its line break.
    pub fn line(&self) -> String {
        let mut cells = vec![self.run.to_string()];
        cells.extend(self.parameters.iter().map(|x| format_number(*x)));
        cells.push(self.success.to_string());
        cells.push(quote(&self.reason));
        cells.extend(self.metrics.iter().map(|x| format_number(*x)));
        format!("{}\n", cells.join(","))
    }

    /// The value of metric column `i` if finite.
    pub fn finite_metric(&self, i: usize) -> Option<f64> {
        self.metrics.get(i).copied().filter(|x| x.is_finite())
    }
}

/// The shortest text that reads back to the same `x`; NaN is empty.
pub fn format_number(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else if x == 0.0 || x.is_infinite() || (1e-5..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Reads a number cell; empty is NaN.
pub fn parse_number(s: &str) -> Result<f64, String> {
    if s.is_empty() {
        Ok(f64::NAN)
    } else {
        s.parse().map_err(|_| format!("'{s}' is not a number"))
    }
}

/// A CSV cell: quoted if it holds a comma, a quote or surrounding blanks.
fn quote(s: &str) -> String {
    if s.contains([',', '"']) || s.trim() != s {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// What an existing `runs.csv` holds.
#[derive(Debug, Clone, PartialEq)]
pub struct RunsFile {
    /// Its columns.
    pub header: Vec<String>,
    /// Its complete rows, in file order.
    pub rows: Vec<Row>,
    /// Bytes of complete lines (a cut last line is not counted).
    pub complete_len: u64,
    /// Whether the last line was cut (a killed study).
    pub truncated: bool,
}

/// Reads `runs.csv`, which must have `columns`. A last line without its
/// line break (a study killed while writing it) is left out.
pub fn read_runs(path: &Path, columns: &Columns) -> Result<RunsFile, StudyError> {
    let bytes = std::fs::read(path).map_err(|e| StudyError::io(path, e))?;
    let complete_len = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1);
    let file = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(&bytes[..complete_len]);
    let mut records = reader.records();
    let header: Vec<String> = match records.next() {
        None => Vec::new(),
        Some(r) => r
            .map_err(|e| StudyError::invalid(&file, "", e.to_string()))?
            .iter()
            .map(String::from)
            .collect(),
    };
    if !header.is_empty() && header != columns.header() {
        return Err(StudyError::invalid(&file, "", {
            let want = columns.header();
            let at = header.iter().zip(&want).position(|(a, b)| a != b);
            let found = |v: &[String], i: usize| v.get(i).map_or("nothing".to_string(), |c| format!("'{}'", shown(c)));
            match at {
                Some(i) => format!(
                    "its columns are not this study's: column {} is {}, the study's is {}",
                    i + 1,
                    found(&header, i),
                    found(&want, i)
                ),
                None => format!(
                    "its columns are not this study's: it has {} columns, the study {}",
                    header.len(),
                    want.len()
                ),
            }
        }));
    }
    let mut rows = Vec::new();
    for (i, record) in records.enumerate() {
        let line = i + 2;
        let record = record.map_err(|e| StudyError::invalid(&file, format!("line {line}"), e.to_string()))?;
        let cells: Vec<&str> = record.iter().collect();
        rows.push(parse_row(&cells, columns).map_err(|e| StudyError::invalid(&file, format!("line {line}"), e))?);
    }
    Ok(RunsFile {
        header,
        rows,
        complete_len: complete_len as u64,
        truncated: complete_len < bytes.len(),
    })
}

fn parse_row(cells: &[&str], columns: &Columns) -> Result<Row, String> {
    let np = columns.parameters.len();
    let want = np + 3 + columns.metrics.len();
    if cells.len() != want {
        return Err(format!("has {} cells, the header {want}", cells.len()));
    }
    let numbers = |cells: &[&str]| cells.iter().map(|c| parse_number(c)).collect::<Result<Vec<_>, _>>();
    Ok(Row {
        run: cells[0]
            .parse()
            .map_err(|_| format!("run '{}' is not an index", cells[0]))?,
        parameters: numbers(&cells[1..1 + np])?,
        success: match cells[1 + np] {
            "true" => true,
            "false" => false,
            other => return Err(format!("success '{other}' is neither true nor false")),
        },
        reason: cells[2 + np].to_string(),
        metrics: numbers(&cells[3 + np..])?,
    })
}

/// Writes `rows` sorted by run index into `path`, through a temporary file
/// renamed into place (a kill leaves the old or the new file, whole).
pub fn write_sorted(path: &Path, columns: &Columns, rows: &mut [Row]) -> Result<(), StudyError> {
    rows.sort_by_key(|r| r.run);
    let mut text = columns.header_line();
    for r in rows.iter() {
        text += &r.line();
    }
    replace(path, "csv.tmp", text)
}

/// Appends rows as runs finish, one `write` per row, from any thread.
#[derive(Debug)]
pub struct RowWriter(AppendFile);

impl RowWriter {
    /// Opens `path` for appending after its first `keep` bytes (the rest, a
    /// cut line, is dropped); writes the header into an empty file.
    pub fn open(path: &Path, columns: &Columns, keep: u64) -> Result<Self, StudyError> {
        AppendFile::open(path, columns.header_line().as_bytes(), keep).map(RowWriter)
    }

    /// Appends one row.
    pub fn write(&self, row: &Row) -> Result<(), StudyError> {
        self.0.append(row.line().as_bytes())
    }

    /// Flushes the file to the disk.
    pub fn sync(&self) -> Result<(), StudyError> {
        self.0.sync()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn columns() -> Columns {
        Columns {
            parameters: vec!["a".into(), "b[0]".into()],
            metrics: vec!["m".into(), "n".into()],
        }
    }

    fn row(run: usize) -> Row {
        Row {
            run,
            parameters: vec![0.1 * run as f64, 1.0 / 3.0],
            success: run.is_multiple_of(2),
            reason: if run.is_multiple_of(2) {
                String::new()
            } else {
                "t = 1 s: \"x\", y".into()
            },
            metrics: vec![f64::NAN, 1e-300 * run as f64],
        }
    }

    #[test]
    fn numbers_read_back_to_the_same_bits() {
        for x in [
            0.0,
            -0.0,
            0.1,
            1.0 / 3.0,
            1e-5,
            9.99e-6,
            1e16,
            123.0,
            -2.5e-17,
            1e300,
            5e-324,
            f64::INFINITY,
        ] {
            let s = format_number(x);
            assert_eq!(parse_number(&s).unwrap().to_bits(), x.to_bits(), "{x} -> {s}");
        }
        assert_eq!(format_number(1e-7), "1e-7");
        assert_eq!(format_number(0.25), "0.25");
        assert!(parse_number("").unwrap().is_nan());
    }

    #[test]
    fn rows_round_trip_and_a_cut_last_line_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("runs.csv");
        let c = columns();
        let w = RowWriter::open(&path, &c, 0).unwrap();
        for k in [3, 0, 1] {
            w.write(&row(k)).unwrap();
        }
        let mut text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("run,a,b[0],success,reason,m,n\n"));
        let whole = text.len() as u64;
        text += "2,0.2,0.33";
        std::fs::write(&path, &text).unwrap();
        let f = read_runs(&path, &c).unwrap();
        assert!(f.truncated);
        assert_eq!(f.complete_len, whole);
        assert_eq!(f.rows.len(), 3);
        for (got, k) in f.rows.iter().zip([3, 0, 1]) {
            assert_eq!(got.line(), row(k).line());
        }
        let w = RowWriter::open(&path, &c, f.complete_len).unwrap();
        w.write(&row(2)).unwrap();
        let mut rows = read_runs(&path, &c).unwrap().rows;
        assert_eq!(rows.len(), 4);
        write_sorted(&path, &c, &mut rows).unwrap();
        let runs: Vec<usize> = read_runs(&path, &c).unwrap().rows.iter().map(|r| r.run).collect();
        assert_eq!(runs, [0, 1, 2, 3]);
    }

    #[test]
    fn foreign_or_broken_tables_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("runs.csv");
        std::fs::write(&path, "run,x,success,reason,m,n\n").unwrap();
        assert!(
            read_runs(&path, &columns())
                .unwrap_err()
                .to_string()
                .contains("not this study's")
        );
        std::fs::write(&path, "run,a,b[0],success,reason,m,n\n0,1,2,maybe,,1,2\n").unwrap();
        let e = read_runs(&path, &columns()).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("neither true nor false"), "{e}");
    }
}
