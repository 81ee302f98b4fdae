//! The first-pass table (built once per index) and the ordering bounds the scan's first pass
//! reads from it (SPEC §4): LB_Kim's end values and LB_Keogh over segment means.

use super::setup::Setup;
use crate::search::bounds::{lb_segment_means, lb_segment_means_curves, steps_error};
use crate::search::index::MotionFeatures;
use rayon::prelude::*;

/// Samples per segment of [`FirstPass`].
pub const SEGMENT: usize = 4;
/// Samples per segment of [`FirstPass`]'s summary level.
pub const SUMMARY: usize = 32;

/// What the scan's first pass reads of every candidate, in one contiguous table, so that the
/// pass streams through memory instead of visiting each motion's curves: per motion and curve,
/// the first and last values (LB_Kim) and, over segments of [`SEGMENT`] samples, the means of
/// the curve (rounded down) and of its envelope (U rounded up, L rounded down), for
/// [`crate::search::bounds::lb_segment_means`]. The means are stored as u16 steps of `step`
/// above `origin` (a power of two, so each step converts back exactly): the pass is limited by
/// how many bytes it reads, and u16 reads half the bytes of f32 (docs/results.md §5).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FirstPass {
    pub curves: usize,
    pub segments: usize,
    /// [motion][curve][first, last].
    pub ends: Vec<f64>,
    /// [motion][curve][segment], in steps above `origin`.
    pub mean: Vec<u16>,
    pub upper: Vec<u16>,
    pub lower: Vec<u16>,
    /// The same over segments of [`SUMMARY`] samples, read first: a candidate whose bound
    /// from these already prunes needs none of the finer ones.
    pub summary_segments: usize,
    pub summary_mean: Vec<u16>,
    pub summary_upper: Vec<u16>,
    pub summary_lower: Vec<u16>,
    /// Every curve's values in steps rounded down, [motion][curve][sample], for LB_Keogh with
    /// the envelope on the query ([`crate::search::bounds::lb_keogh_steps`]): a quarter of the
    /// bytes of the f64 curves, side by side.
    pub values: Vec<u16>,
    /// Samples per curve.
    pub length: usize,
    pub origin: f64,
    /// Zero when the values do not fit (not finite): the segment bound is then left out.
    pub step: f64,
}

/// Steps of a quantised table: the lowest value and a power of two that spans the values in
/// fewer than 65,000 steps (None when a value is not finite).
fn quantisation(motions: &[MotionFeatures]) -> Option<(f64, f64)> {
    let (lo, hi) = motions
        .par_iter()
        .flat_map_iter(|m| &m.curves)
        .map(|c| {
            let all = c
                .values
                .iter()
                .chain(&c.envelope.upper)
                .chain(&c.envelope.lower);
            all.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            })
        })
        .reduce(
            || (f64::INFINITY, f64::NEG_INFINITY),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        );
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    // Steps no finer than f64 resolves at these magnitudes, so that rounding stays a
    // fraction of a step (see `steps_error`).
    let span = (hi - lo)
        .max(lo.abs().max(hi.abs()) * 2f64.powi(-40) * 65_000.0)
        .max(f64::MIN_POSITIVE);
    let step = 2f64.powi((span / 65_000.0).log2().ceil() as i32);
    let origin = (lo / step).floor() * step;
    (step.is_finite() && step > 0.0 && (hi - origin) / step < 65_400.0).then_some((origin, step))
}

/// Values to steps above `origin`, rounded outwards past the rounding error of the means and
/// of the conversion.
#[derive(Clone, Copy)]
pub(super) struct Steps {
    pub(super) origin: f64,
    /// The inverse of a power of two: multiplying by it is exact.
    pub(super) per_step: f64,
}

impl Steps {
    pub(super) fn of(&self, x: f64, up: bool) -> u16 {
        let t = (x - self.origin) * self.per_step;
        let margin = 1e-6 + steps_error(x, self.origin, self.per_step);
        // Casts truncate (and saturate): the floor of a non-negative number, without a call
        // into libm.
        if up {
            let u = (t + margin).max(0.0);
            let f = u as u16;
            if f64::from(f) < u {
                f.saturating_add(1)
            } else {
                f
            }
        } else {
            (t - margin).max(0.0) as u16
        }
    }

    /// The means of runs of `width` values of `v`, in steps.
    fn means(&self, out: &mut [u16], v: &[f64], width: usize, up: bool) {
        for (o, chunk) in out.iter_mut().zip(v.chunks(width)) {
            *o = self.of(chunk.iter().sum::<f64>() / chunk.len() as f64, up);
        }
    }
}

