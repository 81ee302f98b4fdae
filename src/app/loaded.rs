//! A library as the explorer holds it: its clips, the curves the search sees (with or without
//! the heading curves), the files that failed and the labels.

use super::clips::Clips;
use super::jobs::{Opened, Source};
use crate::curve::BoneAngleCurves;
use crate::library::LoadFailure;
use crate::library::cache::{CacheError, OpenReport};
use std::sync::Arc;

/// A loaded library.
pub struct Loaded {
    pub source: Source,
    pub clips: Arc<Clips>,
    /// Each clip's ten bone-angle curves.
    base_curves: Arc<Vec<BoneAngleCurves>>,
    /// The curves the search sees (shared with query threads): the base curves, or with the
    /// heading curves after them.
    pub curves: Arc<Vec<BoneAngleCurves>>,
    pub failures: Vec<LoadFailure>,
    /// The distinct labels, sorted.
    pub labels: Vec<String>,
    /// Whether `curves` hold the heading curves after the ten bone angles.
    pub heading: bool,
    /// How the feature index was used (None: opened without one).
    pub report: Option<OpenReport>,
}

impl Loaded {
    /// Lets go of a replaced library off the UI thread (see [`super::jobs::release`]).
    pub fn release(self) {
        super::jobs::release(self.clips);
        super::jobs::release(self.base_curves);
        super::jobs::release(self.curves);
    }

    /// The curves the search sees: the bone angles, with the heading curves if asked (these
    /// need every clip parsed). Fails, naming the file, when a clip no longer parses.
    pub fn set_heading(&mut self, heading: bool) -> Result<(), String> {
        if heading == self.heading {
            return Ok(());
        }
        if !heading {
            self.curves = Arc::clone(&self.base_curves);
            self.heading = false;
            return Ok(());
        }
        // On all cores: a library opened through the feature index parses its clips here.
        use rayon::prelude::*;
        let curves: Result<Vec<BoneAngleCurves>, String> = (0..self.clips.len())
            .into_par_iter()
            .map(|i| match self.clips.get(i) {
                Some(Ok(clip)) => Ok(clip.with_heading()),
                Some(Err(e)) => Err(format!("No heading curves: {e}")),
                None => Err("No heading curves: a clip is missing".into()),
            })
            .collect();
        self.curves = Arc::new(curves?);
        self.heading = true;
        Ok(())
    }

    pub fn new(source: Source, opened: Opened) -> Self {
        let mut labels: Vec<String> = opened
            .clips
            .infos()
            .iter()
            .filter_map(|c| c.label.clone())
            .collect();
        labels.sort();
        labels.dedup();
        let curves = Arc::new(opened.curves);
        Self {
            source,
            clips: Arc::new(opened.clips),
            base_curves: Arc::clone(&curves),
            curves,
            failures: opened.failures,
            labels,
            heading: false,
            report: opened.report,
        }
    }

    /// The status line after opening: how many motions, failures, and the index's use.
    pub fn summary(&self) -> String {
        if let Some(empty) = self.empty_message() {
            return empty;
        }
        let failed = if self.failures.is_empty() {
            String::new()
        } else {
            format!("; {} failed", files(self.failures.len()))
        };
        let index = match &self.report {
            Some(r) => format!(
                " (feature index: {} reused, {} parsed{})",
                r.reused,
                r.parsed,
                match &r.rebuilt {
                    None => String::new(),
                    Some(CacheError::Missing) => ", new index".into(),
                    Some(e) => format!(", rebuilt: {e}"),
                }
            ),
            None => String::new(),
        };
        format!(
            "Loaded {} motions from {}{failed}{index}",
            self.clips.len(),
            self.source.describe()
        )
    }

    /// What there is to say about a library without motions (None: it has some).
    pub fn empty_message(&self) -> Option<String> {
        if !self.clips.is_empty() {
            return None;
        }
        let place = self.source.describe();
        Some(if self.failures.is_empty() {
            format!(
                "Nothing to show: no motion files (.bvh, .amc, .fbx, .glb, .gltf) found in {place}."
            )
        } else {
            format!(
                "Nothing to show: {} in {place} failed to load (listed in the library panel).",
                files(self.failures.len())
            )
        })
    }
}

/// The curve whose values span the widest range (the most telling one to show first).
pub fn most_varying_curve(curves: &BoneAngleCurves) -> usize {
    (0..curves.curve_count())
        .map(|k| {
            let c = curves.curve(k);
            let (lo, hi) = c
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            (k, hi - lo)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(0, |(k, _)| k)
}

/// "1 file", "2 files".
pub fn files(n: usize) -> String {
    if n == 1 {
        "1 file".into()
    } else {
        format!("{n} files")
    }
}
