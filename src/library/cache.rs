//! The persistent feature index: per library, the curves of every clip and their search
//! features (SPEC §4–§6 at the working length), so a library reopens without parsing a file.
//!
//! One file per library in the user's cache directory (`XDG_CACHE_HOME/mocurve`, else
//! `~/.cache/mocurve`, or a folder given), never in the data folder. Layout: the magic
//! `MOCURVEX`, a format version (u32 LE), the payload length (u64 LE), a checksum of the
//! payload (u64 LE, word-wise FNV-1a), then the payload in postcard. Entries are keyed by file path, size
//! and modification time; the payload records the load options and index parameters that
//! shaped it. A missing, corrupt, truncated or older-version file is reported and rebuilt; a
//! changed or new clip is parsed again, a deleted one dropped. Writes go to a unique temporary
//! file renamed over the old one, so a reader (or a second instance writing at the same time)
//! sees either the old file or the new one, never a mix.

use crate::curve::BoneAngleCurves;
use crate::library::{LoadFailure, LoadOptions, load_clip};
use crate::library::{motion_files, read_labels};
use crate::motion::LoadError;
use crate::search::{IndexParams, MotionFeatures, SearchError, SearchIndex};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::UNIX_EPOCH;

/// The first bytes of every index file.
pub const MAGIC: &[u8; 8] = b"MOCURVEX";
/// The format version; an index of another version is rebuilt.
pub const VERSION: u32 = 3;
const HEADER: usize = 8 + 4 + 8 + 8;

/// One clip as the index keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    pub path: PathBuf,
    pub size: u64,
    pub modified_ns: u64,
    pub frames: usize,
    pub frame_time_secs: f64,
    pub curves: BoneAngleCurves,
    /// Features at `Payload::params` (None until built; moved into the index when an open
    /// writes nothing).
    pub features: Option<MotionFeatures>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Payload {
    library: PathBuf,
    /// What shaped the curves (load options, as text).
    options: String,
    params: IndexParams,
    entries: Vec<Entry>,
    /// Files that failed, with their size and time, so they are not parsed again until they
    /// change: (path, size, modified, error).
    failed: Vec<(PathBuf, u64, u64, LoadError)>,
}

/// Why an index file could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CacheError {
    #[error("no index yet")]
    Missing,
    #[error("not a mocurve index (bad magic)")]
    Magic,
    #[error("index format version {found}, this mocurve reads {VERSION}")]
    Version { found: u32 },
    #[error("index truncated: {found} bytes of {expected}")]
    Truncated { found: usize, expected: usize },
    #[error("index checksum mismatch")]
    Checksum,
    #[error("index does not decode: {0}")]
    Decode(String),
    #[error("index is of another library or other options")]
    Stale,
    #[error("cannot read the index: {0}")]
    Io(String),
}

/// How the open went.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenReport {
    /// Why the stored index was not used as it was (None: it was).
    pub rebuilt: Option<CacheError>,
    pub reused: usize,
    pub parsed: usize,
    pub dropped: usize,
    pub features_built: usize,
    pub written: bool,
}

/// A library opened through the index.
#[derive(Debug, Clone)]
pub struct CachedLibrary {
    pub entries: Vec<Entry>,
    /// Label of each entry, from the labels.csv beside it (read fresh at every open).
    pub labels: Vec<Option<String>>,
    pub failures: Vec<LoadFailure>,
    pub index: SearchIndex,
    pub report: OpenReport,
}

/// Where index files live.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureCache {
    pub dir: PathBuf,
}

fn fnv1a(bytes: &[u8]) -> u64 {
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

fn stat(path: &Path) -> Option<(u64, u64)> {
    let meta = std::fs::metadata(path).ok()?;
    let modified = meta
        .modified()
        .ok()
        .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX));
    Some((meta.len(), modified))
}

/// Encodes a payload with its header.
fn encode(payload: &Payload) -> Result<Vec<u8>, String> {
    let body = postcard::to_stdvec(payload).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(HEADER + body.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&checksum(&body).to_le_bytes());
    out.extend_from_slice(&body);
    Ok(out)
}

