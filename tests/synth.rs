//! The demo library: `mocurve synth` reproduces the committed assets/demo byte for byte, the
//! embedded copy loads, and its actions are told apart by the engine.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::search::{IndexParams, MotionFeatures, NoSink, ScanOptions, SearchIndex, scan};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn files_of(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().to_string(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

#[test]
fn synth_reproduces_the_committed_demo_library() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("demo");
    let (code, stdout, stderr) = common::mocurve(&["synth", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("35 clips"), "{stdout}");
    let written = files_of(&dir);
    let committed = files_of(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo"));
    let names: Vec<&String> = written.keys().collect();
    assert_eq!(names, committed.keys().collect::<Vec<_>>());
    for (name, bytes) in &written {
        assert!(
            committed[name] == *bytes,
            "{name} differs from assets/demo/{name}"
        );
    }
    let total: usize = committed.values().map(Vec::len).sum();
    assert!(
        total < 3 << 20,
        "the demo library is {total} bytes, over 3 MB"
    );
    // The embedded copy is the committed one.
    assert_eq!(mocurve::library::demo::FILES.len() + 1, committed.len());
    for (name, text) in mocurve::library::demo::FILES {
        assert!(
            committed[*name] == text.as_bytes(),
            "embedded {name} is stale"
        );
    }
    // Another seed gives other takes.
    let other = out.path().join("other");
    let (code, _, _) = common::mocurve(&["synth", other.to_str().unwrap(), "--seed", "7"]);
    assert_eq!(code, 0);
    let other = files_of(&other);
    assert!(other.iter().any(|(name, bytes)| written[name] != *bytes));
}

#[test]
fn synth_refuses_a_folder_with_other_files() {
    let out = tempfile::tempdir().unwrap();
    std::fs::write(out.path().join("mine.txt"), "keep me").unwrap();
    let (code, _, stderr) = common::mocurve(&["synth", out.path().to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(stderr.contains("mine.txt"), "{stderr}");
    assert_eq!(files_of(out.path()).len(), 1);
}

#[test]
fn the_embedded_demo_loads_and_its_actions_are_told_apart() {
    let library = mocurve::library::demo::library();
    assert!(library.failures.is_empty(), "{:?}", library.failures);
    assert_eq!(library.clips.len(), 35);
    let mut per_label: BTreeMap<String, usize> = BTreeMap::new();
    for clip in &library.clips {
        *per_label.entry(clip.label.clone().unwrap()).or_default() += 1;
        assert_eq!(clip.curves.curve_count(), 10);
        assert!(clip.motion.frame_count() >= 90);
        for k in 0..10 {
            assert!(
                clip.curves
                    .curve(k)
                    .iter()
                    .all(|v| (0.0..=180.0).contains(v))
            );
        }
    }
    assert_eq!(per_label.len(), 7);
    assert!(per_label.values().all(|&n| n == 5), "{per_label:?}");
    // Leave-one-out 1-NN with the default search: the nearest motion has the same action.
    let curves: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
    let params = IndexParams::default();
    let index = SearchIndex::build(&curves, params).unwrap();
    let mut right = 0;
    for (i, clip) in library.clips.iter().enumerate() {
        let query = MotionFeatures::new(&clip.curves, &params);
        let options = ScanOptions {
            exclude: vec![i],
            ..ScanOptions::default()
        };
        let result = scan(&index, &query, &options, &AtomicBool::new(false), &NoSink).unwrap();
        let best = result.matches[0].motion;
        if library.clips[best].label == clip.label {
            right += 1;
        }
    }
    eprintln!("demo leave-one-out 1-NN: {right} of 35 right");
    assert!(
        right >= 30,
        "only {right} of 35 nearest neighbours share the action"
    );
}
