//! Several folders (or files) as one library: each is loaded as it would be alone (its own
//! feature index, its own `labels.csv` files) and the clips follow one another, folder after
//! folder; [`clip_names`] names each clip by its folder so that names stay distinct.

use super::cache::{CachedLibrary, FeatureCache, OpenError, OpenReport};
use super::{Library, LoadOptions, LoadProgress};
use crate::search::{IndexParams, SearchIndex};
use std::path::{Path, PathBuf};

/// Loads every root in turn (each in parallel), calling `progress` after each file with the
/// counts of the root being loaded.
pub fn load_all(
    roots: &[PathBuf],
    options: &LoadOptions,
    progress: &(dyn Fn(&LoadProgress) + Sync),
) -> Library {
    let mut all = Library::default();
    for root in roots {
        let library = Library::load(root, options, progress);
        all.clips.extend(library.clips);
        all.failures.extend(library.failures);
    }
    all
}

impl FeatureCache {
    /// Opens every root through its own index ([`FeatureCache::open_with_progress`]) and joins
    /// them: entries and labels root after root, one search index of all, the reports added.
    pub fn open_all(
        &self,
        roots: &[PathBuf],
        options: &LoadOptions,
        params: IndexParams,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<CachedLibrary, OpenError> {
        let mut parts = Vec::with_capacity(roots.len());
        for root in roots {
            parts.push(self.open_with_progress(root, options, params, progress)?);
        }
        Ok(join(parts, params))
    }
}

/// The libraries one after the other.
fn join(parts: Vec<CachedLibrary>, params: IndexParams) -> CachedLibrary {
    let mut entries = Vec::new();
    let mut labels = Vec::new();
    let mut failures = Vec::new();
    let mut motions = Vec::new();
    let mut curve_names = Vec::new();
    let mut report = OpenReport {
        rebuilt: None,
        reused: 0,
        parsed: 0,
        dropped: 0,
        features_built: 0,
        written: false,
    };
    for part in parts {
        if curve_names.is_empty() {
            curve_names = part.index.curve_names;
        }
        motions.extend(part.index.motions);
        entries.extend(part.entries);
        labels.extend(part.labels);
        failures.extend(part.failures);
        let r = part.report;
        report.rebuilt = report.rebuilt.or(r.rebuilt);
        report.reused += r.reused;
        report.parsed += r.parsed;
        report.dropped += r.dropped;
        report.features_built += r.features_built;
        report.written |= r.written;
    }
    CachedLibrary {
        entries,
        labels,
        failures,
        index: SearchIndex::from_motions(params, curve_names, motions),
        report,
    }
}

/// What a root is called in its clips' names: its last component, or its whole path when two
/// roots end alike.
fn root_labels(roots: &[PathBuf]) -> Vec<String> {
    let last = |r: &PathBuf| {
        r.file_name()
            .map_or_else(|| r.display().to_string(), |n| n.to_string_lossy().into())
    };
    roots
        .iter()
        .map(|r| {
            let label = last(r);
            if roots.iter().filter(|o| last(o) == label).count() > 1 {
                r.display().to_string()
            } else {
                label
            }
        })
        .collect()
}

/// The name of each file of a library of several roots: `folder/file.bvh` (with the file's
/// path below its root), the root being the deepest one that holds it; a root that is a file
/// is named by its file name.
pub fn clip_names<'a>(roots: &[PathBuf], files: impl IntoIterator<Item = &'a Path>) -> Vec<String> {
    let labels = root_labels(roots);
    files
        .into_iter()
        .map(|file| {
            let root = roots
                .iter()
                .enumerate()
                .filter(|(_, r)| file.starts_with(r))
                .max_by_key(|(_, r)| r.components().count());
            let file_name = || {
                file.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            };
            match root {
                Some((i, r)) if file != r.as_path() => {
                    let below = file.strip_prefix(r).unwrap_or(file);
                    let label = labels.get(i).cloned().unwrap_or_default();
                    format!("{label}/{}", below.display())
                }
                _ => file_name(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_carry_their_folder_and_stay_distinct() {
        let roots = vec![PathBuf::from("/data/a"), PathBuf::from("/data/b")];
        let files = [
            PathBuf::from("/data/a/walk.bvh"),
            PathBuf::from("/data/b/walk.bvh"),
            PathBuf::from("/data/b/sub/run.bvh"),
        ];
        let names = clip_names(&roots, files.iter().map(PathBuf::as_path));
        assert_eq!(names, ["a/walk.bvh", "b/walk.bvh", "b/sub/run.bvh"]);
        let same_ends = vec![PathBuf::from("/x/mocap"), PathBuf::from("/y/mocap")];
        let files = [
            PathBuf::from("/x/mocap/a.bvh"),
            PathBuf::from("/y/mocap/a.bvh"),
        ];
        let names = clip_names(&same_ends, files.iter().map(PathBuf::as_path));
        assert_eq!(names, ["/x/mocap/a.bvh", "/y/mocap/a.bvh"]);
    }
}
