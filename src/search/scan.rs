//! The scan over a library (SPEC §8): k nearest neighbours or a range query.
//!
//! Exact modes compute a cheap lower bound for every candidate (the cascade, block by block,
//! computing each block's most promising candidate at once so that the later blocks' bounds
//! can stop early), visit candidates in increasing bound order on several threads sharing the
//! best-so-far, prune each with tighter bounds where
//! the mode has them, compute cDTW curve by curve with early abandoning (the distances of the
//! curves done plus the bounds of the curves still to do, UCR Suite style), and stop once the
//! next bound reaches the k-th best. They return what brute force returns (ties aside).
//! The paper mode reproduces the paper's sequential scan with its LB_Keogh_Lowe, which can
//! drop true answers; its results are labelled approximate.

use super::bounds::{
    EnvelopeSteps, SegmentMeans, TimeLevels, lb_keogh, lb_keogh_lowe, lb_keogh_lowe_paper,
    lb_keogh_steps, lb_kim, lb_segment_means,
};
use super::dtw::{LANES, Tails, cdtw, cdtw_lanes, cdtw_sum, dependent_cdtw};
use super::index::{FirstPass, SEGMENT, SUMMARY};
use super::index::{MotionFeatures, SearchIndex};
use super::params::{BoundMode, CostMode, SearchError};
use serde::Serialize;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

/// k nearest neighbours, or every motion within delta (SPEC §7: distance <= delta * m * K).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum QueryKind {
    Nearest(usize),
    Range,
}

/// How to scan.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanOptions {
    pub kind: QueryKind,
    pub bound: BoundMode,
    pub cost: CostMode,
    /// Degrees per frame and per curve, for range queries.
    pub delta: f64,
    /// Worker threads; 0 means one per core.
    pub threads: usize,
    /// Motions left out of the results (the query's own clip).
    pub exclude: Vec<usize>,
    /// Per-curve weights (default all 1).
    pub weights: Option<Vec<f64>>,
    /// One warping path shared by all curves instead of one per curve.
    pub dependent: bool,
}

impl Default for ScanOptions {
    fn default() -> Self {
        Self {
            kind: QueryKind::Nearest(1),
            bound: BoundMode::Cascade,
            cost: CostMode::Paper,
            delta: 10.0,
            threads: 0,
            exclude: Vec::new(),
            weights: None,
            dependent: false,
        }
    }
}

/// Where a scan reports as it goes: the CLI prints, the explorer collects, tests assert.
pub trait ScanSink: Sync {
    /// `visited` of `total` candidates have been decided.
    fn progress(&self, _visited: usize, _total: usize) {}
}

/// A sink that ignores everything.
pub struct NoSink;

impl ScanSink for NoSink {}

/// What the scan did with one candidate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Left out (the query itself).
    Excluded,
    /// Its ordering bound reached the k-th best: never visited.
    PrunedByOrder,
    /// A tighter bound at its visit reached the k-th best.
    PrunedByBound,
    /// cDTW was cut short by early abandoning.
    Abandoned,
    /// cDTW was computed in full.
    Computed,
    /// The scan was cancelled before deciding it.
    Cancelled,
}

/// One candidate's fate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Outcome {
    pub stage: Stage,
    pub lower_bound: f64,
    pub distance: Option<f64>,
}

/// A result: a motion of the index, its distance and the lower bound the scan had for it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Match {
    pub motion: usize,
    pub distance: f64,
    pub lower_bound: f64,
}

/// What the scan cost (SPEC §8: P2 and its parts).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ScanStats {
    /// Candidates searched (the library less the excluded).
    pub motions: usize,
    /// Full cDTWs computed.
    pub full_dtw: usize,
    pub pruned_by_order: usize,
    pub pruned_by_bound: usize,
    pub abandoned: usize,
    /// P2 as a fraction: motions that did not need a full cDTW / motions searched.
    pub pruning_power: f64,
    pub elapsed_ms: f64,
}

/// A scan's answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScanResult {
    pub matches: Vec<Match>,
    pub stats: ScanStats,
    /// One per motion of the index.
    pub outcomes: Vec<Outcome>,
    /// False for the paper's approximate mode.
    pub exact: bool,
    pub cancelled: bool,
}

struct Setup<'a> {
    index: &'a SearchIndex,
    query: &'a MotionFeatures,
    options: &'a ScanOptions,
    weights: Vec<f64>,
    band: usize,
    range_threshold: f64,
    /// The query's time levels, one per curve (cascade with a time cost only).
    levels: Vec<TimeLevels>,
    /// The query's segment means, one per curve, over segments of [`SUMMARY`] and of
    /// [`SEGMENT`] samples (cascade only).
    segments: Vec<[SegmentMeans; 2]>,
    /// The query's envelopes in the table's steps, one per curve (cascade only).
    envelope_steps: Vec<EnvelopeSteps>,
}

