//! What identifies and guards an index file (see the module doc of [`super`]): the format tag
//! and version in the Arrow schema's metadata, the header (library, options, parameters, the
//! first-pass table's quantisation, the files that failed) beside it, and the checksums: one
//! per column block, one per motion's curve row, one over every byte before the footer.

use super::CacheError;
use crate::library::LoadOptions;
use crate::motion::LoadError;
use crate::search::IndexParams;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::PathBuf;

/// The tag of every index file (in its Arrow schema's metadata, as `MOCURVEA-v0006`).
pub const MAGIC: &[u8; 8] = b"MOCURVEA";
/// The format version; an index of another version is rebuilt (6: Arrow IPC columns with the
/// first-pass table; 5 and before: one postcard payload behind the magic `MOCURVEX`).
pub const VERSION: u32 = 6;
/// The first bytes of the postcard index files of versions up to 5, followed by their
/// version (u32 LE).
pub const LEGACY_MAGIC: &[u8; 8] = b"MOCURVEX";
/// The first bytes of every Arrow IPC file.
pub(super) const ARROW_MAGIC: &[u8; 6] = b"ARROW1";

/// Schema metadata keys.
pub(super) const KEY_FORMAT: &str = "mocurve.format";
pub(super) const KEY_HEADER: &str = "mocurve.header";
/// Footer metadata keys: the checksums of the column blocks, and the length and checksum of
/// every byte before the footer.
pub(super) const KEY_BLOCKS: &str = "mocurve.block_checksums";
pub(super) const KEY_BODY: &str = "mocurve.body_checksum";

/// A file that did not load, with the size and time it had: (path, size, modified, error).
pub(super) type Failed = (PathBuf, u64, u64, LoadError);

/// The tag of format `version` as the schema metadata holds it.
pub fn format_tag(version: u32) -> String {
    format!("{}-v{version:04}", String::from_utf8_lossy(MAGIC))
}

/// What shaped an index and what a reader needs before its columns (JSON in the schema
/// metadata, readable by other tools).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// The library's absolute path (empty for a generated library).
    pub library: PathBuf,
    pub options: LoadOptions,
    pub params: IndexParams,
    pub curve_names: Vec<String>,
    /// The first-pass table's steps: values = origin + step * steps (step 0: no steps).
    pub origin: f64,
    pub step: f64,
    pub failed: Vec<Failed>,
}

/// Checks the format tag of a schema's metadata.
pub(super) fn check_tag(metadata: &HashMap<String, String>) -> Result<(), CacheError> {
    let tag = metadata.get(KEY_FORMAT).ok_or(CacheError::Magic)?;
    let prefix = format_tag(0);
    let prefix = &prefix[..prefix.len() - 4];
    let version = tag
        .strip_prefix(prefix)
        .ok_or(CacheError::Magic)?
        .parse::<u32>()
        .map_err(|_| CacheError::Magic)?;
    if version != VERSION {
        return Err(CacheError::Version { found: version });
    }
    Ok(())
}

/// Recognises the file's kind by its first bytes: an Arrow file (Ok), a postcard index of an
/// older version, or something else.
pub(super) fn check_start(start: &[u8]) -> Result<(), CacheError> {
    if start.len() >= 12 && start[..8] == *LEGACY_MAGIC {
        let mut v = [0u8; 4];
        v.copy_from_slice(&start[8..12]);
        return Err(CacheError::Version {
            found: u32::from_le_bytes(v),
        });
    }
    if start.len() < 8 || start[..6] != *ARROW_MAGIC {
        return Err(CacheError::Magic);
    }
    Ok(())
}

pub(super) fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A streaming checksum: FNV-1a's multiply over 8-byte words in four interleaved lanes (a
/// byte-wise hash costs more than reading the file), the tail bytes and the length folded in.
/// Any single flipped bit changes it; the same bytes give the same sum however they are fed.
#[derive(Debug, Clone)]
pub(super) struct Checksum {
    lanes: [u64; 4],
    pending: [u8; 32],
    pending_len: usize,
    len: u64,
}

const PRIME: u64 = 0x0000_0100_0000_01b3;

impl Default for Checksum {
    fn default() -> Self {
        Self {
            lanes: [
                0xcbf2_9ce4_8422_2325,
                0x8422_2325_cbf2_9ce4,
                0x9e37_79b9_7f4a_7c15,
                0xc2b2_ae3d_27d4_eb4f,
            ],
            pending: [0; 32],
            pending_len: 0,
            len: 0,
        }
    }
}

impl Checksum {
    fn block(&mut self, block: &[u8]) {
        for (lane, word) in self.lanes.iter_mut().zip(block.chunks_exact(8)) {
            let mut w = [0u8; 8];
            w.copy_from_slice(word);
            *lane = (*lane ^ u64::from_le_bytes(w))
                .wrapping_mul(PRIME)
                .rotate_left(29);
        }
    }

    pub(super) fn update(&mut self, mut bytes: &[u8]) {
        self.len += bytes.len() as u64;
        if self.pending_len > 0 {
            let take = (32 - self.pending_len).min(bytes.len());
            self.pending[self.pending_len..self.pending_len + take].copy_from_slice(&bytes[..take]);
            self.pending_len += take;
            bytes = &bytes[take..];
            if self.pending_len < 32 {
                return;
            }
            let block = self.pending;
            self.block(&block);
            self.pending_len = 0;
        }
        let mut blocks = bytes.chunks_exact(32);
        for block in &mut blocks {
            self.block(block);
        }
        let rest = blocks.remainder();
        self.pending[..rest.len()].copy_from_slice(rest);
        self.pending_len = rest.len();
    }

    pub(super) fn finish(&self) -> u64 {
        let tail = fnv1a(&self.pending[..self.pending_len]);
        self.lanes.iter().fold(tail ^ self.len, |h, &l| {
            (h ^ l).wrapping_mul(PRIME).rotate_left(31)
        })
    }

    pub(super) fn len(&self) -> u64 {
        self.len
    }

    /// The checksum of one run of bytes.
    pub(super) fn of(bytes: &[u8]) -> u64 {
        let mut c = Self::default();
        c.update(bytes);
        c.finish()
    }
}

/// A writer that sums what passes through it.
pub(super) struct Summing<W> {
    pub(super) inner: W,
    pub(super) sum: Checksum,
}

impl<W: std::io::Write> std::io::Write for Summing<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.sum.update(&buf[..n]);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_checksum_does_not_depend_on_how_the_bytes_are_fed() {
        let bytes: Vec<u8> = (0..1000u32).map(|i| (i * 37 % 251) as u8).collect();
        let whole = Checksum::of(&bytes);
        for split in [1, 7, 31, 32, 33, 500, 999] {
            let mut c = Checksum::default();
            for part in bytes.chunks(split) {
                c.update(part);
            }
            assert_eq!(c.finish(), whole, "{split}");
        }
        let mut flipped = bytes.clone();
        flipped[500] ^= 1;
        assert_ne!(Checksum::of(&flipped), whole);
        assert_ne!(Checksum::of(&bytes[..999]), whole);
    }
}
