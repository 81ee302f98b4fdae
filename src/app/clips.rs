//! The explorer's clips: what the library panel lists (name, label, frames, frame time) for
//! every clip, and the parsed clips (skeleton and frames, for the 3D view) made on first use.
//! A library opened through the feature index ([`crate::library::cache`]) lists its clips and searches
//! their curves without parsing a file; a clip is parsed when it is first shown.

use crate::library::{Clip, LoadOptions, load_clip};
use crate::motion::LoadError;
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

/// What the explorer shows of a clip before parsing it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipInfo {
    /// The file (None for the embedded demo, whose clips are always parsed).
    pub path: Option<PathBuf>,
    pub name: String,
    pub label: Option<String>,
    pub frames: usize,
    pub frame_time_secs: f64,
}

impl ClipInfo {
    fn of(clip: &Clip, path: Option<PathBuf>) -> Self {
        Self {
            path,
            name: clip.file_name(),
            label: clip.label.clone(),
            frames: clip.motion.frame_count(),
            frame_time_secs: clip.motion.frame_time_secs,
        }
    }

    pub fn fps(&self) -> f64 {
        if self.frame_time_secs > 0.0 {
            1.0 / self.frame_time_secs
        } else {
            0.0
        }
    }

    pub fn duration_secs(&self) -> f64 {
        self.frames as f64 * self.frame_time_secs
    }
}

/// The clips of a library: each listed, each parsed at most once.
#[derive(Debug, Default)]
pub struct Clips {
    infos: Vec<ClipInfo>,
    parsed: Vec<OnceLock<Result<Arc<Clip>, LoadError>>>,
    options: LoadOptions,
}

impl Clips {
    /// Clips already parsed.
    pub fn parsed(clips: Vec<Clip>) -> Self {
        let infos = clips.iter().map(|c| ClipInfo::of(c, None)).collect();
        let parsed = clips
            .into_iter()
            .map(|c| OnceLock::from(Ok(Arc::new(c))))
            .collect();
        Self {
            infos,
            parsed,
            options: LoadOptions::default(),
        }
    }

    /// Clips to parse from their files when first asked for.
    pub fn lazy(infos: Vec<ClipInfo>, options: LoadOptions) -> Self {
        let parsed = infos.iter().map(|_| OnceLock::new()).collect();
        Self {
            infos,
            parsed,
            options,
        }
    }

    /// Names the clips anew, in order (a library of several folders names each by its folder).
    pub fn rename(&mut self, names: Vec<String>) {
        for (info, name) in self.infos.iter_mut().zip(names) {
            info.name = name;
        }
    }

    pub fn len(&self) -> usize {
        self.infos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.infos.is_empty()
    }

    pub fn info(&self, i: usize) -> Option<&ClipInfo> {
        self.infos.get(i)
    }

    pub fn infos(&self) -> &[ClipInfo] {
        &self.infos
    }

    /// Clip `i`, parsed now if it was not yet. None when there is no such clip; the error when
    /// its file no longer parses (it changed since the index was made).
    pub fn get(&self, i: usize) -> Option<Result<Arc<Clip>, LoadError>> {
        let (info, slot) = (self.infos.get(i)?, self.parsed.get(i)?);
        let parsed = slot.get_or_init(|| {
            let path = info.path.clone().unwrap_or_default();
            load_clip(&path, &self.options).map(|mut clip| {
                clip.label.clone_from(&info.label);
                Arc::new(clip)
            })
        });
        Some(parsed.clone())
    }

    /// Clip `i` when it parses.
    pub fn clip(&self, i: usize) -> Option<Arc<Clip>> {
        self.get(i).and_then(Result::ok)
    }

    /// How many clips have been parsed.
    pub fn parsed_count(&self) -> usize {
        self.parsed.iter().filter(|p| p.get().is_some()).count()
    }
}
