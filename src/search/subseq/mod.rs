//! Subsequence search: the query against every window of its length in every take (long
//! motions holding many actions), k nearest windows or every window within a range, with an
//! exclusion zone so that the answers are different places.
//!
//! A take is a motion's curves at the working frame rate; the query has n frames at that rate.
//! The distance of a window is the one whole motions have (SPEC §3): the sum over curves of
//! cDTW with band r = floor(epsilon · n) and the chosen cost. Two windows of one take
//! *conflict* when they overlap by more than `exclusion · n` frames; the answer is chosen
//! greedily, as matrix-profile and UCR-style motif searches do: windows by increasing distance
//! (ties by take, then start), each kept unless it conflicts with one kept before. A window
//! overlapping the query's own occurrence (when the query is a range of a take) by more than
//! n/2 is never reported.
//!
//! [`brute`] computes every window's distance (the reference). [`find`] returns the same
//! answer faster with the lower bounds of SPEC §4 adapted to sliding windows (see
//! [`pruned`]): a window is skipped, or its cDTW abandoned, only when its distance is sure to
//! exceed a threshold that the k-th answer cannot exceed (see [`Threshold`]).

mod paa;
mod pruned;

use super::params::{CostMode, SearchError, band_radius};
use super::scan::{QueryKind, ScanSink};
use crate::curve::Envelope;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

pub use pruned::{find, find_all};

/// One take: its curves (the same curves in the same order for every take and the query), all
/// of one length, at the working frame rate.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Take {
    /// Not to be changed once the take has been searched: its envelopes are kept (build a new
    /// take instead).
    pub curves: Vec<Vec<f64>>,
    envelopes: EnvelopeCache,
}

/// What searches derive from a take's curves and keep: the envelopes for the last band radius
/// a search asked for (a pass over every frame of every curve, the same for every query of one
/// length), and the sums of every run of [`PAA`] frames.
#[derive(Default)]
struct EnvelopeCache(
    Mutex<Option<(usize, Arc<TakeEnvelopes>)>>,
    std::sync::OnceLock<Arc<Vec<Vec<f64>>>>,
);

impl Clone for EnvelopeCache {
    fn clone(&self) -> Self {
        Self(
            Mutex::new(self.0.lock().ok().and_then(|c| c.clone())),
            self.1.clone(),
        )
    }
}

/// Frames per block of the piecewise-aggregate bound ([`pruned`]'s first LB_Keogh).
pub(crate) const PAA: usize = 8;

/// A cache of what the curves determine: takes are equal when their curves are.
impl PartialEq for EnvelopeCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for EnvelopeCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("EnvelopeCache")
    }
}

impl Take {
    /// A take from its curves; None when they are not all of one length.
    pub fn new(curves: Vec<Vec<f64>>) -> Option<Self> {
        let len = curves.first().map_or(0, Vec::len);
        curves.iter().all(|c| c.len() == len).then(|| Self {
            curves,
            envelopes: EnvelopeCache::default(),
        })
    }

    /// Per curve, the sum of frames i..i + PAA for every i (kept once computed).
    fn block_sums(&self) -> Arc<Vec<Vec<f64>>> {
        let sums = self.envelopes.1.get_or_init(|| {
            Arc::new(
                self.curves
                    .par_iter()
                    .map(|c| c.windows(PAA).map(|w| w.iter().sum()).collect())
                    .collect(),
            )
        });
        Arc::clone(sums)
    }

    /// The envelope of every curve for radius `r` (SPEC §4), kept for the next search of the
    /// same radius.
    fn envelopes(&self, r: usize) -> Arc<TakeEnvelopes> {
        let mut cache = self.envelopes.0.lock().ok();
        if let Some(Some((radius, envelopes))) = cache.as_deref()
            && *radius == r
        {
            return Arc::clone(envelopes);
        }
        let envelopes = Arc::new(take_envelopes(self, r));
        if let Some(slot) = cache.as_deref_mut() {
            *slot = Some((r, Arc::clone(&envelopes)));
        }
        envelopes
    }