impl Setup<'_> {
    fn prunes(&self, bound: f64, threshold: f64) -> bool {
        match self.options.kind {
            QueryKind::Nearest(_) => bound >= threshold,
            QueryKind::Range => bound > threshold,
        }
    }

    /// Per-curve ordering bounds of candidate `c` from the index's contiguous first-pass table:
    /// LB_Kim, and for the cascade the larger of it and LB_Keogh over segment means both ways
    /// (SPEC §4, [`lb_segment_means`]). (Measured before it at 100,000 motions: LB_Keogh
    /// against a coarse envelope, the max of U and min of L per 8 samples, let 1.3 to 18 times as
    /// many candidates through at the same cost; envelopes over groups of 32 similar motions
    /// passed over too few groups to pay.) Returns early, with the bounds so far, once their
    /// total prunes against `stop_at`.
    fn first_pass_bounds(&self, pass: &FirstPass, c: usize, out: &mut [f64], stop_at: f64) {
        let cost = self.options.cost;
        // The summary level first; the finer level only when it does not prune.
        for level in 0..2 {
            let mut total = 0.0;
            for (k, slot) in out.iter_mut().enumerate() {
                let Some(q) = self.query.curves.get(k) else {
                    continue;
                };
                let at = c * pass.curves + k;
                let (Some(&first), Some(&last), Some(&q0), Some(&qn)) = (
                    pass.ends.get(2 * at),
                    pass.ends.get(2 * at + 1),
                    q.values.first(),
                    q.values.last(),
                ) else {
                    continue;
                };
                if first.is_nan() || last.is_nan() {
                    continue;
                }
                let mut b = if level == 0 {
                    cost.value_cost(q0 - first)
                        + if q.values.len() > 1 {
                            cost.value_cost(qn - last)
                        } else {
                            0.0
                        }
                } else {
                    *slot
                };
                let (n, mean, upper, lower) = if level == 0 {
                    (
                        pass.summary_segments,
                        &pass.summary_mean,
                        &pass.summary_upper,
                        &pass.summary_lower,
                    )
                } else {
                    (pass.segments, &pass.mean, &pass.upper, &pass.lower)
                };
                let span = at * n..(at + 1) * n;
                if let (Some(means), Some(mean), Some(upper), Some(lower)) = (
                    self.segments.get(k).and_then(|s| s.get(level)),
                    mean.get(span.clone()),
                    upper.get(span.clone()),
                    lower.get(span),
                ) {
                    b = b.max(lb_segment_means(means, mean, upper, lower, cost));
                }
                *slot = b;
                total += b * self.weights.get(k).copied().unwrap_or(1.0);
                if level == 1 && self.prunes(total, stop_at) {
                    return;
                }
            }
            if self.segments.is_empty() || self.prunes(total, stop_at) {
                return;
            }
        }
    }

    /// An upper bound of the k-th best distance from a sample of the candidates, before any
    /// ordering: the first pass's bounds of every `stride`-th candidate pick the most promising
    /// few, whose diagonal paths' costs (the diagonal lies in every band) bound their cDTWs,
    /// and so the k-th best, from above. Infinity when too few.
    fn sampled_upper(&self, pass: &FirstPass, candidates: &[usize], k: usize) -> f64 {
        let curves = self.index.curve_names.len();
        let stride = (candidates.len() / 1024).max(1);
        let mut scratch = vec![0.0; curves];
        let mut sample: Vec<(f64, usize)> = candidates
            .iter()
            .step_by(stride)
            .map(|&c| {
                scratch.iter_mut().for_each(|x| *x = 0.0);
                self.first_pass_bounds(pass, c, &mut scratch, f64::INFINITY);
                let total = scratch.iter().zip(&self.weights).map(|(b, w)| b * w).sum();
                (total, c)
            })
            .collect();
        sample.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut uppers: Vec<f64> = sample
            .iter()
            .take(4 * k)
            .filter_map(|&(_, c)| self.index.motions.get(c))
            .map(|m| self.diagonal_cost(m))
            .collect();
        uppers.sort_by(f64::total_cmp);
        // The scan's sums round differently from this one's: leave room.
        uppers
            .get(k - 1)
            .map_or(f64::INFINITY, |u| u * (1.0 + 1e-9) + 1e-9)
    }

    /// Per-curve ordering bounds of one candidate for the mode.
    fn ordering_bounds(&self, candidate: &MotionFeatures, out: &mut [f64]) {
        let cost = self.options.cost;
        let m = self.index.params.length;
        for (k, slot) in out.iter_mut().enumerate() {
            let (Some(q), Some(c)) = (self.query.curves.get(k), candidate.curves.get(k)) else {
                continue;
            };
            let lowe = || {
                lb_keogh_lowe(&c.lowe, &q.lowe, m, cost)
                    .max(lb_keogh_lowe(&q.lowe, &c.lowe, m, cost))
            };
            *slot = match self.options.bound {
                BoundMode::None | BoundMode::LowePaper => 0.0,
                // The ordered scan reads these two from the first-pass table instead.
                BoundMode::Kim | BoundMode::Cascade => lb_kim(&q.values, &c.values, cost),
                BoundMode::Keogh => lb_keogh(&q.envelope, &c.values, cost, f64::INFINITY)
                    .max(lb_keogh(&c.envelope, &q.values, cost, f64::INFINITY)),
                BoundMode::Lowe => lowe(),
            };
        }
    }

    /// The cascade's second stage, for candidate `c_index`: LB_Keogh in full with the envelope
    /// on the query, for costs with a time term the levelled time-aware bound (SPEC §4,
    /// [`TimeLevels`]), then LB_Keogh with the envelope on the candidate, raising `bounds` in
    /// place and stopping as soon as the total reaches the threshold. Returns false when it
    /// does.
    fn tighten(
        &self,
        c_index: usize,
        candidate: &MotionFeatures,
        bounds: &mut [f64],
        threshold: f64,
    ) -> bool {
        let cost = self.options.cost;
        let pass = (!self.envelope_steps.is_empty()).then(|| self.index.first_pass());
        let mut total: f64 = bounds.iter().zip(&self.weights).map(|(b, w)| b * w).sum();
        // Curves go in decreasing order of their first bounds, which tend to rise most, and
        // each bound stops as soon as it alone settles the total.
        let mut curves: Vec<usize> = (0..bounds.len()).collect();
        curves.sort_unstable_by(|&a, &b| bounds[b].total_cmp(&bounds[a]));
        #[derive(Clone, Copy, PartialEq)]
        enum Bound {
            /// LB_Keogh with the envelope on the query: it is in cache, and only the
            /// candidate's values are read (from the table's steps when there is one).
            OnQuery,
            /// The levelled time-aware bound (O(m log r)), never below `OnQuery`.
            TimeAware,
            /// LB_Keogh with the envelope on the candidate: its envelopes are read only for
            /// the candidates that survive the others.
            OnCandidate,
        }
        let time_aware =
            !self.levels.is_empty() && cost.time_weight() > 0.0 && !self.options.dependent;
        // With a time cost the time-aware bound comes second: at 100,000 motions it settles
        // most candidates that LB_Keogh on the query does not, and going there before
        // LB_Keogh on the candidate made queries about a quarter faster (measured in one run,
        // alternating both orders query by query).
        let order: &[Bound] = if time_aware {
            &[Bound::OnQuery, Bound::TimeAware, Bound::OnCandidate]
        } else {
            &[Bound::OnQuery, Bound::OnCandidate]
        };
        let n = self.index.params.length;
        let mut scratch = Vec::new();
        for &kind in order {
            for &k in &curves {
                let (Some(q), Some(c), Some(bound)) = (
                    self.query.curves.get(k),
                    candidate.curves.get(k),
                    bounds.get_mut(k),
                ) else {
                    continue;
                };
                let w = self.weights.get(k).copied().unwrap_or(1.0);
                if w == 0.0 {
                    continue;
                }
                let enough = *bound + (threshold - total) / w;
                let b = match kind {
                    Bound::OnQuery => {
                        let at = (c_index * self.index.curve_names.len() + k) * n;
                        match (
                            pass.and_then(|p| p.values.get(at..at + n)),
                            self.envelope_steps.get(k),
                        ) {
                            (Some(values), Some(envelope)) => {
                                lb_keogh_steps(values, envelope, cost)
                            }
                            _ => lb_keogh(&q.envelope, &c.values, cost, enough),
                        }
                    }
                    Bound::TimeAware => match self.levels.get(k) {
                        Some(levels) => levels.bound(&c.values, cost, &mut scratch),
                        None => 0.0,
                    },
                    Bound::OnCandidate => lb_keogh(&c.envelope, &q.values, cost, enough),
                };
                if b > *bound {
                    total += w * (b - *bound);
                    *bound = b;
                }
                if self.prunes(total, threshold) {
                    return false;
                }
            }
        }
        true
    }

    /// The cost of the diagonal warping path: an upper bound of the motion distance.
    fn diagonal_cost(&self, candidate: &MotionFeatures) -> f64 {
        let cost = self.options.cost;
        let mut total = 0.0;
        for (k, (q, c)) in self.query.curves.iter().zip(&candidate.curves).enumerate() {
            let w = self.weights.get(k).copied().unwrap_or(1.0);
            let sum: f64 = q
                .values
                .iter()
                .zip(&c.values)
                .map(|(x, y)| cost.value_cost(x - y))
                .sum();
            total += w * sum;
        }
        // Summation order differs from cDTW's: leave room for rounding.
        total * (1.0 + 1e-9) + 1e-9
    }

    /// The motion distance, or None when early abandoning shows it exceeds `threshold`.
    fn distance(&self, candidate: &MotionFeatures, threshold: f64) -> Option<f64> {
        let cost = self.options.cost;
        if self.options.dependent {
            let a: Vec<&[f64]> = self
                .query
                .curves
                .iter()
                .map(|c| c.values.as_slice())
                .collect();
            let b: Vec<&[f64]> = candidate
                .curves
                .iter()
                .map(|c| c.values.as_slice())
                .collect();
            let d = dependent_cdtw(&a, &b, &self.weights, self.band, cost, threshold);
            return d.is_finite().then_some(d);
        }
        if !threshold.is_finite() {
            let mut total = 0.0;
            for (k, (q, c)) in self.query.curves.iter().zip(&candidate.curves).enumerate() {
                let w = self.weights.get(k).copied().unwrap_or(1.0);
                total += w * cdtw(&q.values, &c.values, self.band, cost, f64::INFINITY);
            }
            return Some(total);
        }
        // Rows of the query against the candidate's envelope, columns of the candidate against
        // the query's: what the rest of each curve's path must still pay.
        let mut scratch = Vec::new();
        let tails: Vec<(Vec<f64>, Vec<f64>)> = self
            .query
            .curves
            .iter()
            .zip(&candidate.curves)
            .enumerate()
            .map(|(k, (q, c))| {
                let (mut rows, mut cols) = (Vec::new(), Vec::new());
                suffix_terms(&q.values, &c.envelope, cost, &mut rows);
                match self.levels.get(k) {
                    // The levelled time-aware terms: each column's share of the time cost too.
                    Some(levels) => {
                        levels.bound(&c.values, cost, &mut scratch);
                        cols.clear();
                        cols.resize(scratch.len() + 1, 0.0);
                        for i in (0..scratch.len()).rev() {
                            cols[i] = cols[i + 1] + scratch[i];
                        }
                    }
                    None => suffix_terms(&c.values, &q.envelope, cost, &mut cols),
                }
                (rows, cols)
            })
            .collect();
        let pairs: Vec<(&[f64], &[f64], f64, Tails<'_>)> = self
            .query
            .curves
            .iter()
            .zip(&candidate.curves)
            .zip(&tails)
            .enumerate()
            .map(|(k, ((q, c), (rows, cols)))| {
                (
                    q.values.as_slice(),
                    c.values.as_slice(),
                    self.weights.get(k).copied().unwrap_or(1.0),
                    Tails { rows, cols },
                )
            })
            .collect();
        cdtw_sum(&pairs, self.band, cost, threshold)
    }
}

