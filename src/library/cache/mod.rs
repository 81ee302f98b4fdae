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

mod format;
mod open;

pub use format::{MAGIC, VERSION};

use crate::curve::BoneAngleCurves;
use crate::library::{LoadFailure, LoadOptions};
use crate::search::{IndexParams, MotionFeatures, SearchError, SearchIndex};
use format::{Payload, decode, encode, fnv1a};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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

/// Why a library could not be opened through the index at all (a stored index that cannot be
/// used is no error: it is rebuilt, and [`OpenReport::rebuilt`] says why).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OpenError {
    #[error("the index cannot be built with these parameters")]
    Parameters(#[source] SearchError),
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

    /// The index file of a library opened with `options`: [`FeatureCache::file_for`] for the
    /// default options, else a file of its own per options (a user mapping does not overwrite
    /// the index of the automatic one).
    pub fn file_for_options(&self, library: &Path, options: &LoadOptions) -> PathBuf {
        let file = self.file_for(library);
        if *options == LoadOptions::default() {
            return file;
        }
        let key = fnv1a(
            serde_json::to_string(options)
                .unwrap_or_default()
                .as_bytes(),
        );
        file.with_extension(format!("{key:016x}.idx"))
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
    ) -> Result<CachedLibrary, OpenError> {
        self.open_with_progress(library, options, params, &|_, _| {})
    }

    /// [`FeatureCache::open`], calling `progress(parsed, to_parse)` after each file it parses.
    pub fn open_with_progress(
        &self,
        library: &Path,
        options: &LoadOptions,
        params: IndexParams,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<CachedLibrary, OpenError> {
        params.validate().map_err(OpenError::Parameters)?;
        Ok(open::open(self, library, options, params, progress))
    }
}
