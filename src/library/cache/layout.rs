//! Where everything is in an index file, from its footer alone: the header (schema metadata),
//! the checksums (footer metadata) and, per record batch, the file offset and length of every
//! data buffer of every column, so that a column block, or one motion's row of the curves, is
//! read by a positional read of exactly its bytes and checked against its checksum.

use super::CacheError;
use super::columns::{COLUMNS, KINDS};
use super::format::{
    ARROW_MAGIC, Checksum, Header, KEY_BLOCKS, KEY_BODY, KEY_FORMAT, KEY_HEADER, check_start,
    check_tag,
};
use std::collections::HashMap;

/// Bytes read at a position: a file, or a whole file in memory.
pub trait Positional: Send + Sync {
    fn size(&self) -> u64;
    fn read_at(&self, offset: u64, len: usize) -> std::io::Result<Vec<u8>>;
}

impl Positional for Vec<u8> {
    fn size(&self) -> u64 {
        self.len() as u64
    }

    fn read_at(&self, offset: u64, len: usize) -> std::io::Result<Vec<u8>> {
        usize::try_from(offset)
            .ok()
            .and_then(|at| self.get(at..at.checked_add(len)?))
            .map(<[u8]>::to_vec)
            .ok_or_else(|| std::io::ErrorKind::UnexpectedEof.into())
    }
}

/// An open file read by positional reads (pread: no shared cursor, so scan threads read side
/// by side; a file renamed over it later leaves this one readable as it was).
#[derive(Debug)]
pub struct FileSource {
    file: std::fs::File,
    size: u64,
}

impl FileSource {
    pub fn open(path: &std::path::Path) -> std::io::Result<Self> {
        let file = std::fs::File::open(path)?;
        let size = file.metadata()?.len();
        Ok(Self { file, size })
    }
}

impl Positional for FileSource {
    fn size(&self) -> u64 {
        self.size
    }

    #[cfg(unix)]
    fn read_at(&self, offset: u64, len: usize) -> std::io::Result<Vec<u8>> {
        use std::os::unix::fs::FileExt;
        let mut buf = vec![0u8; len];
        self.file.read_exact_at(&mut buf, offset)?;
        Ok(buf)
    }

    #[cfg(windows)]
    fn read_at(&self, offset: u64, len: usize) -> std::io::Result<Vec<u8>> {
        use std::os::windows::fs::FileExt;
        let mut buf = vec![0u8; len];
        let mut done = 0;
        while done < len {
            let n = self
                .file
                .seek_read(&mut buf[done..], offset + done as u64)?;
            if n == 0 {
                return Err(std::io::ErrorKind::UnexpectedEof.into());
            }
            done += n;
        }
        Ok(buf)
    }
}

/// One record batch: its first row, its rows, and per column the (offset, length) in the file
/// of each data buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchLayout {
    pub first: usize,
    pub rows: usize,
    pub columns: Vec<Vec<(u64, u64)>>,
}

/// Everything a reader needs to know before reading a column.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub header: Header,
    /// The fixed-size columns' widths per row, by column number (0 for the others).
    pub widths: Vec<usize>,
    pub batches: Vec<BatchLayout>,
    /// [batch][column]: the checksum of the column block's data buffers.
    pub block_checksums: Vec<Vec<u64>>,
    /// Bytes before the footer and their checksum.
    pub body: [u64; 2],
    pub rows: usize,
}

fn decode_error(what: impl std::fmt::Display) -> CacheError {
    CacheError::Decode(what.to_string())
}

fn io_error(e: std::io::Error) -> CacheError {
    if e.kind() == std::io::ErrorKind::UnexpectedEof {
        CacheError::Decode("a buffer lies past the end of the file".into())
    } else {
        CacheError::Io(e.to_string())
    }
}

/// Key-value pairs of a flatbuffer metadata vector.
fn pairs<'a>(
    kv: Option<impl IntoIterator<Item = arrow_ipc::KeyValue<'a>>>,
) -> HashMap<String, String> {
    kv.map(|v| {
        v.into_iter()
            .filter_map(|p| Some((p.key()?.to_string(), p.value()?.to_string())))
            .collect()
    })
    .unwrap_or_default()
}

