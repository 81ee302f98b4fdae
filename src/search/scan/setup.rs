//! One query's prepared state, shared by every scan strategy: its weights, band and threshold,
//! the stages the ordered scan runs, and the bounds and distances computed against one
//! candidate.

use super::stages::{Stages, VisitBound};
use super::{QueryKind, ScanOptions};
use crate::curve::Envelope;
use crate::search::bounds::{
    LevelSteps, TimeLevels, lb_keogh, lb_keogh_lowe_full, lb_keogh_lowe_seg, lb_keogh_steps,
    outside_terms,
};
use crate::search::dtw::{Tails, cdtw_sum, dependent_cdtw};
use crate::search::index::{MotionFeatures, SearchIndex};
use crate::search::params::{BoundMode, CostMode};
use std::sync::OnceLock;

/// A query curve's levels for the time-aware bound (SPEC §4): in the first-pass table's steps
/// when the scan reads the table (half the bytes, against the candidates' u16 values: about
/// twice as fast), else in f64 against the candidates' curves.
#[derive(Debug)]
pub(super) enum QueryLevels {
    Steps(LevelSteps),
    Values(TimeLevels),
}

/// What a candidate's visit bounds computed that its cDTW's tails read again: each curve's
/// per-row terms of the time-aware bound ([`Setup::time_bound`], the columns' tails) and of
/// LB_Keogh with the envelope on the candidate (the rows' tails), when computed. One per
/// thread, reused from candidate to candidate.
#[derive(Debug, Default)]
pub(super) struct VisitTerms {
    time: Kept,
    keogh: Kept,
}

/// One visit bound's per-row terms, by curve.
#[derive(Debug, Default)]
struct Kept {
    terms: Vec<Vec<f64>>,
    have: Vec<bool>,
}

impl Kept {
    fn clear(&mut self, curves: usize) {
        self.have.clear();
        self.have.resize(curves, false);
        if self.terms.len() < curves {
            self.terms.resize_with(curves, Vec::new);
        }
    }

    /// Where curve `curve`'s row terms go, marked as computed.
    fn slot(&mut self, curve: usize) -> Option<&mut Vec<f64>> {
        *self.have.get_mut(curve)? = true;
        self.terms.get_mut(curve)
    }

    fn of(&self, curve: usize) -> Option<&[f64]> {
        self.have
            .get(curve)
            .copied()
            .unwrap_or(false)
            .then(|| self.terms.get(curve).map(Vec::as_slice))
            .flatten()
    }
}

impl VisitTerms {
    /// Forgets the last candidate's terms.
    fn clear(&mut self, curves: usize) {
        self.time.clear(curves);
        self.keogh.clear(curves);
    }

    /// Curve `curve`'s time-aware row terms, when the visit bounds computed them.
    pub(super) fn of(&self, curve: usize) -> Option<&[f64]> {
        self.time.of(curve)
    }

    /// Curve `curve`'s LB_Keogh terms with the envelope on the candidate, when computed.
    pub(super) fn rows_of(&self, curve: usize) -> Option<&[f64]> {
        self.keogh.of(curve)
    }
}

pub(super) struct Setup<'a> {
    pub(super) index: &'a SearchIndex,
    pub(super) query: &'a MotionFeatures,
    pub(super) options: &'a ScanOptions,
    /// One per curve.
    pub(super) weights: Vec<f64>,
    pub(super) band: usize,
    /// SPEC §7: delta * m * (sum of the weights).
    pub(super) range_threshold: f64,
    pub(super) stages: Stages,
    /// The query's time levels, one per curve, when the cascade runs with a time cost: for the
    /// time-aware bound and for the column tails of early abandoning. Each is built when first
    /// read ([`Setup::levels`]): a query decided by its pilots and the first pass reads none,
    /// and a visit's time-aware bound often stops after a few curves.
    time_levels: Option<Vec<OnceLock<QueryLevels>>>,
}

impl<'a> Setup<'a> {
    /// `weights` has one entry per curve (checked by the caller).
    pub(super) fn new(
        index: &'a SearchIndex,
        query: &'a MotionFeatures,
        options: &'a ScanOptions,
        weights: Vec<f64>,
    ) -> Self {
        let band = index.params.band();
        let time_levels = (options.bound == BoundMode::Cascade && options.cost.time_weight() > 0.0)
            .then(|| query.curves.iter().map(|_| OnceLock::new()).collect());
        Self {
            index,
            query,
            options,
            range_threshold: options.delta
                * index.params.length as f64
                * weights.iter().sum::<f64>(),
            weights,
            band,
            stages: Stages::new(index, query, options),
            time_levels,
        }
    }

