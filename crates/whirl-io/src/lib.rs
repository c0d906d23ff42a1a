//! Writers for whirl results. Every file is written atomically (temporary
//! file in the same directory, then rename), so an interrupted run never
//! leaves a half-written file that looks complete.
//!
//! CSV and JSON cover the linear analyses; Parquet ([`write_parquet`],
//! [`read_parquet`]) holds time series and sweep stores.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

mod parquet;
pub mod sweep;

/// JSON values (sweep manifests), re-exported for the faces.
pub use serde_json::Value as JsonValue;

pub use crate::parquet::{read_parquet, write_parquet, Column, ColumnRef, Table, ROW_GROUP_ROWS};

/// A number for JSON output: JSON has no NaN or infinity, so those become `null`.
pub fn json_number(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        serde_json::Value::Null
    }
}

/// Failure to write an output file.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {reason}")]
pub struct WriteError {
    /// File being written.
    pub path: PathBuf,
    /// Why.
    pub reason: String,
}

/// Failure to read an input file (e.g. a Parquet table).
#[derive(Debug, thiserror::Error)]
#[error("cannot read {path}: {reason}")]
pub struct ReadError {
    /// File being read.
    pub path: PathBuf,
    /// Why.
    pub reason: String,
}

fn werr(path: &Path, e: impl std::fmt::Display) -> WriteError {
    WriteError {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// Create `dir` (and parents).
pub fn ensure_dir(dir: &Path) -> Result<(), WriteError> {
    fs::create_dir_all(dir).map_err(|e| werr(dir, e))
}

/// Write `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// Write `path` atomically by streaming into a temporary file in the same
/// directory, then renaming it into place.
///
/// `write` receives the open temporary file. If it fails (or the file cannot
/// be synced or renamed), the temporary file is removed and `path` is left as
/// it was: absent, or with its previous contents.
pub fn write_atomic_with<E, F>(path: &Path, write: F) -> Result<(), WriteError>
where
    E: std::fmt::Display,
    F: FnOnce(&mut fs::File) -> Result<(), E>,
{
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| werr(path, "not a file path"))?
        .to_string_lossy()
        .to_string();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let mut f = fs::File::create(&tmp).map_err(|e| werr(path, e))?;
    let written = write(&mut f)
        .map_err(|e| werr(path, e))
        .and_then(|()| f.sync_all().map_err(|e| werr(path, e)));
    drop(f);
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp);
        return Err(e);
    }
    fs::rename(&tmp, path).map_err(|e| {
        let _ = fs::remove_file(&tmp);
        werr(path, e)
    })
}

/// Write a value as pretty JSON, atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), WriteError> {
    let mut s = serde_json::to_string_pretty(value).map_err(|e| werr(path, e))?;
    s.push('\n');
    write_atomic(path, s.as_bytes())
}

/// A CSV table built in memory: header and rows of already formatted cells.
#[derive(Debug, Clone, Default)]
pub struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    /// Table with the given column names.
    pub fn new(header: &[&str]) -> Self {
        Csv {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }
    /// Append a row (must have as many cells as the header).
    pub fn row(&mut self, cells: Vec<String>) {
        debug_assert_eq!(cells.len(), self.header.len());
        self.rows.push(cells);
    }
    /// Render as RFC 4180 text (cells quoted when they contain , " or newlines).
    pub fn to_text(&self) -> String {
        let quote = |c: &String| {
            if c.contains([',', '"', '\n']) {
                format!("\"{}\"", c.replace('"', "\"\""))
            } else {
                c.clone()
            }
        };
        let mut out = String::new();
        for line in std::iter::once(&self.header).chain(self.rows.iter()) {
            out.push_str(&line.iter().map(quote).collect::<Vec<_>>().join(","));
            out.push('\n');
        }
        out
    }
    /// Write atomically.
    pub fn write(&self, path: &Path) -> Result<(), WriteError> {
        write_atomic(path, self.to_text().as_bytes())
    }
}

/// Format a float for CSV with full round-trip precision.
pub fn num(v: f64) -> String {
    format!("{v:e}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_and_atomic_write() {
        let mut c = Csv::new(&["a", "b"]);
        c.row(vec!["1".into(), "x,y".into()]);
        assert_eq!(c.to_text(), "a,b\n1,\"x,y\"\n");
        let dir = std::env::temp_dir().join(format!("whirl-io-{}", std::process::id()));
        ensure_dir(&dir).unwrap();
        let p = dir.join("t.csv");
        c.write(&p).unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), c.to_text());
        let left: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
            .collect();
        assert!(left.is_empty());
        fs::remove_dir_all(&dir).unwrap();
        assert_eq!(num(0.5).parse::<f64>().unwrap(), 0.5);
    }
}