/// Suffix sums of the LB_Keogh terms of `v` against `envelope`: out[i] = sum of terms i..m,
/// out[m] = 0.
fn suffix_terms(v: &[f64], envelope: &crate::curve::Envelope, cost: CostMode, out: &mut Vec<f64>) {
    let m = v.len();
    out.clear();
    out.resize(m + 1, 0.0);
    let mut acc = 0.0;
    for i in (0..m).rev() {
        let (hi, lo) = (envelope.upper[i], envelope.lower[i]);
        let x = v[i];
        let d = if x > hi {
            x - hi
        } else if x < lo {
            lo - x
        } else {
            0.0
        };
        acc += cost.value_cost(d);
        out[i] = acc;
    }
}

/// The best answers so far, shared by the workers.
struct Best {
    kind: QueryKind,
    matches: Mutex<Vec<Match>>,
    /// The current threshold as f64 bits: the k-th best distance, or the range.
    threshold: AtomicU64,
}

impl Best {
    fn new(kind: QueryKind, range_threshold: f64) -> Self {
        let start = match kind {
            QueryKind::Nearest(_) => f64::INFINITY,
            QueryKind::Range => range_threshold,
        };
        Self {
            kind,
            matches: Mutex::new(Vec::new()),
            threshold: AtomicU64::new(start.to_bits()),
        }
    }

