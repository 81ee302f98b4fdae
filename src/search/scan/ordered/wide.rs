//! The ordered scan's visits through the wide kernel (SPEC §8): when the first pass leaves many
//! candidates to visit, bounds prune little and most cDTWs run to the end or abandon late, so
//! the visits go `WIDE` candidates at a time through [`cdtw_wide`], curve by curve, each lane
//! abandoning on its own sum: the curves done, plus the current curve's partial cDTW, plus the
//! remaining curves' bounds (the first pass's, raised by the visit bounds), against the k-th
//! best of the moment; the curves with the largest bounds go first.

use super::{VisitTerms, Visits, decide};
use crate::search::dtw::{WIDE, cdtw_wide};
use crate::search::index::MotionFeatures;
use crate::search::scan::{Match, Outcome, Stage};
use std::sync::atomic::Ordering;

/// A candidate waiting for its lane: motion, features, weighted bound, per-curve bounds.
type Waiting<'f> = (usize, &'f MotionFeatures, f64, Vec<f64>);

impl<'s> Visits<'s, '_> {
    /// One thread's visits in batches of `WIDE`: each candidate first meets the visit bounds
    /// one by one, as in [`Visits::worker`], and those left go to the wide kernel together.
    pub(super) fn worker_wide(&self) -> Vec<(usize, Outcome)> {
        let curves = self.setup.index.curve_names.len();
        let mut local = Vec::new();
        let mut batch: Vec<Waiting<'s>> = Vec::with_capacity(WIDE);
        // The wide kernel's tails are the bounds' totals: the kept terms go unread.
        let mut kept = VisitTerms::default();
        loop {
            let ended = self.stop.load(Ordering::Relaxed) || self.cancel.load(Ordering::Relaxed);
            let next = if ended { None } else { self.next_visit() };
            let Some((slot, c, total, candidate)) = next else {
                self.run_batch(&mut batch, &mut local);
                break;
            };
            let mut own = self
                .bounds
                .get(slot * curves..slot * curves + curves)
                .map_or_else(|| vec![0.0; curves], <[f64]>::to_vec);
            let threshold = self.best.threshold();
            let mut lower = total;
            if !self.setup.stages.visit.is_empty() {
                let passed = self
                    .setup
                    .tighten(c, candidate, &mut own, threshold, &mut kept);
                lower = self.setup.weighted(&own);
                if !passed {
                    let outcome = Outcome {
                        stage: Stage::PrunedByBound,
                        lower_bound: lower,
                        distance: None,
                    };
                    local.push((c, outcome));
                    continue;
                }
            }
            batch.push((c, candidate, lower, own));
            if batch.len() == WIDE {
                self.run_batch(&mut batch, &mut local);
            }
        }
        local
    }

    /// The next slot in order with its motion, weighted bound and features; None once the order
    /// is used up or its next bound prunes (then so does every later one).
    fn next_visit(&self) -> Option<(usize, usize, f64, &'s MotionFeatures)> {
        loop {
            let at = self.cursor.fetch_add(1, Ordering::Relaxed);
            let &slot = self.order.get(at)?;
            let (&c, &total) = self.candidates.get(slot).zip(self.totals.get(slot))?;
            if self.setup.prunes(total, self.best.threshold()) {
                self.stop.store(true, Ordering::Relaxed);
                return None;
            }
            if let Some(candidate) = self.setup.index.motions.get(c) {
                return Some((slot, c, total, candidate));
            }
        }
    }

    /// Decides the waiting candidates (emptying `batch`): a full batch through the wide kernel,
    /// a short one candidate by candidate as the single-pair scan would.
    fn run_batch(&self, batch: &mut Vec<Waiting<'s>>, local: &mut Vec<(usize, Outcome)>) {
        let threshold = self.best.threshold();
        if batch.len() < WIDE {
            for (c, candidate, lower, _) in batch.drain(..) {
                local.push((
                    c,
                    decide(
                        self.setup,
                        self.best,
                        c,
                        candidate,
                        (lower, threshold),
                        None,
                    ),
                ));
            }
            return;
        }
        let totals = self.wide_totals(batch, threshold);
        for ((c, _, lower, _), total) in batch.drain(..).zip(totals) {
            let outcome = match total {
                Some(d) if d <= threshold => {
                    self.best.offer(Match {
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
                _ => Outcome {
                    stage: Stage::Abandoned,
                    lower_bound: lower,
                    distance: None,
                },
            };
            local.push((c, outcome));
        }
        let n = self.visited.fetch_add(WIDE, Ordering::Relaxed) + WIDE;
        self.sink.progress(n, self.candidates.len());
    }

    /// The batch's distances (None: abandoned, so above `threshold`), curve by curve, the
    /// curves whose bounds are largest over the batch first (UCR Suite's reordering:
    /// a lane that will abandon crosses its threshold sooner). Lane l's threshold for a curve
    /// is (T - done_l - rest_l) / w, done_l its weighted cDTWs so far and rest_l the weighted
    /// bounds of the curves still to do (each a lower bound of its cDTW): a lane
    /// abandons only if w * d > T - done_l - rest_l, so its total is above T. The totals and
    /// the partial sums round apart, so the threshold gets a margin of 1e-9 relative (far above
    /// a sum's rounding, which is below 1e-15 relative per term): rounding never abandons. A
    /// finished lane is the weighted sum of [`crate::search::dtw::cdtw`]s in curve order, as
    /// brute force sums it, whatever order computed them.
    fn wide_totals(&self, batch: &[Waiting<'s>], threshold: f64) -> [Option<f64>; WIDE] {
        let setup = self.setup;
        let margin = 1e-9 * threshold.abs().max(1.0);
        let curves = setup.query.curves.len();
        let bound = |l: usize, k: usize| -> f64 {
            batch.get(l).map_or(0.0, |(_, _, _, own)| {
                setup.weight(k) * own.get(k).copied().unwrap_or(0.0)
            })
        };
        let mut order: Vec<(f64, usize)> = (0..curves)
            .map(|k| ((0..WIDE).map(|l| bound(l, k)).sum(), k))
            .collect();
        order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let mut done = [0.0; WIDE];
        let mut alive = [true; WIDE];
        let mut each = vec![[0.0; WIDE]; curves];
        for (at, &(_, k)) in order.iter().enumerate() {
            let (Some(q), Some(out)) = (setup.query.curves.get(k), each.get_mut(k)) else {
                continue;
            };
            let w = setup.weight(k);
            // The weighted bounds of lane l's curves still to do.
            let rest =
                |l: usize| -> f64 { order.iter().skip(at + 1).map(|&(_, j)| bound(l, j)).sum() };
            let lanes: [&[f64]; WIDE] = std::array::from_fn(|l| {
                batch
                    .get(l)
                    .and_then(|(_, f, _, _)| f.curves.get(k))
                    .map_or(&[][..], |cf| cf.values.as_slice())
            });
            let limits: [f64; WIDE] = std::array::from_fn(|l| {
                if !alive[l] {
                    -1.0
                } else if w > 0.0 && threshold.is_finite() {
                    (threshold - done[l] - rest(l) + margin) / w
                } else {
                    f64::INFINITY
                }
            });
            *out = cdtw_wide(&q.values, lanes, setup.band, setup.options.cost, limits);
            for l in 0..WIDE {
                alive[l] &= out[l].is_finite();
                done[l] += w * out[l];
            }
            if !alive.iter().any(|&a| a) {
                break;
            }
        }
        std::array::from_fn(|l| {
            alive[l].then(|| {
                each.iter()
                    .enumerate()
                    .fold(0.0, |sum, (k, d)| sum + setup.weight(k) * d[l])
            })
        })
    }
}
