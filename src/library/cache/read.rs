//! Reading an index file: whole (a folder's index, opened by [`super::FeatureCache`]: every
//! byte checked, every column decoded), or on demand ([`IndexFile`]: the header, the motions'
//! identity and the first-pass table at open, each motion's curves when a scan first asks).

use super::columns::{BLOCK, ENDS, NATIVE, PATH, VALUES, VALUES_CHECKSUM};
use super::format::{Checksum, Header};
use super::layout::{FileSource, Layout, Positional, extend_values, values};
use super::{CacheError, Entry};
use crate::curve::BoneAngleCurves;
use crate::search::index::{CurveFeatures, FirstPass, SEGMENT, SUMMARY};
use crate::search::{IndexParams, MotionFeatures, MotionSource, Motions, SearchIndex};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The features of one motion from its curves at the working length, curve after curve.
pub(super) fn features_of(row: &[f64], params: &IndexParams) -> MotionFeatures {
    MotionFeatures {
        curves: row
            .chunks(params.length.max(1))
            .map(|v| CurveFeatures::new(v.to_vec(), params))
            .collect(),
    }
}

/// The curves and envelopes of one motion from its row's little-endian bytes, without the
/// simplifications (which only the LB_Keogh_Lowe modes read, and which cost most of the
/// features' time).
fn curves_and_envelopes(row: &[u8], params: &IndexParams) -> MotionFeatures {
    MotionFeatures {
        curves: row
            .chunks(8 * params.length.max(1))
            .map(|bytes| {
                let v = values(bytes, f64::from_le_bytes);
                CurveFeatures {
                    envelope: crate::curve::envelope::Envelope::new(&v, params.band()),
                    values: v,
                    lowe: Default::default(),
                }
            })
            .collect(),
    }
}

/// The motions' identity columns, over every batch.
#[derive(Debug, Default)]
pub(super) struct Identity {
    pub paths: Vec<PathBuf>,
    pub sizes: Vec<u64>,
    pub modified: Vec<u64>,
    pub frames: Vec<u64>,
    pub frame_times: Vec<f64>,
    pub labels: Vec<String>,
    pub values_checksums: Vec<u64>,
}

fn u64s(block: &[Vec<u8>]) -> Vec<u64> {
    block
        .first()
        .map(|b| values(b, u64::from_le_bytes))
        .unwrap_or_default()
}

/// A Utf8 block (offsets, bytes) as strings.
fn texts(block: &[Vec<u8>], rows: usize) -> Result<Vec<String>, CacheError> {
    let (Some(offsets), Some(bytes)) = (block.first(), block.get(1)) else {
        return Err(CacheError::Decode("a text column lacks its buffers".into()));
    };
    let offsets = values(offsets, i32::from_le_bytes);
    if offsets.len() != rows + 1 {
        return Err(CacheError::Decode(
            "text offsets do not match the rows".into(),
        ));
    }
    offsets
        .windows(2)
        .map(|w| {
            let (a, b) = (usize::try_from(w[0]), usize::try_from(w[1]));
            match (a, b) {
                (Ok(a), Ok(b)) if a <= b => bytes
                    .get(a..b)
                    .map(|s| String::from_utf8_lossy(s).into_owned())
                    .ok_or_else(|| CacheError::Decode("text past its buffer".into())),
                _ => Err(CacheError::Decode("bad text offsets".into())),
            }
        })
        .collect()
}

