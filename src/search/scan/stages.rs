//! Which bounds the ordered scan runs, in which order (SPEC §4, §7, §8): the bound that orders
//! the candidates (the first pass), how a threshold is found before the visits, and the bounds
//! a visit tightens with before cDTW (the cascade's second stage).

use super::ScanOptions;
use super::first_pass::{FirstPass, SEGMENT, SUMMARY};
use crate::search::bounds::{EnvelopeSteps, SegmentMeans};
use crate::search::index::{MotionFeatures, SearchIndex};
use crate::search::params::BoundMode;

/// The bound that gives every candidate its place in the order.
pub(super) enum OrderBound {
    /// LB_Kim from the first-pass table's end values.
    TableKim,
    /// The larger of LB_Kim and LB_Keogh over segment means both ways (SPEC §4,
    /// [`crate::search::bounds::lb_segment_means`]), from the first-pass table: the summary
    /// level first, the finer level only where it does not prune. Holds the query's means per
    /// curve, over segments of [`SUMMARY`] and of [`SEGMENT`] samples.
    TableSegments(Vec<[SegmentMeans; 2]>, SegmentMeans),
    /// LB_Keogh with the envelope on either side, the larger (SPEC §4), from each candidate's
    /// features.
    Keogh,
    /// The exact LB_Keogh_Lowe of SPEC §7 form (a) in both orientations, the larger.
    LoweFull,
    /// The exact LB_Keogh_Lowe of SPEC §7 form (b) in both orientations, the larger.
    LoweSeg,
}

/// How the k nearest neighbours' threshold is found before the visits begin (beyond the
/// diagonal-path bound every ordered scan takes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum EarlyThreshold {
    /// None: the first pass runs against the range, or against infinity.
    None,
    /// From a sample of the first-pass bounds, before the pass.
    Sampled,
    /// The first pass decides its most promising candidates (the pilots) once it has the
    /// cheap summary bounds of all, so that the finer bounds stop early.
    Pilots,
}

/// A bound a visit raises the candidate's per-curve bounds with.
pub(super) enum VisitBound {
    /// LB_Keogh with the envelope on the query, from the first-pass table's copy of the
    /// candidate's values in steps ([`crate::search::bounds::lb_keogh_steps`]): it is in
    /// cache, and reads a quarter of the bytes. Holds the query's envelopes in the table's
    /// steps, one per curve.
    OnQuerySteps(Vec<EnvelopeSteps>),
    /// LB_Keogh with the envelope on the query, from the candidate's f64 values (when the
    /// table's steps cannot hold the values).
    OnQuery,
    /// The levelled time-aware bound (SPEC §4, [`crate::search::bounds::TimeLevels`]),
    /// O(m log r), never below LB_Keogh on the query (in the table's steps,
    /// [`crate::search::bounds::LevelSteps`], up to about a step a row below it).
    TimeAware,
    /// LB_Keogh with the envelope on the candidate: its envelopes are read only for the
    /// candidates that survive the others.
    OnCandidate,
}

/// What the ordered scan runs for one query.
pub(super) struct Stages {
    pub(super) order: OrderBound,
    pub(super) early: EarlyThreshold,
    /// The bounds of a visit, in order, before cDTW; none outside the cascade.
    pub(super) visit: Vec<VisitBound>,
}

impl Stages {
    /// The stages of `options.bound` (for the modes of the ordered scan; the others run none).
    pub(super) fn new(index: &SearchIndex, query: &MotionFeatures, options: &ScanOptions) -> Self {
        let nearest = matches!(options.kind, super::QueryKind::Nearest(_));
        match options.bound {
            BoundMode::Cascade => {
                // The table's steps are zero when its values do not fit (not finite): then
                // only its LB_Kim ends bound anything.
                let table = Some(index.first_pass()).filter(|pass| pass.step > 0.0);
                let order = match table {
                    Some(pass) => {
                        let means = query_means(index, query, options, pass);
                        let summary = SegmentMeans::concat(means.iter().map(|[s, _]| s));
                        OrderBound::TableSegments(means, summary)
                    }
                    None => OrderBound::TableKim,
                };
                // With a time cost the time-aware bound, alone before LB_Keogh on the candidate:
                // it settles most of the candidates the first pass leaves and costs no read of
                // the candidate's envelopes (docs/results.md §5); it is never below LB_Keogh on
                // the query (in f64; in steps up to a step a row), so that bound first pruned
                // no candidate it would not (the same
                // counts on the clip and §9 sets, docs/results.md §4, sixth sitting) and only
                // cost its time.
                let mut visit = Vec::new();
                if options.cost.time_weight() > 0.0 && !options.dependent {
                    visit.push(VisitBound::TimeAware);
                } else {
                    visit.push(match table {
                        Some(pass) => VisitBound::OnQuerySteps(query_steps(query, pass)),
                        None => VisitBound::OnQuery,
                    });
                }
                visit.push(VisitBound::OnCandidate);
                Self {
                    order,
                    early: if nearest {
                        EarlyThreshold::Pilots
                    } else {
                        EarlyThreshold::None
                    },
                    visit,
                }
            }
            BoundMode::Kim => Self {
                order: OrderBound::TableKim,
                early: if nearest {
                    EarlyThreshold::Sampled
                } else {
                    EarlyThreshold::None
                },
                visit: Vec::new(),
            },
            BoundMode::Lowe => Self::by_features(OrderBound::LoweFull),
            BoundMode::LoweSeg => Self::by_features(OrderBound::LoweSeg),
            // Keogh; brute force and the paper's scan do not order.
            BoundMode::Keogh | BoundMode::None | BoundMode::LowePaper => {
                Self::by_features(OrderBound::Keogh)
            }
        }
    }

