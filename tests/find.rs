//! Subsequence search in long takes, on real motion capture: takes made by concatenating
//! bandai1 clips (one rig) with a segments.csv; the exact search against brute force over
//! every window; the places found for held-out clips; bad input.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use common::mocurve;
use mocurve::library::takes::{Timing, at_rate, take_of};
use mocurve::library::{Clip, Library, LoadOptions};
use mocurve::motion::{Motion, MotionFormat};
use mocurve::rng::SplitMix64;
use mocurve::search::subseq::{self, FindOptions, Occurrence};
use mocurve::search::{CostMode, QueryKind};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn bandai() -> Option<Library> {
    let dir = common::mocap_dir()?.join("bandai1");
    Some(Library::load(&dir, &LoadOptions::default(), &|_| {}))
}

/// Writes `clips` one after the other as one BVH take; returns the segments.csv rows.
fn write_take(dir: &Path, name: &str, clips: &[&Clip]) -> Vec<String> {
    let first = &clips[0].motion;
    let mut values = Vec::new();
    let mut rows = Vec::new();
    let mut frame = 0;
    for clip in clips {
        let shape = |m: &Motion| {
            m.skeleton
                .joints
                .iter()
                .map(|j| (j.name.clone(), j.channels.clone()))
                .collect::<Vec<_>>()
        };
        assert_eq!(shape(&clip.motion), shape(first), "one rig");
        values.extend_from_slice(clip.motion.values());
        let frames = clip.motion.frame_count();
        rows.push(format!(
            "{name},{frame},{},{}",
            frame + frames,
            clip.label.as_deref().unwrap()
        ));
        frame += frames;
    }
    let take = Motion::new(
        dir.join(name),
        MotionFormat::Bvh,
        first.skeleton.clone(),
        first.frame_time_secs,
        values,
    );
    std::fs::write(dir.join(name), take.to_bvh()).unwrap();
    rows
}

/// The curves of `part` one after another, as one take at `fps`.
fn joined_take(part: &[&Clip], fps: f64) -> mocurve::search::subseq::Take {
    let curves: Vec<Vec<f64>> = (0..10)
        .map(|k| {
            part.iter()
                .flat_map(|c| c.curves.curve(k).iter().copied())
                .collect()
        })
        .collect();
    let joined =
        mocurve::curve::BoneAngleCurves::from_curves(part[0].curves.names().to_vec(), &curves)
            .unwrap();
    take_of(part[0], &joined, fps).0
}

#[test]
fn the_exact_search_equals_brute_force_over_every_window_of_real_takes() {
    let Some(library) = bandai() else { return };
    let clips: Vec<&Clip> = library.clips.iter().collect();
    for fps in [30.0, 12.0] {
        // Two takes of six clips each, the query a piece of a clip in neither.
        let takes: Vec<_> = [&clips[0..6], &clips[40..46]]
            .iter()
            .map(|part| joined_take(part, fps))
            .collect();
        let source = clips[100];
        let piece = source.curves.slice(10..70);
        let query = at_rate(&piece, &Timing::new(60, source.motion.frame_time_secs, fps));
        for cost in [CostMode::Paper, CostMode::Abs, CostMode::Squared] {
            for kind in [QueryKind::Nearest(1), QueryKind::Nearest(5)] {
                for exclusion in [0.5, 1.0] {
                    let options = FindOptions {
                        kind,
                        cost,
                        exclusion,
                        threads: 2,
                        ..FindOptions::default()
                    };
                    let cancel = AtomicBool::new(false);
                    let brute = subseq::brute(&query, &takes, &options, &cancel).unwrap();
                    let found = subseq::find_all(&query, &takes, &options).unwrap();
                    assert_eq!(found.matches, {
                        let mut b = brute.matches.clone();
                        for (b, f) in b.iter_mut().zip(&found.matches) {
                            b.lower_bound = f.lower_bound;
                        }
                        b
                    });
                    assert!(found.matches.iter().all(|m| m.lower_bound <= m.distance));
                    assert!(
                        found.stats.full_dtw < brute.stats.full_dtw,
                        "bounds prune: {fps} fps, {cost:?}, {kind:?}, exclusion {exclusion}: {:?}",
                        found.stats
                    );
                }
            }
            // A range query, and the query's own place left out.
            let own = take_of(clips[2], &clips[2].curves, fps).0;
            let takes_with_own = vec![takes[0].clone(), own];
            let at = 5;
            let query_own: Vec<Vec<f64>> = takes_with_own[1]
                .curves
                .iter()
                .map(|c| c[at..at + 20].to_vec())
                .collect();
            let options = FindOptions {
                kind: QueryKind::Range,
                delta: 3.0,
                cost,
                occurrence: Some(Occurrence { take: 1, start: at }),
                ..FindOptions::default()
            };
            let cancel = AtomicBool::new(false);
            let brute = subseq::brute(&query_own, &takes_with_own, &options, &cancel).unwrap();
            let found = subseq::find_all(&query_own, &takes_with_own, &options).unwrap();
            let places = |r: &subseq::FindResult| {
                r.matches
                    .iter()
                    .map(|m| (m.take, m.start, m.distance))
                    .collect::<Vec<_>>()
            };
            assert_eq!(places(&found), places(&brute));
            assert!(
                found
                    .matches
                    .iter()
                    .all(|m| m.take != 1 || m.start.abs_diff(at) >= 10)
            );
        }
    }
}

