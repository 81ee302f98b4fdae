//! Exactness of the ordered scan's wide visits (SPEC §8): on the §9 set at 256, where the
//! bounds leave many candidates to visit and the scan takes them 8 at a time through the wide
//! kernel, every exact bound returns brute force's ranking, on 1 and 2 threads, three costs.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::eval::dataset::build_set;
use mocurve::library::{Library, LoadOptions};
use mocurve::search::{
    BoundMode, CostMode, IndexParams, Match, NoSink, QueryKind, ScanOptions, SearchIndex, scan,
};
use std::sync::atomic::AtomicBool;

fn run(
    index: &SearchIndex,
    q: usize,
    k: usize,
    bound: BoundMode,
    cost: CostMode,
    threads: usize,
) -> Vec<Match> {
    let options = ScanOptions {
        kind: QueryKind::Nearest(k),
        bound,
        cost,
        threads,
        exclude: vec![q],
        ..ScanOptions::default()
    };
    scan(
        index,
        &index.motions[q],
        &options,
        &AtomicBool::new(false),
        &NoSink,
    )
    .unwrap()
    .matches
}

#[test]
fn wide_visits_return_the_brute_force_ranking_on_the_spec9_set() {
    let Some(dir) = common::mocap_dir() else {
        return;
    };
    let library = Library::load(&dir.join("bandai1"), &LoadOptions::default(), &|_| {});
    let clips: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
    let length = 256;
    let set: Vec<_> = build_set(&clips, 270, length, 1)
        .into_iter()
        .map(|m| m.curves)
        .collect();
    let params = IndexParams {
        length,
        ..IndexParams::default()
    };
    let index = SearchIndex::build(&set, params).unwrap();
    for cost in [CostMode::Paper, CostMode::Abs, CostMode::Squared] {
        for q in (0..index.len()).step_by(27) {
            let truth = run(&index, q, 5, BoundMode::None, cost, 1);
            for bound in [BoundMode::Kim, BoundMode::Keogh, BoundMode::Cascade] {
                for (k, threads) in [(1, 1), (5, 1), (1, 2), (5, 2)] {
                    let got = run(&index, q, k, bound, cost, threads);
                    assert_eq!(got.len(), k);
                    for (x, y) in got.iter().zip(&truth) {
                        assert!(
                            (x.distance - y.distance).abs() <= 1e-9 * y.distance.abs().max(1.0),
                            "{cost:?} {bound:?} query {q} k {k} threads {threads}: {got:?} vs {truth:?}"
                        );
                    }
                }
            }
        }
    }
}
