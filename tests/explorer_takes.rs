//! The explorer's takes view (issue 15, item 6), on real takes: bandai1 clips written one
//! after the other as BVH takes with a segments.csv, and a query clip that is in no take. After
//! "Find in takes" the places appear as spans on their takes' bars, labelled in rank order and
//! equal to `search::subseq::find` called directly; a click on a span opens the comparison of
//! the query with that window (at the find's rate and band: its cDTW total is the distance),
//! playing the take from the window's start; the loop range as the query leaves its own place
//! out; and a snapshot of the view (UPDATE_SNAPSHOTS=1 to refresh it).

#![cfg(feature = "gui")]
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use common::takes::{bandai, clip, write_takes};
use common::ui::{harness_at, mask_timings, motion_index, select, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use mocurve::app::jobs::Source;
use mocurve::app::takes_timeline::span_label;
use mocurve::app::{Explorer, View};
use mocurve::library::takes::take_of;
use mocurve::library::{Library, LoadOptions};
use mocurve::search::subseq::{self, FindOptions, Occurrence, WindowMatch};
use mocurve::search::{NoSink, QueryKind};
use std::sync::atomic::AtomicBool;
use tempfile::TempDir;

const QUERY: &str = "dataset-1_bow_normal_001.bvh";

/// Three takes of five actions (15 clips, none the query) and the query clip beside them.
fn takes_folder() -> Option<TempDir> {
    let library = bandai()?;
    let dir = tempfile::tempdir().unwrap();
    let c = |name: &str| clip(&library, &format!("dataset-1_{name}_001.bvh"));
    write_takes(
        dir.path(),
        &[
            (
                "take_a.bvh",
                vec![
                    c("walk_active"),
                    c("bow_active"),
                    c("dash_active"),
                    c("bye_angry"),
                    c("run_giant"),
                ],
            ),
            (
                "take_b.bvh",
                vec![
                    c("run_happy"),
                    c("bye_old"),
                    c("bow_feminine"),
                    c("walk_normal"),
                    c("dash_old"),
                ],
            ),
            (
                "take_c.bvh",
                vec![
                    c("dash_sad"),
                    c("bow_tired"),
                    c("bye_proud"),
                    c("run_old"),
                    c("walk_sad"),
                ],
            ),
        ],
    );
    let from = common::mocap_dir()?.join("bandai1").join(QUERY);
    std::fs::copy(from, dir.path().join(QUERY)).unwrap();
    Some(dir)
}

/// The engine's answer for motion `query` frames `frames` of the folder, called directly.
fn engine(
    dir: &std::path::Path,
    query: &str,
    frames: (usize, usize),
    kind: QueryKind,
) -> (Library, Vec<WindowMatch>) {
    let library = Library::load(dir, &LoadOptions::default(), &|_| {});
    let takes: Vec<_> = library
        .clips
        .iter()
        .map(|c| take_of(c, &c.curves, 30.0))
        .collect();
    let q = library
        .clips
        .iter()
        .position(|c| c.file_name() == query)
        .unwrap();
    let clip = &library.clips[q];
    let (curves, _) = take_of(clip, &clip.curves.slice(frames.0..frames.1), 30.0);
    let options = FindOptions {
        kind,
        // For range queries.
        delta: 14.0,
        occurrence: Some(Occurrence {
            take: q,
            start: frames.0,
        }),
        ..FindOptions::default()
    };
    let all: Vec<_> = takes.iter().map(|(t, _)| t.clone()).collect();
    let result = subseq::find(
        &curves.curves,
        &all,
        &options,
        &AtomicBool::new(false),
        &NoSink,
    )
    .unwrap();
    (library, result.matches)
}

/// The query clip's frames.
fn query_frames(harness: &Harness<'static, Explorer>) -> usize {
    let q = motion_index(harness, QUERY);
    harness
        .state()
        .library()
        .unwrap()
        .clips
        .info(q)
        .unwrap()
        .frames
}

/// The library's motion names, in the explorer's order.
fn names_of(harness: &Harness<'static, Explorer>) -> Vec<String> {
    let library = harness.state().library().unwrap();
    library
        .clips
        .infos()
        .iter()
        .map(|c| c.name.clone())
        .collect()
}

/// The spans' labels, as the accessibility tree holds them, with their rectangles.
fn spans(harness: &Harness<'static, Explorer>) -> Vec<(String, egui::Rect)> {
    harness
        .query_all_by_role(Role::Button)
        .filter_map(|n| {
            let label = n.accesskit_node().label()?;
            label.starts_with("match ").then(|| (label, n.rect()))
        })
        .collect()
}

/// Opens the folder at `size`, selects `query` and presses the motion view's Find in takes
/// with k nearest.
fn find(
    dir: &std::path::Path,
    size: [f32; 2],
    query: &str,
    k: usize,
) -> Harness<'static, Explorer> {
    let mut harness = harness_at(Source::Path(dir.to_path_buf()), size);
    harness.state_mut().find_settings_mut().k = k;
    select(&mut harness, query);
    harness
        .get_by_role_and_label(Role::Button, "Find in takes")
        .click();
    settle(&mut harness);
    harness
}

