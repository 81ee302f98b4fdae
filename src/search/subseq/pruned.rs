//! The exact subsequence search, UCR Suite style (Rakthanmanon et al. 2012) on the bounds of
//! SPEC §4: windows in take order, blocks of them shared out to the workers; for each window,
//! cheapest first, each against the shared threshold ([`super::Threshold`]):
//!
//! 1. The piecewise-aggregate LB_Keogh both ways ([`super::paa`]), computed for every window
//!    before the scan ([`seed`]) and compared there with one instruction.
//! 2. LB_Keogh of the query against the take's envelope (one term per row; the take's
//!    envelope, computed once per band radius and kept, contains every window's own),
//!    abandoned as soon as it passes the threshold.
//! 3. The window against the query, per curve the larger of this and 2: the levelled
//!    time-aware bound (SPEC §4, [`TimeLevels`]) where the cost has a time term, else LB_Keogh
//!    against the query's envelope; its column terms are kept.
//! 4. cDTW curve after curve, eight windows per vector, each lane abandoned once what it has
//!    paid, plus the tail of its column terms ([`cdtw_wide_tails`]), plus the curves done,
//!    plus the bounds of the curves still to do, passes the threshold.
//!
//! Before the scan, the windows with the smallest aggregate bound get their exact distance, so
//! that the threshold is low from the first block on. LB_Kim (first and last cells) is not
//! used: placed first, it pruned none of the 3.9 million windows it saw in the 3-hour
//! benchmark (`mocurve scale --takes 3`, 12 queries), where the aggregate bound after it
//! pruned 73% of them.
//!
//! A window is dropped only when a lower bound, or the cDTW's partial bound, exceeds the
//! threshold (strictly, with a margin for rounding), so every window whose distance can be an
//! answer gets its exact distance, and the greedy choice among them is brute force's.

use super::{
    FindOptions, FindResult, FindStats, PAA, Prepared, Take, TakeEnvelopes, Threshold, WindowMatch,
    progress,
};
use crate::curve::Envelope;
use crate::search::bounds::TimeLevels;
use crate::search::dtw::{WIDE, cdtw, cdtw_wide_tails};
use crate::search::params::{CostMode, SearchError};
use crate::search::scan::{NoSink, ScanSink};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

mod seed;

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
    let mut search = Search::new(&prepared);
    let threads = match options.threads {
        0 => std::thread::available_parallelism().map_or(1, usize::from),
        t => t,
    };
    search.aggregate_pass(threads, cancel);
    search.seed(cancel);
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
    /// The query's time-aware levels per curve, for costs with a time term.
    query_levels: Option<Vec<TimeLevels>>,
    take_envelopes: Vec<std::sync::Arc<TakeEnvelopes>>,
    /// Per query curve, the means of its blocks of [`PAA`] frames.
    query_means: Vec<Vec<f64>>,
    /// Per take and curve, the sums of every run of [`PAA`] frames.
    take_sums: Vec<std::sync::Arc<Vec<Vec<f64>>>>,
    /// Per query curve and block of [`PAA`] frames, the largest U and the smallest L of the
    /// query's envelope over the block.
    query_blocks: Vec<(Vec<f64>, Vec<f64>)>,
    /// (take, first window) of every block.
    blocks: Vec<(usize, usize)>,
    next: AtomicUsize,
    done: AtomicU64,
    threshold: Threshold,
    /// Per take and window, the piecewise-aggregate bound ([`super::paa::aggregates`]).
    aggregates: Vec<Vec<f64>>,
    /// The windows [`Search::seed`] computed (take, start, whether to the end), sorted: the
    /// scan does not compute them again.
    seeded: Vec<(usize, usize, bool)>,
}

