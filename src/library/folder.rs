//! A folder of clips, loaded in parallel; the files that fail are listed, the rest load.

use super::clip::{Clip, LoadOptions, load_clips};
use super::labels::{label_of, read_labels};
use crate::motion::{LoadError, LoadErrorKind, parse_bvh_text};
use crate::motion::{is_motion_file, split_clip_path};
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// How far a load has come.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadProgress {
    pub done: usize,
    pub total: usize,
    pub path: PathBuf,
}

/// A motion file that did not load. The error may name another file (the `.asf` of an AMC).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadFailure {
    pub file: PathBuf,
    pub error: LoadError,
}

impl std::fmt::Display for LoadFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.error.path == self.file {
            write!(f, "{}", self.error)
        } else {
            write!(f, "{}: {}", self.file.display(), self.error)
        }
    }
}

/// The clips of a folder and the files that could not be read.
#[derive(Debug, Clone, Default)]
pub struct Library {
    pub clips: Vec<Clip>,
    pub failures: Vec<LoadFailure>,
}

/// The motion files under a path (a file is its own list), sorted, recursively: `.bvh`,
/// `.amc` (their `.asf` skeletons are found by each AMC), `.fbx`, `.glb` and `.gltf`; a clip
/// path `FILE#NAME` is its own list.
pub fn motion_files(path: &Path) -> Result<Vec<PathBuf>, LoadError> {
    if path.is_file() || split_clip_path(path).1.is_some() {
        return Ok(vec![path.to_path_buf()]);
    }
    let mut files = Vec::new();
    let mut pending = vec![path.to_path_buf()];
    while let Some(dir) = pending.pop() {
        let entries = std::fs::read_dir(&dir)
            .map_err(|e| LoadError::new(&dir, None, LoadErrorKind::Io(e.to_string())))?;
        for entry in entries.flatten() {
            let p = entry.path();
            let Ok(kind) = entry.file_type() else {
                continue;
            };
            if kind.is_dir() {
                pending.push(p);
            } else if is_motion_file(&p) {
                files.push(p);
            }
        }
    }
    files.sort();
    Ok(files)
}

/// Why a folder gave no motion file: the extensions mocurve reads, and what the folder holds
/// instead (the most common extensions first), e.g. `no motion files (.bvh, .amc, .fbx, .glb,
/// .gltf) in DIR; it holds 3 .obj, 1 .txt`.
pub fn no_motion_files(path: &Path) -> String {
    let mut counts: HashMap<String, usize> = HashMap::new();
    let mut pending = vec![path.to_path_buf()];
    let mut seen = 0usize;
    while let Some(dir) = pending.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            seen += 1;
            if seen > 100_000 {
                break;
            }
            let p = entry.path();
            if entry.file_type().is_ok_and(|k| k.is_dir()) {
                pending.push(p);
            } else {
                let ext = p.extension().map_or_else(
                    || "files without extension".to_string(),
                    |e| format!(".{}", e.to_string_lossy().to_lowercase()),
                );
                *counts.entry(ext).or_default() += 1;
            }
        }
    }
    let kinds: Vec<String> = crate::motion::MOTION_EXTENSIONS
        .iter()
        .map(|e| format!(".{e}"))
        .collect();
    let mut found: Vec<(String, usize)> = counts.into_iter().collect();
    found.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    let holds = if found.is_empty() {
        "it holds no files".to_string()
    } else {
        let parts: Vec<String> = found
            .iter()
            .take(6)
            .map(|(ext, n)| format!("{n} {ext}"))
            .collect();
        format!("it holds {}, none of them read", parts.join(", "))
    };
    format!(
        "no motion files ({}) in {}; {holds}",
        kinds.join(", "),
        path.display()
    )
}

impl Library {
    /// Loads motions from BVH texts held in memory (the embedded demo library), each named by
    /// the path it stands for; `labels` maps file names to labels.
    pub fn from_texts(
        sources: &[(PathBuf, &str)],
        labels: &HashMap<String, String>,
        options: &LoadOptions,
    ) -> Self {
        let results: Vec<(PathBuf, Result<Vec<Clip>, LoadError>)> = sources
            .par_iter()
            .map(|(path, text)| {
                let clip = parse_bvh_text(path, text)
                    .and_then(|motion| Clip::from_motion(motion, options))
                    .map(|mut clip| {
                        clip.label = label_of(labels, &clip.file_name());
                        clip
                    });
                (path.clone(), clip.map(|c| vec![c]))
            })
            .collect();
        Self::from_results(results)
    }

    /// Loads every motion file under `path` in parallel, calling `progress` after each file.
    pub fn load(
        path: &Path,
        options: &LoadOptions,
        progress: &(dyn Fn(&LoadProgress) + Sync),
    ) -> Self {
        let files = match motion_files(path) {
            Ok(files) => files,
            Err(error) => {
                return Self {
                    clips: Vec::new(),
                    failures: vec![LoadFailure {
                        file: path.to_path_buf(),
                        error,
                    }],
                };
            }
        };
        let mut labels: HashMap<PathBuf, HashMap<String, String>> = HashMap::new();
        for file in &files {
            let folder = file.parent().unwrap_or(Path::new("")).to_path_buf();
            labels
                .entry(folder.clone())
                .or_insert_with(|| read_labels(&folder));
        }
        let total = files.len();
        let done = AtomicUsize::new(0);
        let results: Vec<(PathBuf, Result<Vec<Clip>, LoadError>)> = files
            .par_iter()
            .map(|file| {
                let folder = file.parent().unwrap_or(Path::new(""));
                let result = load_clips(file, options).map(|clips| {
                    clips
                        .into_iter()
                        .map(|mut clip| {
                            clip.label = labels
                                .get(folder)
                                .and_then(|l| label_of(l, &clip.file_name()));
                            clip
                        })
                        .collect()
                });
                let finished = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(&LoadProgress {
                    done: finished,
                    total,
                    path: file.clone(),
                });
                (file.clone(), result)
            })
            .collect();
        Self::from_results(results)
    }

    fn from_results(results: Vec<(PathBuf, Result<Vec<Clip>, LoadError>)>) -> Self {
        let mut library = Self::default();
        for (file, result) in results {
            match result {
                Ok(clips) => library.clips.extend(clips),
                Err(error) => library.failures.push(LoadFailure { file, error }),
            }
        }
        library
    }
}