/// One motion's rows of every part of the table.
struct Row<'a> {
    ends: &'a mut [f64],
    mean: &'a mut [u16],
    upper: &'a mut [u16],
    lower: &'a mut [u16],
    summary_mean: &'a mut [u16],
    summary_upper: &'a mut [u16],
    summary_lower: &'a mut [u16],
    values: &'a mut [u16],
}

impl FirstPass {
    pub fn new(motions: &[MotionFeatures], curves: usize, length: usize) -> Self {
        super::first_pass_stored::count_build();
        let segments = length.div_ceil(SEGMENT);
        let summary_segments = length.div_ceil(SUMMARY);
        let n = motions.len();
        let (origin, step) = quantisation(motions).unwrap_or((0.0, 0.0));
        let mut pass = Self {
            curves,
            segments,
            ends: vec![f64::NAN; n * curves * 2],
            mean: vec![0; n * curves * segments],
            upper: vec![u16::MAX; n * curves * segments],
            lower: vec![0; n * curves * segments],
            summary_segments,
            summary_mean: vec![0; n * curves * summary_segments],
            summary_upper: vec![u16::MAX; n * curves * summary_segments],
            summary_lower: vec![0; n * curves * summary_segments],
            values: vec![0; n * curves * length],
            length,
            origin,
            step,
        };
        if step == 0.0 {
            pass.fill_ends_only(motions);
            return pass;
        }
        let steps = Steps {
            origin,
            per_step: 1.0 / step,
        };
        let c = curves.max(1);
        let rows = motions
            .par_iter()
            .zip(pass.ends.par_chunks_mut(2 * c))
            .zip(pass.mean.par_chunks_mut(c * segments))
            .zip(pass.upper.par_chunks_mut(c * segments))
            .zip(pass.lower.par_chunks_mut(c * segments))
            .zip(pass.summary_mean.par_chunks_mut(c * summary_segments))
            .zip(pass.summary_upper.par_chunks_mut(c * summary_segments))
            .zip(pass.summary_lower.par_chunks_mut(c * summary_segments))
            .zip(pass.values.par_chunks_mut(c * length));
        let shape = (curves, segments, summary_segments, length);
        rows.for_each(
            |((((((((motion, ends), mean), upper), lower), sm), su), sl), values)| {
                let row = Row {
                    ends,
                    mean,
                    upper,
                    lower,
                    summary_mean: sm,
                    summary_upper: su,
                    summary_lower: sl,
                    values,
                };
                fill_row(row, motion, steps, shape);
            },
        );
        pass
    }

    /// For values that do not fit in steps: only LB_Kim's ends (the rest bounds nothing).
    fn fill_ends_only(&mut self, motions: &[MotionFeatures]) {
        for (ends, motion) in self.ends.chunks_mut(2 * self.curves.max(1)).zip(motions) {
            for (e, c) in ends.chunks_mut(2).zip(&motion.curves) {
                if let ([first, last], Some(&f), Some(&l)) = (e, c.values.first(), c.values.last())
                {
                    (*first, *last) = (f, l);
                }
            }
        }
    }

    pub fn heap_bytes(&self) -> usize {
        8 * self.ends.capacity()
            + 2 * (self.mean.capacity()
                + self.upper.capacity()
                + self.lower.capacity()
                + self.summary_mean.capacity()
                + self.summary_upper.capacity()
                + self.summary_lower.capacity()
                + self.values.capacity())
    }
}

/// Fills one motion's row; `shape` is (curves, segments, summary segments, length).
fn fill_row(
    row: Row<'_>,
    motion: &MotionFeatures,
    steps: Steps,
    shape: (usize, usize, usize, usize),
) {
    let (curves, segments, summary_segments, length) = shape;
    for k in 0..curves {
        // A motion with fewer curves keeps bounds of zero (never prunes).
        let Some(curve) = motion.curves.get(k).filter(|c| c.values.len() == length) else {
            continue;
        };
        let (v, env) = (&curve.values, &curve.envelope);
        let fine = k * segments..(k + 1) * segments;
        let coarse = k * summary_segments..(k + 1) * summary_segments;
        if let (Some(e), Some(&first), Some(&last)) =
            (row.ends.get_mut(2 * k..2 * k + 2), v.first(), v.last())
        {
            e.copy_from_slice(&[first, last]);
        }
        let parts = [
            (row.mean.get_mut(fine.clone()), v, SEGMENT, false),
            (row.upper.get_mut(fine.clone()), &env.upper, SEGMENT, true),
            (row.lower.get_mut(fine), &env.lower, SEGMENT, false),
            (row.summary_mean.get_mut(coarse.clone()), v, SUMMARY, false),
            (
                row.summary_upper.get_mut(coarse.clone()),
                &env.upper,
                SUMMARY,
                true,
            ),
            (
                row.summary_lower.get_mut(coarse),
                &env.lower,
                SUMMARY,
                false,
            ),
        ];
        for (out, source, width, up) in parts {
            if let Some(out) = out {
                steps.means(out, source, width, up);
            }
        }
        if let Some(out) = row.values.get_mut(k * length..(k + 1) * length) {
            for (o, &x) in out.iter_mut().zip(v) {
                *o = steps.of(x, false);
            }
        }
    }
}

