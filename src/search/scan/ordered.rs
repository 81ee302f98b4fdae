//! The exact ordered scan (SPEC §8), for every exact mode but brute force: a cheap bound for
//! every candidate (the first pass, block by block on several threads), then visits in
//! increasing bound order sharing the best-so-far, each pruned by the mode's tighter bounds
//! (the cascade's second stage, [`super::stages::VisitBound`]) before a cDTW that abandons
//! early, until the next bound reaches the k-th best. It returns what brute force returns
//! (ties aside): every bound is a lower bound of the distance, and nothing is dropped whose
//! bound is below the final threshold.

use super::best::Best;
use super::first_pass::FirstPass;
use super::setup::{Setup, VisitTerms};
use super::stages::EarlyThreshold;
use super::{Match, Outcome, QueryKind, ScanSink, Stage, thread_count};
use crate::search::index::MotionFeatures;
use crate::search::workers::on_workers;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

mod wide;

/// The visits go through the wide kernel when at least this share of the candidates is left
/// to visit after the first pass (the per-query plan, from what the first pass measured: the
/// bounds prune little, so lanes of full cDTWs beat one early-abandoning cDTW at a time).
const WIDE_VISITS_SHARE: f64 = 0.25;

/// The first pass's pilots come from the candidates with the this-many-times-k smallest
/// summary bounds.
const PILOT_POOL: usize = 8;

/// Candidates per block of the first pass, at most.
const FIRST_PASS_BLOCK: usize = 2048;

/// The candidates' per-curve bounds after the first pass, and the outcomes of the candidates
/// decided during it (the pilots), by slot in the candidate list.
struct FirstPassBounds {
    /// [slot][curve].
    bounds: Vec<f64>,
    early: Vec<(usize, Outcome)>,
}