fn decode(bytes: &[u8]) -> Result<Payload, CacheError> {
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

fn changed_any(rebuilt: &Option<CacheError>, parsed: usize, built: usize, dropped: usize) -> bool {
    rebuilt.is_some() || parsed > 0 || built > 0 || dropped > 0
}

impl FeatureCache {
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    /// `XDG_CACHE_HOME/mocurve`, else `~/.cache/mocurve` (None without either).
    pub fn default_dir() -> Option<PathBuf> {
        let base = std::env::var_os("XDG_CACHE_HOME")
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
        Some(base.join("mocurve"))
    }

    /// The index file of a library (named by a hash of its absolute path).
    pub fn file_for(&self, library: &Path) -> PathBuf {
        let absolute = std::fs::canonicalize(library).unwrap_or_else(|_| library.to_path_buf());
        let name = absolute
            .file_name()
            .map(|n| {
                n.to_string_lossy()
                    .replace(|c: char| !c.is_ascii_alphanumeric(), "_")
            })
            .unwrap_or_default();
        let hash = fnv1a(absolute.to_string_lossy().as_bytes());
        self.dir.join(format!("{name}-{hash:016x}.idx"))
    }

    fn read(&self, file: &Path) -> Result<Payload, CacheError> {
        match std::fs::read(file) {
            Ok(bytes) => decode(&bytes),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(CacheError::Missing),
            Err(e) => Err(CacheError::Io(e.to_string())),
        }
    }

    /// Writes `payload` atomically: a unique temporary file, then a rename over `file`.
    fn write(&self, file: &Path, payload: &Payload) -> std::io::Result<()> {
        std::fs::create_dir_all(&self.dir)?;
        let bytes = encode(payload).map_err(std::io::Error::other)?;
        let unique = format!(
            "{}.{}.{:?}.tmp",
            file.file_name()
                .map(|n| n.to_string_lossy())
                .unwrap_or_default(),
            std::process::id(),
            std::thread::current().id()
        )
        .replace(['(', ')'], "");
        let tmp = self.dir.join(unique);
        std::fs::write(&tmp, &bytes)?;
        std::fs::rename(&tmp, file).inspect_err(|_| {
            let _ = std::fs::remove_file(&tmp);
        })
    }

    /// Opens `library` (a folder or a file) through its index: reuses what is unchanged,
    /// parses the rest, builds the features at `params`, and stores the result when anything
    /// changed.
    pub fn open(
        &self,
        library: &Path,
        options: &LoadOptions,
        params: IndexParams,
    ) -> Result<CachedLibrary, SearchError> {
        self.open_with_progress(library, options, params, &|_, _| {})
    }

    /// [`FeatureCache::open`], calling `progress(parsed, to_parse)` after each file it parses.
    pub fn open_with_progress(
        &self,
        library: &Path,
        options: &LoadOptions,
        params: IndexParams,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<CachedLibrary, SearchError> {
        params.validate()?;
        let file = self.file_for(library);
        let option_text = format!("{options:?}");
        let absolute = std::fs::canonicalize(library).unwrap_or_else(|_| library.to_path_buf());
        let stored = self.read(&file).and_then(|p| {
            if p.library == absolute && p.options == option_text {
                Ok(p)
            } else {
                Err(CacheError::Stale)
            }
        });
        let (mut rebuilt, old) = match stored {
            Ok(p) => (None, Some(p)),
            Err(e) => (Some(e), None),
        };
        let files = match motion_files(library) {
            Ok(files) => files,
            Err(error) => {
                return Ok(CachedLibrary {
                    entries: Vec::new(),
                    labels: Vec::new(),
                    failures: vec![LoadFailure {
                        file: library.to_path_buf(),
                        error,
                    }],
                    index: SearchIndex::build(&[], params).unwrap_or_else(|_| {
                        SearchIndex::from_motions(params, Vec::new(), Vec::new())
                    }),
                    report: OpenReport {
                        rebuilt,
                        reused: 0,
                        parsed: 0,
                        dropped: 0,
                        features_built: 0,
                        written: false,
                    },
                });
            }
        };
        let same_params = old.as_ref().is_some_and(|p| p.params == params);
        let mut by_path: HashMap<PathBuf, Entry> = HashMap::new();
        let mut failed_before: HashMap<PathBuf, (u64, u64, LoadError)> = HashMap::new();
        if let Some(p) = old {
            for e in p.entries {
                by_path.insert(e.path.clone(), e);
            }
            for (path, size, modified, error) in p.failed {
                failed_before.insert(path, (size, modified, error));
            }
        }
        enum Plan {
            Reuse(Entry),
            KnownFailure(PathBuf, u64, u64, LoadError),
            Parse(PathBuf, u64, u64),
        }
        let mut plans = Vec::with_capacity(files.len());
        for path in &files {
            let (size, modified) = stat(path).unwrap_or((0, 0));
            match (by_path.remove(path), failed_before.remove(path)) {
                (Some(e), _) if e.size == size && e.modified_ns == modified => {
                    plans.push(Plan::Reuse(e));
                }
                (None, Some((s, m, error))) if s == size && m == modified => {
                    plans.push(Plan::KnownFailure(path.clone(), size, modified, error));
                }
                _ => plans.push(Plan::Parse(path.clone(), size, modified)),
            }
        }
        let dropped = by_path.len() + failed_before.len();
        let parsed = plans
            .iter()
            .filter(|p| matches!(p, Plan::Parse(..)))
            .count();
        let done = std::sync::atomic::AtomicUsize::new(0);
        let results: Vec<Result<Entry, (PathBuf, u64, u64, LoadError)>> = plans
            .into_par_iter()
            .filter_map(|plan| match plan {
                Plan::Reuse(e) => Some(Ok(e)),
                Plan::KnownFailure(path, size, modified, error) => {
                    Some(Err((path, size, modified, error)))
                }
                Plan::Parse(path, size, modified) => Some({
                    let clip = load_clip(&path, options);
                    let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    progress(n, parsed);
                    clip.map(|clip| Entry {
                        path: path.clone(),
                        size,
                        modified_ns: modified,
                        frames: clip.motion.frame_count(),
                        frame_time_secs: clip.motion.frame_time_secs,
                        curves: clip.curves,
                        features: None,
                    })
                    .map_err(|e| (path, size, modified, e))
                }),
            })
            .collect();
        let mut entries = Vec::new();
        let mut failures = Vec::new();
        let mut failed = Vec::new();
        for r in results {
            match r {
                Ok(e) => entries.push(e),
                Err((path, size, modified, error)) => {
                    failed.push((path.clone(), size, modified, error.clone()));
                    failures.push(LoadFailure { file: path, error });
                }
            }
        }
        let mut features_built = 0;
        for e in &mut entries {
            if !same_params || e.features.is_none() {
                e.features = Some(MotionFeatures::new(&e.curves, &params));
                features_built += 1;
            }
        }
        let curve_names = entries
            .first()
            .map(|e| e.curves.names().to_vec())
            .unwrap_or_default();
        let motions: Vec<MotionFeatures> = if changed_any(&rebuilt, parsed, features_built, dropped)
        {
            // The payload is written below with the features; the index gets a copy.
            entries
                .iter()
                .map(|e| e.features.clone().unwrap_or_default())
                .collect()
        } else {
            // Nothing to write: the features move into the index, the entries keep the curves.
            entries
                .iter_mut()
                .map(|e| e.features.take().unwrap_or_default())
                .collect()
        };
        let index = SearchIndex::from_motions(params, curve_names, motions);
        let changed = changed_any(&rebuilt, parsed, features_built, dropped);
        let mut written = false;
        if changed {
            let payload = Payload {
                library: absolute,
                options: option_text,
                params,
                entries,
                failed,
            };
            match self.write(&file, &payload) {
                Ok(()) => written = true,
                Err(e) => {
                    rebuilt.get_or_insert(CacheError::Io(format!("{}: {e}", file.display())));
                }
            }
            entries = payload.entries;
        }
        let mut label_maps: HashMap<PathBuf, HashMap<String, String>> = HashMap::new();
        let labels = entries
            .iter()
            .map(|e| {
                let folder = e.path.parent().unwrap_or(Path::new("")).to_path_buf();
                let map = label_maps
                    .entry(folder.clone())
                    .or_insert_with(|| read_labels(&folder));
                let name = e.path.file_name()?.to_string_lossy().to_string();
                map.get(&name).cloned()
            })
            .collect();
        Ok(CachedLibrary {
            entries,
            labels,
            failures,
            index,
            report: OpenReport {
                rebuilt,
                reused: files.len() - parsed,
                parsed,
                dropped,
                features_built,
                written,
            },
        })
    }
}
