//! The scan over a library (SPEC §8): k nearest neighbours or a range query, by one of three
//! strategies.
//!
//! - [`brute`]: every candidate's full distance (BoundMode::None), the reference.
//! - [`sequential`]: the paper's sequential scan with its LB_Keogh_Lowe (SPEC §7), which can
//!   drop true answers; its results are labelled approximate.
//! - [`ordered`]: the exact modes. A cheap bound for every candidate (for the cascade from the
//!   [`first_pass`] table), visits in increasing bound order on several threads sharing the
//!   best so far ([`best`]), pruning each with the tighter bounds the mode has ([`stages`]),
//!   cDTW curve by curve with early abandoning (the distances of the curves done plus the
//!   bounds of the curves still to do, UCR Suite style), stopping once the next bound reaches
//!   the k-th best. They return what brute force returns (ties aside).

mod best;
mod brute;
pub(super) mod first_pass;
pub(super) mod first_pass_stored;
pub mod mirror;
mod ordered;
mod sequential;
mod setup;
mod stages;

use super::index::{MotionFeatures, SearchIndex};
use super::params::{BoundMode, CostMode, SearchError};
use best::Best;
use serde::Serialize;
use setup::Setup;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// k nearest neighbours, or every motion within delta (SPEC §7: distance <= delta * m * K).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum QueryKind {
    Nearest(usize),
    Range,
}

/// How to scan.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanOptions {
    pub kind: QueryKind,
    pub bound: BoundMode,
    pub cost: CostMode,
    /// Degrees per frame and per curve, for range queries.
    pub delta: f64,
    /// Worker threads; 0 means one per core.
    pub threads: usize,
    /// Motions left out of the results (the query's own clip).
    pub exclude: Vec<usize>,
    /// Per-curve weights (default all 1).
    pub weights: Option<Vec<f64>>,
    /// One warping path shared by all curves instead of one per curve.
    pub dependent: bool,
}

impl Default for ScanOptions {
    fn default() -> Self {
        Self {
            kind: QueryKind::Nearest(1),
            bound: BoundMode::Cascade,
            cost: CostMode::Paper,
            delta: 10.0,
            threads: 0,
            exclude: Vec::new(),
            weights: None,
            dependent: false,
        }
    }
}

/// Where a scan reports as it goes: the CLI prints, the explorer collects, tests assert.
pub trait ScanSink: Sync {
    /// `visited` of `total` candidates have been decided.
    fn progress(&self, _visited: usize, _total: usize) {}
}

/// A sink that ignores everything.
pub struct NoSink;

impl ScanSink for NoSink {}

/// What the scan did with one candidate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Left out (the query itself).
    Excluded,
    /// Its ordering bound reached the k-th best: never visited.
    PrunedByOrder,
    /// A tighter bound at its visit reached the k-th best.
    PrunedByBound,
    /// cDTW was cut short by early abandoning.
    Abandoned,
    /// cDTW was computed in full.
    Computed,
    /// The scan was cancelled before deciding it.
    Cancelled,
}

/// One candidate's fate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Outcome {
    pub stage: Stage,
    pub lower_bound: f64,
    pub distance: Option<f64>,
}

/// A result: a motion of the index, its distance and the lower bound the scan had for it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Match {
    pub motion: usize,
    pub distance: f64,
    pub lower_bound: f64,
}

/// What the scan cost (SPEC §8: P2 and its parts).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ScanStats {
    /// Candidates searched (the library less the excluded).
    pub motions: usize,
    /// Full cDTWs computed.
    pub full_dtw: usize,
    pub pruned_by_order: usize,
    pub pruned_by_bound: usize,
    pub abandoned: usize,
    /// P2 as a fraction: motions that did not need a full cDTW / motions searched.
    pub pruning_power: f64,
    pub elapsed_ms: f64,
}

/// A scan's answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScanResult {
    pub matches: Vec<Match>,
    pub stats: ScanStats,
    /// One per motion of the index.
    pub outcomes: Vec<Outcome>,
    /// False for the paper's approximate mode.
    pub exact: bool,
    pub cancelled: bool,
}

