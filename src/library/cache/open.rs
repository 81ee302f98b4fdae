//! Opening a library through its index, step by step: read the stored index and check that it
//! belongs to this library and these options; plan each file (reuse, a known failure, or parse);
//! parse what must be parsed, in parallel; build the missing features; store the result when
//! anything changed; read the labels.

use super::format::{Failed, Header};
use super::read::Stored;
use super::{CacheError, CachedLibrary, Entry, FeatureCache, OpenReport, Row};
use crate::library::{LoadFailure, LoadOptions, label_of, load_clips, motion_files, read_labels};
use crate::motion::{LoadError, split_clip_path};
use crate::search::index::FirstPass;
use crate::search::{IndexParams, MotionFeatures, SearchIndex};
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::UNIX_EPOCH;

/// A stored first-pass table and the paths of its motions, in its order.
type StoredTable = (Vec<PathBuf>, FirstPass);

/// What to do with one file (its entries: one per clip, several for a file of several
/// animations).
enum Plan {
    Reuse(Vec<Entry>),
    KnownFailure(Failed),
    Parse(PathBuf, u64, u64),
}

/// What became of one file.
enum Outcome {
    Loaded(Vec<Entry>),
    Failed(Failed),
}

/// The files of an open, planned against the stored index.
struct Plans {
    plans: Vec<Plan>,
    to_parse: usize,
    dropped: usize,
}

/// The outcome of carrying the plans out.
struct Loaded {
    entries: Vec<Entry>,
    failures: Vec<LoadFailure>,
    failed: Vec<Failed>,
}

pub(super) fn open(
    cache: &FeatureCache,
    library: &Path,
    options: &LoadOptions,
    params: IndexParams,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> CachedLibrary {
    let file = cache.file_for_options(library, options);
    let absolute = std::fs::canonicalize(library).unwrap_or_else(|_| library.to_path_buf());
    let (mut rebuilt, old) = match stored(cache, &file, &absolute, options, &params) {
        Ok(p) => (None, Some(p)),
        Err(e) => (Some(e), None),
    };
    let files = match motion_files(library) {
        Ok(files) => files,
        Err(error) => return unreadable(library, error, params, rebuilt),
    };
    let same_params = old.as_ref().is_some_and(|p| p.header.params == params);
    let (plans, table) = plan(&files, old);
    let (to_parse, dropped) = (plans.to_parse, plans.dropped);
    let mut loaded = carry_out(plans.plans, options, to_parse, progress);
    let features_built = build_features(&mut loaded.entries, &params, same_params);
    let changed = rebuilt.is_some() || to_parse > 0 || features_built > 0 || dropped > 0;
    // The stored first-pass table serves only the very motions it was built from, in order.
    let table = table
        .filter(|(paths, _)| !changed && paths.iter().eq(loaded.entries.iter().map(|e| &e.path)))
        .map(|(_, t)| t);
    let index = index_of(&mut loaded.entries, params, table);
    let mut written = false;
    let entries = loaded.entries;
    if changed {
        let header = Header {
            library: absolute,
            options: options.clone(),
            params,
            curve_names: index.curve_names.clone(),
            origin: 0.0,
            step: 0.0,
            failed: loaded.failed,
        };
        let rows: Vec<Row<'_>> = entries.iter().map(row_of).collect();
        match cache.write(&file, &header, &rows, &index) {
            Ok(()) => written = true,
            Err(e) => {
                rebuilt.get_or_insert(CacheError::Io(format!("{}: {e}", file.display())));
            }
        }
    }
    let paths: Vec<PathBuf> = entries.iter().map(|e| e.path.clone()).collect();
    let labels = labels_of_paths(&paths);
    CachedLibrary {
        entries,
        labels,
        failures: loaded.failures,
        index,
        report: OpenReport {
            rebuilt,
            reused: files.len() - to_parse,
            parsed: to_parse,
            dropped,
            features_built,
            written,
        },
    }
}

/// An entry as a row of the index file.
fn row_of(e: &Entry) -> Row<'_> {
    Row {
        path: &e.path,
        size: e.size,
        modified_ns: e.modified_ns,
        frames: e.frames,
        frame_time_secs: e.frame_time_secs,
        label: None,
        native: Some(&e.curves),
    }
}

/// The stored index, if it is of this library (by absolute path) and these load options.
fn stored(
    cache: &FeatureCache,
    file: &Path,
    absolute: &Path,
    options: &LoadOptions,
    params: &IndexParams,
) -> Result<Stored, CacheError> {
    cache.read(file, params).and_then(|p| {
        if p.header.library == absolute && p.header.options == *options {
            Ok(p)
        } else {
            Err(CacheError::Stale)
        }
    })
}

/// A library whose folder cannot be listed: no clip, one failure naming it.
fn unreadable(
    library: &Path,
    error: LoadError,
    params: IndexParams,
    rebuilt: Option<CacheError>,
) -> CachedLibrary {
    CachedLibrary {
        entries: Vec::new(),
        labels: Vec::new(),
        failures: vec![LoadFailure {
            file: library.to_path_buf(),
            error,
        }],
        index: SearchIndex::from_motions(params, Vec::new(), Vec::new()),
        report: OpenReport {
            rebuilt,
            reused: 0,
            parsed: 0,
            dropped: 0,
            features_built: 0,
            written: false,
        },
    }
}

