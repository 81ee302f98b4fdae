//! Before the scan: the piecewise-aggregate bound of every window ([`super::super::paa`]),
//! computed on all workers, kept for the scan (one comparison prunes most windows), and the
//! windows with the smallest of it computed exactly, so that the threshold is low from the
//! first block on.

use super::{BLOCK, Search};
use crate::search::bounds::outside_cost;
use crate::search::subseq::WindowMatch;
use crate::search::subseq::paa::{Sides, aggregates};
use std::sync::atomic::{AtomicBool, Ordering};

/// Windows computed exactly before the scan, per answer wanted.
const SEEDS_PER_ANSWER: usize = 64;

/// Seeds are the windows of smallest bound among those that are the smallest of their run of
/// this many windows, so that they come from different places.
const SEED_SPACING: usize = 32;

impl Search<'_> {
    /// Fills [`Search::aggregates`] on `threads` workers (blocks dealt out in turn).
    pub(super) fn aggregate_pass(&mut self, threads: usize, cancel: &AtomicBool) {
        let n = self.prepared.n;
        let mut out: Vec<Vec<f64>> = self
            .prepared
            .takes
            .iter()
            .map(|t| vec![0.0; t.windows(n)])
            .collect();
        let mut groups: Vec<Vec<(usize, usize, &mut [f64])>> =
            (0..threads.max(1)).map(|_| Vec::new()).collect();
        let mut dealt = 0;
        for (take, values) in out.iter_mut().enumerate() {
            for (b, chunk) in values.chunks_mut(BLOCK).enumerate() {
                let group = dealt % groups.len();
                groups[group].push((take, b * BLOCK, chunk));
                dealt += 1;
            }
        }
        let search = &*self;
        std::thread::scope(|scope| {
            for group in groups {
                scope.spawn(move || {
                    for (take, first, chunk) in group {
                        if cancel.load(Ordering::Relaxed) {
                            return;
                        }
                        let bounds = &search.take_envelopes[take];
                        let sides = Sides {
                            sums: &search.take_sums[take],
                            query_blocks: &search.query_blocks,
                            query_means: &search.query_means,
                            take_upper: &bounds.block_upper,
                            take_lower: &bounds.block_lower,
                        };
                        let (n, cost) = (search.prepared.n, search.prepared.options.cost);
                        aggregates(&sides, n, first, cost, chunk);
                    }
                });
            }
        });
        self.aggregates = out;
    }

    /// A first threshold before the scan: the exact distances of the windows with the smallest
    /// aggregate bound, one per run of [`SEED_SPACING`] windows at most (some per answer
    /// wanted), so that the scan prunes from its first block on. Needs
    /// [`Search::aggregate_pass`] first.
    pub(super) fn seed(&mut self, cancel: &AtomicBool) {
        let p = self.prepared;
        let Some(needed) = self.threshold.needed else {
            return;
        };
        let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
        for (take, values) in self.aggregates.iter().enumerate() {
            for (run, chunk) in values.chunks(SEED_SPACING).enumerate() {
                let best = chunk
                    .iter()
                    .enumerate()
                    .map(|(i, &b)| (b, run * SEED_SPACING + i))
                    .filter(|&(_, start)| !p.is_occurrence(take, start))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                if let Some((bound, start)) = best {
                    candidates.push((bound, take, start));
                }
            }
        }
        let seeds = (SEEDS_PER_ANSWER * needed).min(candidates.len());
        if seeds == 0 {
            return;
        }
        // The most promising by the aggregate bound, then by the tighter bound of each window.
        let shortlist = (4 * seeds).min(candidates.len());
        candidates.select_nth_unstable_by(shortlist - 1, |a, b| a.0.total_cmp(&b.0));
        candidates.truncate(shortlist);
        for candidate in candidates.iter_mut() {
            candidate.0 = candidate.0.max(self.tighter(candidate.1, candidate.2));
        }
        candidates.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        candidates.truncate(seeds);
        let everything = vec![0.0; p.query.len()];
        let mut seeded = Vec::with_capacity(seeds);
        // Best first, each abandoned once above the threshold the ones before have set (it is
        // then no answer, and the scan skips it).
        for &(bound, take, start) in &candidates {
            if cancel.load(Ordering::Relaxed) {
                break;
            }
            let threshold = self.threshold.get();
            let limit = threshold + 1e-9 * threshold.abs().max(1.0);
            let distance = self.curve_by_curve(take, start, limit, &everything);
            seeded.push((take, start, distance.is_some()));
            if let Some(distance) = distance {
                let found = WindowMatch {
                    take,
                    start,
                    distance,
                    lower_bound: bound,
                };
                self.threshold.record(p, found);
            }
        }
        seeded.sort_unstable();
        self.seeded = seeded;
    }

    /// The bound of window `start` of `take` that the scan's steps 2 and 3 compute: per curve
    /// the larger of LB_Keogh of the query against the take's envelope and the window's
    /// time-aware (or LB_Keogh) bound against the query.
    fn tighter(&self, take: usize, start: usize) -> f64 {
        let p = self.prepared;
        let (n, cost) = (p.n, p.options.cost);
        let mut scratch = Vec::new();
        let mut total = 0.0;
        for (curve, c) in p.takes[take].curves.iter().enumerate() {
            let env = &self.take_envelopes[take].envelopes[curve];
            let rows = outside_cost(
                &p.query[curve],
                &env.upper[start..start + n],
                &env.lower[start..start + n],
                cost,
            );
            let window = &c[start..start + n];
            let columns = match &self.query_levels {
                Some(levels) => levels[curve].bound(window, cost, &mut scratch),
                None => {
                    let q = &self.query_envelopes[curve];
                    outside_cost(window, &q.upper, &q.lower, cost)
                }
            };
            total += rows.max(columns);
        }
        total
    }
}
