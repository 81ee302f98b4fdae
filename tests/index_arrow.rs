//! The feature index as Arrow IPC columns: a damaged, truncated, older (Arrow or postcard) or
//! foreign file is detected and rebuilt; a saved index (`scale --save-index`) opened with its
//! curves read on demand answers every bound mode as the in-memory index does; a damaged
//! curve row or table block is caught when read; `query --index` from the command line.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::eval::scale::{ScaleConfig, build_index, query_variants};
use mocurve::library::cache::{CacheError, FeatureCache, IndexFile, LEGACY_MAGIC, format_tag};
use mocurve::library::{Library, LoadOptions};
use mocurve::search::{BoundMode, NoSink, QueryKind, ScanOptions, SearchIndex, scan};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

fn demo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo")
}

/// Replaces every occurrence of `from` in `bytes` by `to` (same length); returns how many.
fn replace_all(bytes: &mut [u8], from: &[u8], to: &[u8]) -> usize {
    assert_eq!(from.len(), to.len());
    let mut n = 0;
    let mut at = 0;
    while let Some(i) = bytes[at..].windows(from.len()).position(|w| w == from) {
        bytes[at + i..at + i + to.len()].copy_from_slice(to);
        at += i + to.len();
        n += 1;
    }
    n
}

#[test]
fn a_damaged_index_is_detected_and_rebuilt() {
    let data = tempfile::tempdir().unwrap();
    let cache_dir = tempfile::tempdir().unwrap();
    common::write_demo_files(data.path(), &common::SOME_DEMO);
    let cache = FeatureCache::new(cache_dir.path());
    let params = mocurve::search::IndexParams::default();
    let good = cache
        .open(data.path(), &LoadOptions::default(), params)
        .unwrap();
    let file = cache.file_for(data.path());
    let intact = std::fs::read(&file).unwrap();
    assert_eq!(&intact[..6], b"ARROW1");
    type Damage = (&'static str, fn(&mut Vec<u8>), fn(&CacheError) -> bool);
    let damages: [Damage; 7] = [
        (
            "flipped byte",
            |b| {
                let at = b.len() / 2;
                b[at] ^= 0x5a;
            },
            |e| *e == CacheError::Checksum,
        ),
        (
            "flipped byte in the first record batch's data",
            |b| {
                let at = b.len() / 5;
                b[at] ^= 0x01;
            },
            |e| *e == CacheError::Checksum,
        ),
        (
            "truncated",
            |b| b.truncate(b.len() * 2 / 3),
            |e| matches!(e, CacheError::Truncated { .. }),
        ),
        (
            "older version",
            |b| {
                let (now, old) = (format_tag(6), format_tag(5));
                assert_eq!(replace_all(b, now.as_bytes(), old.as_bytes()), 2);
            },
            |e| *e == CacheError::Version { found: 5 },
        ),
        (
            "the postcard format of version 5",
            |b| {
                b.truncate(64);
                b[..8].copy_from_slice(LEGACY_MAGIC);
                b[8..12].copy_from_slice(&5u32.to_le_bytes());
            },
            |e| *e == CacheError::Version { found: 5 },
        ),
        (
            "not an index",
            |b| b[..8].copy_from_slice(b"GARBAGE!"),
            |e| *e == CacheError::Magic,
        ),
        ("empty", |b| b.clear(), |e| *e == CacheError::Magic),
    ];
    for (what, damage, expected) in damages {
        let mut bytes = intact.clone();
        damage(&mut bytes);
        std::fs::write(&file, &bytes).unwrap();
        let opened = cache
            .open(data.path(), &LoadOptions::default(), params)
            .unwrap();
        let reason = opened.report.rebuilt.clone().expect(what);
        assert!(expected(&reason), "{what}: {reason}");
        assert_eq!(opened.report.parsed, 4, "{what}: every clip parsed again");
        assert_eq!(opened.index, good.index, "{what}");
        let again = cache
            .open(data.path(), &LoadOptions::default(), params)
            .unwrap();
        assert_eq!(
            again.report.rebuilt, None,
            "{what}: the rebuilt index is good"
        );
        assert_eq!(std::fs::read(&file).unwrap().len(), intact.len(), "{what}");
    }
}

/// A generated library of `count` variants of the demo clips, its queries, and its index
/// saved in `dir`.
fn saved_library(count: usize, dir: &Path) -> (SearchIndex, Vec<mocurve::search::MotionFeatures>) {
    let library = Library::load(&demo(), &LoadOptions::default(), &|_| {});
    let sources: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
    let config = ScaleConfig {
        count,
        queries: 4,
        ..ScaleConfig::default()
    };
    let index = build_index(&sources, &config).unwrap();
    let saved = mocurve::eval::scale_save::save(&index, dir).unwrap();
    assert!(saved.ratio < 2.5, "{} x the curves", saved.ratio);
    (index, query_variants(&sources, &config))
}

#[test]
fn a_saved_index_read_on_demand_answers_as_the_in_memory_index() {
    let dir = tempfile::tempdir().unwrap();
    let (memory, queries) = saved_library(5000, dir.path());
    let file = dir.path().join("index.arrow");
    let lean = IndexFile::open(&file, false).unwrap();
    let full = IndexFile::open(&file, true).unwrap();
    assert_eq!(lean.index.len(), 5000);
    assert_eq!(lean.index.params, memory.params);
    assert_eq!(lean.files[42], PathBuf::from("variant-000042"));
    // The stored first-pass table is the built one (its curves in steps are not stored).
    let (stored, built) = (lean.index.first_pass(), memory.first_pass());
    assert_eq!(stored.ends.len(), built.ends.len());
    for (a, b) in stored.ends.iter().zip(&built.ends) {
        assert!(a == b || (a.is_nan() && b.is_nan()));
    }
    assert_eq!(
        (&stored.mean, &stored.upper, &stored.lower),
        (&built.mean, &built.upper, &built.lower)
    );
    assert_eq!(
        (
            &stored.summary_mean,
            &stored.summary_upper,
            &stored.summary_lower
        ),
        (
            &built.summary_mean,
            &built.summary_upper,
            &built.summary_lower
        )
    );
    assert_eq!((stored.origin, stored.step), (built.origin, built.step));
    assert!(stored.values.is_empty());
    let never = AtomicBool::new(false);
    let modes = [
        BoundMode::Cascade,
        BoundMode::None,
        BoundMode::Kim,
        BoundMode::Keogh,
        BoundMode::Lowe,
        BoundMode::LoweSeg,
    ];
    for (q, query) in queries.iter().enumerate() {
        for bound in modes {
            let kind = [
                QueryKind::Nearest(1),
                QueryKind::Nearest(5),
                QueryKind::Range,
            ][q % 3];
            let options = ScanOptions {
                kind,
                bound,
                delta: 4.0,
                threads: 2,
                ..ScanOptions::default()
            };
            let saved = if matches!(bound, BoundMode::Lowe | BoundMode::LoweSeg) {
                &full.index
            } else {
                &lean.index
            };
            let a = scan(&memory, query, &options, &never, &NoSink).unwrap();
            let b = scan(saved, query, &options, &never, &NoSink).unwrap();
            let answers = |r: &mocurve::search::ScanResult| -> Vec<(usize, f64)> {
                r.matches.iter().map(|m| (m.motion, m.distance)).collect()
            };
            assert_eq!(answers(&a), answers(&b), "query {q} {bound:?}");
            assert!(
                kind == QueryKind::Range || !a.matches.is_empty(),
                "query {q} {bound:?}"
            );
        }
    }
    assert!(lean.index.motions.load_error().is_none());
    // The cascade reads the curves of a fraction of the motions.
    let fresh = IndexFile::open(&file, false).unwrap();
    let options = ScanOptions {
        kind: QueryKind::Nearest(1),
        threads: 2,
        ..ScanOptions::default()
    };
    scan(&fresh.index, &queries[0], &options, &never, &NoSink).unwrap();
    let read = fresh.index.motions.capacity();
    assert!(read > 0 && read < 5000 / 4, "{read}");
    // Every motion read on demand is the in-memory one (the simplified shapes too).
    for c in (0..5000).step_by(97) {
        assert_eq!(
            full.index.motions.get(c),
            memory.motions.get(c),
            "motion {c}"
        );
        let lean_motion = lean.index.motions.get(c).unwrap();
        for (a, b) in lean_motion.curves.iter().zip(&memory.motions[c].curves) {
            assert_eq!((&a.values, &a.envelope), (&b.values, &b.envelope));
        }
    }
}

#[test]
fn damage_in_a_saved_index_is_caught_where_it_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let (memory, queries) = saved_library(300, dir.path());
    let file = dir.path().join("index.arrow");
    let intact = std::fs::read(&file).unwrap();
    // A byte of motion 123's curves, found by its values.
    let first = memory.motions[123].curves[0].values[0].to_le_bytes();
    let second = memory.motions[123].curves[0].values[1].to_le_bytes();
    let pattern: Vec<u8> = first.iter().chain(&second).copied().collect();
    let at = intact
        .windows(16)
        .position(|w| w == pattern.as_slice())
        .unwrap();
    let mut bytes = intact.clone();
    bytes[at + 3] ^= 0x10;
    std::fs::write(&file, &bytes).unwrap();
    // The open reads the table and the identity, not the curves: it succeeds.
    let opened = IndexFile::open(&file, false).unwrap();
    assert!(opened.index.motions.get(122).is_some());
    assert!(opened.index.motions.get(123).is_none());
    let error = opened.index.motions.load_error().unwrap();
    assert!(
        error.contains("index.arrow") && error.contains("motion 123") && error.contains("checksum"),
        "{error}"
    );
    // Brute force reads every motion: the damage is reported, not answered around.
    let never = AtomicBool::new(false);
    let options = ScanOptions {
        kind: QueryKind::Nearest(1),
        bound: BoundMode::None,
        ..ScanOptions::default()
    };
    let opened = IndexFile::open(&file, false).unwrap();
    scan(&opened.index, &queries[0], &options, &never, &NoSink).unwrap();
    assert!(opened.index.motions.load_error().is_some());
    // A damaged table block (LB_Kim's ends of motion 7) fails the open, naming the file.
    let table = memory.first_pass();
    let ends: Vec<u8> = table.ends[2 * 10 * 7..2 * 10 * 7 + 2]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let at = intact
        .windows(16)
        .position(|w| w == ends.as_slice())
        .unwrap();
    let mut bytes = intact.clone();
    bytes[at] ^= 0x01;
    std::fs::write(&file, &bytes).unwrap();
    let error = IndexFile::open(&file, false).unwrap_err();
    assert_eq!(error.cause, CacheError::Checksum);
    assert!(error.to_string().contains("index.arrow"), "{error}");
    // The file replaced underneath an open reader: the reader keeps the file it opened.
    std::fs::write(&file, &intact).unwrap();
    let opened = IndexFile::open(&file, true).unwrap();
    let replacement = dir.path().join("other");
    saved_library(50, &replacement);
    std::fs::rename(replacement.join("index.arrow"), &file).unwrap();
    assert_eq!(opened.index.motions.get(299), memory.motions.get(299));
    assert!(opened.index.motions.load_error().is_none());
    assert_eq!(IndexFile::open(&file, false).unwrap().index.len(), 50);
}

