//! The takes view's background work, on the thread `mocurve-find` in the searches' pool
//! ([`super::jobs::search_threads`] threads): the library's motions as takes at the working
//! frame rate (built once per library curves and rate, with their `segments.csv` labels, and
//! kept for the next find), then the exact subsequence search of the query over every window
//! ([`crate::search::subseq::find`]), cancellable, its progress counted as the scan's is.

use super::QuerySpec;
use super::jobs::{Job, Progress, Sink, search_pool, search_threads};
use crate::cli::find::{most_overlapped, working_frame};
use crate::curve::BoneAngleCurves;
use crate::library::takes::{Segment, Timing, at_rate, read_segments};
use crate::search::subseq::{self, FindOptions, FindResult, Occurrence, Take};
use crate::search::{CostMode, QueryKind};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// How the takes view searches; the defaults are `mocurve find`'s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FindSettings {
    /// How many places (k nearest), unless `range`.
    pub k: usize,
    /// Every place within `delta` instead of the k nearest.
    pub range: bool,
    /// Range threshold, degrees per frame and curve.
    pub delta: f64,
    /// Two places conflict when they overlap by more than this share of the query.
    pub exclusion: f64,
    /// Band r = floor(epsilon · n).
    pub epsilon: f64,
    pub cost: CostMode,
    /// The working frame rate every take and the query are resampled to.
    pub fps: f64,
}

impl Default for FindSettings {
    fn default() -> Self {
        Self {
            k: 1,
            range: false,
            delta: 10.0,
            exclusion: 0.5,
            epsilon: 0.2,
            cost: CostMode::Paper,
            fps: 30.0,
        }
    }
}

/// What a find knows of each motion of the library.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipRef {
    /// Seconds per frame of its file.
    pub frame_time: f64,
    /// Its file (its folder's segments.csv labels it).
    pub path: Option<PathBuf>,
    /// Its label (labels.csv), for a take without segments.
    pub label: Option<String>,
}

/// The library's motions as takes at one working rate.
pub struct TakeSet {
    /// The curves they were built from (a new set when the library or its curves change).
    pub curves: Arc<Vec<BoneAngleCurves>>,
    pub fps: f64,
    pub takes: Vec<Take>,
    pub timings: Vec<Timing>,
    /// Each take's labelled segments (empty without a `segments.csv` row).
    pub segments: Vec<Vec<Segment>>,
    /// Rows of `segments.csv` files that could not be read (file:line: why).
    pub segment_errors: Vec<String>,
}

impl TakeSet {
    /// Every motion of `curves` as a take at `fps`; `clips` gives each motion's frame time and
    /// file (for its segments). None when cancelled midway.
    fn build(
        curves: Arc<Vec<BoneAngleCurves>>,
        clips: &[ClipRef],
        fps: f64,
        cancel: &AtomicBool,
        progress: &Progress,
    ) -> Option<Self> {
        progress.total.store(curves.len(), Ordering::Relaxed);
        let (mut takes, mut timings) = (Vec::new(), Vec::new());
        for (i, c) in curves.iter().enumerate() {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            let frame_time = clips.get(i).map_or(1.0 / 30.0, |c| c.frame_time);
            let timing = Timing::new(c.len(), frame_time, fps);
            takes.push(Take::new(at_rate(c, &timing)).unwrap_or_default());
            timings.push(timing);
            progress.done.store(i + 1, Ordering::Relaxed);
        }
        let paths: Vec<&std::path::Path> = clips.iter().filter_map(|c| c.path.as_deref()).collect();
        let (by_path, segment_errors) = read_segments(paths);
        // A take without segments.csv rows but with a label (labels.csv) is one segment.
        let segments = clips
            .iter()
            .zip(&timings)
            .map(|(c, t)| {
                let rows = c.path.as_ref().and_then(|p| by_path.get(p).cloned());
                rows.or_else(|| {
                    let label = c.label.clone()?;
                    Some(vec![Segment {
                        start: 0,
                        end: t.frames,
                        label,
                    }])
                })
                .unwrap_or_default()
            })
            .collect();
        Some(Self {
            curves,
            fps,
            takes,
            timings,
            segments,
            segment_errors,
        })
    }

