//! The persistent feature index: per library, the curves of every clip and their search
//! features (SPEC §4–§6 at the working length), so a library reopens without parsing a file.
//!
//! One file per library in the user's cache directory (`XDG_CACHE_HOME/mocurve`, else
//! `~/.cache/mocurve`, or a folder given), never in the data folder. The file is Apache Arrow
//! IPC ([`columns`]: one row per motion, record batches of [`columns::BLOCK`] motions), so other
//! tools read it (`bench/peers/read_index.py`); its schema metadata holds the format tag
//! (`MOCURVEA-v0006`) and the header (library, load options, index parameters, curve names, the
//! first-pass table's quantisation, the files that failed), its footer metadata a checksum per
//! column block and one over every byte before the footer, and the curves at the working
//! length a checksum per motion. The first-pass table is stored, built when the index is
//! built. Entries are keyed by file path, size and modification time. A missing, corrupt,
//! truncated or older-version file (the postcard files of versions up to 5 included) is
//! reported and rebuilt; a changed or new clip is parsed again, a deleted one dropped. Writes
//! go to a unique temporary file renamed over the old one, so a reader (or a second instance
//! writing at the same time) sees either the old file or the new one, never a mix; a reader
//! of a saved index ([`IndexFile`]) keeps its open file, so a rename leaves it reading the old.

pub mod columns;
mod format;
pub mod layout;
mod open;
mod read;

pub use columns::{BLOCK, COLUMNS, Row};
pub use format::{Header, LEGACY_MAGIC, MAGIC, VERSION, format_tag};
pub use read::{IndexFile, IndexFileError};

use crate::curve::BoneAngleCurves;
use crate::library::{LoadFailure, LoadOptions};
use crate::search::{IndexParams, MotionFeatures, SearchError, SearchIndex};
use format::fnv1a;
use read::Stored;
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
    /// Features at the index's parameters (None until built; moved into the index by an open).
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
    #[error("index truncated: {found} bytes and no Arrow footer")]
    Truncated { found: u64 },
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

    fn read(&self, file: &Path, params: &IndexParams) -> Result<Stored, CacheError> {
        match std::fs::read(file) {
            Ok(bytes) => read::read_all(bytes, params),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(CacheError::Missing),
            Err(e) => Err(CacheError::Io(e.to_string())),
        }
    }

    /// Writes the index atomically: a unique temporary file, then a rename over `file`.
    fn write(
        &self,
        file: &Path,
        header: &Header,
        rows: &[Row<'_>],
        index: &SearchIndex,
    ) -> std::io::Result<()> {
        std::fs::create_dir_all(&self.dir)?;
        save_index(file, header, rows, index)
    }
}

/// Writes an index file atomically (a unique temporary file beside `file`, then a rename over
/// it): the rows (one per motion of `index`, in order), the header, the first-pass table.
pub fn save_index(
    file: &Path,
    header: &Header,
    rows: &[Row<'_>],
    index: &SearchIndex,
) -> std::io::Result<()> {
    let dir = file.parent().unwrap_or(Path::new("."));
    let unique = format!(
        "{}.{}.{:?}.tmp",
        file.file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default(),
        std::process::id(),
        std::thread::current().id()
    )
    .replace(['(', ')'], "");
    let tmp = dir.join(unique);
    let written = std::fs::File::create(&tmp)
        .and_then(|out| columns::write(&out, header, rows, index).map_err(std::io::Error::other));
    written
        .and_then(|()| std::fs::rename(&tmp, file))
        .inspect_err(|_| {
            let _ = std::fs::remove_file(&tmp);
        })
}

impl FeatureCache {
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
