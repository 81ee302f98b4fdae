//! Before the scan: the piecewise-aggregate bound of every window ([`super::super::paa`]),
//! computed on all workers, kept for the scan (one comparison prunes most windows), and the
//! windows with the smallest of it computed exactly, so that the threshold is low from the
//! first block on.

use super::{BLOCK, Search};
use crate::search::subseq::WindowMatch;
use crate::search::subseq::paa::{Sides, aggregates};
use std::sync::atomic::{AtomicBool, Ordering};

/// Windows computed exactly before the scan, per answer wanted.
const SEEDS_PER_ANSWER: usize = 16;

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
    /// aggregate bound (a few per answer wanted), so that the scan prunes from its first block
    /// on. Needs [`Search::aggregate_pass`] first.
    pub(super) fn seed(&mut self) {
        let p = self.prepared;
        let Some(needed) = self.threshold.needed else {
            return;
        };
        let mut candidates: Vec<(f64, usize, usize)> = Vec::with_capacity(p.window_count());
        for (take, values) in self.aggregates.iter().enumerate() {
            for (start, &bound) in values.iter().enumerate() {
                if !p.is_occurrence(take, start) {
                    candidates.push((bound, take, start));
                }
            }
        }
        let seeds = (SEEDS_PER_ANSWER * needed).min(candidates.len());
        if seeds == 0 {
            return;
        }
        candidates.select_nth_unstable_by(seeds - 1, |a, b| a.0.total_cmp(&b.0));
        let everything = vec![0.0; p.query.len()];
        self.seeded = candidates[..seeds]
            .iter()
            .map(|&(_, t, s)| (t, s))
            .collect();
        self.seeded.sort_unstable();
        for &(bound, take, start) in &candidates[..seeds] {
            if let Some(distance) = self.curve_by_curve(take, start, f64::INFINITY, &everything) {
                let found = WindowMatch {
                    take,
                    start,
                    distance,
                    lower_bound: bound,
                };
                self.threshold.record(p, found);
            }
        }
    }
}
