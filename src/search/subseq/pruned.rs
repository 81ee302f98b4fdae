//! The exact subsequence search, UCR Suite style (Rakthanmanon et al. 2012) on the bounds of
//! SPEC §4: windows in take order, blocks of them shared out to the workers; for each window,
//! cheapest first, each against the shared threshold ([`super::Threshold`]):
//!
//! 1. LB_Kim: the first and the last cells, on every path.
//! 2. LB_Keogh of the window against the query's envelope (one term per column), abandoned as
//!    soon as it passes the threshold.
//! 3. LB_Keogh of the query against the take's envelope (one term per row; the take's
//!    envelope, computed once per query, contains every window's own).
//! 4. cDTW of every curve in lockstep, abandoned on the sum of what the curves have paid plus
//!    the suffix sums of 2 and 3 still to come ([`crate::search::dtw::cdtw_sum`]).
//!
//! A window is dropped only when a lower bound, or the cDTW's partial bound, exceeds the
//! threshold (strictly), so every window whose distance can be an answer gets its exact
//! distance, and the greedy choice among them is brute force's.

use super::{
    FindOptions, FindResult, FindStats, Prepared, Take, Threshold, WindowMatch, progress,
    take_envelopes,
};
use crate::curve::Envelope;
use crate::search::dtw::{Tails, cdtw_sum};
use crate::search::params::{CostMode, SearchError};
use crate::search::scan::{NoSink, ScanSink};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

/// Windows a worker takes at a time.
const BLOCK: usize = 2048;

/// The exact k nearest windows (or every window within the range) of `query` in `takes`: the
/// answer of [`super::brute`], with lower bounds and early abandoning. `cancel` stops it (the
/// result is then marked inexact); `sink` hears the progress.
pub fn find(
    query: &[Vec<f64>],
    takes: &[Take],
    options: &FindOptions,
    cancel: &AtomicBool,
    sink: &dyn ScanSink,
) -> Result<FindResult, SearchError> {
    let started = Instant::now();
    let prepared = Prepared::new(query, takes, options)?;
    let search = Search::new(&prepared);
    let threads = match options.threads {
        0 => std::thread::available_parallelism().map_or(1, usize::from),
        t => t,
    };
    let stats: Vec<FindStats> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| scope.spawn(|| search.work(cancel, sink)))
            .collect();
        workers.into_iter().filter_map(|w| w.join().ok()).collect()
    });
    let mut total = FindStats {
        takes: takes.len(),
        windows: prepared.window_count(),
        ..FindStats::default()
    };
    for s in &stats {
        total.excluded += s.excluded;
        total.pruned_by_bound += s.pruned_by_bound;
        total.abandoned += s.abandoned;
        total.full_dtw += s.full_dtw;
    }
    let cancelled = cancel.load(Ordering::Relaxed);
    let found = search.threshold.into_found();
    total.elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    Ok(FindResult {
        matches: prepared.select(found),
        stats: total,
        exact: !cancelled,
    })
}

/// What every worker shares: the prepared query, its envelopes, the takes' envelopes, the
/// blocks still to do and the threshold.
struct Search<'a> {
    prepared: &'a Prepared<'a>,
    query_envelopes: Vec<Envelope>,
    take_envelopes: Vec<Vec<Envelope>>,
    /// (take, first window) of every block.
    blocks: Vec<(usize, usize)>,
    next: AtomicUsize,
    done: AtomicU64,
    threshold: Threshold,
}

/// One worker's buffers for the cDTW's tails.
#[derive(Default)]
struct Scratch {
    rows: Vec<Vec<f64>>,
    cols: Vec<Vec<f64>>,
}

impl<'a> Search<'a> {
    fn new(prepared: &'a Prepared<'a>) -> Self {
        let r = prepared.band;
        let blocks = prepared
            .takes
            .iter()
            .enumerate()
            .flat_map(|(t, take)| {
                (0..take.windows(prepared.n))
                    .step_by(BLOCK)
                    .map(move |s| (t, s))
            })
            .collect();
        Self {
            prepared,
            query_envelopes: prepared.query.iter().map(|q| Envelope::new(q, r)).collect(),
            take_envelopes: prepared
                .takes
                .iter()
                .map(|t| take_envelopes(t, r))
                .collect(),
            blocks,
            next: AtomicUsize::new(0),
            done: AtomicU64::new(0),
            threshold: Threshold::new(prepared),
        }
    }

    /// Takes blocks until none is left (or the search is cancelled); returns its counts.
    fn work(&self, cancel: &AtomicBool, sink: &dyn ScanSink) -> FindStats {
        let mut stats = FindStats::default();
        let mut scratch = Scratch::default();
        let total = self.prepared.window_count();
        loop {
            let b = self.next.fetch_add(1, Ordering::Relaxed);
            let Some(&(take, first)) = self.blocks.get(b) else {
                break;
            };
            if cancel.load(Ordering::Relaxed) {
                break;
            }
            let end = (first + BLOCK).min(self.prepared.takes[take].windows(self.prepared.n));
            for start in first..end {
                self.window(take, start, &mut stats, &mut scratch);
            }
            progress(sink, &self.done, end - first, total);
        }
        stats
    }