/// One worker's buffers.
#[derive(Default)]
struct Scratch {
    /// A lower bound of each curve's cDTW for the window at hand.
    bounds: Vec<f64>,
    /// Windows that passed the bounds, waiting for their cDTW: (start, lower bound).
    survivors: Vec<(usize, f64)>,
    /// Their per-curve bounds, one run of `curves` each.
    survivor_bounds: Vec<f64>,
    /// The cDTW tails of the lanes at hand ([`tails_of`]).
    tails: Vec<[f64; WIDE]>,
    /// The survivors' column terms, n per curve each: the time-aware ones where the cost has a
    /// time term, else LB_Keogh's against the query's envelope.
    terms: Vec<f64>,
    /// One curve's time-aware terms.
    level: Vec<f64>,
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
        let query_envelopes: Vec<Envelope> =
            prepared.query.iter().map(|q| Envelope::new(q, r)).collect();
        let query_blocks = query_envelopes
            .iter()
            .map(|e| {
                let over = |v: &[f64], f: fn(f64, f64) -> f64, start: f64| {
                    v.chunks_exact(PAA)
                        .map(|b| b.iter().copied().fold(start, f))
                        .collect()
                };
                (
                    over(&e.upper, f64::max, f64::NEG_INFINITY),
                    over(&e.lower, f64::min, f64::INFINITY),
                )
            })
            .collect();
        Self {
            prepared,
            query_levels: (prepared.options.cost.time_weight() > 0.0).then(|| {
                prepared
                    .query
                    .iter()
                    .map(|q| TimeLevels::new(q, r, prepared.options.cost))
                    .collect()
            }),
            query_envelopes,
            take_envelopes: prepared.takes.iter().map(|t| t.envelopes(r)).collect(),
            query_means: prepared
                .query
                .iter()
                .map(|q| {
                    q.chunks_exact(PAA)
                        .map(|b| b.iter().sum::<f64>() / PAA as f64)
                        .collect()
                })
                .collect(),
            take_sums: prepared.takes.iter().map(Take::block_sums).collect(),
            query_blocks,
            blocks,
            next: AtomicUsize::new(0),
            done: AtomicU64::new(0),
            threshold: Threshold::new(prepared),
            seeded: Vec::new(),
            aggregates: Vec::new(),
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
            scratch.survivors.clear();
            scratch.survivor_bounds.clear();
            scratch.terms.clear();
            for start in first..end {
                self.window(take, start, &mut stats, &mut scratch);
                if scratch.survivors.len() == 4 * WIDE {
                    self.batch(take, &mut stats, &mut scratch);
                    // A long query's cDTWs take a while: stop between batches too.
                    if cancel.load(Ordering::Relaxed) {
                        return stats;
                    }
                }
            }
            self.batch(take, &mut stats, &mut scratch);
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
        if let Ok(i) = self
            .seeded
            .binary_search_by(|&(t, s, _)| (t, s).cmp(&(take, start)))
        {
            if self.seeded[i].2 {
                stats.full_dtw += 1;
            } else {
                stats.abandoned += 1;
            }
            return;
        }
        let cost = p.options.cost;
        let curves = &p.takes[take].curves;
        let n = p.n;
        let threshold = self.threshold.get();
        // Bounds and distances are summed in different orders: never prune on rounding alone.
        let limit = threshold + 1e-9 * threshold.abs().max(1.0);
        // The piecewise-aggregate bound, both ways, computed before the scan: it prunes most
        // windows alone.
        let aggregate = self.aggregates[take][start];
        if aggregate > limit {
            stats.pruned_by_bound += 1;
            return;
        }
        let bounds = &self.take_envelopes[take];
        // LB_Keogh of the query against the take's envelope, curve after curve, abandoned once
        // past the threshold.
        scratch.bounds.clear();
        let mut rows = 0.0;
        for (q, take_env) in p.query.iter().zip(&bounds.envelopes) {
            let (upper, lower) = (
                &take_env.upper[start..start + n],
                &take_env.lower[start..start + n],
            );
            let row = outside(q, upper, lower, cost);
            rows += row;
            scratch.bounds.push(row);
            if rows > limit {
                stats.pruned_by_bound += 1;
                return;
            }
        }
        // Then the window against the query: the time-aware bound (SPEC §4) where the cost has
        // a time term (every column j of a path pays at least the levelled min over offsets of
        // the window's value outside the query's envelope of that offset, plus the offset's
        // time; never below LB_Keogh), else LB_Keogh against the query's envelope. Per curve
        // the larger of the two ways; the column terms are kept for the cDTW's tails.
        let first = scratch.terms.len();
        // The rows' bounds of the curves still to do count as well.
        let mut total = rows;
        let mut columns = 0.0;
        for (curve, c) in curves.iter().enumerate() {
            let window = &c[start..start + n];
            let column = match &self.query_levels {
                Some(levels) => levels[curve].bound(window, cost, &mut scratch.level),
                None => {
                    let env = &self.query_envelopes[curve];
                    crate::search::bounds::outside_terms(
                        window,
                        &env.upper,
                        &env.lower,
                        cost,
                        &mut scratch.level,
                    )
                }
            };
            scratch.terms.extend_from_slice(&scratch.level);
            columns += column;
            total += (column - scratch.bounds[curve]).max(0.0);
            scratch.bounds[curve] = scratch.bounds[curve].max(column);
            if total > limit {
                scratch.terms.truncate(first);
                stats.pruned_by_bound += 1;
                return;
            }
        }
        let lower_bound = aggregate.max(columns).max(rows).max(total);
        scratch.survivors.push((start, lower_bound));
        scratch.survivor_bounds.extend_from_slice(&scratch.bounds);
    }