/// Runs the ordered scan; returns whether it was cancelled.
pub(super) fn ordered_scan(
    setup: &Setup<'_>,
    candidates: &[usize],
    best: &Best,
    outcomes: &mut [Outcome],
    cancel: &AtomicBool,
    sink: &dyn ScanSink,
) -> bool {
    let pass = setup.stages.reads_table().then(|| setup.index.first_pass());
    // Candidates whose first-pass bound reaches a known upper bound of the answer need no
    // more of it, and no place in the order.
    if let (Some(pass), EarlyThreshold::Sampled, QueryKind::Nearest(neighbours)) =
        (pass, setup.stages.early, setup.options.kind)
    {
        best.tighten_to(setup.sampled_upper(pass, candidates, neighbours));
    }
    let first = first_pass(setup, pass, candidates, best, cancel);
    let curves = setup.index.curve_names.len();
    let totals: Vec<f64> = first
        .bounds
        .chunks(curves.max(1))
        .map(|b| setup.weighted(b))
        .collect();
    let order = visit_order(setup, &totals, &first.early, best.threshold());
    for (slot, &c) in candidates.iter().enumerate() {
        if let Some(o) = outcomes.get_mut(c) {
            *o = Outcome {
                stage: Stage::PrunedByOrder,
                lower_bound: totals[slot],
                distance: None,
            };
        }
    }
    for &(slot, outcome) in &first.early {
        if let Some(o) = candidates.get(slot).and_then(|&c| outcomes.get_mut(c)) {
            *o = outcome;
        }
    }
    // With a time cost the pilots were the smallest diagonal costs of the most promising
    // candidates, and their distances are the threshold: the first candidates' diagonals
    // would seldom lower it.
    if first.early.is_empty() || setup.options.cost.time_weight() == 0.0 {
        start_from_diagonals(setup, candidates, &order, best);
    }
    let visits = Visits {
        setup,
        candidates,
        bounds: &first.bounds,
        totals: &totals,
        order: &order,
        best,
        cancel,
        sink,
        cursor: AtomicUsize::new(0),
        stop: AtomicBool::new(false),
        visited: AtomicUsize::new(0),
        wide: !setup.options.dependent
            && order.len() >= crate::search::dtw::WIDE
            && order.len() as f64 >= WIDE_VISITS_SHARE * candidates.len() as f64,
    };
    let decided = visits.run();
    let was_cancelled = cancel.load(Ordering::Relaxed)
        && !visits.stop.load(Ordering::Relaxed)
        && visits.cursor.load(Ordering::Relaxed) < order.len();
    for (c, outcome) in decided {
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

/// The first pass: per-curve ordering bounds for every candidate, in parallel, a block of
/// candidates at a time, each stopping once it prunes against the threshold of the moment.
/// With [`EarlyThreshold::Pilots`] and the table, in two rounds ([`first_pass_with_pilots`]).
fn first_pass(
    setup: &Setup<'_>,
    pass: Option<&FirstPass>,
    candidates: &[usize],
    best: &Best,
    cancel: &AtomicBool,
) -> FirstPassBounds {
    let curves = setup.index.curve_names.len().max(1);
    let threads = thread_count(setup.options.threads);
    // Blocks small enough that every thread has several in a small library.
    let block = candidates
        .len()
        .div_ceil(4 * threads)
        .clamp(16, FIRST_PASS_BLOCK);
    if let (Some(pass), EarlyThreshold::Pilots) = (pass, setup.stages.early) {
        return first_pass_with_pilots(setup, pass, candidates, best, cancel, block);
    }
    let mut bounds = vec![0.0; candidates.len() * curves];
    {
        let blocks = Mutex::new(bounds.chunks_mut(block * curves).enumerate());
        on_workers(threads, || {
            loop {
                let next = blocks.lock().ok().and_then(|mut b| b.next());
                let Some((b, out)) = next else { break };
                let stop = best.threshold();
                for (i, out) in out.chunks_mut(curves).enumerate() {
                    let Some(&c) = candidates.get(b * block + i) else {
                        break;
                    };
                    match pass {
                        Some(pass) => setup.first_pass_bounds(pass, c, out, stop),
                        None => {
                            if let Some(f) = setup.index.motions.get(c) {
                                setup.feature_bounds(f, out);
                            }
                        }
                    }
                }
            }
        });
    }
    FirstPassBounds {
        bounds,
        early: Vec::new(),
    }
}

/// The first pass with [`EarlyThreshold::Pilots`] from the table, in two rounds: the summary
/// level for every candidate (cheap); then the pilots decided at once: of the
/// [`PILOT_POOL`] x k candidates with the smallest summary bounds, the k with the smallest
/// diagonal-path costs with a time cost, the smallest finer bounds without (for k nearest);
/// then the finer level for every other candidate, which already stops at a threshold from a
/// real distance. (Deciding the most promising candidate
/// of each block as it was reached, the pass before, spent a full cDTW on a poor first
/// choice more often: docs/results.md §4.)
fn first_pass_with_pilots(
    setup: &Setup<'_>,
    pass: &FirstPass,
    candidates: &[usize],
    best: &Best,
    cancel: &AtomicBool,
    block: usize,
) -> FirstPassBounds {
    let curves = setup.index.curve_names.len().max(1);
    let n = candidates.len();
    // A small library's rounds take tens of microseconds: less than a second thread's start.
    let threads = if n < 4096 {
        1
    } else {
        thread_count(setup.options.threads)
    };
    let mut bounds = vec![0.0; n * curves];
    let mut totals = vec![0.0; n];
    {
        let blocks = Mutex::new(
            bounds
                .chunks_mut(block * curves)
                .zip(totals.chunks_mut(block))
                .enumerate(),
        );
        on_workers(threads, || {
            loop {
                let next = blocks.lock().ok().and_then(|mut b| b.next());
                let Some((b, (out, totals))) = next else {
                    break;
                };
                for (i, (out, total)) in out.chunks_mut(curves).zip(totals).enumerate() {
                    if let Some(&c) = candidates.get(b * block + i) {
                        *total = setup.summary_bounds(pass, c, out);
                    }
                }
            }
        });
    }
    let neighbours = match setup.options.kind {
        QueryKind::Nearest(k) => k,
        QueryKind::Range => 0,
    };
    let mut pool: Vec<(f64, usize)> = totals.iter().copied().zip(0..).collect();
    let size = PILOT_POOL.saturating_mul(neighbours).min(n);
    if size > 0 && size < n {
        pool.select_nth_unstable_by(size - 1, by_bound);
    }
    pool.truncate(size);
    // The pool's finer bounds are done here: the second round skips it.
    let mut in_pool = vec![false; n];
    for (total, slot) in pool.iter_mut() {
        let (Some(&c), Some(own)) = (
            candidates.get(*slot),
            bounds.get_mut(*slot * curves..(*slot + 1) * curves),
        ) else {
            continue;
        };
        setup.finer_bounds(pass, c, own, *total, f64::INFINITY);
        *total = setup.weighted(own);
        if let (Some(t), Some(p)) = (totals.get_mut(*slot), in_pool.get_mut(*slot)) {
            (*t, *p) = (*total, true);
        }
    }
    let pilots = choose_pilots(setup, pass, candidates, &mut pool, neighbours);
    let mut early = Vec::new();
    for &(total, slot) in &pilots {
        let own = bounds
            .get(slot * curves..(slot + 1) * curves)
            .unwrap_or(&[]);
        if let Some(outcome) = decide_pilot(setup, candidates, (slot, total), own, best, cancel) {
            early.push((slot, outcome));
        }
    }
    let stop = best.threshold();
    {
        let blocks = Mutex::new(
            bounds
                .chunks_mut(block * curves)
                .zip(totals.chunks(block).zip(in_pool.chunks(block)))
                .enumerate(),
        );
        on_workers(threads, || {
            loop {
                let next = blocks.lock().ok().and_then(|mut b| b.next());
                let Some((b, (out, (totals, in_pool)))) = next else {
                    break;
                };
                let rows = out.chunks_mut(curves).zip(totals.iter().zip(in_pool));
                for (i, (own, (&total, &done))) in rows.enumerate() {
                    if let (Some(&c), false) = (candidates.get(b * block + i), done) {
                        setup.finer_bounds(pass, c, own, total, stop);
                    }
                }
            }
        });
    }
    FirstPassBounds { bounds, early }
}

/// Orders (value, slot) pairs by value, ties by slot (library order).
fn by_bound(a: &(f64, usize), b: &(f64, usize)) -> std::cmp::Ordering {
    a.0.total_cmp(&b.0).then(a.1.cmp(&b.1))
}

/// The k pilots (weighted bound, slot) of the `pool` (finer bounds done), for k nearest.
fn choose_pilots(
    setup: &Setup<'_>,
    pass: &FirstPass,
    candidates: &[usize],
    pool: &mut [(f64, usize)],
    neighbours: usize,
) -> Vec<(f64, usize)> {
    // With a time cost, the pool's smallest diagonal-path costs name the pilots: the time term
    // keeps the warping paths near the diagonal, so its cost tracks the distance more closely
    // than the lower bounds do (docs/results.md §4); taken from the table's values in steps,
    // which read a quarter of the bytes (the pilots' distances are computed exactly; only
    // the choice is rough). Without one, its smallest bounds.
    if setup.options.cost.time_weight() > 0.0 {
        let slots: Vec<usize> = pool.iter().map(|&(_, slot)| slot).collect();
        let diagonals = setup
            .rough_diagonals(pass, candidates, &slots)
            .unwrap_or_else(|| {
                slots
                    .iter()
                    .map(|&slot| {
                        candidates
                            .get(slot)
                            .and_then(|&c| setup.index.motions.get(c))
                            .map_or(f64::INFINITY, |m| setup.diagonal_cost(m))
                    })
                    .collect()
            });
        let mut by_upper: Vec<(f64, usize, f64)> = pool
            .iter()
            .zip(diagonals)
            .map(|(&(total, slot), diagonal)| (diagonal, slot, total))
            .collect();
        by_upper.sort_unstable_by(|a, b| by_bound(&(a.0, a.1), &(b.0, b.1)));
        by_upper
            .iter()
            .take(neighbours)
            .map(|&(_, slot, total)| (total, slot))
            .collect()
    } else {
        pool.sort_unstable_by(by_bound);
        pool.iter().take(neighbours).copied().collect()
    }
}

/// Decides a pilot at `slot` with first-pass bounds `own` (its curves first) and
/// weighted total `total`, unless its first-pass bound prunes or the scan is cancelled.
fn decide_pilot(
    setup: &Setup<'_>,
    candidates: &[usize],
    (slot, total): (usize, f64),
    own: &[f64],
    best: &Best,
    cancel: &AtomicBool,
) -> Option<Outcome> {
    let curves = setup.index.curve_names.len();
    let threshold = best.threshold();
    let &c = candidates.get(slot)?;
    if setup.prunes(total, threshold) || cancel.load(Ordering::Relaxed) {
        return None;
    }
    let candidate = setup.index.motions.get(c)?;
    // The second stage first, as a visit would run it: a pilot its bounds rule out needs no
    // cDTW, and one they pass has every bound complete, so the reported bound does not depend
    // on which way the candidate came.
    let mut own = own.get(..curves).unwrap_or(&[]).to_vec();
    let mut kept = VisitTerms::default();
    let passed = setup.tighten(c, candidate, &mut own, threshold, &mut kept);
    let lower = setup.weighted(&own).max(total);
    if !passed {
        return Some(Outcome {
            stage: Stage::PrunedByBound,
            lower_bound: lower,
            distance: None,
        });
    }
    Some(decide(
        setup,
        best,
        c,
        candidate,
        (lower, threshold),
        Some(&kept),
    ))
}

/// The slots to visit, by increasing weighted bound (`totals`), ties in library order: all
/// but those that prune against `stop_at` and those decided in the first pass.
fn visit_order(
    setup: &Setup<'_>,
    totals: &[f64],
    early: &[(usize, Outcome)],
    stop_at: f64,
) -> Vec<usize> {
    let mut done_early = vec![false; totals.len()];
    for &(slot, _) in early {
        if let Some(d) = done_early.get_mut(slot) {
            *d = true;
        }
    }
    // Sorting (bound, slot) pairs keeps the keys beside the slots (no lookups while sorting).
    let mut keyed: Vec<(f64, usize)> = totals
        .iter()
        .copied()
        .zip(0..)
        .filter(|&(total, slot)| {
            !setup.prunes(total, stop_at) && !done_early.get(slot).copied().unwrap_or(false)
        })
        .collect();
    keyed.sort_unstable_by(by_bound);
    keyed.into_iter().map(|(_, slot)| slot).collect()
}

/// An upper bound to start the visits from: the diagonal path lies in every band, so its cost
/// bounds cDTW from above; the k-th smallest among the first candidates in order bounds the
/// k-th best, so even the first cDTWs can abandon.
fn start_from_diagonals(setup: &Setup<'_>, candidates: &[usize], order: &[usize], best: &Best) {
    let QueryKind::Nearest(neighbours) = setup.options.kind else {
        return;
    };
    let mut uppers: Vec<f64> = order
        .iter()
        .take(neighbours.saturating_mul(4))
        .filter_map(|&slot| {
            candidates
                .get(slot)
                .and_then(|&c| setup.index.motions.get(c))
        })
        .map(|candidate| setup.diagonal_cost(candidate))
        .collect();
    uppers.sort_by(f64::total_cmp);
    if let Some(&upper) = uppers.get(neighbours - 1) {
        best.tighten_to(upper);
    }
}

/// The visits in order, on several threads sharing a cursor into the order.
struct Visits<'s, 'a> {
    setup: &'s Setup<'a>,
    candidates: &'s [usize],
    /// [slot][curve] first-pass bounds.
    bounds: &'s [f64],
    /// [slot] weighted first-pass bounds.
    totals: &'s [f64],
    order: &'s [usize],
    best: &'s Best,
    cancel: &'s AtomicBool,
    sink: &'s dyn ScanSink,
    cursor: AtomicUsize,
    /// Set once the next bound in order prunes: so does every later one.
    stop: AtomicBool,
    visited: AtomicUsize,
    /// Visit through the wide kernel ([`Visits::worker_wide`]).
    wide: bool,
}

impl Visits<'_, '_> {
    /// Every visited candidate's outcome, by motion.
    fn run(&self) -> Vec<(usize, Outcome)> {
        let threads = thread_count(self.setup.options.threads).min(self.candidates.len());
        on_workers(threads, || {
            if self.wide {
                self.worker_wide()
            } else {
                self.worker()
            }
        })
        .into_iter()
        .flatten()
        .collect()
    }

    /// One thread's visits, until the order is used up, a bound prunes or the scan is
    /// cancelled.
    fn worker(&self) -> Vec<(usize, Outcome)> {
        let curves = self.setup.index.curve_names.len();
        let mut local = Vec::new();
        let mut own = vec![0.0; curves];
        let mut kept = VisitTerms::default();
        while !self.stop.load(Ordering::Relaxed) {
            if self.cancel.load(Ordering::Relaxed) {
                break;
            }
            let at = self.cursor.fetch_add(1, Ordering::Relaxed);
            let Some(&slot) = self.order.get(at) else {
                break;
            };
            let (Some(&c), Some(&total)) = (self.candidates.get(slot), self.totals.get(slot))
            else {
                break;
            };
            let Some(candidate) = self.setup.index.motions.get(c) else {
                continue;
            };
            let threshold = self.best.threshold();
            if self.setup.prunes(total, threshold) {
                // Sorted order: every later candidate's bound is at least this one's.
                self.stop.store(true, Ordering::Relaxed);
                break;
            }
            if let Some(b) = self.bounds.get(slot * curves..slot * curves + curves) {
                own.copy_from_slice(b);
            }
            let outcome = self.visit((c, candidate), total, &mut own, threshold, &mut kept);
            let computed = outcome.stage != Stage::PrunedByBound;
            local.push((c, outcome));
            if computed {
                let n = self.visited.fetch_add(1, Ordering::Relaxed) + 1;
                if n.is_multiple_of(16) {
                    self.sink.progress(n, self.candidates.len());
                }
            }
        }
        local
    }

    /// Candidate `c`'s visit: the visit bounds raise `own` (its first-pass bounds, weighted
    /// total `total`), then an early-abandoning cDTW unless they prune against `threshold`.
    fn visit(
        &self,
        (c, candidate): (usize, &MotionFeatures),
        total: f64,
        own: &mut [f64],
        threshold: f64,
        kept: &mut VisitTerms,
    ) -> Outcome {
        let setup = self.setup;
        let mut lower = total;
        if !setup.stages.visit.is_empty() {
            let passed = setup.tighten(c, candidate, own, threshold, kept);
            lower = setup.weighted(own);
            if !passed {
                return Outcome {
                    stage: Stage::PrunedByBound,
                    lower_bound: lower,
                    distance: None,
                };
            }
        }
        decide(
            setup,
            self.best,
            c,
            candidate,
            (lower, threshold),
            Some(kept),
        )
    }
}

/// Computes candidate `c`'s distance, abandoning past `threshold`, and offers it to `best`.
fn decide(
    setup: &Setup<'_>,
    best: &Best,
    c: usize,
    candidate: &MotionFeatures,
    (lower, threshold): (f64, f64),
    kept: Option<&VisitTerms>,
) -> Outcome {
    match setup.distance(c, candidate, threshold, kept) {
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
