//! The index as Arrow IPC columns: one row per motion, in record batches of [`BLOCK`] motions.
//! Its file's metadata and the motions' identity (path, size, time, frames, label) and curves
//! at their own frames, the curves at the working length (`values`, the one column read on
//! demand, with a checksum per row), and the first-pass table (LB_Kim's ends and the segment
//! means as u16 steps at both levels). Envelopes, simplifications and the table's curves in
//! steps are derived when read, not stored.

use super::format::{Checksum, Header, KEY_BLOCKS, KEY_BODY, KEY_FORMAT, KEY_HEADER, Summing};
use super::format::{VERSION, format_tag};
use crate::curve::BoneAngleCurves;
use crate::search::SearchIndex;
use crate::search::index::FirstPass;
use arrow_array::types::{ArrowPrimitiveType, Float64Type, UInt16Type};
use arrow_array::{
    ArrayRef, FixedSizeListArray, Float64Array, LargeListArray, PrimitiveArray, RecordBatch,
    StringArray, UInt64Array,
};
use arrow_buffer::OffsetBuffer;
use arrow_ipc::writer::FileWriter;
use arrow_schema::{DataType, Field, Schema};
use std::collections::HashMap;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;

/// Motions per record batch.
pub const BLOCK: usize = 4096;

/// The columns, in order.
pub const COLUMNS: [&str; 16] = [
    "path",
    "size",
    "modified_ns",
    "frames",
    "frame_time_secs",
    "label",
    "native",
    "values",
    "values_checksum",
    "ends",
    "mean",
    "upper",
    "lower",
    "summary_mean",
    "summary_upper",
    "summary_lower",
];

/// Column numbers the reader needs.
pub(super) const PATH: usize = 0;
pub(super) const NATIVE: usize = 6;
pub(super) const VALUES: usize = 7;
pub(super) const VALUES_CHECKSUM: usize = 8;
pub(super) const ENDS: usize = 9;

/// How a column is laid out in the file: which of its buffers hold data (the others are
/// validity bitmaps), for [`super::layout`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    /// Fixed-width values: [validity, values].
    Primitive,
    /// Utf8: [validity, offsets (i32), bytes].
    Text,
    /// LargeList of f64: [validity, offsets (i64), child validity, values].
    List,
    /// FixedSizeList: [validity, child validity, values].
    Fixed,
}

impl Kind {
    /// Buffers of the column, and which of them hold data.
    pub(super) fn buffers(self) -> (usize, &'static [usize]) {
        match self {
            Kind::Primitive => (2, &[1]),
            Kind::Text => (3, &[1, 2]),
            Kind::List => (4, &[1, 3]),
            Kind::Fixed => (3, &[2]),
        }
    }
}

pub(super) const KINDS: [Kind; 16] = [
    Kind::Text,
    Kind::Primitive,
    Kind::Primitive,
    Kind::Primitive,
    Kind::Primitive,
    Kind::Text,
    Kind::List,
    Kind::Fixed,
    Kind::Primitive,
    Kind::Fixed,
    Kind::Fixed,
    Kind::Fixed,
    Kind::Fixed,
    Kind::Fixed,
    Kind::Fixed,
    Kind::Fixed,
];

/// One motion's row besides its features.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    pub path: &'a Path,
    pub size: u64,
    pub modified_ns: u64,
    pub frames: usize,
    pub frame_time_secs: f64,
    /// Stored for a generated library (a folder's labels are read from its labels.csv).
    pub label: Option<&'a str>,
    /// The curves at the file's own frames (None: the curves at the working length are the
    /// motion's, as in a generated library).
    pub native: Option<&'a BoneAngleCurves>,
}

/// The widths of the fixed-size columns: curves x length, 2 x curves, curves x segments,
/// curves x summary segments (at least 1: Arrow has no empty fixed-size lists).
fn widths(table: &FirstPass, curves: usize, length: usize) -> [usize; 4] {
    [
        curves * length,
        2 * curves,
        curves * table.segments,
        curves * table.summary_segments,
    ]
    .map(|w| w.max(1))
}

fn fixed(item: DataType, width: usize) -> DataType {
    DataType::FixedSizeList(
        Arc::new(Field::new("item", item, false)),
        i32::try_from(width).unwrap_or(i32::MAX),
    )
}

