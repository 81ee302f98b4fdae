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

/// `synth --from DIR --takes N --minutes M OUT`: takes of bandai1's clips, each at least M
/// minutes, every frame covered by one segment of segments.csv, each segment's frames the
/// frames of a clip of its label; the odd rigs are skipped and named; `find` on the takes finds
/// a clip that went into them at distance 0 where its segment starts; a folder holding other
/// files is refused.
#[test]
fn synth_takes_writes_long_takes_of_real_clips_with_their_segments() {
    let Some(data) = common::mocap_dir() else {
        return;
    };
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("takes");
    let (code, stdout, stderr) = common::mocurve(&[
        "synth",
        "--from",
        data.to_str().unwrap(),
        "--takes",
        "2",
        "--minutes",
        "1.5",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(stdout.lines().count(), 3, "{stdout}");
    // The four files of odd/ are other rigs than bandai1's first clip.
    assert_eq!(stderr.matches("another rig").count(), 4, "{stderr}");
    let segments = std::fs::read_to_string(dir.join("segments.csv")).unwrap();
    let labels = mocurve::library::labels::read_labels(&data.join("bandai1"));
    let mut ends: BTreeMap<String, usize> = BTreeMap::new();
    let mut first: Option<(String, usize, usize, String)> = None;
    for line in segments.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (start, end): (usize, usize) = (f[1].parse().unwrap(), f[2].parse().unwrap());
        let at = ends.entry(f[0].to_string()).or_insert(0);
        assert_eq!(*at, start, "segments of {} leave a gap: {line}", f[0]);
        *at = end;
        assert!(
            labels.values().any(|l| l == f[3]),
            "{line}: not a bandai1 label"
        );
        first.get_or_insert((f[0].to_string(), start, end, f[3].to_string()));
    }
    assert_eq!(ends.len(), 2);
    for (take, frames) in &ends {
        assert!(
            *frames >= 90 * 30,
            "{take}: {frames} frames, under 1.5 minutes"
        );
        assert_eq!(common::declared_frames(&dir.join(take)), *frames, "{take}");
    }
    // The first segment is a clip of its label: find it with each clip of that label in turn
    // until one is at distance 0 at the segment's start.
    let (take, start, end, label) = first.unwrap();
    let found = labels
        .iter()
        .filter(|(_, l)| **l == label)
        .any(|(file, _)| {
            let clip = data.join("bandai1").join(file);
            if common::declared_frames(&clip) != end - start {
                return false;
            }
            let (code, stdout, stderr) = common::mocurve(&[
                "find",
                "--library",
                dir.to_str().unwrap(),
                "--query",
                clip.to_str().unwrap(),
                "-k",
                "1",
                "--json",
            ]);
            assert_eq!(code, 0, "{stderr}");
            let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
            let m = &report["matches"][0];
            m["distance"].as_f64().unwrap() < 1e-6
                && m["start_frame"].as_u64() == Some(start as u64)
                && m["file"].as_str().unwrap().ends_with(&take)
        });
    assert!(
        found,
        "no {label} clip of {end} frames found at {take} frame {start}"
    );
    let (code, _, stderr) = common::mocurve(&[
        "synth",
        "--from",
        data.to_str().unwrap(),
        "--takes",
        "1",
        out.path().to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(stderr.contains("choose an empty folder"), "{stderr}");
}