    fn by_features(order: OrderBound) -> Self {
        Self {
            order,
            early: EarlyThreshold::None,
            visit: Vec::new(),
        }
    }

    /// Whether the first pass reads the first-pass table.
    pub(super) fn reads_table(&self) -> bool {
        matches!(
            self.order,
            OrderBound::TableKim | OrderBound::TableSegments(..)
        )
    }

    /// The query's segment means, when the order reads them.
    pub(super) fn segment_means(&self) -> Option<&[[SegmentMeans; 2]]> {
        match &self.order {
            OrderBound::TableSegments(means, _) => Some(means),
            _ => None,
        }
    }

    /// The query's summary-level segment means of every curve, one after the other.
    pub(super) fn summary_means(&self) -> Option<&SegmentMeans> {
        match &self.order {
            OrderBound::TableSegments(_, summary) => Some(summary),
            _ => None,
        }
    }
}

/// The query's means over segments of [`SUMMARY`] and of [`SEGMENT`] samples, per curve, in
/// the table's steps.
fn query_means(
    index: &SearchIndex,
    query: &MotionFeatures,
    options: &ScanOptions,
    pass: &FirstPass,
) -> Vec<[SegmentMeans; 2]> {
    // An index motion's means are in the table already (built from the same curves): reading
    // them is a fraction of computing them (clip set, 256, paper: a query 2.3-2.8% faster).
    if let Some(c) = index.motions.position_of(query, &options.exclude)
        && let Some(means) = table_means(pass, c, query.curves.len())
    {
        return means;
    }
    query
        .curves
        .iter()
        .map(|c| {
            [SUMMARY, SEGMENT].map(|width| {
                SegmentMeans::new(&c.values, &c.envelope, width, pass.origin, pass.step)
            })
        })
        .collect()
}

/// Motion `c`'s means per curve at both levels from the table, when it has `curves` curves.
fn table_means(pass: &FirstPass, c: usize, curves: usize) -> Option<Vec<[SegmentMeans; 2]>> {
    if pass.curves != curves {
        return None;
    }
    fn row(
        (c, k, curves, n): (usize, usize, usize, usize),
        [mean, upper, lower]: [&[u16]; 3],
    ) -> Option<(&[u16], &[u16], &[u16])> {
        let at = (c * curves + k) * n..(c * curves + k + 1) * n;
        Some((
            mean.get(at.clone())?,
            upper.get(at.clone())?,
            lower.get(at)?,
        ))
    }
    (0..curves)
        .map(|k| {
            let summary = row(
                (c, k, curves, pass.summary_segments),
                [&pass.summary_mean, &pass.summary_upper, &pass.summary_lower],
            )?;
            let fine = row(
                (c, k, curves, pass.segments),
                [&pass.mean, &pass.upper, &pass.lower],
            )?;
            Some([
                SegmentMeans::from_steps(pass.length, SUMMARY, summary, pass.step),
                SegmentMeans::from_steps(pass.length, SEGMENT, fine, pass.step),
            ])
        })
        .collect()
}