impl Setup<'_> {
    /// Per-curve ordering bounds of candidate `c` from the first-pass table: LB_Kim, and when
    /// the order reads segment means the larger of it and LB_Keogh over segment means both
    /// ways (SPEC §4), first at the summary level and then, unless that prunes, at the finer
    /// one. Returns early, with the bounds so far, once their total prunes against `stop_at`.
    pub(super) fn first_pass_bounds(
        &self,
        pass: &FirstPass,
        c: usize,
        out: &mut [f64],
        stop_at: f64,
    ) {
        let total = self.summary_bounds(pass, c, out);
        self.finer_bounds(pass, c, out, total, stop_at);
    }

    /// The summary level of [`Setup::first_pass_bounds`] alone: every curve's LB_Kim raised by
    /// the summary segment means; returns the weighted total.
    pub(super) fn summary_bounds(&self, pass: &FirstPass, c: usize, out: &mut [f64]) -> f64 {
        self.summary_level(pass, c, out, self.stages.segment_means())
    }

    /// The finer level of [`Setup::first_pass_bounds`] on top of [`Setup::summary_bounds`]'
    /// `out` (weighted total `total`): nothing when that already prunes against `stop_at`.
    pub(super) fn finer_bounds(
        &self,
        pass: &FirstPass,
        c: usize,
        out: &mut [f64],
        total: f64,
        stop_at: f64,
    ) {
        if let Some(means) = self.stages.segment_means()
            && !self.prunes(total, stop_at)
        {
            self.fine_level(pass, c, out, means, stop_at);
        }
    }

    /// LB_Kim of candidate `c`'s curve `curve`, or None when the query or the table has no
    /// ends for it.
    fn table_kim(&self, pass: &FirstPass, c: usize, curve: usize) -> Option<f64> {
        let q = self.query.curves.get(curve)?;
        let at = c * pass.curves + curve;
        let (&first, &last) = (pass.ends.get(2 * at)?, pass.ends.get(2 * at + 1)?);
        let (&q0, &qn) = (q.values.first()?, q.values.last()?);
        if first.is_nan() || last.is_nan() {
            return None;
        }
        let cost = self.options.cost;
        Some(
            cost.value_cost(q0 - first)
                + if q.values.len() > 1 {
                    cost.value_cost(qn - last)
                } else {
                    0.0
                },
        )
    }

    /// LB_Keogh over segment means of candidate `c`'s curve `curve` at `level` (0 the summary,
    /// 1 the finer), when the table and the query have them.
    fn table_segments(
        &self,
        pass: &FirstPass,
        c: usize,
        curve: usize,
        means: Option<&[[crate::search::bounds::SegmentMeans; 2]]>,
        level: usize,
    ) -> Option<f64> {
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
        let at = c * pass.curves + curve;
        let span = at * n..(at + 1) * n;
        let query = means?.get(curve)?.get(level)?;
        let (mean, upper, lower) = (
            mean.get(span.clone())?,
            upper.get(span.clone())?,
            lower.get(span)?,
        );
        Some(lb_segment_means(
            query,
            mean,
            upper,
            lower,
            self.options.cost,
        ))
    }

    /// The summary level: every curve's LB_Kim, raised by the summary segment means when there
    /// are any. Returns the weighted total.
    fn summary_level(
        &self,
        pass: &FirstPass,
        c: usize,
        out: &mut [f64],
        means: Option<&[[crate::search::bounds::SegmentMeans; 2]]>,
    ) -> f64 {
        let together = self.summary_segments_together(pass, c, out.len());
        let mut total = 0.0;
        for (curve, slot) in out.iter_mut().enumerate() {
            let Some(mut b) = self.table_kim(pass, c, curve) else {
                continue;
            };
            let s = if let Some(segments) = &together {
                segments.get(curve).copied()
            } else {
                self.table_segments(pass, c, curve, means, 0)
            };
            if let Some(s) = s {
                b = b.max(s);
            }
            *slot = b;
            total += b * self.weight(curve);
        }
        total
    }

    /// The summary segment bounds of candidate `c`'s `curves` curves in one call
    /// ([`lb_segment_means_curves`]), when the query has them all and they are at most 16.
    fn summary_segments_together(
        &self,
        pass: &FirstPass,
        c: usize,
        curves: usize,
    ) -> Option<[f64; 16]> {
        let n = pass.summary_segments;
        let query = self.stages.summary_means()?;
        let mut segments = [0.0f64; 16];
        if query.len.len() != pass.curves * n || curves > segments.len() {
            return None;
        }
        let row = c * pass.curves * n..(c + 1) * pass.curves * n;
        let mean = pass.summary_mean.get(row.clone())?;
        let upper = pass.summary_upper.get(row.clone())?;
        let lower = pass.summary_lower.get(row)?;
        let out = &mut segments[..curves];
        lb_segment_means_curves(query, (mean, upper, lower), n, self.options.cost, out);
        Some(segments)
    }

    /// The finer level: raises each curve's bound by the finer segment means, stopping once
    /// the weighted total prunes against `stop_at`.
    fn fine_level(
        &self,
        pass: &FirstPass,
        c: usize,
        out: &mut [f64],
        means: &[[crate::search::bounds::SegmentMeans; 2]],
        stop_at: f64,
    ) {
        let mut total = 0.0;
        for (curve, slot) in out.iter_mut().enumerate() {
            if self.table_kim(pass, c, curve).is_none() {
                continue;
            }
            let mut b = *slot;
            if let Some(s) = self.table_segments(pass, c, curve, Some(means), 1) {
                b = b.max(s);
            }
            *slot = b;
            total += b * self.weight(curve);
            if self.prunes(total, stop_at) {
                return;
            }
        }
    }

    /// Each of `slots`' diagonal-path cost (the paper cost's value part, |q_i - c_i| summed,
    /// weighted), roughly: from the table's values in steps (a quarter of the bytes of the
    /// curves), the query's rounded the same way; within a step a sample of the exact one.
    /// For choosing pilots, which needs no bound; None without steps.
    pub(super) fn rough_diagonals(
        &self,
        pass: &FirstPass,
        candidates: &[usize],
        slots: &[usize],
    ) -> Option<Vec<f64>> {
        let n = pass.length;
        if pass.step <= 0.0 || pass.curves != self.query.curves.len() {
            return None;
        }
        let row = pass.curves * n;
        let per_step = 1.0 / pass.step;
        // An index motion's values are in the table; another query's are rounded down the
        // same way (saturating casts: a value off the table's range only makes the choice
        // rougher).
        let stored = (self.index.motions)
            .position_of(self.query, &self.options.exclude)
            .and_then(|q| pass.values.get(q * row..(q + 1) * row));
        let computed: Vec<u16>;
        let query = match stored {
            Some(values) => values,
            None => {
                computed = (self.query.curves.iter())
                    .flat_map(|c| c.values.iter().take(n))
                    .map(|&x| ((x - pass.origin) * per_step) as u16)
                    .collect();
                &computed
            }
        };
        let mut out = Vec::with_capacity(slots.len());
        for &slot in slots {
            let c = *candidates.get(slot)?;
            let values = pass.values.get(c * row..(c + 1) * row)?;
            let mut total = 0.0;
            for (curve, (q, v)) in query.chunks(n).zip(values.chunks(n)).enumerate() {
                let steps: u64 = q
                    .iter()
                    .zip(v)
                    .map(|(&a, &b)| u64::from(a.abs_diff(b)))
                    .sum();
                total += self.weight(curve) * steps as f64;
            }
            out.push(total * pass.step);
        }
        Some(out)
    }

    /// An upper bound of the k-th best distance from a sample of the candidates, before any
    /// ordering: the first pass's bounds of every `stride`-th candidate pick the most promising
    /// few, whose diagonal paths' costs (the diagonal lies in every band) bound their cDTWs,
    /// and so the k-th best, from above. Infinity when too few.
    pub(super) fn sampled_upper(
        &self,
        pass: &FirstPass,
        candidates: &[usize],
        neighbours: usize,
    ) -> f64 {
        let curves = self.index.curve_names.len();
        let stride = (candidates.len() / 1024).max(1);
        let mut scratch = vec![0.0; curves];
        let mut sample: Vec<(f64, usize)> = candidates
            .iter()
            .step_by(stride)
            .map(|&c| {
                scratch.iter_mut().for_each(|x| *x = 0.0);
                self.first_pass_bounds(pass, c, &mut scratch, f64::INFINITY);
                (self.weighted(&scratch), c)
            })
            .collect();
        sample.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut uppers: Vec<f64> = sample
            .iter()
            .take(neighbours.saturating_mul(4))
            .filter_map(|&(_, c)| self.index.motions.get(c))
            .map(|m| self.diagonal_cost(m))
            .collect();
        uppers.sort_by(f64::total_cmp);
        // The scan's sums round differently from this one's: leave room.
        uppers
            .get(neighbours - 1)
            .map_or(f64::INFINITY, |u| u * (1.0 + 1e-9) + 1e-9)
    }
}

#[cfg(test)]
mod tests;