    /// Decides one window.
    fn window(&self, take: usize, start: usize, stats: &mut FindStats, scratch: &mut Scratch) {
        let p = self.prepared;
        if p.is_occurrence(take, start) {
            stats.excluded += 1;
            return;
        }
        let cost = p.options.cost;
        let curves = &p.takes[take].curves;
        let n = p.n;
        let threshold = self.threshold.get();
        // Bounds and distances are summed in different orders: never prune on rounding alone.
        let limit = threshold + 1e-9 * threshold.abs().max(1.0);
        let mut kim = 0.0;
        for (q, c) in p.query.iter().zip(curves) {
            kim += cost.value_cost(q[0] - c[start]) + cost.value_cost(q[n - 1] - c[start + n - 1]);
        }
        if kim > limit {
            stats.pruned_by_bound += 1;
            return;
        }
        let mut columns = 0.0;
        for (env, c) in self.query_envelopes.iter().zip(curves) {
            columns += outside(&c[start..start + n], &env.upper, &env.lower, cost);
            if columns > limit {
                stats.pruned_by_bound += 1;
                return;
            }
        }
        let mut rows = 0.0;
        for (env, q) in self.take_envelopes[take].iter().zip(p.query) {
            let (upper, lower) = (&env.upper[start..start + n], &env.lower[start..start + n]);
            rows += outside(q, upper, lower, cost);
            if rows > limit {
                stats.pruned_by_bound += 1;
                return;
            }
        }
        let lower_bound = kim.max(columns).max(rows);
        match self.cdtw(take, start, threshold, scratch) {
            Some(distance) => {
                stats.full_dtw += 1;
                let found = WindowMatch {
                    take,
                    start,
                    distance,
                    lower_bound,
                };
                self.threshold.record(p, found);
            }
            None => stats.abandoned += 1,
        }
    }

    /// The window's distance, or None once it is sure to exceed `threshold`.
    fn cdtw(&self, take: usize, start: usize, threshold: f64, s: &mut Scratch) -> Option<f64> {
        let p = self.prepared;
        let n = p.n;
        let k = p.query.len();
        s.rows.resize_with(k, Vec::new);
        s.cols.resize_with(k, Vec::new);
        let curves = &p.takes[take].curves;
        let each = p
            .query
            .iter()
            .zip(curves)
            .zip(self.take_envelopes[take].iter().zip(&self.query_envelopes))
            .zip(s.rows.iter_mut().zip(s.cols.iter_mut()));
        for (((q, c), (take_env, query_env)), (rows, cols)) in each {
            let (upper, lower) = (
                &take_env.upper[start..start + n],
                &take_env.lower[start..start + n],
            );
            suffix(q, upper, lower, p.options.cost, rows);
            let window = &c[start..start + n];
            suffix(
                window,
                &query_env.upper,
                &query_env.lower,
                p.options.cost,
                cols,
            );
        }
        let pairs: Vec<(&[f64], &[f64], f64, Tails<'_>)> = (0..k)
            .map(|curve| {
                (
                    p.query[curve].as_slice(),
                    &curves[curve][start..start + n],
                    1.0,
                    Tails {
                        rows: &s.rows[curve],
                        cols: &s.cols[curve],
                    },
                )
            })
            .collect();
        cdtw_sum(&pairs, p.band, p.options.cost, threshold)
    }
}

/// The cost of the distance from `x` to [lo, hi].
#[inline(always)]
fn term(x: f64, hi: f64, lo: f64, cost: CostMode) -> f64 {
    let d = if x > hi {
        x - hi
    } else if x < lo {
        lo - x
    } else {
        0.0
    };
    cost.value_cost(d)
}

/// LB_Keogh's sum (SPEC §4) of `v` against the envelope `upper`/`lower`.
fn outside(v: &[f64], upper: &[f64], lower: &[f64], cost: CostMode) -> f64 {
    v.iter()
        .zip(upper.iter().zip(lower))
        .map(|(&x, (&hi, &lo))| term(x, hi, lo, cost))
        .sum()
}

/// Suffix sums of LB_Keogh's terms of `v` against the envelope: out[i] = terms i.., out[n] = 0.
fn suffix(v: &[f64], upper: &[f64], lower: &[f64], cost: CostMode, out: &mut Vec<f64>) {
    out.clear();
    out.resize(v.len() + 1, 0.0);
    let mut acc = 0.0;
    for i in (0..v.len()).rev() {
        acc += term(v[i], upper[i], lower[i], cost);
        out[i] = acc;
    }
}

/// [`find`] with no progress and no cancel: for tests and tools.
pub fn find_all(
    query: &[Vec<f64>],
    takes: &[Take],
    options: &FindOptions,
) -> Result<FindResult, SearchError> {
    find(query, takes, options, &AtomicBool::new(false), &NoSink)
}
