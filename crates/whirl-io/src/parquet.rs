//! Parquet tables: flat, non-null columns of four types, plus string
//! key-value metadata in the file footer.
//!
//! Files are standard Parquet (format 1.0 data pages, Snappy compressed) and
//! open in pyarrow, polars, DuckDB and the like. Only the low-level column
//! API of the `parquet` crate is used (no arrow).

use std::fs::File;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;

use ::parquet::basic::{Compression, LogicalType, Repetition, Type as PhysicalType};
use ::parquet::column::reader::{ColumnReader, ColumnReaderImpl};
use ::parquet::column::writer::ColumnWriter;
use ::parquet::data_type::{ByteArray, DataType};
use ::parquet::file::metadata::KeyValue;
use ::parquet::file::properties::WriterProperties;
use ::parquet::file::reader::FileReader;
use ::parquet::file::serialized_reader::SerializedFileReader;
use ::parquet::file::writer::SerializedFileWriter;
use ::parquet::schema::types::{ColumnPath, Type};

use crate::{werr, write_atomic_with, ReadError, WriteError};

/// Rows per row group written by [`write_parquet`]. Bounds the writer's
/// memory (one row group is buffered before it is flushed) and lets readers
/// stream large time series.
pub const ROW_GROUP_ROWS: usize = 1 << 20;

/// Strings are converted to Parquet byte arrays this many at a time.
const STR_CHUNK: usize = 1 << 14;

/// Records requested per read call, so a reader never sizes a buffer from
/// counts in a (possibly corrupt) footer alone.
const READ_BATCH: usize = 1 << 16;

/// One column's values, borrowed; the input of [`write_parquet`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ColumnRef<'a> {
    /// 64-bit floats (Parquet `DOUBLE`).
    F64(&'a [f64]),
    /// 64-bit signed integers (Parquet `INT64`).
    I64(&'a [i64]),
    /// Booleans (Parquet `BOOLEAN`).
    Bool(&'a [bool]),
    /// UTF-8 strings (Parquet `BYTE_ARRAY` annotated `STRING`).
    Str(&'a [String]),
}

impl ColumnRef<'_> {
    /// Number of values (rows).
    pub fn len(&self) -> usize {
        match self {
            ColumnRef::F64(v) => v.len(),
            ColumnRef::I64(v) => v.len(),
            ColumnRef::Bool(v) => v.len(),
            ColumnRef::Str(v) => v.len(),
        }
    }

    /// True when the column has no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One column's values, owned; what [`read_parquet`] returns.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// 64-bit floats (Parquet `DOUBLE`).
    F64(Vec<f64>),
    /// 64-bit signed integers (Parquet `INT64`).
    I64(Vec<i64>),
    /// Booleans (Parquet `BOOLEAN`).
    Bool(Vec<bool>),
    /// UTF-8 strings (Parquet `BYTE_ARRAY`).
    Str(Vec<String>),
}

impl Column {
    /// The values at `rows`, in that order.
    pub fn take(&self, rows: &[usize]) -> Column {
        match self {
            Column::F64(v) => Column::F64(rows.iter().map(|&r| v[r]).collect()),
            Column::I64(v) => Column::I64(rows.iter().map(|&r| v[r]).collect()),
            Column::Bool(v) => Column::Bool(rows.iter().map(|&r| v[r]).collect()),
            Column::Str(v) => Column::Str(rows.iter().map(|&r| v[r].clone()).collect()),
        }
    }

    /// Append `other`'s values; an error if its type differs.
    pub fn extend(&mut self, other: Column) -> Result<(), String> {
        match (self, other) {
            (Column::F64(a), Column::F64(b)) => a.extend(b),
            (Column::I64(a), Column::I64(b)) => a.extend(b),
            (Column::Bool(a), Column::Bool(b)) => a.extend(b),
            (Column::Str(a), Column::Str(b)) => a.extend(b),
            _ => return Err("a column's type differs between parts".into()),
        }
        Ok(())
    }
}

impl Column {
    /// Number of values (rows).
    pub fn len(&self) -> usize {
        self.as_ref().len()
    }

    /// True when the column has no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Borrow as a [`ColumnRef`] (for writing).
    pub fn as_ref(&self) -> ColumnRef<'_> {
        match self {
            Column::F64(v) => ColumnRef::F64(v),
            Column::I64(v) => ColumnRef::I64(v),
            Column::Bool(v) => ColumnRef::Bool(v),
            Column::Str(v) => ColumnRef::Str(v),
        }
    }

    /// The values if this is an `F64` column.
    pub fn as_f64(&self) -> Option<&[f64]> {
        match self {
            Column::F64(v) => Some(v),
            _ => None,
        }
    }

    /// The values if this is an `I64` column.
    pub fn as_i64(&self) -> Option<&[i64]> {
        match self {
            Column::I64(v) => Some(v),
            _ => None,
        }
    }

    /// The values if this is a `Bool` column.
    pub fn as_bool(&self) -> Option<&[bool]> {
        match self {
            Column::Bool(v) => Some(v),
            _ => None,
        }
    }

    /// The values if this is a `Str` column.
    pub fn as_str(&self) -> Option<&[String]> {
        match self {
            Column::Str(v) => Some(v),
            _ => None,
        }
    }
}

/// A table held in memory: named columns of equal length, in order, and
/// key-value metadata (stored in the Parquet footer, order kept).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Columns as (name, values).
    pub columns: Vec<(String, Column)>,
    /// Footer key-value metadata as (key, value).
    pub metadata: Vec<(String, String)>,
}

