//! The persistent feature index: reused when nothing changed, rebuilt when corrupt, truncated
//! or of another version, updated for changed, new and deleted clips, safe with two writers,
//! and never written into the data folder.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::library::cache::{CacheError, FeatureCache};
use mocurve::library::{Library, LoadOptions};
use mocurve::search::{IndexParams, SearchIndex};
use std::path::Path;

fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    names
}

#[test]
fn a_warm_open_reuses_everything_and_equals_a_fresh_load() {
    let data = tempfile::tempdir().unwrap();
    let cache_dir = tempfile::tempdir().unwrap();
    common::write_demo_files(data.path(), &common::SOME_DEMO);
    let before = listing(data.path());
    let cache = FeatureCache::new(cache_dir.path());
    let params = IndexParams::default();
    let cold = cache
        .open(data.path(), &LoadOptions::default(), params)
        .unwrap();
    assert_eq!(cold.report.rebuilt, Some(CacheError::Missing));
    assert_eq!((cold.report.parsed, cold.report.reused), (4, 0));
    assert!(cold.report.written);
    assert!(cache.file_for(data.path()).is_file());
    let warm = cache
        .open(data.path(), &LoadOptions::default(), params)
        .unwrap();
    assert_eq!(warm.report.rebuilt, None);
    assert_eq!((warm.report.parsed, warm.report.reused), (0, 4));
    assert_eq!(warm.report.features_built, 0);
    assert!(!warm.report.written);
    // The same as loading the files and building the index afresh.
    let library = Library::load(data.path(), &LoadOptions::default(), &|_| {});
    let curves: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
    let fresh = SearchIndex::build(&curves, params).unwrap();
    assert_eq!(warm.index, fresh);
    assert_eq!(cold.index, fresh);
    for (entry, clip) in warm.entries.iter().zip(&library.clips) {
        assert_eq!(entry.path, clip.motion.source);
        assert_eq!(entry.curves, clip.curves);
    }
    // Nothing was written beside the data.
    assert_eq!(listing(data.path()), before);
    // New parameters rebuild the features, not the curves.
    let other = IndexParams {
        epsilon: 0.35,
        ..params
    };
    let moved = cache
        .open(data.path(), &LoadOptions::default(), other)
        .unwrap();
    assert_eq!((moved.report.parsed, moved.report.features_built), (0, 4));
    assert_eq!(moved.index.params, other);
}

// A damaged, truncated, older or foreign index file: tests/index_arrow.rs.

#[test]
fn changed_new_deleted_and_broken_clips_are_picked_up() {
    let data = tempfile::tempdir().unwrap();
    let cache_dir = tempfile::tempdir().unwrap();
    common::write_demo_files(data.path(), &common::SOME_DEMO);
    std::fs::write(data.path().join("broken.bvh"), "HIERARCHY\nROOT Hips\n{\n").unwrap();
    let cache = FeatureCache::new(cache_dir.path());
    let params = IndexParams::default();
    let first = cache
        .open(data.path(), &LoadOptions::default(), params)
        .unwrap();
    assert_eq!(first.entries.len(), 4);
    assert_eq!(first.failures.len(), 1);
    // A broken file is remembered: not parsed again while it is unchanged, still listed.
    let second = cache
        .open(data.path(), &LoadOptions::default(), params)
        .unwrap();
    assert_eq!(second.report.parsed, 0);
    assert_eq!(second.failures.len(), 1);
    assert_eq!(second.failures[0].error, first.failures[0].error);
    // Change one clip (another take's text), delete one, add one.
    let wave = mocurve::library::demo::FILES
        .iter()
        .find(|(n, _)| *n == "wave_big_001.bvh")
        .unwrap()
        .1;
    std::fs::write(data.path().join("run_fast_001.bvh"), wave).unwrap();
    std::fs::remove_file(data.path().join("bow_slow_001.bvh")).unwrap();
    common::write_demo_files(data.path(), &["squat_noisy_001.bvh"]);
    let third = cache
        .open(data.path(), &LoadOptions::default(), params)
        .unwrap();
    assert_eq!(third.report.parsed, 2, "the changed and the new clip");
    assert_eq!(third.report.reused, 3, "two clips and the broken file");
    assert_eq!(third.report.dropped, 1);
    assert_eq!(third.entries.len(), 4);
    let library = Library::load(data.path(), &LoadOptions::default(), &|_| {});
    for (entry, clip) in third.entries.iter().zip(&library.clips) {
        assert_eq!(entry.path, clip.motion.source);
        assert_eq!(entry.curves, clip.curves, "{}", entry.path.display());
    }
}

#[test]
fn two_writers_at_once_never_leave_a_broken_index() {
    let data = tempfile::tempdir().unwrap();
    let cache_dir = tempfile::tempdir().unwrap();
    common::write_demo_files(data.path(), &common::SOME_DEMO);
    let cache = FeatureCache::new(cache_dir.path());
    let file = cache.file_for(data.path());
    std::thread::scope(|s| {
        for t in 0..2 {
            let (cache, data, file) = (&cache, data.path(), &file);
            s.spawn(move || {
                for round in 0..12 {
                    // Force a write each round: a new epsilon, or a removed index file.
                    let params = IndexParams {
                        epsilon: 0.1 + 0.01 * (round * 2 + t) as f64,
                        ..IndexParams::default()
                    };
                    if round % 3 == 0 {
                        let _ = std::fs::remove_file(file);
                    }
                    let opened = cache.open(data, &LoadOptions::default(), params).unwrap();
                    assert_eq!(opened.entries.len(), 4);
                    // Whatever a reader finds is whole: decoded, or absent.
                    if let Some(reason) = &opened.report.rebuilt {
                        assert!(
                            matches!(reason, CacheError::Missing),
                            "thread {t} round {round}: {reason}"
                        );
                    }
                }
            });
        }
    });
    let last = cache
        .open(data.path(), &LoadOptions::default(), IndexParams::default())
        .unwrap();
    assert!(last.report.rebuilt.is_none() || last.report.rebuilt == Some(CacheError::Missing));
    let leftovers: Vec<String> = listing(cache_dir.path())
        .into_iter()
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn query_answers_the_same_through_the_index() {
    let data = tempfile::tempdir().unwrap();
    let cache_dir = tempfile::tempdir().unwrap();
    let names: Vec<&str> = mocurve::library::demo::FILES
        .iter()
        .map(|(n, _)| *n)
        .collect();
    common::write_demo_files(data.path(), &names);
    std::fs::write(
        data.path().join("labels.csv"),
        mocurve::library::demo::LABELS,
    )
    .unwrap();
    let query = data.path().join("walk_normal_001.bvh");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "query",
            "--library",
            data.path().to_str().unwrap(),
            "--query",
            query.to_str().unwrap(),
            "-k",
            "5",
            "--json",
        ];
        args.extend_from_slice(extra);
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_mocurve"))
            .args(&args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let dir = cache_dir.path().to_str().unwrap();
    let fresh = run(&["--no-cache"]);
    let cold = run(&["--cache-dir", dir]);
    let warm = run(&["--cache-dir", dir]);
    assert_eq!(fresh["stats"]["index"], serde_json::Value::Null);
    assert_eq!(cold["stats"]["index"]["parsed"], 35);
    assert_eq!(warm["stats"]["index"]["reused"], 35);
    assert_eq!(warm["stats"]["index"]["parsed"], 0);
    assert_eq!(fresh["matches"], cold["matches"]);
    assert_eq!(fresh["matches"], warm["matches"]);
    assert_eq!(warm["matches"][0]["label"], "walk");
}