    /// Frames at the working rate.
    pub fn len(&self) -> usize {
        self.curves.first().map_or(0, Vec::len)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Windows of `n` frames in this take.
    pub fn windows(&self, n: usize) -> usize {
        (self.len() + 1).saturating_sub(n)
    }
}

/// Where the query itself lies, when it is a range of a take of the library.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Occurrence {
    pub take: usize,
    /// First frame at the working rate.
    pub start: usize,
}

/// How to search.
#[derive(Debug, Clone, PartialEq)]
pub struct FindOptions {
    pub kind: QueryKind,
    /// Range queries: degrees per frame and curve (threshold delta · n · curves).
    pub delta: f64,
    /// Band: r = floor(epsilon · n).
    pub epsilon: f64,
    pub cost: CostMode,
    /// Two windows conflict when they overlap by more than this share of n; 1 keeps every
    /// window (no exclusion zone).
    pub exclusion: f64,
    /// The query's own place, never reported.
    pub occurrence: Option<Occurrence>,
    /// Worker threads; 0 means one per core.
    pub threads: usize,
}

impl Default for FindOptions {
    fn default() -> Self {
        Self {
            kind: QueryKind::Nearest(1),
            delta: 10.0,
            epsilon: 0.2,
            cost: CostMode::Paper,
            exclusion: 0.5,
            occurrence: None,
            threads: 0,
        }
    }
}

/// One window found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowMatch {
    pub take: usize,
    /// First frame of the window at the working rate.
    pub start: usize,
    pub distance: f64,
    /// The largest lower bound computed for it before its cDTW (0 for brute force).
    pub lower_bound: f64,
}

/// What the search did.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FindStats {
    pub takes: usize,
    pub windows: usize,
    /// Windows left out: they overlap the query's own occurrence.
    pub excluded: usize,
    /// Windows ruled out by a lower bound before any cDTW.
    pub pruned_by_bound: usize,
    /// Windows whose cDTW was abandoned early.
    pub abandoned: usize,
    /// Windows whose cDTW ran to the end.
    pub full_dtw: usize,
    pub elapsed_ms: f64,
}

/// The answer: matches by increasing distance, and how it was found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FindResult {
    pub matches: Vec<WindowMatch>,
    pub stats: FindStats,
    pub exact: bool,
}

/// A query checked against the takes, with what every strategy needs.
struct Prepared<'a> {
    query: &'a [Vec<f64>],
    takes: &'a [Take],
    n: usize,
    band: usize,
    /// Windows of take t conflict when their starts differ by less than this.
    spacing: usize,
    /// The range threshold (range queries) or infinity.
    range: f64,
    /// Answers wanted (k), or all within the range.
    wanted: Option<usize>,
    options: &'a FindOptions,
}

impl<'a> Prepared<'a> {
    fn new(
        query: &'a [Vec<f64>],
        takes: &'a [Take],
        options: &'a FindOptions,
    ) -> Result<Self, SearchError> {
        let n = query.first().map_or(0, Vec::len);
        if n < 2 || query.iter().any(|c| c.len() != n) {
            return Err(SearchError::Parameter(format!(
                "the query needs at least 2 frames in every curve (has {n})"
            )));
        }
        if !(options.epsilon.is_finite() && (0.0..=1.0).contains(&options.epsilon)) {
            return Err(SearchError::Parameter(format!(
                "epsilon {} must lie in [0, 1]",
                options.epsilon
            )));
        }
        if !(options.exclusion.is_finite() && (0.0..=1.0).contains(&options.exclusion)) {
            return Err(SearchError::Parameter(format!(
                "exclusion {} must lie in [0, 1]",
                options.exclusion
            )));
        }
        if let Some(t) = takes.iter().find(|t| t.curves.len() != query.len()) {
            return Err(SearchError::CurveMismatch {
                query: format!("{} curves", query.len()),
                library: format!("{} curves", t.curves.len()),
            });
        }
        let wanted = match options.kind {
            QueryKind::Nearest(0) => {
                return Err(SearchError::Parameter("k must be at least 1".into()));
            }
            QueryKind::Nearest(k) => Some(k),
            QueryKind::Range => None,
        };
        let range = match options.kind {
            QueryKind::Range if options.delta.is_finite() && options.delta >= 0.0 => {
                options.delta * n as f64 * query.len() as f64
            }
            QueryKind::Range => {
                return Err(SearchError::Parameter(format!(
                    "delta {} must be a non-negative number",
                    options.delta
                )));
            }
            QueryKind::Nearest(_) => f64::INFINITY,
        };
        let spacing = ((1.0 - options.exclusion) * n as f64).ceil() as usize;
        Ok(Self {
            query,
            takes,
            n,
            band: band_radius(options.epsilon, n),
            spacing,
            range,
            wanted,
            options,
        })
    }