/// The footer's bytes, after checking the file's first bytes and its tail.
fn footer_bytes(source: &dyn Positional) -> Result<Vec<u8>, CacheError> {
    let size = source.size();
    let start = source
        .read_at(0, usize::try_from(size.min(12)).unwrap_or(12))
        .map_err(io_error)?;
    check_start(&start)?;
    let truncated = CacheError::Truncated { found: size };
    if size < 8 + 10 {
        return Err(truncated);
    }
    let tail = source.read_at(size - 10, 10).map_err(io_error)?;
    if tail[4..] != *ARROW_MAGIC {
        return Err(truncated);
    }
    let len = u64::from(u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]));
    if len + 18 > size {
        return Err(decode_error("footer longer than the file"));
    }
    source
        .read_at(size - 10 - len, len as usize)
        .map_err(io_error)
}

/// The fixed-size columns' widths, after checking the columns' names.
fn widths(schema: &arrow_ipc::Schema<'_>) -> Result<Vec<usize>, CacheError> {
    let fields = schema.fields().ok_or_else(|| decode_error("no fields"))?;
    let names: Vec<&str> = fields.iter().map(|f| f.name().unwrap_or("")).collect();
    if names != COLUMNS {
        return Err(decode_error(format!("unexpected columns {names:?}")));
    }
    Ok(fields
        .iter()
        .map(|f| {
            f.type_as_fixed_size_list()
                .map_or(0, |t| usize::try_from(t.listSize()).unwrap_or(0))
        })
        .collect())
}