impl Identity {
    fn read(layout: &Layout, source: &dyn Positional) -> Result<Self, CacheError> {
        let mut out = Self::default();
        for (b, batch) in layout.batches.iter().enumerate() {
            let block = |c: usize| layout.read_block(source, b, c);
            out.paths.extend(
                texts(&block(PATH)?, batch.rows)?
                    .into_iter()
                    .map(PathBuf::from),
            );
            out.sizes.extend(u64s(&block(1)?));
            out.modified.extend(u64s(&block(2)?));
            out.frames.extend(u64s(&block(3)?));
            if let Some(b) = block(4)?.first() {
                out.frame_times.extend(values(b, f64::from_le_bytes));
            }
            out.labels.extend(texts(&block(5)?, batch.rows)?);
            out.values_checksums.extend(u64s(&block(VALUES_CHECKSUM)?));
        }
        let n = layout.rows;
        let lengths = [
            out.sizes.len(),
            out.modified.len(),
            out.frames.len(),
            out.frame_times.len(),
            out.labels.len(),
            out.values_checksums.len(),
        ];
        if out.paths.len() != n || lengths.iter().any(|&l| l != n) {
            return Err(CacheError::Decode("columns of unequal length".into()));
        }
        Ok(out)
    }
}

/// The first-pass table from its columns (without its curves in steps, which are derived).
fn table(layout: &Layout, source: &dyn Positional) -> Result<FirstPass, CacheError> {
    let header = &layout.header;
    let (curves, length) = (header.curve_names.len(), header.params.length);
    let mut pass = FirstPass {
        curves,
        segments: length.div_ceil(SEGMENT),
        summary_segments: length.div_ceil(SUMMARY),
        length,
        origin: header.origin,
        step: header.step,
        ..FirstPass::default()
    };
    let widths = [
        (ENDS, 2 * curves),
        (ENDS + 1, curves * pass.segments),
        (ENDS + 4, curves * pass.summary_segments),
    ];
    if curves > 0
        && widths
            .iter()
            .any(|&(c, w)| layout.widths.get(c) != Some(&w))
    {
        return Err(CacheError::Decode(
            "table widths do not match the header".into(),
        ));
    }
    let n = layout.rows;
    pass.ends.reserve(n * 2 * curves);
    for b in 0..layout.batches.len() {
        // A fixed-size column has one data buffer.
        let block = |c: usize| -> Result<Vec<u8>, CacheError> {
            Ok(layout
                .read_block(source, b, c)?
                .into_iter()
                .next()
                .unwrap_or_default())
        };
        extend_values(&mut pass.ends, &block(ENDS)?, f64::from_le_bytes);
        let parts = [
            &mut pass.mean,
            &mut pass.upper,
            &mut pass.lower,
            &mut pass.summary_mean,
            &mut pass.summary_upper,
            &mut pass.summary_lower,
        ];
        for (k, part) in parts.into_iter().enumerate() {
            extend_values(part, &block(ENDS + 1 + k)?, u16::from_le_bytes);
        }
    }
    let expected = [
        (pass.ends.len(), 2 * curves),
        (pass.mean.len(), curves * pass.segments),
        (pass.summary_mean.len(), curves * pass.summary_segments),
    ];
    if curves > 0 && expected.iter().any(|&(got, w)| got != n * w) {
        return Err(CacheError::Decode(
            "table columns do not match the rows".into(),
        ));
    }
    Ok(pass)
}

/// A whole index file, decoded.
pub(super) struct Stored {
    pub header: Header,
    pub entries: Vec<Entry>,
    /// Without its curves in steps ([`FirstPass::derive_values`]).
    pub table: FirstPass,
}

/// The curves at the files' own frames, per motion (empty for a generated library).
fn natives(layout: &Layout, source: &dyn Positional) -> Result<Vec<Vec<f64>>, CacheError> {
    let mut out = Vec::with_capacity(layout.rows);
    for (b, batch) in layout.batches.iter().enumerate() {
        let block = layout.read_block(source, b, NATIVE)?;
        let (Some(offsets), Some(data)) = (block.first(), block.get(1)) else {
            return Err(CacheError::Decode(
                "the curves column lacks its buffers".into(),
            ));
        };
        let offsets = values(offsets, i64::from_le_bytes);
        let data = values(data, f64::from_le_bytes);
        if offsets.len() != batch.rows + 1 {
            return Err(CacheError::Decode(
                "curve offsets do not match the rows".into(),
            ));
        }
        for w in offsets.windows(2) {
            let range = usize::try_from(w[0]).ok().zip(usize::try_from(w[1]).ok());
            let row = range.and_then(|(a, z)| data.get(a..z));
            out.push(
                row.ok_or_else(|| CacheError::Decode("bad curve offsets".into()))?
                    .to_vec(),
            );
        }
    }
    Ok(out)
}