    /// Whether two windows of one take conflict (overlap by more than `exclusion · n`).
    fn conflict(&self, a: usize, b: usize) -> bool {
        a.abs_diff(b) < self.spacing
    }

    /// Whether a window overlaps the query's own occurrence by more than n/2.
    fn is_occurrence(&self, take: usize, start: usize) -> bool {
        self.options
            .occurrence
            .is_some_and(|o| o.take == take && 2 * o.start.abs_diff(start) < self.n)
    }

    /// The windows to visit.
    fn window_count(&self) -> usize {
        self.takes.iter().map(|t| t.windows(self.n)).sum()
    }

    /// The greedy choice among `found` (every window whose distance may be an answer).
    fn select(&self, mut found: Vec<WindowMatch>) -> Vec<WindowMatch> {
        found.retain(|m| m.distance <= self.range);
        found.sort_by(|a, b| {
            a.distance
                .total_cmp(&b.distance)
                .then(a.take.cmp(&b.take))
                .then(a.start.cmp(&b.start))
        });
        let mut kept: Vec<WindowMatch> = Vec::new();
        for m in found {
            if self.wanted.is_some_and(|k| kept.len() >= k) {
                break;
            }
            if !kept
                .iter()
                .any(|k| k.take == m.take && self.conflict(k.start, m.start))
            {
                kept.push(m);
            }
        }
        kept
    }
}

/// The threshold a window must beat to matter, shared by the workers: the range for range
/// queries; for k nearest, the M-th distance of a set of mutually non-conflicting windows found
/// so far, M = 2k - 1 with an exclusion zone (k without). It never falls below the final k-th
/// answer: a window conflicts with at most two mutually non-conflicting windows (their starts
/// are at least the spacing apart, its conflict zone is shorter than twice the spacing), so
/// the first k - 1 answers rule out at most 2(k - 1) of those M, and the k-th answer is at most
/// the distance of one that is left. A window whose distance exceeds it is never an answer.
struct Threshold {
    bits: AtomicU64,
    found: Mutex<Vec<WindowMatch>>,
    needed: Option<usize>,
}

impl Threshold {
    fn new(prepared: &Prepared<'_>) -> Self {
        let needed = prepared
            .wanted
            .map(|k| if prepared.spacing > 0 { 2 * k - 1 } else { k });
        Self {
            bits: AtomicU64::new(prepared.range.to_bits()),
            found: Mutex::new(Vec::new()),
            needed,
        }
    }

    fn get(&self) -> f64 {
        f64::from_bits(self.bits.load(Ordering::Relaxed))
    }

    /// Records a window's exact distance; lowers the threshold when it can.
    fn record(&self, prepared: &Prepared<'_>, found: WindowMatch) {
        if found.distance > self.get() {
            return;
        }
        let Ok(mut all) = self.found.lock() else {
            return;
        };
        all.push(found);
        let Some(needed) = self.needed else {
            return;
        };
        let chosen = prepared.select_first(&all, needed);
        if let Some(m) = chosen.get(needed - 1) {
            let lowered = m.distance.min(self.get());
            self.bits.store(lowered.to_bits(), Ordering::Relaxed);
            all.retain(|w| w.distance <= lowered);
        }
    }