    /// Whether these takes are those of `curves` at `fps`.
    pub fn holds(&self, curves: &Arc<Vec<BoneAngleCurves>>, fps: f64) -> bool {
        Arc::ptr_eq(&self.curves, curves) && self.fps == fps
    }

    /// A take's length in seconds (its file's frames and frame time).
    pub fn seconds(&self, take: usize) -> f64 {
        self.timings
            .get(take)
            .map_or(0.0, |t| t.seconds(t.frames.saturating_sub(1)))
    }
}

/// One place found, in its take's own frames.
#[derive(Debug, Clone, PartialEq)]
pub struct TakeMatch {
    /// 1 for the nearest.
    pub rank: usize,
    /// The take: a motion of the library.
    pub take: usize,
    /// The window's first frame at the working rate.
    pub start: usize,
    /// File frames [start, end).
    pub frames: (usize, usize),
    /// Seconds from the take's start to those frames.
    pub seconds: (f64, f64),
    pub distance: f64,
    pub lower_bound: f64,
    /// The label of the segment (segments.csv) the place overlaps most.
    pub label: Option<String>,
}

/// A find's answer.
pub struct FindAnswer {
    pub query: QuerySpec,
    pub settings: FindSettings,
    /// The query's frames at the working rate.
    pub n: usize,
    pub matches: Vec<TakeMatch>,
    pub result: FindResult,
    /// The takes searched.
    pub takes: Arc<TakeSet>,
}

/// Everything a find needs, moved to its thread.
pub struct FindRequest {
    pub curves: Arc<Vec<BoneAngleCurves>>,
    /// Each motion's frame time and file.
    pub clips: Vec<ClipRef>,
    /// The takes of the last find, reused when they are of these curves at this rate.
    pub takes: Option<Arc<TakeSet>>,
    pub query: QuerySpec,
    pub settings: FindSettings,
}

/// What a find thread hands back: the takes (kept for the next find) and the answer.
pub struct FindDone {
    pub takes: Option<Arc<TakeSet>>,
    pub answer: Result<FindAnswer, String>,
}

/// A running find.
pub struct FindJob {
    pub progress: Arc<Progress>,
    /// Set once the takes are built and the search runs.
    pub searching: Arc<AtomicBool>,
    job: Job<FindDone>,
}

impl FindJob {
    pub fn start(
        request: FindRequest,
        wake: impl Fn() + Send + Sync + 'static,
    ) -> Result<Self, String> {
        let progress = Arc::new(Progress::default());
        let searching = Arc::new(AtomicBool::new(false));
        let wake: Arc<dyn Fn() + Send + Sync> = Arc::new(wake);
        let sink = Sink::new(Arc::clone(&progress), Arc::clone(&wake));
        let flag = Arc::clone(&searching);
        let job = Job::spawn(
            "mocurve-find",
            move |cancel| match search_pool() {
                Some(pool) => pool.install(|| run(request, cancel, &sink, &flag)),
                None => run(request, cancel, &sink, &flag),
            },
            move || wake(),
        )?;
        Ok(Self {
            progress,
            searching,
            job,
        })
    }

    pub fn poll(&mut self) -> Option<FindDone> {
        self.job.poll()
    }

    /// Stops the search early: its partial answer still arrives, marked inexact.
    pub fn cancel(&self) {
        self.job.cancel();
    }
}