#[test]
fn the_matches_appear_as_spans_in_their_takes_in_rank_order_as_the_engine_finds_them() {
    let Some(dir) = takes_folder() else { return };
    let mut harness = find(dir.path(), [1500.0, 950.0], QUERY, 5);
    assert_eq!(harness.state().view(), View::Takes);
    let frames = query_frames(&harness);
    assert_eq!(
        harness.state().finder().query.map(|s| s.frames),
        Some((0, frames))
    );
    let (library, expected) = engine(dir.path(), QUERY, (0, frames), QueryKind::Nearest(5));
    assert_eq!(expected.len(), 5);
    let answer = harness.state().finder().answer().unwrap().clone();
    let explorer_names = names_of(&harness);
    let mut labels = Vec::new();
    for (rank, (m, e)) in answer.matches.iter().zip(&expected).enumerate() {
        assert_eq!(m.rank, rank + 1);
        let take = &library.clips[e.take];
        assert_eq!(explorer_names[m.take], take.file_name(), "rank {}", m.rank);
        assert_eq!(m.start, e.start, "rank {}", m.rank);
        assert!((m.distance - e.distance).abs() <= 1e-9 * e.distance.max(1.0));
        // bandai1 is at 30 fps: the working frames are the file's.
        assert_eq!(m.frames, (e.start, e.start + answer.n));
        assert!(m.label.is_some(), "every frame of a take is in a segment");
        labels.push(span_label(m.rank, &take.file_name(), m.frames));
    }
    // The spans on screen: one per match, labelled as the ranks go, each on its take's bar at
    // its time, the takes' bars in one scale of seconds.
    let shown = spans(&harness);
    let mut shown_labels: Vec<String> = shown.iter().map(|(l, _)| l.clone()).collect();
    shown_labels.sort_by_key(|l| l[6..l.find(':').unwrap()].parse::<usize>().unwrap());
    assert_eq!(shown_labels, labels);
    for label in &labels {
        let rect = shown.iter().find(|(l, _)| l == label).unwrap().1;
        assert!(rect.width() >= 3.0, "{label}: {rect:?}");
    }
    // Each span on its take's row: the rows go in the library's order.
    let row_of = |m: &mocurve::app::takes_job::TakeMatch, l: &String| {
        (
            m.take,
            shown.iter().find(|(s, _)| s == l).unwrap().1.center().y,
        )
    };
    let mut rows: Vec<(usize, f32)> = answer
        .matches
        .iter()
        .zip(&labels)
        .map(|(m, l)| row_of(m, l))
        .collect();
    rows.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    for w in rows.windows(2) {
        if w[0].0 == w[1].0 {
            assert!((w[0].1 - w[1].1).abs() < 0.5, "one row per take: {rows:?}");
        } else {
            assert!(w[0].1 < w[1].1, "rows in the library's order: {rows:?}");
        }
    }
    // Within a take, spans lie left to right as their windows do.
    for take in 0..explorer_names.len() {
        let mut on: Vec<(usize, f32)> = answer
            .matches
            .iter()
            .zip(&labels)
            .filter(|(m, _)| m.take == take)
            .map(|(m, l)| {
                (
                    m.start,
                    shown.iter().find(|(s, _)| s == l).unwrap().1.left(),
                )
            })
            .collect();
        on.sort_by_key(|&(start, _)| start);
        assert!(
            on.windows(2).all(|w| w[0].1 < w[1].1),
            "take {take}: {on:?}"
        );
    }
    // The list beside the timeline: a row per match.
    for m in &answer.matches {
        harness.get_by_role_and_label(Role::Button, &format!("#{}", m.rank));
    }
    let by_label: Vec<&str> = answer
        .matches
        .iter()
        .filter_map(|m| m.label.as_deref())
        .collect();
    eprintln!("takes view, query {QUERY}: top 5 labels {by_label:?}");
    mask_timings(&mut harness);
    // The temporary folder's name, in the library panel (a fixed width: its letters vary).
    let folder = dir.path().display().to_string();
    let rects: Vec<egui::Rect> = harness
        .query_all_by_label_contains(&folder)
        .map(|n| egui::Rect::from_min_size(n.rect().min, egui::vec2(300.0, n.rect().height())))
        .collect();
    for rect in rects {
        harness.mask(rect);
    }
    // The pruning counts: how the bounds split the windows is the engine's business (the
    // answer is asserted above), not the view's.
    let counts: Vec<egui::Rect> = harness
        .query_all_by_label_contains("pruned by bounds")
        .map(|n| n.rect())
        .collect();
    for rect in counts {
        harness.mask(rect);
    }
    harness.snapshot("takes_view");
}