/// A property test on real curves: in each seeded round, takes of bandai1 clips drawn at random,
/// a query cut at random from a clip (in a take or not), a random cost, k or range, exclusion,
/// epsilon, frame rate and thread count: the search returns brute force's places and distances.
#[test]
fn random_real_takes_and_queries_give_brute_forces_answer() {
    let Some(library) = bandai() else { return };
    let clips: Vec<&Clip> = library.clips.iter().collect();
    let mut rng = SplitMix64::new(2026);
    let costs = [CostMode::Paper, CostMode::Abs, CostMode::Squared];
    let mut checked = 0;
    for round in 0..16 {
        let fps = [30.0, 20.0, 12.0][rng.below(3)];
        let takes: Vec<_> = (0..1 + rng.below(3))
            .map(|_| {
                let part: Vec<&Clip> = (0..2 + rng.below(4))
                    .map(|_| clips[rng.below(clips.len())])
                    .collect();
                joined_take(&part, fps)
            })
            .collect();
        let source = clips[rng.below(clips.len())];
        let len = 20 + rng.below(60);
        let start = rng.below(source.curves.len().saturating_sub(len).max(1));
        let piece = source
            .curves
            .slice(start..(start + len).min(source.curves.len()));
        let query = at_rate(
            &piece,
            &Timing::new(piece.len(), source.motion.frame_time_secs, fps),
        );
        if query.first().is_none_or(|q| q.len() < 2)
            || takes.iter().all(|t| t.len() < query[0].len())
        {
            continue;
        }
        let options = FindOptions {
            kind: match rng.below(3) {
                0 => QueryKind::Nearest(1),
                1 => QueryKind::Nearest(1 + rng.below(6)),
                _ => QueryKind::Range,
            },
            delta: 5.0 + rng.below(20) as f64,
            epsilon: [0.0, 0.1, 0.2, 0.5][rng.below(4)],
            cost: costs[rng.below(3)],
            exclusion: [0.0, 0.5, 1.0][rng.below(3)],
            threads: 1 + rng.below(2),
            ..FindOptions::default()
        };
        let cancel = AtomicBool::new(false);
        let brute = subseq::brute(&query, &takes, &options, &cancel).unwrap();
        let found = subseq::find_all(&query, &takes, &options).unwrap();
        let places = |r: &subseq::FindResult| {
            r.matches
                .iter()
                .map(|m| (m.take, m.start, m.distance))
                .collect::<Vec<_>>()
        };
        assert_eq!(places(&found), places(&brute), "round {round}: {options:?}");
        assert!(found.exact);
        checked += 1;
    }
    assert!(
        checked >= 12,
        "only {checked} of 16 rounds had a query that fits"
    );
}

/// Five actions, one clip of each held out as the query, the others in five takes.
const ACTIONS: [&str; 5] = ["bow", "dash", "guide", "run", "walk-back"];