impl Table {
    /// The column called `name`, if any.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, c)| c)
    }

    /// The value of metadata key `key` (the first, if repeated).
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.metadata
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Number of rows (that of the first column; 0 without columns).
    pub fn num_rows(&self) -> usize {
        self.columns.first().map_or(0, |(_, c)| c.len())
    }

    /// Write with [`write_parquet`] (atomically).
    pub fn write(&self, path: &Path) -> Result<(), WriteError> {
        let cols: Vec<(&str, ColumnRef<'_>)> = self
            .columns
            .iter()
            .map(|(n, c)| (n.as_str(), c.as_ref()))
            .collect();
        let meta: Vec<(&str, &str)> = self
            .metadata
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        write_parquet(path, &cols, &meta)
    }
}

/// Write `columns` and footer key-value `metadata` to the Parquet file
/// `path`, atomically (temporary file in the same directory, then rename).
///
/// Every column is `REQUIRED` (no nulls) and all must have the same length;
/// zero rows, and zero columns, are allowed. Column names must be distinct
/// and non-empty. Rows are written in row groups of at most
/// [`ROW_GROUP_ROWS`]. On any error `path` is left untouched and no
/// temporary file remains; the error names the file and the reason (e.g. the
/// column whose length differs).
///
/// ```no_run
/// use whirl_io::{write_parquet, ColumnRef};
/// let t = [0.0, 0.1, 0.2];
/// let x = [1.0e-6, 2.0e-6, 1.5e-6];
/// write_parquet(
///     std::path::Path::new("orbit.parquet"),
///     &[("t", ColumnRef::F64(&t)), ("x", ColumnRef::F64(&x))],
///     &[("units.t", "s"), ("units.x", "m")],
/// )?;
/// # Ok::<(), whirl_io::WriteError>(())
/// ```
pub fn write_parquet(
    path: &Path,
    columns: &[(&str, ColumnRef<'_>)],
    metadata: &[(&str, &str)],
) -> Result<(), WriteError> {
    write_parquet_groups(path, columns, metadata, ROW_GROUP_ROWS)
}

/// [`write_parquet`] with a chosen row-group size (tests use small ones).
fn write_parquet_groups(
    path: &Path,
    columns: &[(&str, ColumnRef<'_>)],
    metadata: &[(&str, &str)],
    group_rows: usize,
) -> Result<(), WriteError> {
    let rows = check_columns(columns).map_err(|e| werr(path, e))?;
    let schema = schema(columns).map_err(|e| werr(path, e))?;
    let props = properties(columns, metadata);
    write_atomic_with(path, |file| -> Result<(), String> {
        let mut w = SerializedFileWriter::new(file, schema, props)
            .map_err(|e| format!("Parquet writer: {e}"))?;
        let mut start = 0;
        while start < rows {
            let end = rows.min(start + group_rows.max(1));
            write_group(&mut w, columns, start..end)
                .map_err(|e| format!("Parquet writer: rows {start}..{end}: {e}"))?;
            start = end;
        }
        // Writes the footer and flushes the writer's buffer into the file.
        w.into_inner()
            .map(drop)
            .map_err(|e| format!("Parquet writer: footer: {e}"))
    })
}

/// Distinct non-empty names and equal lengths; returns the row count.
fn check_columns(columns: &[(&str, ColumnRef<'_>)]) -> Result<usize, String> {
    let Some((first, c0)) = columns.first() else {
        return Ok(0);
    };
    for (i, (name, col)) in columns.iter().enumerate() {
        if name.is_empty() {
            return Err(format!("column {i} has an empty name"));
        }
        if columns[..i].iter().any(|(n, _)| n == name) {
            return Err(format!("column name {name:?} appears more than once"));
        }
        if col.len() != c0.len() {
            return Err(format!(
                "column {name:?} has {} rows, but column {first:?} has {}",
                col.len(),
                c0.len()
            ));
        }
    }
    Ok(c0.len())
}

fn schema(columns: &[(&str, ColumnRef<'_>)]) -> Result<Arc<Type>, String> {
    let fields = columns
        .iter()
        .map(|(name, col)| {
            let (physical, logical) = match col {
                ColumnRef::F64(_) => (PhysicalType::DOUBLE, None),
                ColumnRef::I64(_) => (PhysicalType::INT64, None),
                ColumnRef::Bool(_) => (PhysicalType::BOOLEAN, None),
                ColumnRef::Str(_) => (PhysicalType::BYTE_ARRAY, Some(LogicalType::String)),
            };
            Type::primitive_type_builder(name, physical)
                .with_repetition(Repetition::REQUIRED)
                .with_logical_type(logical)
                .build()
                .map(Arc::new)
                .map_err(|e| format!("column {name:?}: {e}"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Type::group_type_builder("schema")
        .with_fields(fields)
        .build()
        .map(Arc::new)
        .map_err(|e| format!("Parquet schema: {e}"))
}

fn properties(
    columns: &[(&str, ColumnRef<'_>)],
    metadata: &[(&str, &str)],
) -> Arc<WriterProperties> {
    let kv: Vec<KeyValue> = metadata
        .iter()
        .map(|(k, v)| KeyValue::new(k.to_string(), v.to_string()))
        .collect();
    // Dictionaries pay off for repeated labels, not for float time series.
    let mut b = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_dictionary_enabled(false)
        .set_key_value_metadata((!kv.is_empty()).then_some(kv));
    for (name, col) in columns {
        if matches!(col, ColumnRef::Str(_)) {
            b = b.set_column_dictionary_enabled(ColumnPath::from(*name), true);
        }
    }
    Arc::new(b.build())
}

fn write_group<W: Write + Send>(
    w: &mut SerializedFileWriter<W>,
    columns: &[(&str, ColumnRef<'_>)],
    rows: std::ops::Range<usize>,
) -> ::parquet::errors::Result<()> {
    let mut group = w.next_row_group()?;
    for (_, col) in columns {
        let Some(mut cw) = group.next_column()? else {
            return Err(::parquet::errors::ParquetError::General(
                "schema has fewer columns than the table".into(),
            ));
        };
        match (cw.untyped(), col) {
            (ColumnWriter::DoubleColumnWriter(t), ColumnRef::F64(v)) => {
                t.write_batch(&v[rows.clone()], None, None)?;
            }
            (ColumnWriter::Int64ColumnWriter(t), ColumnRef::I64(v)) => {
                t.write_batch(&v[rows.clone()], None, None)?;
            }
            (ColumnWriter::BoolColumnWriter(t), ColumnRef::Bool(v)) => {
                t.write_batch(&v[rows.clone()], None, None)?;
            }
            (ColumnWriter::ByteArrayColumnWriter(t), ColumnRef::Str(v)) => {
                for chunk in v[rows.clone()].chunks(STR_CHUNK) {
                    let bytes: Vec<ByteArray> =
                        chunk.iter().map(|s| ByteArray::from(s.as_str())).collect();
                    t.write_batch(&bytes, None, None)?;
                }
            }
            _ => {
                return Err(::parquet::errors::ParquetError::General(
                    "column writer type differs from the schema".into(),
                ))
            }
        }
        cw.close()?;
    }
    group.close()?;
    Ok(())
}

/// Read a Parquet file written by [`write_parquet`] (or any flat Parquet
/// file whose columns are `DOUBLE`, `INT64`, `BOOLEAN` or UTF-8 `BYTE_ARRAY`)
/// back into a [`Table`], with its footer key-value metadata (a key without
/// value reads as the empty string).
///
/// `OPTIONAL` columns are accepted as long as they hold no nulls. Errors name
/// the file and the reason: not Parquet, truncated, nested or unsupported
/// column types, nulls, invalid UTF-8.
pub fn read_parquet(path: &Path) -> Result<Table, ReadError> {
    let rerr = |reason: String| ReadError {
        path: path.to_path_buf(),
        reason,
    };
    let file = File::open(path).map_err(|e| rerr(e.to_string()))?;
    let len = file.metadata().map_err(|e| rerr(e.to_string()))?.len();
    // The `parquet` crate returns errors for most damage but still asserts
    // on some corrupt footers and pages; turn such a panic into an error
    // (the panic hook may still print a line to stderr).
    std::panic::catch_unwind(move || {
        let reader =
            SerializedFileReader::new(file).map_err(|e| format!("not a Parquet file: {e}"))?;
        read_table(&reader, len)
    })
    .unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(format!("malformed Parquet data ({what})"))
    })
    .map_err(rerr)
}

fn read_table(reader: &SerializedFileReader<File>, file_len: u64) -> Result<Table, String> {
    let meta = reader.metadata();
    for (g, group) in meta.row_groups().iter().enumerate() {
        for c in group.columns() {
            let start = c.dictionary_page_offset().unwrap_or(c.data_page_offset());
            let size = c.compressed_size();
            let inside = u64::try_from(start)
                .ok()
                .zip(u64::try_from(size).ok())
                .and_then(|(a, b)| a.checked_add(b))
                .is_some_and(|end| end <= file_len);
            if !inside {
                return Err(format!(
                    "column {:?}, row group {g}: chunk at byte {start} of size {size} \
                     lies outside the file ({file_len} bytes)",
                    c.column_path().string()
                ));
            }
        }
    }
    let fmeta = meta.file_metadata();
    let descr = fmeta.schema_descr();
    let mut columns = Vec::with_capacity(descr.num_columns());
    for c in descr.columns() {
        let name = c.path().string();
        if c.path().parts().len() != 1 || c.max_rep_level() != 0 {
            return Err(format!(
                "column {name:?} is nested or repeated; only flat tables are read"
            ));
        }
        let col = match c.physical_type() {
            PhysicalType::DOUBLE => Column::F64(Vec::new()),
            PhysicalType::INT64 => Column::I64(Vec::new()),
            PhysicalType::BOOLEAN => Column::Bool(Vec::new()),
            PhysicalType::BYTE_ARRAY => Column::Str(Vec::new()),
            other => {
                return Err(format!(
                    "column {name:?} has physical type {other}; \
                     only DOUBLE, INT64, BOOLEAN and BYTE_ARRAY are read"
                ))
            }
        };
        columns.push((name, col));
    }
    for g in 0..reader.num_row_groups() {
        let group = reader
            .get_row_group(g)
            .map_err(|e| format!("row group {g}: {e}"))?;
        let rows = usize::try_from(group.metadata().num_rows())
            .map_err(|_| format!("row group {g}: negative row count"))?;
        for (i, (name, col)) in columns.iter_mut().enumerate() {
            let ctx = |e: String| format!("column {name:?}, row group {g}: {e}");
            let max_def = descr.column(i).max_def_level();
            let reader = group.get_column_reader(i).map_err(|e| ctx(e.to_string()))?;
            match (reader, col) {
                (ColumnReader::DoubleColumnReader(r), Column::F64(v)) => {
                    read_values(r, rows, max_def, v)
                }
                (ColumnReader::Int64ColumnReader(r), Column::I64(v)) => {
                    read_values(r, rows, max_def, v)
                }
                (ColumnReader::BoolColumnReader(r), Column::Bool(v)) => {
                    read_values(r, rows, max_def, v)
                }
                (ColumnReader::ByteArrayColumnReader(r), Column::Str(v)) => {
                    let mut raw = Vec::new();
                    read_values(r, rows, max_def, &mut raw).and_then(|()| {
                        v.reserve(raw.len());
                        for (k, b) in raw.iter().enumerate() {
                            let s = b
                                .as_utf8()
                                .map_err(|_| format!("value {k} is not valid UTF-8"))?;
                            v.push(s.to_owned());
                        }
                        Ok(())
                    })
                }
                _ => Err("column reader type differs from the schema".into()),
            }
            .map_err(ctx)?;
        }
    }
    let metadata = fmeta
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|e| (e.key.clone(), e.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default();
    Ok(Table { columns, metadata })
}

/// Append exactly `rows` non-null values of one column chunk to `out`.
fn read_values<T: DataType>(
    mut r: ColumnReaderImpl<T>,
    rows: usize,
    max_def: i16,
    out: &mut Vec<T::T>,
) -> Result<(), String> {
    let mut defs = Vec::new();
    let mut done = 0;
    while done < rows {
        defs.clear();
        let want = (rows - done).min(READ_BATCH);
        let (records, values, levels) = r
            .read_records(want, (max_def > 0).then_some(&mut defs), None, out)
            .map_err(|e| e.to_string())?;
        if max_def > 0 && values < levels {
            return Err("holds null values, which whirl tables cannot".into());
        }
        if records == 0 {
            return Err(format!("holds {done} values, the row group {rows}"));
        }
        done += records;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;
    use std::path::PathBuf;

    /// Fresh empty directory for one test.
    fn scratch(test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("whirl-io-pq-{test}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn temp_files(dir: &Path) -> Vec<String> {
        fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().to_string())
            .filter(|n| n.contains(".tmp"))
            .collect()
    }

    fn sample(n: usize) -> Table {
        Table {
            columns: vec![
                (
                    "t".into(),
                    Column::F64((0..n).map(|i| i as f64 * 1e-3).collect()),
                ),
                (
                    "x".into(),
                    Column::F64(
                        (0..n)
                            .map(|i| match i % 5 {
                                0 => f64::NAN,
                                1 => -0.0,
                                2 => f64::INFINITY,
                                3 => f64::MIN_POSITIVE,
                                _ => (i as f64).sin() * 1e-6,
                            })
                            .collect(),
                    ),
                ),
                (
                    "step".into(),
                    Column::I64((0..n as i64).map(|i| i * 7 - 3 + i64::MIN / 2).collect()),
                ),
                (
                    "ok".into(),
                    Column::Bool((0..n).map(|i| i % 3 == 0).collect()),
                ),
                (
                    "label".into(),
                    Column::Str((0..n).map(|i| format!("mode-{}ü,\"{}", i % 4, i)).collect()),
                ),
            ],
            metadata: vec![
                ("whirl.version".into(), "0.1.0".into()),
                ("units.t".into(), "s".into()),
                ("empty".into(), String::new()),
                ("model".into(), "{\"shaft\": \"rotor.toml\"}\nline 2".into()),
            ],
        }
    }

    /// Equality that treats NaN as equal to NaN and tells -0.0 from 0.0.
    fn same(a: &Table, b: &Table) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        a.metadata == b.metadata
            && a.columns.len() == b.columns.len()
            && a.columns
                .iter()
                .zip(&b.columns)
                .all(|((na, ca), (nb, cb))| {
                    na == nb
                        && match (ca, cb) {
                            (Column::F64(x), Column::F64(y)) => bits(x) == bits(y),
                            _ => ca == cb,
                        }
                })
    }

    #[test]
    fn round_trip_all_types_and_metadata() {
        let dir = scratch("round");
        let table = sample(1000);
        let p = dir.join("run.parquet");
        table.write(&p).unwrap();
        assert!(temp_files(&dir).is_empty());
        assert_eq!(&fs::read(&p).unwrap()[..4], b"PAR1");
        let back = read_parquet(&p).unwrap();
        assert!(same(&table, &back), "{back:?}");
        assert_eq!(back.num_rows(), 1000);
        assert_eq!(back.meta("units.t"), Some("s"));
        assert_eq!(
            back.column("step").unwrap().as_i64().unwrap()[1],
            table.column("step").unwrap().as_i64().unwrap()[1]
        );
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn many_row_groups_and_borrowed_columns() {
        let dir = scratch("groups");
        let table = sample(2500);
        let cols: Vec<(&str, ColumnRef<'_>)> = table
            .columns
            .iter()
            .map(|(n, c)| (n.as_str(), c.as_ref()))
            .collect();
        let meta: Vec<(&str, &str)> = table
            .metadata
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        let p = dir.join("groups.parquet");
        write_parquet_groups(&p, &cols, &meta, 1000).unwrap();
        let reader = SerializedFileReader::new(File::open(&p).unwrap()).unwrap();
        assert_eq!(reader.num_row_groups(), 3);
        let kv = reader
            .metadata()
            .file_metadata()
            .key_value_metadata()
            .unwrap();
        assert_eq!(kv.len(), 4);
        assert_eq!(kv[0].key, "whirl.version");
        for c in reader.metadata().file_metadata().schema_descr().columns() {
            assert_eq!(c.max_def_level(), 0, "{} must be REQUIRED", c.name());
        }
        assert!(same(&table, &read_parquet(&p).unwrap()));
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn empty_tables() {
        let dir = scratch("empty");
        let p = dir.join("zero_rows.parquet");
        let table = sample(0);
        table.write(&p).unwrap();
        let back = read_parquet(&p).unwrap();
        assert!(same(&table, &back));
        assert_eq!(back.num_rows(), 0);
        assert!(matches!(back.column("label"), Some(Column::Str(v)) if v.is_empty()));

        let p = dir.join("nothing.parquet");
        write_parquet(&p, &[], &[]).unwrap();
        assert_eq!(read_parquet(&p).unwrap(), Table::default());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn mismatched_lengths_name_the_column_and_leave_no_file() {
        let dir = scratch("mismatch");
        let p = dir.join("bad.parquet");
        let t = [0.0, 1.0, 2.0];
        let x = [0.0, 1.0];
        let e = write_parquet(
            &p,
            &[("t", ColumnRef::F64(&t)), ("x", ColumnRef::F64(&x))],
            &[],
        )
        .unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("bad.parquet"), "{msg}");
        assert!(msg.contains("\"x\" has 2 rows"), "{msg}");
        assert!(msg.contains("\"t\" has 3"), "{msg}");
        assert!(!p.exists());
        assert!(temp_files(&dir).is_empty());

        let e = write_parquet(
            &p,
            &[("t", ColumnRef::F64(&t)), ("t", ColumnRef::F64(&t))],
            &[],
        )
        .unwrap_err();
        assert!(e.to_string().contains("more than once"), "{e}");
        let e = write_parquet(&p, &[("", ColumnRef::F64(&t))], &[]).unwrap_err();
        assert!(e.to_string().contains("empty name"), "{e}");
        assert!(!p.exists());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn failed_write_keeps_old_file_and_leaves_no_temp() {
        let dir = scratch("atomic");
        let p = dir.join("run.parquet");
        let good = sample(10);
        good.write(&p).unwrap();
        let before = fs::read(&p).unwrap();
        // Validation failure: the old file stays as it was.
        let short = [1i64];
        let t = [0.0, 1.0];
        assert!(write_parquet(
            &p,
            &[("t", ColumnRef::F64(&t)), ("n", ColumnRef::I64(&short))],
            &[]
        )
        .is_err());
        assert_eq!(fs::read(&p).unwrap(), before);
        // Failure after the temporary file was written to: removed, no target.
        let q = dir.join("partial.parquet");
        let e = write_atomic_with(&q, |f| {
            f.write_all(b"PAR1 half a file")
                .map_err(|e| e.to_string())?;
            Err("simulated crash".to_string())
        })
        .unwrap_err();
        assert!(e.to_string().contains("partial.parquet"), "{e}");
        assert!(e.to_string().contains("simulated crash"), "{e}");
        assert!(!q.exists());
        assert!(temp_files(&dir).is_empty());
        // Unwritable location: error names the file, nothing created.
        let r = dir.join("no-such-dir").join("x.parquet");
        let e = good.write(&r).unwrap_err();
        assert!(e.to_string().contains("x.parquet"), "{e}");
        assert!(!r.exists());
        assert!(same(&good, &read_parquet(&p).unwrap()));
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn reading_non_parquet_or_damaged_files_fails_clearly() {
        let dir = scratch("bad");
        let csv = dir.join("run.csv");
        fs::write(&csv, "t,x\n0,1\n").unwrap();
        let msg = read_parquet(&csv).unwrap_err().to_string();
        assert!(msg.contains("run.csv"), "{msg}");
        assert!(msg.contains("not a Parquet file"), "{msg}");

        let empty = dir.join("empty.parquet");
        fs::write(&empty, "").unwrap();
        let msg = read_parquet(&empty).unwrap_err().to_string();
        assert!(
            msg.contains("empty.parquet") && msg.contains("not a Parquet file"),
            "{msg}"
        );

        let missing = dir.join("missing.parquet");
        let msg = read_parquet(&missing).unwrap_err().to_string();
        assert!(msg.contains("missing.parquet"), "{msg}");

        // A truncated file (a crash without the atomic writer) is refused.
        let p = dir.join("run.parquet");
        sample(100).write(&p).unwrap();
        let bytes = fs::read(&p).unwrap();
        let cut = dir.join("cut.parquet");
        fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        let msg = read_parquet(&cut).unwrap_err().to_string();
        assert!(msg.contains("cut.parquet"), "{msg}");
        fs::remove_dir_all(&dir).unwrap();
    }

    /// Every truncation and a few thousand random byte changes of a small
    /// file: reading returns (a table or an error) and never panics, although
    /// the `parquet` crate asserts on some of these.
    #[test]
    fn damaged_files_never_panic() {
        let dir = scratch("damage");
        let p = dir.join("run.parquet");
        sample(300).write(&p).unwrap();
        let bytes = fs::read(&p).unwrap();
        let q = dir.join("damaged.parquet");
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut errors = 0;
        for trial in 0..bytes.len() + 3000 {
            let mut m = bytes.clone();
            if trial < bytes.len() {
                m.truncate(trial);
            } else {
                for _ in 0..1 + next() % 4 {
                    let i = (next() % m.len() as u64) as usize;
                    m[i] = next() as u8;
                }
            }
            fs::write(&q, &m).unwrap();
            if let Err(e) = read_parquet(&q) {
                assert!(e.to_string().contains("damaged.parquet"), "{e}");
                errors += 1;
            }
        }
        assert!(errors > bytes.len());
        fs::remove_dir_all(&dir).unwrap();
    }
}