    /// The query's time levels of curve `curve`, built on first use, when the scan has them.
    fn levels(&self, curve: usize) -> Option<&QueryLevels> {
        let values = &self.query.curves.get(curve)?.values;
        let cell = self.time_levels.as_ref()?.get(curve)?;
        Some(cell.get_or_init(|| {
            let (band, cost) = (self.band, self.options.cost);
            let steps = self.stages.reads_table().then(|| self.index.first_pass());
            steps
                .and_then(|pass| LevelSteps::new(values, band, cost, pass.origin, pass.step))
                .map_or_else(
                    || QueryLevels::Values(TimeLevels::new(values, band, cost)),
                    QueryLevels::Steps,
                )
        }))
    }

    /// The time-aware bound (SPEC §4) of candidate `c_index`'s curve `curve` (its values `v`),
    /// leaving each row's term in `scratch`; None when the scan has no levels. In steps, from
    /// the table's copy of the candidate's values (0 without one: it bounds nothing).
    fn time_bound(
        &self,
        c_index: usize,
        curve: usize,
        v: &[f64],
        scratch: &mut Vec<f64>,
    ) -> Option<f64> {
        Some(match self.levels(curve)? {
            QueryLevels::Values(levels) => levels.bound(v, self.options.cost, scratch),
            QueryLevels::Steps(levels) => {
                let pass = self.index.first_pass();
                let n = pass.length;
                let at = (c_index * pass.curves + curve) * n;
                // A curve of another length has no values in the table (they stay 0).
                match pass.values.get(at..at + n).filter(|_| v.len() == n) {
                    Some(steps) => levels.bound(steps, scratch),
                    None => {
                        scratch.clear();
                        scratch.resize(v.len(), 0.0);
                        0.0
                    }
                }
            }
        })
    }

    /// Whether a lower bound `bound` rules a candidate out against `threshold`: a k-nearest
    /// candidate must beat the k-th best, a range candidate may equal the range.
    pub(super) fn prunes(&self, bound: f64, threshold: f64) -> bool {
        match self.options.kind {
            QueryKind::Nearest(_) => bound >= threshold,
            QueryKind::Range => bound > threshold,
        }
    }

    /// The weight of curve `curve`.
    pub(super) fn weight(&self, curve: usize) -> f64 {
        self.weights.get(curve).copied().unwrap_or(1.0)
    }

    /// The weighted sum of per-curve bounds.
    pub(super) fn weighted(&self, bounds: &[f64]) -> f64 {
        bounds.iter().zip(&self.weights).map(|(b, w)| b * w).sum()
    }

    /// Per-curve ordering bounds of one candidate from its features, for the orders that do
    /// not read the first-pass table: LB_Keogh both ways (SPEC §4) or the exact LB_Keogh_Lowe
    /// both ways (SPEC §7).
    pub(super) fn feature_bounds(&self, candidate: &MotionFeatures, out: &mut [f64]) {
        let cost = self.options.cost;
        let m = self.index.params.length;
        for (curve, slot) in out.iter_mut().enumerate() {
            let (Some(q), Some(c)) = (self.query.curves.get(curve), candidate.curves.get(curve))
            else {
                continue;
            };
            *slot = match self.stages.order {
                super::stages::OrderBound::LoweFull => {
                    lb_keogh_lowe_full(&c.values, &q.lowe, m, cost)
                        .max(lb_keogh_lowe_full(&q.values, &c.lowe, m, cost))
                }
                super::stages::OrderBound::LoweSeg => lb_keogh_lowe_seg(&c.lowe, &q.lowe, m, cost)
                    .max(lb_keogh_lowe_seg(&q.lowe, &c.lowe, m, cost)),
                _ => lb_keogh(&q.envelope, &c.values, cost, f64::INFINITY).max(lb_keogh(
                    &c.envelope,
                    &q.values,
                    cost,
                    f64::INFINITY,
                )),
            };
        }
    }

