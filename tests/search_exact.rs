//! Exactness on real data: every exact bound returns brute force's ranked list (ties aside),
//! with every bandai1 clip as the query in turn. The paper's bound is measured, not trusted.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::library::{Library, LoadOptions};
use mocurve::search::{
    BoundMode, CostMode, IndexParams, NoSink, QueryKind, ScanOptions, SearchIndex, scan,
};
use std::sync::atomic::AtomicBool;

fn same_ranking(a: &[mocurve::search::Match], b: &[mocurve::search::Match]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            let tol = 1e-9 * x.distance.abs().max(1.0);
            (x.distance - y.distance).abs() <= tol
        })
}

/// The ranked answer and the number of full cDTWs it took.
fn run(
    index: &SearchIndex,
    q: usize,
    k: usize,
    bound: BoundMode,
    cost: CostMode,
) -> (Vec<mocurve::search::Match>, usize) {
    let options = ScanOptions {
        kind: QueryKind::Nearest(k),
        bound,
        cost,
        exclude: vec![q],
        ..ScanOptions::default()
    };
    let result = scan(
        index,
        &index.motions[q],
        &options,
        &AtomicBool::new(false),
        &NoSink,
    )
    .unwrap();
    assert_eq!(result.exact, bound.is_exact());
    (result.matches, result.stats.full_dtw)
}

#[test]
fn every_exact_bound_returns_the_brute_force_ranking() {
    let Some(dir) = common::mocap_dir() else {
        return;
    };
    let library = Library::load(&dir.join("bandai1"), &LoadOptions::default(), &|_| {});
    let curves: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
    assert_eq!(curves.len(), 174);
    let exact = [
        BoundMode::Kim,
        BoundMode::Keogh,
        BoundMode::Lowe,
        BoundMode::LoweSeg,
        BoundMode::Cascade,
    ];
    for length in [32, 128, 512] {
        let params = IndexParams {
            length,
            ..IndexParams::default()
        };
        let index = SearchIndex::build(&curves, params).unwrap();
        let mut paper_misses = [0usize; 2];
        let mut pruned = vec![0usize; exact.len()];
        for q in 0..index.len() {
            let (truth, _) = run(&index, q, 5, BoundMode::None, CostMode::Paper);
            assert_eq!(truth.len(), 5);
            assert!(truth.iter().all(|m| m.motion != q));
            for (bi, &bound) in exact.iter().enumerate() {
                for k in [1, 5] {
                    let (got, full) = run(&index, q, k, bound, CostMode::Paper);
                    assert!(
                        same_ranking(&got, &truth[..k]),
                        "length {length}, query {q}, k {k}, {}: {got:?} vs {:?}",
                        bound.name(),
                        &truth[..k]
                    );
                    if k == 1 {
                        pruned[bi] += index.len() - 1 - full;
                    }
                }
            }
            for (slot, k) in [1, 5].into_iter().enumerate() {
                let (got, _) = run(&index, q, k, BoundMode::LowePaper, CostMode::Paper);
                if !same_ranking(&got, &truth[..k]) {
                    paper_misses[slot] += 1;
                }
            }
        }
        let n = index.len();
        let rates: Vec<String> = exact
            .iter()
            .zip(&pruned)
            .map(|(b, p)| {
                format!(
                    "{} {:.1}%",
                    b.name(),
                    100.0 * *p as f64 / (n * (n - 1)) as f64
                )
            })
            .collect();
        eprintln!(
            "length {length}: lowe-paper differs from brute force for {} of {n} queries at k=1, {} at k=5; P2 (k=1): {}",
            paper_misses[0],
            paper_misses[1],
            rates.join(", ")
        );
    }
}

#[test]
fn exact_bounds_hold_for_the_other_costs_too() {
    let Some(dir) = common::mocap_dir() else {
        return;
    };
    let library = Library::load(&dir.join("bandai1"), &LoadOptions::default(), &|_| {});
    let curves: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
    let index = SearchIndex::build(
        &curves,
        IndexParams {
            length: 64,
            ..IndexParams::default()
        },
    )
    .unwrap();
    for cost in [CostMode::Abs, CostMode::Squared] {
        for q in (0..index.len()).step_by(7) {
            let (truth, _) = run(&index, q, 3, BoundMode::None, cost);
            for bound in [
                BoundMode::Kim,
                BoundMode::Keogh,
                BoundMode::Lowe,
                BoundMode::LoweSeg,
                BoundMode::Cascade,
            ] {
                let (got, _) = run(&index, q, 3, bound, cost);
                assert!(
                    same_ranking(&got, &truth),
                    "{} {}: {got:?} vs {truth:?}",
                    cost.name(),
                    bound.name()
                );
            }
        }
    }
}

#[test]
fn range_queries_return_what_brute_force_returns() {
    let Some(dir) = common::mocap_dir() else {
        return;
    };
    let library = Library::load(&dir.join("bandai1"), &LoadOptions::default(), &|_| {});
    let curves: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
    let index = SearchIndex::build(
        &curves,
        IndexParams {
            length: 64,
            ..IndexParams::default()
        },
    )
    .unwrap();
    let mut total = 0;
    for q in (0..index.len()).step_by(5) {
        let run = |bound| {
            let options = ScanOptions {
                kind: QueryKind::Range,
                bound,
                delta: 8.0,
                exclude: vec![q],
                ..ScanOptions::default()
            };
            scan(
                &index,
                &index.motions[q],
                &options,
                &AtomicBool::new(false),
                &NoSink,
            )
            .unwrap()
            .matches
        };
        let truth = run(BoundMode::None);
        let limit = 8.0 * 64.0 * 10.0;
        assert!(truth.iter().all(|m| m.distance <= limit));
        total += truth.len();
        for bound in [
            BoundMode::Kim,
            BoundMode::Keogh,
            BoundMode::Lowe,
            BoundMode::LoweSeg,
            BoundMode::Cascade,
        ] {
            let got = run(bound);
            let ids = |v: &[mocurve::search::Match]| v.iter().map(|m| m.motion).collect::<Vec<_>>();
            assert_eq!(ids(&got), ids(&truth), "query {q}, {}", bound.name());
        }
    }
    assert!(total > 20, "the range holds some motions: {total}");
}