/// One batch's layout from its message at `block`.
fn batch_layout(
    source: &dyn Positional,
    block: &arrow_ipc::Block,
    first: usize,
) -> Result<BatchLayout, CacheError> {
    let (offset, meta_len) = (
        u64::try_from(block.offset()).map_err(decode_error)?,
        usize::try_from(block.metaDataLength()).map_err(decode_error)?,
    );
    let meta = source.read_at(offset, meta_len).map_err(io_error)?;
    let skip = if meta.get(..4) == Some(&[0xff; 4]) {
        8
    } else {
        4
    };
    let message = meta
        .get(skip..)
        .ok_or_else(|| decode_error("short message"))
        .and_then(|m| arrow_ipc::root_as_message(m).map_err(decode_error))?;
    let batch = message
        .header_as_record_batch()
        .ok_or_else(|| decode_error("not a record batch"))?;
    if batch.compression().is_some() {
        return Err(decode_error("compressed buffers"));
    }
    let buffers: Vec<(u64, u64)> = batch
        .buffers()
        .map(|b| {
            b.iter()
                .map(|b| (b.offset() as u64, b.length() as u64))
                .collect()
        })
        .unwrap_or_default();
    let expected: usize = KINDS.iter().map(|k| k.buffers().0).sum();
    if buffers.len() != expected {
        return Err(decode_error(format!(
            "{} buffers in a batch, expected {expected}",
            buffers.len()
        )));
    }
    let body = offset + meta_len as u64;
    let mut at = 0;
    let mut columns = Vec::with_capacity(KINDS.len());
    for kind in KINDS {
        let (count, data) = kind.buffers();
        let own = &buffers[at..at + count];
        at += count;
        let located = data
            .iter()
            .map(|&i| {
                let (o, l) = own[i];
                let start = body
                    .checked_add(o)
                    .filter(|s| s.saturating_add(l) <= source.size());
                start
                    .map(|s| (s, l))
                    .ok_or_else(|| decode_error("a buffer lies past the end of the file"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        columns.push(located);
    }
    Ok(BatchLayout {
        first,
        rows: usize::try_from(batch.length()).map_err(decode_error)?,
        columns,
    })
}

impl Layout {
    /// Reads the layout of the index file behind `source`: its start, tail, footer, header and
    /// every batch's message (not the data).
    pub fn read(source: &dyn Positional) -> Result<Self, CacheError> {
        Self::read_checked(source, None)
    }

    /// [`Layout::read`]; with the whole file in `whole`, every byte before the footer is
    /// checked against its checksum before any batch message is parsed.
    pub fn read_checked(source: &dyn Positional, whole: Option<&[u8]>) -> Result<Self, CacheError> {
        let footer_bytes = footer_bytes(source)?;
        let footer = arrow_ipc::root_as_footer(&footer_bytes).map_err(decode_error)?;
        let schema = footer.schema().ok_or_else(|| decode_error("no schema"))?;
        let metadata = pairs(schema.custom_metadata());
        if !metadata.contains_key(KEY_FORMAT) {
            return Err(CacheError::Magic);
        }
        check_tag(&metadata)?;
        let header: Header = metadata
            .get(KEY_HEADER)
            .ok_or_else(|| decode_error("no header"))
            .and_then(|h| serde_json::from_str(h).map_err(decode_error))?;
        let widths = widths(&schema)?;
        let custom = pairs(footer.custom_metadata());
        let json = |key: &str| {
            custom
                .get(key)
                .ok_or_else(|| decode_error(format!("no {key}")))
        };
        let block_checksums: Vec<Vec<u64>> =
            serde_json::from_str(json(KEY_BLOCKS)?).map_err(decode_error)?;
        let body: [u64; 2] = serde_json::from_str(json(KEY_BODY)?).map_err(decode_error)?;
        if let Some(bytes) = whole {
            check_body(bytes, body)?;
        }
        let mut batches = Vec::new();
        let mut rows = 0;
        for block in footer.recordBatches().iter().flatten() {
            let b = batch_layout(source, block, rows)?;
            rows += b.rows;
            batches.push(b);
        }
        if block_checksums.len() != batches.len()
            || block_checksums.iter().any(|c| c.len() != COLUMNS.len())
        {
            return Err(CacheError::Checksum);
        }
        Ok(Self {
            header,
            widths,
            batches,
            block_checksums,
            body,
            rows,
        })
    }

    /// The data buffers of column `column` of batch `batch`, read and checked.
    pub fn read_block(
        &self,
        source: &dyn Positional,
        batch: usize,
        column: usize,
    ) -> Result<Vec<Vec<u8>>, CacheError> {
        let (Some(b), Some(&expected)) = (
            self.batches.get(batch),
            self.block_checksums.get(batch).and_then(|c| c.get(column)),
        ) else {
            return Err(decode_error("no such column block"));
        };
        let mut sum = Checksum::default();
        let mut out = Vec::new();
        for &(offset, len) in b.columns.get(column).into_iter().flatten() {
            let bytes = source
                .read_at(offset, usize::try_from(len).map_err(decode_error)?)
                .map_err(io_error)?;
            sum.update(&bytes);
            out.push(bytes);
        }
        if sum.finish() != expected {
            return Err(CacheError::Checksum);
        }
        Ok(out)
    }

    /// Bytes of each column's data buffers over every batch (validity bitmaps and padding
    /// not counted), by column.
    pub fn column_bytes(&self) -> Vec<(&'static str, u64)> {
        COLUMNS
            .iter()
            .enumerate()
            .map(|(c, name)| {
                let bytes = self
                    .batches
                    .iter()
                    .flat_map(|b| b.columns.get(c).into_iter().flatten())
                    .map(|&(_, len)| len)
                    .sum();
                (*name, bytes)
            })
            .collect()
    }
}

/// Checks every byte before the footer against `body` ([length, checksum]).
fn check_body(bytes: &[u8], body: [u64; 2]) -> Result<(), CacheError> {
    let len = usize::try_from(body[0]).unwrap_or(usize::MAX);
    match bytes.get(..len) {
        Some(b) if Checksum::of(b) == body[1] => Ok(()),
        _ => Err(CacheError::Checksum),
    }
}

/// Little-endian values of a buffer.
pub fn values<T, const N: usize>(bytes: &[u8], from: impl Fn([u8; N]) -> T) -> Vec<T> {
    let mut out = Vec::with_capacity(bytes.len() / N);
    extend_values(&mut out, bytes, from);
    out
}

/// Appends the little-endian values of a buffer to `out`.
pub fn extend_values<T, const N: usize>(
    out: &mut Vec<T>,
    bytes: &[u8],
    from: impl Fn([u8; N]) -> T,
) {
    out.extend(bytes.chunks_exact(N).map(|c| {
        let mut a = [0u8; N];
        a.copy_from_slice(c);
        from(a)
    }));
}