/// The curves at the working length, per motion, each row checked against its checksum.
fn rows_at_length(
    layout: &Layout,
    source: &dyn Positional,
    checksums: &[u64],
) -> Result<Vec<Vec<f64>>, CacheError> {
    let width = layout.widths.get(VALUES).copied().unwrap_or(0).max(1);
    let mut out = Vec::with_capacity(layout.rows);
    for b in 0..layout.batches.len() {
        let block = layout.read_block(source, b, VALUES)?.concat(); // one buffer
        for row in block.chunks_exact(8 * width) {
            let sum = checksums.get(out.len());
            if sum != Some(&Checksum::of(row)) {
                return Err(CacheError::Checksum);
            }
            out.push(values(row, f64::from_le_bytes));
        }
    }
    Ok(out)
}

/// Decodes a whole index file in memory; every byte is checked. The features are derived from
/// the stored curves when the file's parameters are `params` (else left to be built).
pub(super) fn read_all(bytes: Vec<u8>, params: &IndexParams) -> Result<Stored, CacheError> {
    let layout = Layout::read_checked(&bytes, Some(&bytes))?;
    let ids = Identity::read(&layout, &bytes)?;
    let natives = natives(&layout, &bytes)?;
    let at_length = rows_at_length(&layout, &bytes, &ids.values_checksums)?;
    if natives.len() != layout.rows || at_length.len() != layout.rows {
        return Err(CacheError::Decode("columns of unequal length".into()));
    }
    let header = &layout.header;
    let names = &header.curve_names;
    let same = header.params == *params;
    let entries = (0..layout.rows)
        .into_par_iter()
        .map(|i| {
            let native = &natives[i];
            let row = if native.is_empty() {
                &at_length[i]
            } else {
                native
            };
            let per = (row.len() / names.len().max(1)).max(1);
            let curves: Vec<Vec<f64>> = row.chunks(per).map(<[f64]>::to_vec).collect();
            let curves = BoneAngleCurves::from_curves(names.clone(), &curves)
                .ok_or_else(|| CacheError::Decode("curves of unequal length".into()))?;
            Ok(Entry {
                path: ids.paths[i].clone(),
                size: ids.sizes[i],
                modified_ns: ids.modified[i],
                frames: usize::try_from(ids.frames[i]).unwrap_or(usize::MAX),
                frame_time_secs: ids.frame_times[i],
                curves,
                features: same.then(|| features_of(&at_length[i], &header.params)),
            })
        })
        .collect::<Result<Vec<_>, CacheError>>()?;
    let table = table(&layout, &bytes)?;
    Ok(Stored {
        header: layout.header,
        entries,
        table,
    })
}

/// The curves of an index file's motions, read one motion at a time.
#[derive(Debug)]
struct OnDemand {
    file: PathBuf,
    source: FileSource,
    layout: Layout,
    checksums: Vec<u64>,
    params: IndexParams,
    /// Whether the simplified curves and envelopes are derived too.
    simplified: bool,
    error: Mutex<Option<String>>,
}