/// The query's envelopes in the table's steps, per curve.
fn query_steps(query: &MotionFeatures, pass: &FirstPass) -> Vec<EnvelopeSteps> {
    query
        .curves
        .iter()
        .map(|c| EnvelopeSteps::new(&c.envelope, pass.origin, pass.step))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::index::CurveFeatures;
    use crate::search::params::{CostMode, IndexParams};
    use crate::search::scan::QueryKind;

    fn index(last: f64) -> (SearchIndex, MotionFeatures) {
        let params = IndexParams {
            length: 8,
            ..IndexParams::default()
        };
        let curve = |values: Vec<f64>| MotionFeatures {
            curves: vec![CurveFeatures::new(values, &params)],
        };
        let mut values: Vec<f64> = (0..8).map(f64::from).collect();
        let query = curve(values.clone());
        values[7] = last;
        let index = SearchIndex::from_motions(params, vec!["a".into()], vec![curve(values)]);
        (index, query)
    }

    #[test]
    fn an_index_motions_means_from_the_table_hold_the_computed_ones_within_a_step() {
        let params = IndexParams {
            length: 100,
            ..IndexParams::default()
        };
        let motion = |phase: f64| MotionFeatures {
            curves: (0..3)
                .map(|k| {
                    let values = (0..100)
                        .map(|i| {
                            let t = f64::from(i) * 0.13 + phase * f64::from(k + 1);
                            30.0 + 70.0 * t.sin() - 9.0 * (2.3 * t).cos()
                        })
                        .collect();
                    CurveFeatures::new(values, &params)
                })
                .collect(),
        };
        let motions = (0..5).map(|p| motion(f64::from(p) * 0.7)).collect();
        let names = ["a", "b", "c"].map(String::from).to_vec();
        let index = SearchIndex::from_motions(params, names, motions);
        let pass = index.first_pass();
        assert!(pass.step > 0.0);
        let options = ScanOptions::default();
        for c in 0..index.len() {
            let query = &index.motions[c];
            assert_eq!(index.motions.position_of(query, &[]), Some(c));
            let copy = query.clone();
            assert_eq!(index.motions.position_of(&copy, &[c]), None);
            let stored = query_means(&index, query, &options, pass);
            let computed = query_means(&index, &copy, &options, pass);
            assert_eq!(stored.len(), 3);
            for (s, f) in stored.iter().flatten().zip(computed.iter().flatten()) {
                assert_eq!(s.len, f.len);
                assert_eq!(s.step, f.step);
                for i in 0..f.len.len() {
                    // Both hold the mean (the computed ones are f32 rounded outwards, by up
                    // to 0.02 of a step at these magnitudes); the stored ones at most a step
                    // (and the room above a stored mean) wider.
                    let near = 0.02;
                    let (low, high) = (s.mean_low[i], s.mean_high[i]);
                    let (f_low, f_high) = (f.mean_low[i], f.mean_high[i]);
                    assert!(low <= f_low + near && f_low - low <= 1.0 + near, "{c} {i}");
                    assert!(high >= f_high - near && high - f_high <= 1.0625 + near);
                    assert!(s.upper[i] >= f.upper[i] - near && s.upper[i] - f.upper[i] <= 1.0);
                    assert!(s.lower[i] <= f.lower[i] + near && f.lower[i] - s.lower[i] <= 1.0);
                }
            }
        }
    }

    /// The visit bounds by name.
    fn visits(stages: &Stages) -> Vec<&'static str> {
        stages
            .visit
            .iter()
            .map(|v| match v {
                VisitBound::OnQuerySteps(_) => "on query (steps)",
                VisitBound::OnQuery => "on query",
                VisitBound::TimeAware => "time-aware",
                VisitBound::OnCandidate => "on candidate",
            })
            .collect()
    }

    #[test]
    fn the_cascade_runs_the_time_aware_bound_only_with_a_time_cost_and_independent_curves() {
        let (index, query) = index(7.0);
        let mut options = ScanOptions::default();
        let stages = Stages::new(&index, &query, &options);
        assert!(matches!(stages.order, OrderBound::TableSegments(..)));
        assert_eq!(stages.early, EarlyThreshold::Pilots);
        assert_eq!(visits(&stages), ["time-aware", "on candidate"]);
        options.cost = CostMode::Abs;
        let stages = Stages::new(&index, &query, &options);
        assert_eq!(visits(&stages), ["on query (steps)", "on candidate"]);
        options.cost = CostMode::Paper;
        options.dependent = true;
        options.kind = QueryKind::Range;
        let stages = Stages::new(&index, &query, &options);
        assert_eq!(visits(&stages), ["on query (steps)", "on candidate"]);
        assert_eq!(stages.early, EarlyThreshold::None);
    }

    #[test]
    fn values_outside_the_tables_steps_fall_back_to_lb_kim_and_f64_lb_keogh() {
        let (index, query) = index(f64::INFINITY);
        let mut options = ScanOptions::default();
        let stages = Stages::new(&index, &query, &options);
        assert!(matches!(stages.order, OrderBound::TableKim));
        assert_eq!(visits(&stages), ["time-aware", "on candidate"]);
        options.cost = CostMode::Abs;
        let stages = Stages::new(&index, &query, &options);
        assert_eq!(visits(&stages), ["on query", "on candidate"]);
    }

    #[test]
    fn the_other_exact_modes_order_without_a_second_stage() {
        let (index, query) = index(7.0);
        for (bound, table, early) in [
            (BoundMode::Kim, true, EarlyThreshold::Sampled),
            (BoundMode::Keogh, false, EarlyThreshold::None),
            (BoundMode::Lowe, false, EarlyThreshold::None),
            (BoundMode::LoweSeg, false, EarlyThreshold::None),
        ] {
            let options = ScanOptions {
                bound,
                ..ScanOptions::default()
            };
            let stages = Stages::new(&index, &query, &options);
            assert_eq!(stages.reads_table(), table, "{bound:?}");
            assert_eq!(stages.early, early, "{bound:?}");
            assert!(stages.visit.is_empty(), "{bound:?}");
        }
    }
}