    fn threshold(&self) -> f64 {
        f64::from_bits(self.threshold.load(Ordering::Acquire))
    }

    /// Lowers the threshold to a known upper bound of the k-th best distance.
    fn tighten_to(&self, upper: f64) {
        if upper < self.threshold() {
            self.threshold.store(upper.to_bits(), Ordering::Release);
        }
    }

    fn offer(&self, found: Match) {
        let Ok(mut matches) = self.matches.lock() else {
            return;
        };
        match self.kind {
            QueryKind::Range => {
                if found.distance <= self.threshold() {
                    matches.push(found);
                }
            }
            QueryKind::Nearest(k) => {
                let position = matches
                    .iter()
                    .position(|m| (found.distance, found.motion) < (m.distance, m.motion))
                    .unwrap_or(matches.len());
                if position < k {
                    matches.insert(position, found);
                    matches.truncate(k);
                    if matches.len() == k
                        && let Some(last) = matches.last()
                    {
                        self.threshold
                            .store(last.distance.to_bits(), Ordering::Release);
                    }
                }
            }
        }
    }

    fn into_sorted(self) -> Vec<Match> {
        let mut matches = self.matches.into_inner().unwrap_or_default();
        matches.sort_by(|a, b| {
            a.distance
                .total_cmp(&b.distance)
                .then(a.motion.cmp(&b.motion))
        });
        matches
    }
}