/// The worker threads for `requested` (0: one per core).
fn thread_count(requested: usize) -> usize {
    if requested > 0 {
        return requested;
    }
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs one query against the index.
pub fn scan(
    index: &SearchIndex,
    query: &MotionFeatures,
    options: &ScanOptions,
    cancel: &AtomicBool,
    sink: &dyn ScanSink,
) -> Result<ScanResult, SearchError> {
    let started = Instant::now();
    check_query(index, query, options)?;
    let weights = checked_weights(options, index.curve_names.len())?;
    let candidates: Vec<usize> = (0..index.len())
        .filter(|i| !options.exclude.contains(i))
        .collect();
    if candidates.is_empty() {
        return Err(SearchError::EmptyLibrary);
    }
    let setup = Setup::new(index, query, options, weights);
    let mut outcomes = vec![
        Outcome {
            stage: Stage::Excluded,
            lower_bound: 0.0,
            distance: None,
        };
        index.len()
    ];
    let best = Best::new(options.kind, setup.range_threshold);
    let run = match options.bound {
        BoundMode::None => brute::brute_force,
        BoundMode::LowePaper => sequential::sequential_scan,
        _ => ordered::ordered_scan,
    };
    let cancelled = run(&setup, &candidates, &best, &mut outcomes, cancel, sink);
    let mut matches = best.into_sorted();
    for m in &mut matches {
        if let Some(o) = outcomes.get(m.motion) {
            m.lower_bound = o.lower_bound;
        }
    }
    let stats = ScanStats::of(&outcomes, candidates.len(), started);
    Ok(ScanResult {
        matches,
        stats,
        outcomes,
        exact: options.bound.is_exact(),
        cancelled,
    })
}

/// The per-curve lower bounds the ordered scan holds for candidate `c` once every visit bound
/// has run (as for a candidate whose distance it computed, SPEC §4, §8): the first pass's,
/// raised by the visit bounds, in the scan's own arithmetic (the first-pass table's steps
/// among it). Their weighted sum is the bound the scan reports for such a candidate. None when
/// the query does not fit the index, `c` is not a motion of it, or the mode runs no ordered
/// scan. For showing and checking a listed match's bound (the explorer's comparison).
pub fn visited_bounds(
    index: &SearchIndex,
    query: &MotionFeatures,
    options: &ScanOptions,
    c: usize,
) -> Option<Vec<f64>> {
    check_query(index, query, options).ok()?;
    if matches!(options.bound, BoundMode::None | BoundMode::LowePaper) || options.dependent {
        return None;
    }
    let weights = checked_weights(options, index.curve_names.len()).ok()?;
    let setup = Setup::new(index, query, options, weights);
    let candidate = index.motions.get(c)?;
    let mut own = vec![0.0; index.curve_names.len()];
    if setup.stages.reads_table() {
        setup.first_pass_bounds(index.first_pass(), c, &mut own, f64::INFINITY);
    } else {
        setup.feature_bounds(candidate, &mut own);
    }
    let mut kept = setup::VisitTerms::default();
    setup.tighten(c, candidate, &mut own, f64::INFINITY, &mut kept);
    Some(own)
}

/// Checks that the index can be searched and that the query and options fit it.
fn check_query(
    index: &SearchIndex,
    query: &MotionFeatures,
    options: &ScanOptions,
) -> Result<(), SearchError> {
    index.params.validate()?;
    if index.is_empty() {
        return Err(SearchError::EmptyLibrary);
    }
    let curves = index.curve_names.len();
    if curves == 0 {
        return Err(SearchError::Parameter(
            "the index has no curves to compare".into(),
        ));
    }
    if query.curve_count() != curves {
        return Err(SearchError::CurveMismatch {
            query: format!("{} curves", query.curve_count()),
            library: format!("{curves} curves"),
        });
    }
    if query
        .curves
        .iter()
        .any(|c| c.values.len() != index.params.length)
    {
        return Err(SearchError::Parameter(
            "the query is not at the index's working length".into(),
        ));
    }
    if let QueryKind::Nearest(0) = options.kind {
        return Err(SearchError::Parameter("k must be at least 1".into()));
    }
    if !(options.delta.is_finite() && options.delta >= 0.0) {
        return Err(SearchError::Parameter(format!(
            "delta {} must be a non-negative number of degrees",
            options.delta
        )));
    }
    Ok(())
}

/// The per-curve weights of `options` (all 1 by default), checked against `curves`.
fn checked_weights(options: &ScanOptions, curves: usize) -> Result<Vec<f64>, SearchError> {
    match &options.weights {
        Some(w) if w.len() != curves => Err(SearchError::Parameter(format!(
            "{} weights for {curves} curves",
            w.len()
        ))),
        Some(w) if w.iter().any(|x| !(x.is_finite() && *x >= 0.0)) => Err(SearchError::Parameter(
            "weights must be non-negative".into(),
        )),
        Some(w) => Ok(w.clone()),
        None => Ok(vec![1.0; curves]),
    }
}

impl ScanStats {
    /// The counts of `outcomes` over `searched` candidates, timed from `started`.
    fn of(outcomes: &[Outcome], searched: usize, started: Instant) -> Self {
        let count = |stage: Stage| outcomes.iter().filter(|o| o.stage == stage).count();
        let full_dtw = count(Stage::Computed);
        Self {
            motions: searched,
            full_dtw,
            pruned_by_order: count(Stage::PrunedByOrder),
            pruned_by_bound: count(Stage::PrunedByBound),
            abandoned: count(Stage::Abandoned),
            pruning_power: (searched - full_dtw.min(searched)) as f64 / searched as f64,
            elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::params::IndexParams;

    #[test]
    fn an_index_without_curves_is_an_error_for_every_mode() {
        let none = || MotionFeatures { curves: Vec::new() };
        let index =
            SearchIndex::from_motions(IndexParams::default(), Vec::new(), vec![none(), none()]);
        for bound in [
            BoundMode::None,
            BoundMode::Cascade,
            BoundMode::Keogh,
            BoundMode::LowePaper,
        ] {
            let options = ScanOptions {
                bound,
                ..ScanOptions::default()
            };
            let result = scan(&index, &none(), &options, &AtomicBool::new(false), &NoSink);
            assert!(
                matches!(&result, Err(SearchError::Parameter(m)) if m.contains("no curves")),
                "{bound:?}: {result:?}"
            );
        }
    }

    #[test]
    fn visited_bounds_sum_to_the_bound_the_scan_reports_for_a_computed_candidate() {
        let params = IndexParams {
            length: 40,
            ..IndexParams::default()
        };
        let mut rng = crate::rng::SplitMix64::new(3);
        let motion = |rng: &mut crate::rng::SplitMix64| MotionFeatures {
            curves: (0..3)
                .map(|_| {
                    let mut x = 0.0;
                    let values = (0..40)
                        .map(|_| {
                            x += rng.below(2001) as f64 / 100.0 - 10.0;
                            x
                        })
                        .collect();
                    crate::search::index::CurveFeatures::new(values, &params)
                })
                .collect(),
        };
        let motions = (0..30).map(|_| motion(&mut rng)).collect();
        let names = ["a", "b", "c"].map(String::from).to_vec();
        let index = SearchIndex::from_motions(params, names, motions);
        let mut computed = 0;
        for cost in [CostMode::Paper, CostMode::Abs, CostMode::Squared] {
            for bound in [BoundMode::Cascade, BoundMode::Keogh, BoundMode::Kim] {
                let options = ScanOptions {
                    kind: QueryKind::Nearest(4),
                    bound,
                    cost,
                    exclude: vec![0],
                    ..ScanOptions::default()
                };
                let query = &index.motions[0];
                let cancel = AtomicBool::new(false);
                let Ok(result) = scan(&index, query, &options, &cancel, &NoSink) else {
                    panic!("{cost:?} {bound:?}: the scan runs");
                };
                for (c, o) in result.outcomes.iter().enumerate() {
                    if o.stage != Stage::Computed {
                        continue;
                    }
                    computed += 1;
                    let own = visited_bounds(&index, query, &options, c).unwrap_or_default();
                    let total: f64 = own.iter().sum();
                    assert_eq!(total, o.lower_bound, "{cost:?} {bound:?} candidate {c}");
                }
            }
        }
        assert!(computed >= 9 * 4, "{computed} computed candidates");
        // No bound for a motion the index does not have.
        let options = ScanOptions::default();
        assert_eq!(
            visited_bounds(&index, &index.motions[0], &options, 99),
            None
        );
    }

    #[test]
    fn a_huge_k_returns_every_candidate_for_every_exact_mode() {
        // k times the pilot pool overflowed (a debug build panicked).
        let params = IndexParams {
            length: 16,
            ..IndexParams::default()
        };
        let motion = |shift: f64| MotionFeatures {
            curves: vec![crate::search::index::CurveFeatures::new(
                (0..16)
                    .map(|i| (f64::from(i) * 0.7 + shift).sin() * 20.0)
                    .collect(),
                &params,
            )],
        };
        let motions = (0..6).map(|i| motion(f64::from(i))).collect();
        let index = SearchIndex::from_motions(params, vec!["a".into()], motions);
        for bound in [BoundMode::Cascade, BoundMode::Kim, BoundMode::Keogh] {
            let options = ScanOptions {
                kind: QueryKind::Nearest(usize::MAX / 4),
                bound,
                exclude: vec![0],
                ..ScanOptions::default()
            };
            let query = &index.motions[0];
            let result = scan(&index, query, &options, &AtomicBool::new(false), &NoSink);
            let matches = result.map(|r| r.matches.len());
            assert_eq!(matches, Ok(5), "{bound:?}");
        }
    }
}