/// Size and modification time (ns since the epoch) of a file.
fn stat(path: &Path) -> Option<(u64, u64)> {
    let meta = std::fs::metadata(path).ok()?;
    let modified = meta
        .modified()
        .ok()
        .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX));
    Some((meta.len(), modified))
}

/// Plans every file: an entry or failure of the stored index is kept while the file's size and
/// time are unchanged; everything else is parsed. Stored files no longer listed are dropped.
/// Also returns the stored first-pass table with the paths of the motions it was built from.
fn plan(files: &[PathBuf], old: Option<Stored>) -> (Plans, Option<StoredTable>) {
    let mut by_path: HashMap<PathBuf, Vec<Entry>> = HashMap::new();
    let mut failed_before: HashMap<PathBuf, (u64, u64, LoadError)> = HashMap::new();
    let mut table = None;
    if let Some(p) = old {
        table = Some((p.entries.iter().map(|e| e.path.clone()).collect(), p.table));
        for e in p.entries {
            by_path
                .entry(split_clip_path(&e.path).0)
                .or_default()
                .push(e);
        }
        for (path, size, modified, error) in p.header.failed {
            failed_before.insert(path, (size, modified, error));
        }
    }
    let mut plans = Vec::with_capacity(files.len());
    for path in files {
        let (size, modified) = stat(path).unwrap_or((0, 0));
        plans.push(match (by_path.remove(path), failed_before.remove(path)) {
            (Some(e), _)
                if e.iter()
                    .all(|e| e.size == size && e.modified_ns == modified) =>
            {
                Plan::Reuse(e)
            }
            (None, Some((s, m, error))) if s == size && m == modified => {
                Plan::KnownFailure((path.clone(), size, modified, error))
            }
            _ => Plan::Parse(path.clone(), size, modified),
        });
    }
    let to_parse = plans
        .iter()
        .filter(|p| matches!(p, Plan::Parse(..)))
        .count();
    let plans = Plans {
        plans,
        to_parse,
        dropped: by_path.len() + failed_before.len(),
    };
    (plans, table)
}

/// Carries the plans out on all cores, parsing files (progress after each) and keeping order.
fn carry_out(
    plans: Vec<Plan>,
    options: &LoadOptions,
    to_parse: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Loaded {
    let done = AtomicUsize::new(0);
    let results: Vec<Outcome> = plans
        .into_par_iter()
        .map(|plan| match plan {
            Plan::Reuse(e) => Outcome::Loaded(e),
            Plan::KnownFailure(failed) => Outcome::Failed(failed),
            Plan::Parse(path, size, modified) => {
                let clips = load_clips(&path, options);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, to_parse);
                match clips {
                    Ok(clips) => Outcome::Loaded(
                        clips
                            .into_iter()
                            .map(|clip| Entry {
                                path: clip.motion.source.clone(),
                                size,
                                modified_ns: modified,
                                frames: clip.motion.frame_count(),
                                frame_time_secs: clip.motion.frame_time_secs,
                                curves: clip.curves,
                                features: None,
                            })
                            .collect(),
                    ),
                    Err(e) => Outcome::Failed((path, size, modified, e)),
                }
            }
        })
        .collect();
    let mut loaded = Loaded {
        entries: Vec::new(),
        failures: Vec::new(),
        failed: Vec::new(),
    };
    for r in results {
        match r {
            Outcome::Loaded(e) => loaded.entries.extend(e),
            Outcome::Failed((path, size, modified, error)) => {
                loaded.failures.push(LoadFailure {
                    file: path.clone(),
                    error: error.clone(),
                });
                loaded.failed.push((path, size, modified, error));
            }
        }
    }
    loaded
}

/// Builds the features an entry lacks, or every entry's when the parameters changed; returns
/// how many were built.
fn build_features(entries: &mut [Entry], params: &IndexParams, same_params: bool) -> usize {
    let mut built = 0;
    for e in entries {
        if !same_params || e.features.is_none() {
            e.features = Some(MotionFeatures::new(&e.curves, params));
            built += 1;
        }
    }
    built
}

/// The search index of the entries: their features move into it (the entries keep only the
/// curves), with the stored first-pass table when there is one for them (its curves in steps
/// derived), else none yet (the write, which follows, builds it).
fn index_of(entries: &mut [Entry], params: IndexParams, table: Option<FirstPass>) -> SearchIndex {
    let curve_names = entries
        .first()
        .map(|e| e.curves.names().to_vec())
        .unwrap_or_default();
    let motions: Vec<MotionFeatures> = entries
        .iter_mut()
        .map(|e| e.features.take().unwrap_or_default())
        .collect();
    let table = table.map(|mut t| {
        t.derive_values(&motions);
        t
    });
    SearchIndex::from_parts(params, curve_names, motions.into(), table)
}

/// The label of each file, from the labels.csv beside it (read fresh at every open).
pub(super) fn labels_of_paths(paths: &[PathBuf]) -> Vec<Option<String>> {
    let mut label_maps: HashMap<PathBuf, HashMap<String, String>> = HashMap::new();
    paths
        .iter()
        .map(|path| {
            let folder = path.parent().unwrap_or(Path::new("")).to_path_buf();
            let map = label_maps
                .entry(folder.clone())
                .or_insert_with(|| read_labels(&folder));
            let name = path.file_name()?.to_string_lossy().to_string();
            label_of(map, &name)
        })
        .collect()
}
