//! The first-pass table is built with the index and stored with it: opening a saved index, or
//! a library's unchanged index, and querying it builds none (counted per process, so this file
//! holds one test).

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::eval::scale::{ScaleConfig, build_index, query_variants};
use mocurve::library::cache::{FeatureCache, IndexFile};
use mocurve::library::{Library, LoadOptions};
use mocurve::search::index::first_pass_builds;
use mocurve::search::{IndexParams, NoSink, QueryKind, ScanOptions, scan};
use std::path::Path;
use std::sync::atomic::AtomicBool;

#[test]
fn no_query_builds_the_first_pass_table_of_a_stored_index() {
    let never = AtomicBool::new(false);
    let options = ScanOptions {
        kind: QueryKind::Nearest(3),
        threads: 2,
        ..ScanOptions::default()
    };
    // A generated library: one build, with the index; none for its queries once saved.
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo");
    let library = Library::load(&demo, &LoadOptions::default(), &|_| {});
    let sources: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
    let config = ScaleConfig {
        count: 2000,
        queries: 3,
        ..ScaleConfig::default()
    };
    let before = first_pass_builds();
    let index = build_index(&sources, &config).unwrap();
    assert_eq!(first_pass_builds(), before + 1, "built with the index");
    let dir = tempfile::tempdir().unwrap();
    mocurve::eval::scale_save::save(&index, dir.path()).unwrap();
    assert_eq!(first_pass_builds(), before + 1, "saving builds none");
    let saved = IndexFile::open(&dir.path().join("index.arrow"), false).unwrap();
    for query in query_variants(&sources, &config) {
        let a = scan(&saved.index, &query, &options, &never, &NoSink).unwrap();
        let b = scan(&index, &query, &options, &never, &NoSink).unwrap();
        assert_eq!(a.matches.len(), 3);
        assert_eq!(
            a.matches
                .iter()
                .map(|m| (m.motion, m.distance))
                .collect::<Vec<_>>(),
            b.matches
                .iter()
                .map(|m| (m.motion, m.distance))
                .collect::<Vec<_>>()
        );
    }
    assert_eq!(first_pass_builds(), before + 1, "queries build none");
    // A library's index: the cold open builds the table (with the index it writes), a warm
    // open reads it, and queries of either build no other.
    let data = match common::mocap_dir() {
        Some(dir) => dir,
        None => demo,
    };
    let cache_dir = tempfile::tempdir().unwrap();
    let cache = FeatureCache::new(cache_dir.path());
    let params = IndexParams::default();
    let cold = cache.open(&data, &LoadOptions::default(), params).unwrap();
    assert!(cold.report.written);
    let after_cold = first_pass_builds();
    assert_eq!(after_cold, before + 2, "the cold open's write built it");
    let warm = cache.open(&data, &LoadOptions::default(), params).unwrap();
    assert_eq!(warm.report.rebuilt, None);
    assert_eq!(warm.index, cold.index);
    for q in [0, warm.index.len() / 2] {
        let query = warm.index.motions[q].clone();
        let a = scan(&warm.index, &query, &options, &never, &NoSink).unwrap();
        let b = scan(&cold.index, &query, &options, &never, &NoSink).unwrap();
        assert_eq!(a.matches, b.matches);
    }
    assert_eq!(warm.index.first_pass(), cold.index.first_pass());
    assert_eq!(
        first_pass_builds(),
        after_cold,
        "the warm open and its queries built none"
    );
}