fn run(request: FindRequest, cancel: &AtomicBool, sink: &Sink, searching: &AtomicBool) -> FindDone {
    let s = request.settings;
    if !(s.fps.is_finite() && s.fps > 0.0) {
        return FindDone {
            takes: request.takes,
            answer: Err(format!("fps {}: expected a positive frame rate", s.fps)),
        };
    }
    let takes = match request.takes {
        Some(t) if t.holds(&request.curves, s.fps) => t,
        _ => {
            let built = TakeSet::build(
                Arc::clone(&request.curves),
                &request.clips,
                s.fps,
                cancel,
                sink.counters(),
            );
            match built {
                Some(t) => Arc::new(t),
                None => {
                    return FindDone {
                        takes: None,
                        answer: Err("Find cancelled while the takes were built.".into()),
                    };
                }
            }
        }
    };
    searching.store(true, Ordering::Relaxed);
    let answer = search(
        &request.curves,
        &request.clips,
        &takes,
        request.query,
        s,
        cancel,
        sink,
    );
    FindDone {
        takes: Some(takes),
        answer,
    }
}

/// The query's curves at the working rate and its place among the takes.
fn query_curves(
    curves: &[BoneAngleCurves],
    clips: &[ClipRef],
    takes: &TakeSet,
    query: QuerySpec,
) -> Result<(Vec<Vec<f64>>, Occurrence), String> {
    let motion = curves
        .get(query.motion)
        .ok_or_else(|| "The query's motion is no longer in the library.".to_string())?;
    let (a, b) = (
        query.frames.0.min(motion.len()),
        query.frames.1.min(motion.len()),
    );
    if b < a + 2 {
        return Err(format!("The query range {a}..{b} has fewer than 2 frames."));
    }
    let frame_time = clips.get(query.motion).map_or(1.0 / 30.0, |c| c.frame_time);
    let timing = Timing::new(b - a, frame_time, takes.fps);
    if timing.working_frames < 2 {
        return Err(format!(
            "Frames {a}..{b} are under 2 frames at {} fps.",
            takes.fps
        ));
    }
    let occurrence = Occurrence {
        take: query.motion,
        start: takes
            .timings
            .get(query.motion)
            .map_or(0, |t| working_frame(t, a)),
    };
    Ok((at_rate(&motion.slice(a..b), &timing), occurrence))
}

fn search(
    curves: &[BoneAngleCurves],
    clips: &[ClipRef],
    takes: &Arc<TakeSet>,
    query: QuerySpec,
    s: FindSettings,
    cancel: &AtomicBool,
    sink: &Sink,
) -> Result<FindAnswer, String> {
    let (curves, occurrence) = query_curves(curves, clips, takes, query)?;
    let n = curves.first().map_or(0, Vec::len);
    if takes.takes.iter().all(|t| t.len() < n) {
        return Err(format!(
            "The query ({n} frames at {} fps) is longer than every take.",
            s.fps
        ));
    }
    let options = FindOptions {
        kind: if s.range {
            QueryKind::Range
        } else {
            QueryKind::Nearest(s.k)
        },
        delta: s.delta,
        epsilon: s.epsilon,
        cost: s.cost,
        exclusion: s.exclusion,
        occurrence: Some(occurrence),
        threads: search_threads(),
    };
    // The bar shows how many windows there are before the search's first report.
    let windows = takes.takes.iter().map(|t| t.windows(n)).sum();
    sink.counters().total.store(windows, Ordering::Relaxed);
    sink.counters().done.store(0, Ordering::Relaxed);
    let result =
        subseq::find(&curves, &takes.takes, &options, cancel, sink).map_err(|e| e.to_string())?;
    let matches = result
        .matches
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let timing = &takes.timings[m.take];
            let frames = timing.file_range(m.start, n);
            let label = takes
                .segments
                .get(m.take)
                .and_then(|s| most_overlapped(s, frames.0, frames.1))
                .map(|(label, _)| label);
            TakeMatch {
                rank: i + 1,
                take: m.take,
                start: m.start,
                frames,
                seconds: (timing.seconds(frames.0), timing.seconds(frames.1)),
                distance: m.distance,
                lower_bound: m.lower_bound,
                label,
            }
        })
        .collect();
    Ok(FindAnswer {
        query,
        settings: s,
        n,
        matches,
        result,
        takes: Arc::clone(takes),
    })
}
