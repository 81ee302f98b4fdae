//! `scale --save-index DIR`: the generated library written as an index file (`DIR/index.arrow`)
//! that `query --index` searches like a folder's, with its bytes per motion and per column.

use crate::library::LoadOptions;
use crate::library::cache::layout::{FileSource, Layout};
use crate::library::cache::{Header, Row, save_index};
use crate::search::SearchIndex;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What was saved, and what it costs per motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SavedIndex {
    pub file: PathBuf,
    pub bytes: u64,
    pub write_ms: f64,
    pub bytes_per_motion: f64,
    /// The curves' own bytes per motion (curves x length x 8) and the ratio to it.
    pub curve_bytes_per_motion: f64,
    pub ratio: f64,
    /// Data bytes per motion of each column (validity bitmaps, padding and metadata are the
    /// rest of `bytes_per_motion`).
    pub columns: Vec<(String, f64)>,
}

/// The name of the generated library's motion `i` in the index.
pub fn motion_name(i: usize) -> PathBuf {
    PathBuf::from(format!("variant-{i:06}"))
}

/// Writes `index` (the motions of a generated library) to `dir/index.arrow`.
pub fn save(index: &SearchIndex, dir: &Path) -> std::io::Result<SavedIndex> {
    let started = std::time::Instant::now();
    std::fs::create_dir_all(dir)?;
    let file = dir.join("index.arrow");
    let names: Vec<PathBuf> = (0..index.len()).map(motion_name).collect();
    let m = index.params.length;
    let rows: Vec<Row<'_>> = names
        .iter()
        .map(|path| Row {
            path,
            size: 0,
            modified_ns: 0,
            frames: m,
            frame_time_secs: 1.0 / 30.0,
            label: None,
            native: None,
        })
        .collect();
    let header = Header {
        library: PathBuf::new(),
        options: LoadOptions::default(),
        params: index.params,
        curve_names: index.curve_names.clone(),
        origin: 0.0,
        step: 0.0,
        failed: Vec::new(),
    };
    save_index(&file, &header, &rows, index)?;
    let write_ms = started.elapsed().as_secs_f64() * 1e3;
    let source = FileSource::open(&file)?;
    let layout = Layout::read(&source).map_err(std::io::Error::other)?;
    let bytes = std::fs::metadata(&file)?.len();
    let n = index.len().max(1) as f64;
    let curve_bytes = (index.curve_names.len() * m * 8) as f64;
    Ok(SavedIndex {
        file,
        bytes,
        write_ms,
        bytes_per_motion: bytes as f64 / n,
        curve_bytes_per_motion: curve_bytes,
        ratio: bytes as f64 / n / curve_bytes.max(1.0),
        columns: layout
            .column_bytes()
            .into_iter()
            .map(|(name, b)| (name.to_string(), b as f64 / n))
            .collect(),
    })
}
