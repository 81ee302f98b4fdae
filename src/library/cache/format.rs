//! The index file's bytes: magic, format version, payload length, checksum, then the payload
//! in postcard (see the module doc of [`super`]).

use super::{CacheError, Entry};
use crate::library::LoadOptions;
use crate::motion::LoadError;
use crate::search::IndexParams;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The first bytes of every index file.
pub const MAGIC: &[u8; 8] = b"MOCURVEX";
/// The format version; an index of another version is rebuilt (5: the per-segment errors of
/// the simplified curves, SPEC §7 form (b)).
pub const VERSION: u32 = 5;
const HEADER: usize = 8 + 4 + 8 + 8;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Payload {
    pub library: PathBuf,
    /// What shaped the curves.
    pub options: LoadOptions,
    pub params: IndexParams,
    pub entries: Vec<Entry>,
    /// Files that failed, with their size and time, so they are not parsed again until they
    /// change: (path, size, modified, error).
    pub failed: Vec<(PathBuf, u64, u64, LoadError)>,
}

pub(super) fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The payload checksum: FNV-1a's multiply over 8-byte words in four interleaved lanes (a
/// byte-wise hash costs more than decoding a 10 MB index), the tail bytes and the length
/// folded in. Any single flipped bit changes it.
fn checksum(bytes: &[u8]) -> u64 {
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut lanes: [u64; 4] = [
        0xcbf2_9ce4_8422_2325,
        0x8422_2325_cbf2_9ce4,
        0x9e37_79b9_7f4a_7c15,
        0xc2b2_ae3d_27d4_eb4f,
    ];
    let mut blocks = bytes.chunks_exact(32);
    for block in &mut blocks {
        for (lane, word) in lanes.iter_mut().zip(block.chunks_exact(8)) {
            let mut w = [0u8; 8];
            w.copy_from_slice(word);
            *lane = (*lane ^ u64::from_le_bytes(w))
                .wrapping_mul(PRIME)
                .rotate_left(29);
        }
    }
    let tail = fnv1a(blocks.remainder());
    lanes.iter().fold(tail ^ bytes.len() as u64, |h, &l| {
        (h ^ l).wrapping_mul(PRIME).rotate_left(31)
    })
}

/// Encodes a payload with its header.
pub(super) fn encode(payload: &Payload) -> Result<Vec<u8>, String> {
    let body = postcard::to_stdvec(payload).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(HEADER + body.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&checksum(&body).to_le_bytes());
    out.extend_from_slice(&body);
    Ok(out)
}

pub(super) fn decode(bytes: &[u8]) -> Result<Payload, CacheError> {
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(CacheError::Magic);
    }
    if bytes.len() < HEADER {
        return Err(CacheError::Truncated {
            found: bytes.len(),
            expected: HEADER,
        });
    }
    let word = |at: usize, n: usize| -> u64 {
        bytes[at..at + n]
            .iter()
            .rev()
            .fold(0u64, |acc, &b| (acc << 8) | u64::from(b))
    };
    let version = word(8, 4) as u32;
    if version != VERSION {
        return Err(CacheError::Version { found: version });
    }
    let len = usize::try_from(word(12, 8)).unwrap_or(usize::MAX);
    let expected = HEADER.saturating_add(len);
    if bytes.len() != expected {
        return Err(CacheError::Truncated {
            found: bytes.len(),
            expected,
        });
    }
    let body = &bytes[HEADER..];
    if checksum(body) != word(20, 8) {
        return Err(CacheError::Checksum);
    }
    postcard::from_bytes(body).map_err(|e| CacheError::Decode(e.to_string()))
}