#[test]
fn query_searches_a_saved_index_from_the_command_line() {
    let data = tempfile::tempdir().unwrap();
    let saved = tempfile::tempdir().unwrap();
    let names: Vec<&str> = mocurve::library::demo::FILES
        .iter()
        .map(|(n, _)| *n)
        .collect();
    common::write_demo_files(data.path(), &names);
    let (code, out, err) = common::mocurve(&[
        "scale",
        data.path().to_str().unwrap(),
        "--count",
        "800",
        "--queries",
        "2",
        "--check",
        "1",
        "--save-index",
        saved.path().to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let saved_index = &report["saved_index"];
    assert!(
        saved_index["ratio"].as_f64().unwrap() <= 2.5,
        "{saved_index}"
    );
    let file = saved.path().join("index.arrow");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "query",
            "--index",
            file.to_str().unwrap(),
            "-k",
            "3",
            "--json",
        ];
        args.extend_from_slice(extra);
        let (code, out, err) = common::mocurve(&args);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<serde_json::Value>(&out).unwrap()
    };
    let cascade = run(&["--query-motion", "17"]);
    let brute = run(&["--query-motion", "17", "--bound", "none"]);
    let answers = |r: &serde_json::Value| -> Vec<(String, f64)> {
        r["matches"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| {
                (
                    m["file"].as_str().unwrap().to_string(),
                    m["distance"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    assert_eq!(answers(&cascade), answers(&brute));
    assert_eq!(cascade["matches"].as_array().unwrap().len(), 3);
    assert_ne!(cascade["matches"][0]["file"], "variant-000017");
    let stats = &cascade["stats"];
    assert_eq!(stats["first_pass_builds"], 0, "{stats}");
    assert!(stats["open_ms"].as_f64().unwrap() > 0.0);
    assert!(stats["scan_ms"].as_f64().unwrap() > 0.0);
    assert!(stats["index"]["motions_read"].as_u64().unwrap() < 800);
    assert_eq!(brute["stats"]["index"]["motions_read"], 800);
    // With --include-self the motion finds itself at distance 0.
    let own = run(&["--query-motion", "17", "--include-self"]);
    assert_eq!(own["matches"][0]["file"], "variant-000017");
    assert_eq!(own["matches"][0]["distance"], 0.0);
    // A motion file as the query, and the errors.
    let walk = data.path().join("walk_normal_001.bvh");
    let by_file = run(&["--query", walk.to_str().unwrap()]);
    assert_eq!(by_file["matches"].as_array().unwrap().len(), 3);
    let (code, _, err) = common::mocurve(&[
        "query",
        "--index",
        file.to_str().unwrap(),
        "--query-motion",
        "800",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("800 motions"), "{err}");
    let missing = saved.path().join("none.arrow");
    let (code, _, err) = common::mocurve(&[
        "query",
        "--index",
        missing.to_str().unwrap(),
        "--query-motion",
        "1",
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("none.arrow"), "{err}");
}