/// Candidates per block of the ordered scan's first pass, at most.
const FIRST_PASS_BLOCK: usize = 2048;

fn thread_count(requested: usize) -> usize {
    if requested > 0 {
        return requested;
    }
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs one query against the index.
pub fn scan(
    index: &SearchIndex,
    query: &MotionFeatures,
    options: &ScanOptions,
    cancel: &AtomicBool,
    sink: &dyn ScanSink,
) -> Result<ScanResult, SearchError> {
    let started = Instant::now();
    index.params.validate()?;
    if index.is_empty() {
        return Err(SearchError::EmptyLibrary);
    }
    let curves = index.curve_names.len();
    if query.curve_count() != curves {
        return Err(SearchError::CurveMismatch {
            query: format!("{} curves", query.curve_count()),
            library: format!("{curves} curves"),
        });
    }
    if query
        .curves
        .iter()
        .any(|c| c.values.len() != index.params.length)
    {
        return Err(SearchError::Parameter(
            "the query is not at the index's working length".into(),
        ));
    }
    if let QueryKind::Nearest(0) = options.kind {
        return Err(SearchError::Parameter("k must be at least 1".into()));
    }
    if !(options.delta.is_finite() && options.delta >= 0.0) {
        return Err(SearchError::Parameter(format!(
            "delta {} must be a non-negative number of degrees",
            options.delta
        )));
    }
    let weights = match &options.weights {
        Some(w) if w.len() != curves => {
            return Err(SearchError::Parameter(format!(
                "{} weights for {curves} curves",
                w.len()
            )));
        }
        Some(w) if w.iter().any(|x| !(x.is_finite() && *x >= 0.0)) => {
            return Err(SearchError::Parameter(
                "weights must be non-negative".into(),
            ));
        }
        Some(w) => w.clone(),
        None => vec![1.0; curves],
    };
    let candidates: Vec<usize> = (0..index.len())
        .filter(|i| !options.exclude.contains(i))
        .collect();
    if candidates.is_empty() {
        return Err(SearchError::EmptyLibrary);
    }
    // The cascade's first-pass table, when its values fit in steps.
    let table = (options.bound == BoundMode::Cascade)
        .then(|| index.first_pass())
        .filter(|pass| pass.step > 0.0);
    let setup = Setup {
        index,
        query,
        options,
        range_threshold: options.delta * index.params.length as f64 * weights.iter().sum::<f64>(),
        weights,
        band: index.params.band(),
        levels: if options.bound == BoundMode::Cascade && options.cost.time_weight() > 0.0 {
            query
                .curves
                .iter()
                .map(|c| TimeLevels::new(&c.values, index.params.band(), options.cost))
                .collect()
        } else {
            Vec::new()
        },
        segments: table
            .map(|pass| {
                query
                    .curves
                    .iter()
                    .map(|c| {
                        [SUMMARY, SEGMENT].map(|width| {
                            SegmentMeans::new(&c.values, &c.envelope, width, pass.origin, pass.step)
                        })
                    })
                    .collect()
            })
            .unwrap_or_default(),
        envelope_steps: table
            .map(|pass| {
                query
                    .curves
                    .iter()
                    .map(|c| EnvelopeSteps::new(&c.envelope, pass.origin, pass.step))
                    .collect()
            })
            .unwrap_or_default(),
    };
    let mut outcomes = vec![
        Outcome {
            stage: Stage::Excluded,
            lower_bound: 0.0,
            distance: None,
        };
        index.len()
    ];
    let best = Best::new(options.kind, setup.range_threshold);
    let cancelled = match options.bound {
        BoundMode::None => brute_force(&setup, &candidates, &best, &mut outcomes, cancel, sink),
        BoundMode::LowePaper => paper_scan(&setup, &candidates, &best, &mut outcomes, cancel, sink),
        _ => ordered_scan(&setup, &candidates, &best, &mut outcomes, cancel, sink),
    };
    let mut matches = best.into_sorted();
    for m in &mut matches {
        if let Some(o) = outcomes.get(m.motion) {
            m.lower_bound = o.lower_bound;
        }
    }
    let count = |stage: Stage| outcomes.iter().filter(|o| o.stage == stage).count();
    let full_dtw = count(Stage::Computed);
    let searched = candidates.len();
    let stats = ScanStats {
        motions: searched,
        full_dtw,
        pruned_by_order: count(Stage::PrunedByOrder),
        pruned_by_bound: count(Stage::PrunedByBound),
        abandoned: count(Stage::Abandoned),
        pruning_power: (searched - full_dtw.min(searched)) as f64 / searched as f64,
        elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
    };
    Ok(ScanResult {
        matches,
        stats,
        outcomes,
        exact: options.bound.is_exact(),
        cancelled,
    })
}

/// Every candidate's full distance, four at a time. Returns whether it was cancelled.
fn brute_force(
    setup: &Setup<'_>,
    candidates: &[usize],
    best: &Best,
    outcomes: &mut [Outcome],
    cancel: &AtomicBool,
    sink: &dyn ScanSink,
) -> bool {
    let motions = &setup.index.motions;
    let cost = setup.options.cost;
    let done = AtomicUsize::new(0);
    let chunks: Vec<&[usize]> = candidates.chunks(LANES).collect();
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, f64)>> = Mutex::new(Vec::with_capacity(candidates.len()));
    std::thread::scope(|s| {
        for _ in 0..thread_count(setup.options.threads).min(chunks.len()) {
            s.spawn(|| {
                let mut local = Vec::new();
                loop {
                    let at = next.fetch_add(1, Ordering::Relaxed);
                    let Some(chunk) = chunks.get(at) else { break };
                    if cancel.load(Ordering::Relaxed) {
                        break;
                    }
                    let mut totals = [0.0; LANES];
                    if setup.options.dependent || chunk.len() < LANES {
                        for (lane, &c) in chunk.iter().enumerate() {
                            if let Some(d) = motions
                                .get(c)
                                .and_then(|f| setup.distance(f, f64::INFINITY))
                            {
                                totals[lane] = d;
                            }
                        }
                    } else {
                        for (k, q) in setup.query.curves.iter().enumerate() {
                            let w = setup.weights.get(k).copied().unwrap_or(1.0);
                            let lanes: [&[f64]; LANES] = std::array::from_fn(|l| {
                                chunk
                                    .get(l)
                                    .and_then(|&c| motions.get(c))
                                    .and_then(|f| f.curves.get(k))
                                    .map_or(&[][..], |cf| cf.values.as_slice())
                            });
                            let d = cdtw_lanes(&q.values, lanes, setup.band, cost);
                            for (t, dk) in totals.iter_mut().zip(d) {
                                *t += w * dk;
                            }
                        }
                    }
                    for (&c, &d) in chunk.iter().zip(&totals) {
                        best.offer(Match {
                            motion: c,
                            distance: d,
                            lower_bound: 0.0,
                        });
                        local.push((c, d));
                    }
                    let n = done.fetch_add(chunk.len(), Ordering::Relaxed) + chunk.len();
                    sink.progress(n, candidates.len());
                }
                if let Ok(mut all) = results.lock() {
                    all.extend(local);
                }
            });
        }
    });
    for &c in candidates {
        if let Some(o) = outcomes.get_mut(c) {
            o.stage = Stage::Cancelled;
        }
    }
    for (c, d) in results.into_inner().unwrap_or_default() {
        if let Some(o) = outcomes.get_mut(c) {
            *o = Outcome {
                stage: Stage::Computed,
                lower_bound: 0.0,
                distance: Some(d),
            };
        }
    }
    cancel.load(Ordering::Relaxed)
}