    /// The cascade's second stage for candidate `c_index` (SPEC §4): the visit bounds in their
    /// order, each over the curves, raising `bounds` in place and stopping as soon as the
    /// weighted total prunes against `threshold`. Returns false when it does.
    pub(super) fn tighten(
        &self,
        c_index: usize,
        candidate: &MotionFeatures,
        bounds: &mut [f64],
        threshold: f64,
        keep: &mut VisitTerms,
    ) -> bool {
        keep.clear(bounds.len());
        let mut total = self.weighted(bounds);
        // Curves go in decreasing order of their first bounds, which tend to rise most, and
        // each bound stops as soon as it alone settles the total.
        let mut curves: Vec<usize> = (0..bounds.len()).collect();
        curves.sort_unstable_by(|&a, &b| bounds[b].total_cmp(&bounds[a]));
        let mut scratch = Vec::new();
        for stage in &self.stages.visit {
            for &curve in &curves {
                let (Some(c), Some(bound)) = (candidate.curves.get(curve), bounds.get_mut(curve))
                else {
                    continue;
                };
                let w = self.weight(curve);
                if w == 0.0 || curve >= self.query.curves.len() {
                    continue;
                }
                let enough = *bound + (threshold - total) / w;
                // The time-aware bound and LB_Keogh on the candidate leave their row terms
                // in `keep`, for the tails.
                let terms = match stage {
                    VisitBound::TimeAware => keep.time.slot(curve).unwrap_or(&mut scratch),
                    VisitBound::OnCandidate => keep.keogh.slot(curve).unwrap_or(&mut scratch),
                    _ => &mut scratch,
                };
                let b = self.visit_bound(stage, c_index, curve, c, enough, terms);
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

    /// One visit bound of curve `curve` of candidate `c_index`, whose features are `c`;
    /// `enough` is where LB_Keogh may stop.
    fn visit_bound(
        &self,
        stage: &VisitBound,
        c_index: usize,
        curve: usize,
        c: &crate::search::index::CurveFeatures,
        enough: f64,
        scratch: &mut Vec<f64>,
    ) -> f64 {
        let cost = self.options.cost;
        let Some(q) = self.query.curves.get(curve) else {
            return 0.0;
        };
        match stage {
            VisitBound::OnQuerySteps(envelopes) => {
                let n = self.index.params.length;
                let at = (c_index * self.index.curve_names.len() + curve) * n;
                match (
                    self.index.first_pass().values.get(at..at + n),
                    envelopes.get(curve),
                ) {
                    (Some(values), Some(envelope)) => lb_keogh_steps(values, envelope, cost),
                    _ => lb_keogh(&q.envelope, &c.values, cost, enough),
                }
            }
            VisitBound::OnQuery => lb_keogh(&q.envelope, &c.values, cost, enough),
            VisitBound::TimeAware => self
                .time_bound(c_index, curve, &c.values, scratch)
                .unwrap_or(0.0),
            // Every term, without stopping at `enough`: a candidate this bound does not rule
            // out (most that reach it) has its cDTW's rows' tails from them.
            VisitBound::OnCandidate => {
                let e = &c.envelope;
                outside_terms(&q.values, &e.upper, &e.lower, cost, scratch)
            }
        }
    }

    /// The cost of the diagonal warping path: an upper bound of the motion distance, since
    /// the diagonal lies in every band (SPEC §3).
    pub(super) fn diagonal_cost(&self, candidate: &MotionFeatures) -> f64 {
        let cost = self.options.cost;
        let mut total = 0.0;
        for (curve, (q, c)) in self.query.curves.iter().zip(&candidate.curves).enumerate() {
            total += self.weight(curve) * diagonal_of(cost, &q.values, &c.values);
        }
        // Summation order differs from cDTW's: leave room for rounding.
        total * (1.0 + 1e-9) + 1e-9
    }

    /// The motion distance (SPEC §3), or None when early abandoning shows it exceeds
    /// `threshold`.
    pub(super) fn distance(
        &self,
        c_index: usize,
        candidate: &MotionFeatures,
        threshold: f64,
        kept: Option<&VisitTerms>,
    ) -> Option<f64> {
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
        // With a time cost the kernel prunes the cells that only paths dearer than the
        // diagonal cross, once it knows them (each curve's budget its diagonal path's cost):
        // stepping off the diagonal costs time, so the diagonal is nearly optimal and its cost
        // a tight budget (clip set, 1024, paper: 38% faster; at 256 about even). Without one
        // the diagonal is a loose budget, and the pruning's checks cost more than they save
        // (5-7% slower at 256 and 1024). The tails serve abandoning and pruning alike.
        let prune = cost.time_weight() > 0.0;
        let tails = if prune || threshold.is_finite() {
            self.tails(c_index, candidate, kept)
        } else {
            Vec::new()
        };
        let none: (Vec<f64>, Vec<f64>) = Default::default();
        let pairs: Vec<(&[f64], &[f64], f64, Tails<'_>)> = self
            .query
            .curves
            .iter()
            .zip(&candidate.curves)
            .enumerate()
            .map(|(curve, (q, c))| {
                let (rows, cols) = tails.get(curve).unwrap_or(&none);
                let budget = if prune {
                    diagonal_of(cost, &q.values, &c.values)
                } else {
                    f64::INFINITY
                };
                (
                    q.values.as_slice(),
                    c.values.as_slice(),
                    self.weight(curve),
                    Tails { rows, cols, budget },
                )
            })
            .collect();
        cdtw_sum(&pairs, self.band, cost, threshold)
    }

    /// What the rest of each curve's warping path must still pay, for early abandoning in the
    /// UCR Suite's way ([`Tails`]): rows of the query against the candidate's envelope, columns
    /// of the candidate against the query's envelope, or with a time cost the levelled
    /// time-aware terms, which count each column's share of the time cost too.
    pub(super) fn tails(
        &self,
        c_index: usize,
        candidate: &MotionFeatures,
        kept: Option<&VisitTerms>,
    ) -> Vec<(Vec<f64>, Vec<f64>)> {
        let cost = self.options.cost;
        let mut scratch = Vec::new();
        // Each curve's per-row and per-column terms first, m + 1 entries with a last 0 ...
        let mut tails: Vec<(Vec<f64>, Vec<f64>)> = self
            .query
            .curves
            .iter()
            .zip(&candidate.curves)
            .enumerate()
            .map(|(curve, (q, c))| {
                let (mut rows, mut cols) = (Vec::new(), Vec::new());
                match kept.and_then(|k| k.rows_of(curve)) {
                    Some(terms) => tail_of(terms, &mut rows),
                    None => keogh_terms(&q.values, &c.envelope, cost, &mut rows),
                }
                // The visit bounds' terms when they computed this curve's.
                let terms = match kept.and_then(|k| k.of(curve)) {
                    Some(terms) => Some(terms),
                    None => self
                        .time_bound(c_index, curve, &c.values, &mut scratch)
                        .map(|_| scratch.as_slice()),
                };
                match terms {
                    Some(terms) => tail_of(terms, &mut cols),
                    None => keogh_terms(&c.values, &q.envelope, cost, &mut cols),
                }
                (rows, cols)
            })
            .collect();
        // ... then every suffix sum in one backward pass, the curves' chains of additions side
        // by side (one at a time, each waited on its last addition; the sums are the same).
        let longest = tails
            .iter()
            .map(|(rows, cols)| rows.len().max(cols.len()))
            .max()
            .unwrap_or(0);
        for i in (0..longest.saturating_sub(1)).rev() {
            for (rows, cols) in &mut tails {
                for v in [rows, cols] {
                    if i + 1 < v.len() {
                        v[i] += v[i + 1];
                    }
                }
            }
        }
        tails
    }
}

/// The LB_Keogh terms (SPEC §4) of `v` against `envelope`, then a 0: m + 1 entries, which
/// [`Setup::tails`] turns into suffix sums (out[i] = sum of terms i..m, out[m] = 0).
fn keogh_terms(v: &[f64], envelope: &Envelope, cost: CostMode, out: &mut Vec<f64>) {
    outside_terms(v, &envelope.upper, &envelope.lower, cost, out);
    out.push(0.0);
}

/// A visit bound's per-row `terms`, then a 0, into `out` ([`keogh_terms`]' shape).
fn tail_of(terms: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.reserve(terms.len() + 1);
    out.extend_from_slice(terms);
    out.push(0.0);
}

/// The value costs of the diagonal path of `a` against `b` under `cost` ([`diagonal_sum`]).
fn diagonal_of(cost: CostMode, a: &[f64], b: &[f64]) -> f64 {
    if cost == CostMode::Squared {
        diagonal_sum::<true>(a, b)
    } else {
        diagonal_sum::<false>(a, b)
    }
}

/// The value costs of the diagonal path of `a` against `b`, in eight partial sums (one running
/// sum is a chain of dependent additions as long as the curve).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx+fma", "x86_64+avx2+avx"))]
fn diagonal_sum<const SQUARED: bool>(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut partial = [0.0f64; 8];
    let full = n / 8 * 8;
    for (x, y) in a[..full].chunks_exact(8).zip(b[..full].chunks_exact(8)) {
        for l in 0..8 {
            let d = x[l] - y[l];
            partial[l] += if SQUARED { d * d } else { d.abs() };
        }
    }
    let mut rest = 0.0;
    for (x, y) in a[full..].iter().zip(&b[full..]) {
        let d = x - y;
        rest += if SQUARED { d * d } else { d.abs() };
    }
    partial.iter().sum::<f64>() + rest
}
