//! Several folders in one library: `--open A --open B`, File › Add folder…. Each folder is
//! opened as it would be alone (its own feature index in the cache folder, its own
//! `labels.csv`), the clips follow one another and are named by their folder
//! (`bandai1/walk.bvh`), so the library panel shows where each comes from. Nothing is ever
//! written into the folders themselves.

use super::Explorer;
use super::jobs::{Opened, Source};
use crate::library::LoadOptions;
use crate::library::cache::FeatureCache;
use crate::library::multi::{clip_names, load_all};
use crate::search::IndexParams;
use std::path::PathBuf;

/// "A + B + C".
pub fn describe(roots: &[PathBuf]) -> String {
    roots
        .iter()
        .map(|r| r.display().to_string())
        .collect::<Vec<_>>()
        .join(" + ")
}

/// What the window opens for the paths given on the command line: one path alone, several as
/// one library, none the last library (else the demo).
pub fn start_sources(paths: Vec<PathBuf>, settings: &super::Settings) -> Source {
    match paths.len() {
        0 | 1 => super::start_source(paths.into_iter().next(), settings),
        _ => Source::Folders(paths),
    }
}

/// The library `source` becomes with `path` added (a path already in it is not added twice).
pub fn with_folder(source: Option<&Source>, path: PathBuf) -> Source {
    let mut roots = match source {
        None | Some(Source::Demo) => return Source::Path(path),
        Some(Source::Path(p)) => vec![p.clone()],
        Some(Source::Folders(roots)) => roots.clone(),
    };
    if !roots.contains(&path) {
        roots.push(path);
    }
    if roots.len() == 1 {
        Source::Path(roots.remove(0))
    } else {
        Source::Folders(roots)
    }
}

/// Loads several roots as one library (on the load thread), through their feature indexes
/// when there is a cache.
pub fn load(
    roots: &[PathBuf],
    options: LoadOptions,
    cache: Option<FeatureCache>,
    params: IndexParams,
    report: &(dyn Fn(usize, usize) + Sync),
) -> Opened {
    // Without a cache, or with parameters the index cannot take, every file is parsed.
    if let Some(cache) = cache
        && let Ok(library) = cache.open_all(roots, &options, params, report)
    {
        let names = clip_names(roots, library.entries.iter().map(|e| e.path.as_path()));
        let mut opened = Opened::cached(library, options);
        opened.clips.rename(names);
        return opened;
    }
    let progress = |p: &crate::library::LoadProgress| report(p.done, p.total);
    let library = load_all(roots, &options, &progress);
    let names = clip_names(
        roots,
        library.clips.iter().map(|c| c.motion.source.as_path()),
    );
    let mut opened = Opened::parsed(library);
    opened.clips.rename(names);
    opened
}

impl Explorer {
    /// Adds the clips of `path` to the open library (it reopens with every folder, each
    /// through its feature index).
    pub fn add_folder(&mut self, path: PathBuf) {
        let current = self
            .pending_open
            .as_ref()
            .or(self.load_job.as_ref().map(|j| &j.source))
            .or(self.library.as_ref().map(|l| &l.source));
        let source = with_folder(current, path);
        let current = current.cloned();
        self.rig.library_grows(current.as_ref(), &source);
        self.open(source);
    }
}