#[test]
fn clicking_a_span_shows_the_comparison_with_that_window_and_plays_the_take_from_its_start() {
    let Some(dir) = takes_folder() else { return };
    let mut harness = find(dir.path(), [1500.0, 950.0], QUERY, 3);
    let answer = harness.state().finder().answer().unwrap().clone();
    let second = answer.matches[1].clone();
    let names = names_of(&harness);
    let take = names[second.take].clone();
    let label = span_label(2, &take, second.frames);
    harness.get_by_role_and_label(Role::Button, &label).click();
    harness.run_steps(1);
    assert!(
        harness.state().player().playing,
        "the comparison plays at once"
    );
    settle(&mut harness);
    assert_eq!(harness.state().view(), View::Comparison);
    let window = harness.state().compare_window().unwrap().clone();
    assert_eq!((window.take, window.frames), (second.take, second.frames));
    let (a, b) = second.frames;
    harness.get_by_label_contains(&format!("against {take} frames {a}–{b}"));
    // The comparison is at the find's rate and band: its cDTW total is the find's distance.
    let comparison = harness.state().comparison().unwrap();
    assert_eq!(comparison.key.params.length, answer.n);
    let total = comparison.totals[4];
    assert!(
        (total - second.distance).abs() <= 1e-6 * second.distance.max(1.0),
        "comparison cDTW {total} against the find's {}",
        second.distance
    );
    // Paused at the query's first frame, the take's skeleton shows the window's first frame.
    let q = answer.query;
    harness.state_mut().player_mut().playing = false;
    harness.state_mut().player_mut().frame = q.frames.0;
    harness.run_steps(2);
    harness.get_by_label(&format!("match, aligned frame {a}"));
    // The row of the list opens it too: back to the takes view, click match 1's row.
    harness.state_mut().player_mut().playing = false;
    harness.get_by_label("Takes").click();
    harness.run_steps(2);
    harness.get_by_role_and_label(Role::Button, "#1").click();
    settle(&mut harness);
    let first = &answer.matches[0];
    assert_eq!(
        harness.state().compare_window().map(|w| w.frames),
        Some(first.frames)
    );
    harness.get_by_label_contains(&format!(
        "against {} frames {}–{}",
        names[first.take], first.frames.0, first.frames.1
    ));
}