    /// The windows of `take` that passed the bounds ([`Scratch::survivors`]), eight at a time
    /// through the wide cDTW kernel, curve after curve: each window's lane is abandoned once
    /// what it has paid, plus the curves done, plus the bounds of the curves still to do,
    /// passes the threshold. Curves are summed in order from 0, as brute force sums them, and
    /// a lane that is not abandoned is exact, so a distance is the same number brute force has.
    fn batch(&self, take: usize, stats: &mut FindStats, scratch: &mut Scratch) {
        let p = self.prepared;
        let (n, k) = (p.n, p.query.len());
        let items = std::mem::take(&mut scratch.survivors);
        if items.is_empty() {
            return;
        }
        let bounds = std::mem::take(&mut scratch.survivor_bounds);
        let mut tails = std::mem::take(&mut scratch.tails);
        let threshold = self.threshold.get();
        let limit = threshold + 1e-9 * threshold.abs().max(1.0);
        let curves = &p.takes[take].curves;
        let mut paid = vec![0.0; items.len()];
        let mut rest: Vec<f64> = bounds.chunks(k.max(1)).map(|b| b.iter().sum()).collect();
        let mut alive: Vec<usize> = (0..items.len()).collect();
        for (curve, q) in p.query.iter().enumerate() {
            let mut still = Vec::with_capacity(alive.len());
            for chunk in alive.chunks(WIDE) {
                let first = items[chunk[0]].0;
                let mut others: [&[f64]; WIDE] = [&curves[curve][first..first + n]; WIDE];
                // Spare lanes: a negative threshold abandons them at once.
                let mut budgets = [-1.0; WIDE];
                let mut terms: [&[f64]; WIDE] = [&[]; WIDE];
                for (lane, &i) in chunk.iter().enumerate() {
                    let start = items[i].0;
                    others[lane] = &curves[curve][start..start + n];
                    rest[i] = (rest[i] - bounds[i * k + curve]).max(0.0);
                    budgets[lane] = limit - paid[i] - rest[i] * (1.0 - 1e-12);
                    let at = (i * k + curve) * n;
                    terms[lane] = &scratch.terms[at..at + n];
                }
                tails_of(terms, chunk.len(), &mut tails);
                let d = cdtw_wide_tails(q, others, p.band, p.options.cost, budgets, &tails);
                for (lane, &i) in chunk.iter().enumerate() {
                    if d[lane].is_finite() && paid[i] + d[lane] <= limit {
                        paid[i] += d[lane];
                        still.push(i);
                    } else {
                        stats.abandoned += 1;
                    }
                }
            }
            alive = still;
        }
        for i in alive {
            stats.full_dtw += 1;
            let (start, lower_bound) = items[i];
            let found = WindowMatch {
                take,
                start,
                distance: paid[i],
                lower_bound,
            };
            self.threshold.record(p, found);
        }
        scratch.tails = tails;
        scratch.terms.clear();
        scratch.survivors = items;
        scratch.survivors.clear();
        scratch.survivor_bounds = bounds;
        scratch.survivor_bounds.clear();
    }

    /// The window's distance, or None once it is sure to exceed `limit`: curve after curve,
    /// each cDTW abandoned once it passes what is left of the limit after the curves done and
    /// the lower bounds (`bounds`, one per curve) of the curves still to do. The curves are
    /// summed in order from 0, as brute force sums them, so the distance is the same number.
    fn curve_by_curve(&self, take: usize, start: usize, limit: f64, bounds: &[f64]) -> Option<f64> {
        let p = self.prepared;
        let n = p.n;
        let curves = &p.takes[take].curves;
        let mut rest: f64 = bounds.iter().sum();
        let mut distance = 0.0;
        for ((q, c), bound) in p.query.iter().zip(curves).zip(bounds) {
            rest = (rest - bound).max(0.0);
            // The remaining bounds are a sum of non-negative terms: shave rounding off them.
            let budget = limit - distance - rest * (1.0 - 1e-12);
            let d = cdtw(q, &c[start..start + n], p.band, p.options.cost, budget);
            if !d.is_finite() {
                return None;
            }
            distance += d;
            if distance > limit {
                return None;
            }
        }
        Some(distance)
    }
}

/// The cDTW tails of one curve of the lanes (the first `lanes` of `terms`, the others copies
/// of the first), lanes together, n + 1 values, for [`cdtw_wide_tails`]: at i, the sum of the
/// window's column terms from i on ([`Scratch::terms`]) — what every path still pays in columns
/// i.. (SPEC §4, UCR Suite's cumulative bound). Shaved by 1e-12 for the rounding of sums taken
/// in another order than the cDTW's.
fn tails_of(terms: [&[f64]; WIDE], lanes: usize, out: &mut Vec<[f64; WIDE]>) {
    let n = terms[0].len();
    let terms: [&[f64]; WIDE] = std::array::from_fn(|l| terms[l.min(lanes.max(1) - 1)]);
    out.clear();
    out.resize(n + 1, [0.0; WIDE]);
    let mut sum = [0.0; WIDE];
    for i in (0..n).rev() {
        for l in 0..WIDE {
            sum[l] += terms[l].get(i).copied().unwrap_or(0.0);
        }
        out[i] = sum.map(|x| x * (1.0 - 1e-12));
    }
}

/// LB_Keogh's sum (SPEC §4) of `v` against the envelope `upper`/`lower`, in eight partial sums
/// (vectorised): a bound summed in another order than the distances, which the pruning's
/// tolerance allows for.
fn outside(v: &[f64], upper: &[f64], lower: &[f64], cost: CostMode) -> f64 {
    crate::search::bounds::outside_cost(v, upper, lower, cost)
}

/// [`find`] with no progress and no cancel: for tests and tools.
pub fn find_all(
    query: &[Vec<f64>],
    takes: &[Take],
    options: &FindOptions,
) -> Result<FindResult, SearchError> {
    find(query, takes, options, &AtomicBool::new(false), &NoSink)
}