/// The paper's sequential scan: LB_Keogh_Lowe (paper form) against the best so far, then a
/// full cDTW. One thread, library order, as the paper ran it.
fn paper_scan(
    setup: &Setup<'_>,
    candidates: &[usize],
    best: &Best,
    outcomes: &mut [Outcome],
    cancel: &AtomicBool,
    sink: &dyn ScanSink,
) -> bool {
    let cost = setup.options.cost;
    for (n, &c) in candidates.iter().enumerate() {
        let Some(candidate) = setup.index.motions.get(c) else {
            continue;
        };
        if cancel.load(Ordering::Relaxed) {
            for &rest in &candidates[n..] {
                if let Some(o) = outcomes.get_mut(rest) {
                    o.stage = Stage::Cancelled;
                }
            }
            return true;
        }
        let bound: f64 = candidate
            .curves
            .iter()
            .zip(&setup.query.curves)
            .zip(&setup.weights)
            .map(|((cf, qf), w)| w * lb_keogh_lowe_paper(&cf.lowe, &qf.lowe))
            .sum();
        let outcome = if setup.prunes(bound, best.threshold()) {
            Outcome {
                stage: Stage::PrunedByBound,
                lower_bound: bound,
                distance: None,
            }
        } else {
            let d: f64 = if setup.options.dependent {
                setup
                    .distance(candidate, f64::INFINITY)
                    .unwrap_or(f64::INFINITY)
            } else {
                candidate
                    .curves
                    .iter()
                    .zip(&setup.query.curves)
                    .zip(&setup.weights)
                    .map(|((cf, qf), w)| {
                        w * cdtw(&qf.values, &cf.values, setup.band, cost, f64::INFINITY)
                    })
                    .sum()
            };
            best.offer(Match {
                motion: c,
                distance: d,
                lower_bound: bound,
            });
            Outcome {
                stage: Stage::Computed,
                lower_bound: bound,
                distance: Some(d),
            }
        };
        if let Some(o) = outcomes.get_mut(c) {
            *o = outcome;
        }
        sink.progress(n + 1, candidates.len());
    }
    false
}