    /// Every window recorded whose distance is within the threshold.
    fn into_found(self) -> Vec<WindowMatch> {
        let limit = self.get();
        let mut all = self.found.into_inner().unwrap_or_default();
        all.retain(|w| w.distance <= limit);
        all
    }
}

impl Prepared<'_> {
    /// The first `count` windows of the greedy choice among `found`, whatever the range.
    fn select_first(&self, found: &[WindowMatch], count: usize) -> Vec<WindowMatch> {
        let first = Prepared {
            wanted: Some(count),
            range: f64::INFINITY,
            ..*self
        };
        first.select(found.to_vec())
    }
}

/// Brute force: the cDTW of every window (SPEC §3), then the greedy choice. The reference the
/// pruned search is tested against.
pub fn brute(
    query: &[Vec<f64>],
    takes: &[Take],
    options: &FindOptions,
    cancel: &AtomicBool,
) -> Result<FindResult, SearchError> {
    let started = Instant::now();
    let prepared = Prepared::new(query, takes, options)?;
    let mut found = Vec::new();
    let mut excluded = 0;
    for (t, take) in takes.iter().enumerate() {
        for start in 0..take.windows(prepared.n) {
            if cancel.load(Ordering::Relaxed) {
                break;
            }
            if prepared.is_occurrence(t, start) {
                excluded += 1;
                continue;
            }
            let mut distance = 0.0;
            for (q, c) in query.iter().zip(&take.curves) {
                distance += super::dtw::cdtw(
                    q,
                    &c[start..start + prepared.n],
                    prepared.band,
                    options.cost,
                    f64::INFINITY,
                );
            }
            found.push(WindowMatch {
                take: t,
                start,
                distance,
                lower_bound: 0.0,
            });
        }
    }
    let windows = prepared.window_count();
    let found_count = found.len();
    Ok(FindResult {
        matches: prepared.select(found),
        stats: FindStats {
            takes: takes.len(),
            windows,
            excluded,
            full_dtw: found_count,
            elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
            ..FindStats::default()
        },
        exact: true,
    })
}

/// What the bounds of [`pruned`] read of a take for one band radius.
struct TakeEnvelopes {
    /// The envelope of every curve for radius r: valid for every window inside the take (a
    /// window's own envelope lies within it), so LB_Keogh of the query against it is a lower
    /// bound for every window (SPEC §4).
    envelopes: Vec<Envelope>,
    /// Per curve, at i, the largest U and the smallest L of frames i..i + PAA (for the
    /// piecewise-aggregate bound of the query against the take's envelope).
    block_upper: Vec<Vec<f64>>,
    block_lower: Vec<Vec<f64>>,
}

fn take_envelopes(take: &Take, r: usize) -> TakeEnvelopes {
    // A take's curves are long (an hour is 108,000 frames): one per core.
    let envelopes: Vec<Envelope> = take
        .curves
        .par_iter()
        .map(|c| Envelope::new(c, r))
        .collect();
    let blocks = |side: fn(&Envelope) -> &Vec<f64>, pick: fn(f64, f64) -> f64, pad: f64| {
        envelopes
            .par_iter()
            .map(|e| {
                side(e)
                    .windows(PAA)
                    .map(|w| w.iter().copied().reduce(pick).unwrap_or(pad))
                    .collect()
            })
            .collect()
    };
    TakeEnvelopes {
        block_upper: blocks(|e| &e.upper, f64::max, f64::INFINITY),
        block_lower: blocks(|e| &e.lower, f64::min, f64::NEG_INFINITY),
        envelopes,
    }
}

/// Reports progress to a sink every few thousand windows.
fn progress(sink: &dyn ScanSink, done: &AtomicU64, add: usize, total: usize) {
    let before = done.fetch_add(add as u64, Ordering::Relaxed) as usize;
    if (before + add) / 4096 != before / 4096 || before + add == total {
        sink.progress(before + add, total);
    }
}

#[cfg(test)]
mod tests;