/// The schema, with the format tag and the header in its metadata.
fn schema(header: &Header, widths: [usize; 4]) -> Result<Schema, String> {
    let [values, ends, fine, coarse] = widths;
    let types = [
        DataType::Utf8,
        DataType::UInt64,
        DataType::UInt64,
        DataType::UInt64,
        DataType::Float64,
        DataType::Utf8,
        DataType::LargeList(Arc::new(Field::new("item", DataType::Float64, false))),
        fixed(DataType::Float64, values),
        DataType::UInt64,
        fixed(DataType::Float64, ends),
        fixed(DataType::UInt16, fine),
        fixed(DataType::UInt16, fine),
        fixed(DataType::UInt16, fine),
        fixed(DataType::UInt16, coarse),
        fixed(DataType::UInt16, coarse),
        fixed(DataType::UInt16, coarse),
    ];
    let fields: Vec<Field> = COLUMNS
        .iter()
        .zip(types)
        .map(|(name, t)| Field::new(*name, t, false))
        .collect();
    let metadata = HashMap::from([
        (KEY_FORMAT.to_string(), format_tag(VERSION)),
        (
            KEY_HEADER.to_string(),
            serde_json::to_string(header).map_err(|e| e.to_string())?,
        ),
    ]);
    Ok(Schema::new_with_metadata(fields, metadata))
}

/// Bytes of little-endian values, for the checksums.
fn le_bytes<T: Copy, const N: usize>(values: &[T], to: fn(T) -> [u8; N]) -> Vec<u8> {
    values.iter().flat_map(|&v| to(v)).collect()
}

/// One batch's columns and the checksum of each column's data buffers.
struct Batch {
    columns: Vec<ArrayRef>,
    checksums: Vec<u64>,
}

/// The first-pass table's rows `rows` of one part, `width` per motion.
fn part<T: Copy>(all: &[T], rows: std::ops::Range<usize>, width: usize, fill: T) -> Vec<T> {
    let mut out: Vec<T> = all
        .get(rows.start * width..rows.end * width)
        .map(<[T]>::to_vec)
        .unwrap_or_default();
    out.resize(rows.len() * width, fill);
    out
}

fn fixed_f64(values: Vec<f64>, width: usize) -> (ArrayRef, u64) {
    fixed_column::<Float64Type, 8>(values, width, f64::to_le_bytes)
}

fn fixed_u16(values: Vec<u16>, width: usize) -> (ArrayRef, u64) {
    fixed_column::<UInt16Type, 2>(values, width, u16::to_le_bytes)
}

/// A column of `width` values of `T` per motion, and the checksum of its data buffer.
fn fixed_column<T: ArrowPrimitiveType, const N: usize>(
    values: Vec<T::Native>,
    width: usize,
    to: fn(T::Native) -> [u8; N],
) -> (ArrayRef, u64) {
    let sum = Checksum::of(&le_bytes(&values, to));
    let field = Arc::new(Field::new("item", T::DATA_TYPE, false));
    let child = Arc::new(PrimitiveArray::<T>::new(values.into(), None));
    let w = i32::try_from(width).unwrap_or(i32::MAX);
    (
        Arc::new(FixedSizeListArray::new(field, w, child, None)),
        sum,
    )
}

fn text(values: Vec<String>) -> (ArrayRef, u64) {
    let array = StringArray::from_iter_values(values);
    let mut sum = Checksum::default();
    sum.update(&le_bytes(array.value_offsets(), i32::to_le_bytes));
    sum.update(array.value_data());
    (Arc::new(array), sum.finish())
}

fn uints(values: Vec<u64>) -> (ArrayRef, u64) {
    let sum = Checksum::of(&le_bytes(&values, u64::to_le_bytes));
    (Arc::new(UInt64Array::from(values)), sum)
}