/// Computes candidate `c`'s distance, abandoning past `threshold`, and offers it to `best`.
fn decide(
    setup: &Setup<'_>,
    best: &Best,
    c: usize,
    candidate: &MotionFeatures,
    lower: f64,
    threshold: f64,
) -> Outcome {
    match setup.distance(candidate, threshold) {
        Some(d) => {
            best.offer(Match {
                motion: c,
                distance: d,
                lower_bound: lower,
            });
            Outcome {
                stage: Stage::Computed,
                lower_bound: lower,
                distance: Some(d),
            }
        }
        None => Outcome {
            stage: Stage::Abandoned,
            lower_bound: lower,
            distance: None,
        },
    }
}

/// The exact scan in increasing bound order.
fn ordered_scan(
    setup: &Setup<'_>,
    candidates: &[usize],
    best: &Best,
    outcomes: &mut [Outcome],
    cancel: &AtomicBool,
    sink: &dyn ScanSink,
) -> bool {
    let k = setup.index.curve_names.len();
    let motions = &setup.index.motions;
    let pass = matches!(setup.options.bound, BoundMode::Kim | BoundMode::Cascade)
        .then(|| setup.index.first_pass());
    // Candidates whose first-pass bound reaches a known upper bound of the answer need no
    // more of it, and no place in the order.
    let stop_at = match (pass, setup.options.kind) {
        // The cascade finds its own as it goes (below).
        (Some(pass), QueryKind::Nearest(k)) if setup.options.bound == BoundMode::Kim => {
            setup.sampled_upper(pass, candidates, k)
        }
        (Some(_), QueryKind::Nearest(_)) => f64::INFINITY,
        (Some(_), QueryKind::Range) => setup.range_threshold,
        (None, _) => f64::INFINITY,
    };
    best.tighten_to(stop_at);
    // Ordering bounds, per candidate and curve, in parallel, a block of candidates at a time.
    // For the cascade's k nearest, the most promising candidate of each block is computed at
    // once: its distance lowers the threshold that the later blocks' first pass stops at.
    let early_exact = setup.options.bound == BoundMode::Cascade
        && pass.is_some()
        && matches!(setup.options.kind, QueryKind::Nearest(_));
    // Blocks small enough that every thread has several in a small library.
    let block = candidates
        .len()
        .div_ceil(4 * thread_count(setup.options.threads))
        .clamp(16, FIRST_PASS_BLOCK);
    let mut bounds = vec![0.0; candidates.len() * k];
    let early: Mutex<Vec<(usize, Outcome)>> = Mutex::new(Vec::new());
    {
        let blocks = Mutex::new(bounds.chunks_mut((block * k).max(1)).enumerate());
        std::thread::scope(|s| {
            for _ in 0..thread_count(setup.options.threads) {
                s.spawn(|| {
                    loop {
                        let next = blocks.lock().ok().and_then(|mut b| b.next());
                        let Some((b, out)) = next else { break };
                        let stop = best.threshold();
                        let mut most: Option<(f64, usize)> = None;
                        for (i, out) in out.chunks_mut(k.max(1)).enumerate() {
                            let slot = b * block + i;
                            let Some(&c) = candidates.get(slot) else {
                                break;
                            };
                            match pass {
                                Some(pass) => setup.first_pass_bounds(pass, c, out, stop),
                                None => {
                                    if let Some(f) = motions.get(c) {
                                        setup.ordering_bounds(f, out);
                                    }
                                }
                            }
                            if early_exact {
                                let total: f64 =
                                    out.iter().zip(&setup.weights).map(|(x, w)| x * w).sum();
                                if most.is_none_or(|(t, _)| total < t) {
                                    most = Some((total, slot));
                                }
                            }
                        }
                        let Some((total, slot)) = most else { continue };
                        let threshold = best.threshold();
                        let Some(&c) = candidates.get(slot) else {
                            continue;
                        };
                        if setup.prunes(total, threshold) || cancel.load(Ordering::Relaxed) {
                            continue;
                        }
                        let Some(candidate) = motions.get(c) else {
                            continue;
                        };
                        // The full second-stage bound, as a visit would have found it: the
                        // reported bound does not depend on which way the candidate came.
                        let at = (slot - b * block) * k;
                        let mut own = out.get(at..at + k).unwrap_or(&[]).to_vec();
                        setup.tighten(c, candidate, &mut own, f64::INFINITY);
                        let lower = own
                            .iter()
                            .zip(&setup.weights)
                            .map(|(x, w)| x * w)
                            .sum::<f64>()
                            .max(total);
                        let outcome = decide(setup, best, c, candidate, lower, threshold);
                        if let Ok(mut e) = early.lock() {
                            e.push((slot, outcome));
                        }
                    }
                });
            }
        });
    }
    let early = early.into_inner().unwrap_or_default();
    let stop_at = best.threshold();
    let totals: Vec<f64> = bounds
        .chunks(k.max(1))
        .map(|b| b.iter().zip(&setup.weights).map(|(x, w)| x * w).sum())
        .collect();
    // Sorting (bound, slot) pairs keeps the keys beside the slots (no lookups while sorting);
    // ties keep the library's order.
    let mut done_early = vec![false; candidates.len()];
    for &(slot, _) in &early {
        if let Some(d) = done_early.get_mut(slot) {
            *d = true;
        }
    }
    let mut keyed: Vec<(f64, usize)> = totals
        .iter()
        .copied()
        .zip(0..)
        .filter(|&(total, slot)| {
            !setup.prunes(total, stop_at) && !done_early.get(slot).copied().unwrap_or(false)
        })
        .collect();
    keyed.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let order: Vec<usize> = keyed.into_iter().map(|(_, slot)| slot).collect();
    for (slot, &c) in candidates.iter().enumerate() {
        if let Some(o) = outcomes.get_mut(c) {
            *o = Outcome {
                stage: Stage::PrunedByOrder,
                lower_bound: totals[slot],
                distance: None,
            };
        }
    }
    for &(slot, outcome) in &early {
        if let Some(o) = candidates.get(slot).and_then(|&c| outcomes.get_mut(c)) {
            *o = outcome;
        }
    }
    // An upper bound to start from: the diagonal path lies in every band, so its cost bounds
    // cDTW from above; the k-th smallest among the first candidates in order bounds the k-th
    // best, so even the first cDTWs can abandon.
    if let QueryKind::Nearest(k) = setup.options.kind {
        let mut uppers: Vec<f64> = order
            .iter()
            .take(4 * k)
            .filter_map(|&slot| candidates.get(slot).and_then(|&c| motions.get(c)))
            .map(|candidate| setup.diagonal_cost(candidate))
            .collect();
        uppers.sort_by(f64::total_cmp);
        if let Some(&upper) = uppers.get(k - 1) {
            best.tighten_to(upper);
        }
    }
    let cascade = setup.options.bound == BoundMode::Cascade;
    let cursor = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let visited = AtomicUsize::new(0);
    let decided: Mutex<Vec<(usize, Outcome)>> = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..thread_count(setup.options.threads).min(candidates.len()) {
            s.spawn(|| {
                let mut local = Vec::new();
                let mut own = vec![0.0; k];
                while !stop.load(Ordering::Relaxed) {
                    if cancel.load(Ordering::Relaxed) {
                        break;
                    }
                    let at = cursor.fetch_add(1, Ordering::Relaxed);
                    let Some(&slot) = order.get(at) else { break };
                    let (Some(&c), Some(&total)) = (candidates.get(slot), totals.get(slot)) else {
                        break;
                    };
                    let Some(candidate) = motions.get(c) else {
                        continue;
                    };
                    let threshold = best.threshold();
                    if setup.prunes(total, threshold) {
                        // Sorted order: every later candidate's bound is at least this one's.
                        stop.store(true, Ordering::Relaxed);
                        break;
                    }
                    if let Some(b) = bounds.get(slot * k..slot * k + k) {
                        own.copy_from_slice(b);
                    }
                    let mut lower = total;
                    if cascade {
                        let passed = setup.tighten(c, candidate, &mut own, threshold);
                        lower = own.iter().zip(&setup.weights).map(|(b, w)| b * w).sum();
                        if !passed {
                            local.push((
                                c,
                                Outcome {
                                    stage: Stage::PrunedByBound,
                                    lower_bound: lower,
                                    distance: None,
                                },
                            ));
                            continue;
                        }
                    }
                    let outcome = decide(setup, best, c, candidate, lower, threshold);
                    local.push((c, outcome));
                    let n = visited.fetch_add(1, Ordering::Relaxed) + 1;
                    if n.is_multiple_of(16) {
                        sink.progress(n, candidates.len());
                    }
                }
                if let Ok(mut all) = decided.lock() {
                    all.extend(local);
                }
            });
        }
    });
    let was_cancelled = cancel.load(Ordering::Relaxed)
        && !stop.load(Ordering::Relaxed)
        && cursor.load(Ordering::Relaxed) < order.len();
    for (c, outcome) in decided.into_inner().unwrap_or_default() {
        if let Some(o) = outcomes.get_mut(c) {
            *o = outcome;
        }
    }
    if was_cancelled {
        for o in outcomes.iter_mut() {
            if o.stage == Stage::PrunedByOrder {
                o.stage = Stage::Cancelled;
            }
        }
    }
    sink.progress(candidates.len(), candidates.len());
    was_cancelled
}