#[test]
fn held_out_clips_find_places_of_their_own_action_in_long_takes() {
    let Some(library) = bandai() else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut by_action: BTreeMap<&str, Vec<&Clip>> = BTreeMap::new();
    for clip in &library.clips {
        if let Some(a) = ACTIONS.iter().find(|a| clip.label.as_deref() == Some(**a)) {
            by_action.entry(a).or_default().push(clip);
        }
    }
    let queries: Vec<&Clip> = by_action.values().map(|c| c[0]).collect();
    let mut pool: Vec<&Clip> = by_action.values().flat_map(|c| c[1..].to_vec()).collect();
    let mut rng = SplitMix64::new(5);
    let order = rng.permutation(pool.len());
    pool = order.iter().map(|&i| pool[i]).collect();
    let mut rows = vec!["file,start_frame,end_frame,label".to_string()];
    for (t, part) in pool.chunks(pool.len().div_ceil(5)).enumerate() {
        rows.extend(write_take(dir.path(), &format!("take_{t}.bvh"), part));
    }
    std::fs::write(dir.path().join("segments.csv"), rows.join("\n") + "\n").unwrap();
    let lib = dir.path().to_str().unwrap();
    let mut hits = 0;
    for query in &queries {
        let q = query.motion.source.to_str().unwrap();
        let (code, stdout, stderr) =
            mocurve(&["find", "--library", lib, "--query", q, "-k", "5", "--json"]);
        assert_eq!(code, 0, "{stderr}");
        let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let matches = report["matches"].as_array().unwrap();
        assert_eq!(matches.len(), 5, "{stdout}");
        assert_eq!(report["stats"]["takes"], 5);
        assert!(
            report["stats"]["segment_errors"]
                .as_array()
                .unwrap()
                .is_empty()
        );
        let label = query.label.as_deref().unwrap();
        let same = matches.iter().filter(|m| m["label"] == label).count();
        eprintln!("{}: {same} of 5 places are {label}", query.file_name());
        hits += same;
        for m in matches {
            let (start, end) = (
                m["start_frame"].as_u64().unwrap(),
                m["end_frame"].as_u64().unwrap(),
            );
            assert!(start < end);
            let secs = m["end_secs"].as_f64().unwrap();
            assert!((secs - end as f64 / 30.0).abs() < 1e-4 * end as f64, "{m}");
        }
    }
    eprintln!("{hits} of 25 places share the query's action");
    // evaluate-takes scores the same queries the same way.
    let qdir = tempfile::tempdir().unwrap();
    let mut labels = vec!["file,content".to_string()];
    for query in &queries {
        std::fs::copy(&query.motion.source, qdir.path().join(query.file_name())).unwrap();
        labels.push(format!(
            "{},{}",
            query.file_name(),
            query.label.as_deref().unwrap()
        ));
    }
    std::fs::write(qdir.path().join("labels.csv"), labels.join("\n") + "\n").unwrap();
    let (code, stdout, stderr) = mocurve(&[
        "evaluate-takes",
        lib,
        "--queries",
        qdir.path().to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let evaluation: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(evaluation["queries"], 5);
    let precision = evaluation["precision_at_k"].as_f64().unwrap();
    assert!(
        (precision - hits as f64 / 25.0).abs() < 1e-12,
        "{precision} vs {hits}/25"
    );
    let overlap = evaluation["mean_overlap"].as_f64().unwrap();
    assert!(overlap > 0.5 && overlap <= 1.0, "{overlap}");
    // Measured: 18 of 25 (bow 5, guide 5, run 4, dash 2, walk-back 2; dash is found among
    // runs).
    assert!(hits >= 16, "{hits} of 25 places share the query's action");
    // Brute force over every window gives the same places.
    let q = queries[0].motion.source.to_str().unwrap();
    let run = |bound: &str| {
        let (code, stdout, stderr) = mocurve(&[
            "find",
            "--library",
            lib,
            "--query",
            q,
            "-k",
            "3",
            "--bound",
            bound,
            "--json",
        ]);
        assert_eq!(code, 0, "{stderr}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        v["matches"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| {
                (
                    m["file"].clone(),
                    m["start_frame"].clone(),
                    m["distance"].clone(),
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run("cascade"), run("none"));
    // Through the feature index (the runs above wrote it): every take reused, the same places
    // as with every file parsed afresh.
    let places = |extra: &str| {
        let mut args = vec!["find", "--library", lib, "--query", q, "-k", "3", "--json"];
        if !extra.is_empty() {
            args.push(extra);
        }
        let (code, stdout, stderr) = mocurve(&args);
        assert_eq!(code, 0, "{stderr}");
        serde_json::from_str::<serde_json::Value>(&stdout).unwrap()
    };
    let (cached, fresh) = (places(""), places("--no-cache"));
    assert_eq!(
        cached["stats"]["reused_from_index"], 5,
        "{}",
        cached["stats"]
    );
    assert!(fresh["stats"]["reused_from_index"].is_null());
    assert_eq!(cached["matches"], fresh["matches"]);
}

#[test]
fn bad_input_to_find_is_a_clear_error() {
    let Some(data) = common::mocap_dir() else {
        return;
    };
    let clip = data.join("bandai1/dataset-1_bow_active_001.bvh");
    let q = clip.to_str().unwrap();
    let lib = data.join("bandai1");
    let lib = lib.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let short = dir.path().join("short.bvh");
    let text = std::fs::read_to_string(&clip).unwrap();
    // A take of 10 frames: shorter than the query.
    let motion = mocurve::motion::parse_bvh_text(&clip, &text).unwrap();
    let per = motion.skeleton.values_per_frame;
    let few = Motion::new(
        short.clone(),
        MotionFormat::Bvh,
        motion.skeleton.clone(),
        motion.frame_time_secs,
        motion.values()[..10 * per].to_vec(),
    );
    std::fs::write(&short, few.to_bvh()).unwrap();
    let only_short = dir.path().to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--library", lib, "--query", q, "--query-frames", "5..5"],
            "5..5",
        ),
        (
            vec!["--library", lib, "--query", q, "--query-frames", "0..9999"],
            "0..9999",
        ),
        (vec!["--library", lib, "--query", q, "--fps", "0"], "--fps"),
        (vec!["--library", lib, "--query", q, "--fps=-30"], "--fps"),
        (vec!["--library", lib, "--query", q, "-k", "0"], "k must be"),
        (
            vec!["--library", lib, "--query", q, "--exclusion", "2"],
            "exclusion",
        ),
        (
            vec!["--library", "/no/such/takes", "--query", q],
            "no such file",
        ),
        (
            vec!["--library", only_short, "--query", q],
            "longer than every take",
        ),
    ] {
        let mut all = vec!["find"];
        all.extend(args.iter().copied());
        let (code, _, stderr) = mocurve(&all);
        assert_eq!(code, 2, "{all:?}: {stderr}");
        assert!(
            stderr.starts_with("mocurve: ") && stderr.contains(needle),
            "{all:?}: {stderr}"
        );
    }
    // A short take beside a long one is listed, the long one searched; a bad segments row is
    // named with its line.
    std::fs::copy(&clip, dir.path().join("long.bvh")).unwrap();
    std::fs::write(
        dir.path().join("segments.csv"),
        "file,start_frame,end_frame,label\nlong.bvh,0,oops,bow\nlong.bvh,0,50,bow\n",
    )
    .unwrap();
    let other = data.join("bandai1/dataset-1_bow_angry_001.bvh");
    let (code, stdout, stderr) = mocurve(&[
        "find",
        "--library",
        only_short,
        "--query",
        other.to_str().unwrap(),
        "--query-frames",
        "0..20",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(
        report["stats"]["short_takes"][0]
            .as_str()
            .unwrap()
            .ends_with("short.bvh")
    );
    assert!(
        report["stats"]["segment_errors"][0]
            .as_str()
            .unwrap()
            .contains("segments.csv:2: frames"),
        "{stdout}"
    );
    assert!(
        report["matches"][0]["file"]
            .as_str()
            .unwrap()
            .ends_with("long.bvh")
    );
}