#[test]
fn the_loop_range_with_ctrl_f_is_the_query_and_its_own_place_is_left_out() {
    let Some(dir) = takes_folder() else { return };
    let mut harness = harness_at(Source::Path(dir.path().to_path_buf()), [1000.0, 700.0]);
    harness.state_mut().find_settings_mut().k = 4;
    select(&mut harness, "take_b.bvh");
    harness.state_mut().player_mut().loop_in = Some(200);
    harness.state_mut().player_mut().loop_out = Some(290);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::F);
    settle(&mut harness);
    assert_eq!(harness.state().view(), View::Takes);
    let spec = harness.state().finder().query.unwrap();
    assert_eq!(spec.frames, (200, 290));
    let (_, expected) = engine(dir.path(), "take_b.bvh", (200, 290), QueryKind::Nearest(4));
    let answer = harness.state().finder().answer().unwrap().clone();
    let got: Vec<(usize, usize)> = answer.matches.iter().map(|m| (m.take, m.start)).collect();
    let want: Vec<(usize, usize)> = expected.iter().map(|m| (m.take, m.start)).collect();
    assert_eq!(got, want);
    assert_eq!(answer.n, 90);
    for m in &answer.matches {
        let overlap = (m.start + answer.n)
            .min(290)
            .saturating_sub(m.start.max(200));
        assert!(
            m.take != spec.motion || 2 * overlap <= answer.n,
            "the query's own place was reported: {m:?}"
        );
    }
    // At 1000 x 700 every span lies in the centre, left of the query panel.
    let panel = harness
        .get_by_role_and_label(Role::Button, "Run query")
        .rect()
        .left();
    let shown = spans(&harness);
    assert_eq!(shown.len(), 4);
    for (label, rect) in &shown {
        assert!(
            rect.left() >= 0.0 && rect.right() <= panel,
            "{label}: {rect:?} past {panel}"
        );
    }
}

#[test]
fn a_new_find_replaces_a_running_one_and_a_range_find_keeps_within_its_delta() {
    let Some(dir) = takes_folder() else { return };
    let mut harness = harness_at(Source::Path(dir.path().to_path_buf()), [1500.0, 950.0]);
    select(&mut harness, QUERY);
    harness
        .get_by_role_and_label(Role::Button, "Find in takes")
        .click();
    // The first find starts; a second one (every place within delta 14) is asked while it runs.
    harness.run_steps(2);
    let settings = harness.state_mut().find_settings_mut();
    settings.range = true;
    settings.delta = 14.0;
    harness
        .get_by_role_and_label(Role::Button, "Find in takes")
        .click();
    settle(&mut harness);
    let answer = harness.state().finder().answer().unwrap().clone();
    assert!(answer.settings.range, "the answer is the second find's");
    let frames = query_frames(&harness);
    // Every place within delta 14, called directly.
    let (_, expected) = engine(dir.path(), QUERY, (0, frames), QueryKind::Range);
    let got: Vec<(usize, usize)> = answer.matches.iter().map(|m| (m.take, m.start)).collect();
    let want: Vec<(usize, usize)> = expected.iter().map(|m| (m.take, m.start)).collect();
    assert_eq!(got, want);
    assert!(!got.is_empty());
    let threshold = 14.0 * frames as f64 * 10.0;
    assert!(answer.matches.iter().all(|m| m.distance <= threshold));
    assert_eq!(spans(&harness).len(), got.len());
}
