//! The best answers so far, shared by the scan's workers, and the threshold they prune
//! against (SPEC §8): the k-th best distance for k nearest neighbours, the range for a range
//! query.

use super::{Match, QueryKind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// The best answers so far, shared by the workers.
pub(super) struct Best {
    kind: QueryKind,
    matches: Mutex<Vec<Match>>,
    /// The current threshold as f64 bits: the k-th best distance, or the range.
    threshold: AtomicU64,
}

impl Best {
    pub(super) fn new(kind: QueryKind, range_threshold: f64) -> Self {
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

    pub(super) fn threshold(&self) -> f64 {
        f64::from_bits(self.threshold.load(Ordering::Acquire))
    }

    /// Lowers the threshold to a known upper bound of the k-th best distance.
    pub(super) fn tighten_to(&self, upper: f64) {
        if upper < self.threshold() {
            self.threshold.store(upper.to_bits(), Ordering::Release);
        }
    }

    /// Keeps `found` if it is among the best so far (k nearest) or within the range. Ties in
    /// distance go to the lower motion index, so the answer does not depend on visit order.
    pub(super) fn offer(&self, found: Match) {
        let Ok(mut matches) = self.matches.lock() else {
            return;
        };
        match self.kind {
            QueryKind::Range => {
                if found.distance <= self.threshold() {
                    matches.push(found);
                }
            }
            QueryKind::Nearest(neighbours) => {
                let position = matches
                    .iter()
                    .position(|m| (found.distance, found.motion) < (m.distance, m.motion))
                    .unwrap_or(matches.len());
                if position < neighbours {
                    matches.insert(position, found);
                    matches.truncate(neighbours);
                    if matches.len() == neighbours
                        && let Some(last) = matches.last()
                    {
                        self.threshold
                            .store(last.distance.to_bits(), Ordering::Release);
                    }
                }
            }
        }
    }

    /// The matches by increasing distance, then motion index.
    pub(super) fn into_sorted(self) -> Vec<Match> {
        let mut matches = self.matches.into_inner().unwrap_or_default();
        matches.sort_by(|a, b| {
            a.distance
                .total_cmp(&b.distance)
                .then(a.motion.cmp(&b.motion))
        });
        matches
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(motion: usize, distance: f64) -> Match {
        Match {
            motion,
            distance,
            lower_bound: 0.0,
        }
    }

    #[test]
    fn nearest_keeps_the_k_best_and_their_kth_distance_as_threshold() {
        let best = Best::new(QueryKind::Nearest(2), 0.0);
        assert_eq!(best.threshold(), f64::INFINITY);
        best.offer(at(0, 5.0));
        assert_eq!(best.threshold(), f64::INFINITY, "one of two found");
        best.offer(at(1, 3.0));
        assert_eq!(best.threshold(), 5.0);
        best.offer(at(2, 4.0));
        assert_eq!(best.threshold(), 4.0);
        best.offer(at(3, 9.0));
        let ids: Vec<usize> = best.into_sorted().iter().map(|m| m.motion).collect();
        assert_eq!(ids, [1, 2]);
    }

    #[test]
    fn ties_go_to_the_lower_motion_index() {
        let best = Best::new(QueryKind::Nearest(1), 0.0);
        best.offer(at(7, 2.0));
        best.offer(at(3, 2.0));
        best.offer(at(5, 2.0));
        let ids: Vec<usize> = best.into_sorted().iter().map(|m| m.motion).collect();
        assert_eq!(ids, [3]);
    }

    #[test]
    fn range_keeps_everything_within_and_its_threshold_never_moves() {
        let best = Best::new(QueryKind::Range, 4.0);
        for (motion, d) in [(0, 4.0), (1, 4.5), (2, 1.0)] {
            best.offer(at(motion, d));
        }
        assert_eq!(best.threshold(), 4.0);
        let ids: Vec<usize> = best.into_sorted().iter().map(|m| m.motion).collect();
        assert_eq!(ids, [2, 0]);
    }

    #[test]
    fn tighten_to_only_lowers() {
        let best = Best::new(QueryKind::Nearest(1), 0.0);
        best.tighten_to(10.0);
        best.tighten_to(20.0);
        assert_eq!(best.threshold(), 10.0);
    }
}