impl OnDemand {
    fn read(&self, c: usize) -> Result<MotionFeatures, CacheError> {
        let b = (c / BLOCK).min(self.layout.batches.len().saturating_sub(1));
        let batch = self
            .layout
            .batches
            .get(b)
            .filter(|b| b.first <= c && c < b.first + b.rows)
            .ok_or_else(|| CacheError::Decode(format!("no motion {c}")))?;
        let &(offset, len) = batch
            .columns
            .get(VALUES)
            .and_then(|v| v.first())
            .ok_or_else(|| CacheError::Decode("no curves column".into()))?;
        let width = 8 * self.layout.widths.get(VALUES).copied().unwrap_or(0).max(1) as u64;
        let at = (c - batch.first) as u64 * width;
        if at + width > len {
            return Err(CacheError::Decode("curves column too short".into()));
        }
        let row = self
            .source
            .read_at(offset + at, width as usize)
            .map_err(|e| CacheError::Io(e.to_string()))?;
        if self.checksums.get(c) != Some(&Checksum::of(&row)) {
            return Err(CacheError::Checksum);
        }
        Ok(if self.simplified {
            features_of(&values(&row, f64::from_le_bytes), &self.params)
        } else {
            curves_and_envelopes(&row, &self.params)
        })
    }
}

impl MotionSource for OnDemand {
    fn load(&self, c: usize) -> Option<MotionFeatures> {
        self.read(c)
            .inspect_err(|e| {
                if let Ok(mut first) = self.error.lock() {
                    first
                        .get_or_insert_with(|| format!("{}: motion {c}: {e}", self.file.display()));
                }
            })
            .ok()
    }

    fn error(&self) -> Option<String> {
        self.error.lock().ok().and_then(|e| e.clone())
    }
}

/// A saved index opened for queries: the header, each motion's identity and the first-pass
/// table read at open, each motion's curves read when a scan first needs them.
#[derive(Debug)]
pub struct IndexFile {
    pub path: PathBuf,
    pub header: Header,
    pub files: Vec<PathBuf>,
    /// The stored label, else the one in the labels.csv beside the motion's file.
    pub labels: Vec<Option<String>>,
    pub frames: Vec<usize>,
    pub index: SearchIndex,
    /// Bytes of the file, and of each column's data.
    pub file_bytes: u64,
    pub column_bytes: Vec<(&'static str, u64)>,
}

/// Why a saved index could not be opened: the file and the cause.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {cause}", file.display())]
pub struct IndexFileError {
    pub file: PathBuf,
    #[source]
    pub cause: CacheError,
}

impl IndexFile {
    /// Opens `path` (see [`IndexFile`]). Without `simplified`, the motions read have no
    /// simplified curves and envelopes (empty [`crate::search::bounds::LoweShape`]s): enough for
    /// every bound mode but the LB_Keogh_Lowe ones (`lowe`, `lowe-seg`, `lowe-paper`).
    pub fn open(path: &Path, simplified: bool) -> Result<Self, IndexFileError> {
        let fail = |cause: CacheError| IndexFileError {
            file: path.to_path_buf(),
            cause,
        };
        let source = FileSource::open(path).map_err(|e| {
            fail(if e.kind() == std::io::ErrorKind::NotFound {
                CacheError::Missing
            } else {
                CacheError::Io(e.to_string())
            })
        })?;
        let layout = Layout::read(&source).map_err(fail)?;
        let ids = Identity::read(&layout, &source).map_err(fail)?;
        let table = table(&layout, &source).map_err(fail)?;
        let header = layout.header.clone();
        let stored = ids
            .labels
            .iter()
            .map(|l| (!l.is_empty()).then(|| l.clone()));
        let from_csv = super::open::labels_of_paths(&ids.paths);
        let labels = stored.zip(from_csv).map(|(s, c)| s.or(c)).collect();
        let (file_bytes, column_bytes) = (source.size(), layout.column_bytes());
        let rows = layout.rows;
        let on_demand = OnDemand {
            file: path.to_path_buf(),
            source,
            layout,
            checksums: ids.values_checksums,
            params: header.params,
            simplified,
            error: Mutex::new(None),
        };
        let index = SearchIndex::from_parts(
            header.params,
            header.curve_names.clone(),
            Motions::on_demand(rows, Arc::new(on_demand)),
            Some(table),
        );
        Ok(Self {
            path: path.to_path_buf(),
            header,
            files: ids.paths,
            labels,
            frames: ids.frames.iter().map(|&f| f as usize).collect(),
            index,
            file_bytes,
            column_bytes,
        })
    }
}