/// The curves at the files' own frames, curve after curve, per motion.
fn natives(rows: &[Row<'_>]) -> (ArrayRef, u64) {
    let mut values = Vec::new();
    let mut lengths = Vec::with_capacity(rows.len());
    for row in rows {
        let before = values.len();
        if let Some(curves) = row.native {
            for k in 0..curves.curve_count() {
                values.extend_from_slice(curves.curve(k));
            }
        }
        lengths.push(values.len() - before);
    }
    let offsets = OffsetBuffer::<i64>::from_lengths(lengths);
    let mut sum = Checksum::default();
    sum.update(&le_bytes(&offsets, i64::to_le_bytes));
    sum.update(&le_bytes(&values, f64::to_le_bytes));
    let field = Arc::new(Field::new("item", DataType::Float64, false));
    let child = Arc::new(Float64Array::from(values));
    (
        Arc::new(LargeListArray::new(field, offsets, child, None)),
        sum.finish(),
    )
}

/// Rows `range` of the index as one batch.
fn batch(
    rows: &[Row<'_>],
    index: &SearchIndex,
    range: std::ops::Range<usize>,
    widths: [usize; 4],
) -> Batch {
    let rows = &rows[range.clone()];
    let table = index.first_pass();
    let [width, ends_w, fine, coarse] = widths;
    let mut values = Vec::with_capacity(rows.len() * width);
    let mut row_sums = Vec::with_capacity(rows.len());
    for c in range.clone() {
        let before = values.len();
        if let Some(m) = index.motions.get(c) {
            for curve in &m.curves {
                values.extend_from_slice(&curve.values);
            }
        }
        values.resize(before + width, 0.0);
        row_sums.push(Checksum::of(&le_bytes(&values[before..], f64::to_le_bytes)));
    }
    let parts = [
        text(rows.iter().map(|r| r.path.display().to_string()).collect()),
        uints(rows.iter().map(|r| r.size).collect()),
        uints(rows.iter().map(|r| r.modified_ns).collect()),
        uints(rows.iter().map(|r| r.frames as u64).collect()),
        {
            let v: Vec<f64> = rows.iter().map(|r| r.frame_time_secs).collect();
            let sum = Checksum::of(&le_bytes(&v, f64::to_le_bytes));
            (Arc::new(Float64Array::from(v)) as ArrayRef, sum)
        },
        text(
            rows.iter()
                .map(|r| r.label.unwrap_or("").to_string())
                .collect(),
        ),
        natives(rows),
        fixed_f64(values, width),
        uints(row_sums),
        fixed_f64(part(&table.ends, range.clone(), ends_w, f64::NAN), ends_w),
        fixed_u16(part(&table.mean, range.clone(), fine, 0), fine),
        fixed_u16(part(&table.upper, range.clone(), fine, u16::MAX), fine),
        fixed_u16(part(&table.lower, range.clone(), fine, 0), fine),
        fixed_u16(part(&table.summary_mean, range.clone(), coarse, 0), coarse),
        fixed_u16(
            part(&table.summary_upper, range.clone(), coarse, u16::MAX),
            coarse,
        ),
        fixed_u16(part(&table.summary_lower, range, coarse, 0), coarse),
    ];
    let (columns, checksums) = parts.into_iter().unzip();
    Batch { columns, checksums }
}

/// Writes the index of `rows` (one per motion of `index`, in order) to `out` as an Arrow IPC
/// file. The first-pass table is the index's (built now if it has none yet); the header's
/// quantisation is set from it.
pub fn write(
    out: impl Write,
    header: &Header,
    rows: &[Row<'_>],
    index: &SearchIndex,
) -> Result<(), String> {
    let table = index.first_pass();
    let header = &Header {
        origin: table.origin,
        step: table.step,
        ..header.clone()
    };
    let curves = header.curve_names.len();
    let widths = widths(table, curves, header.params.length);
    let schema = Arc::new(schema(header, widths)?);
    let summing = Summing {
        inner: std::io::BufWriter::new(out),
        sum: Checksum::default(),
    };
    let err = |e: arrow_schema::ArrowError| e.to_string();
    let mut writer = FileWriter::try_new(summing, &schema).map_err(err)?;
    let mut checksums = Vec::new();
    let n = rows.len().min(index.len());
    for start in (0..n).step_by(BLOCK) {
        let b = batch(rows, index, start..(start + BLOCK).min(n), widths);
        let record = RecordBatch::try_new(schema.clone(), b.columns).map_err(err)?;
        writer.write(&record).map_err(err)?;
        checksums.push(b.checksums);
    }
    let body = &writer.get_ref().sum;
    let body = [body.len(), body.finish()];
    let json = |e: serde_json::Error| e.to_string();
    writer.write_metadata(KEY_BLOCKS, serde_json::to_string(&checksums).map_err(json)?);
    writer.write_metadata(KEY_BODY, serde_json::to_string(&body).map_err(json)?);
    writer.finish().map_err(err)?;
    let mut summing = writer.into_inner().map_err(err)?;
    summing.inner.flush().map_err(|e| e.to_string())
}
