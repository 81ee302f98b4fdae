//! The explorer, driven headless with egui_kittest as a person would: widgets found by role and
//! label. Rendering (the snapshots) goes through wgpu; on Linux that is Mesa's lavapipe
//! (Debian's mesa-vulkan-drivers). Create or refresh the snapshots with UPDATE_SNAPSHOTS=1.

#![cfg(feature = "gui")]
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use common::ui::{harness, mask_timings, motion_index, run_query_on, select, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use mocurve::app::jobs::Source;
use mocurve::app::{Explorer, Settings, View};
use mocurve::search::{BoundMode, MotionFeatures, NoSink, SearchIndex, scan};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

#[test]
fn opens_on_the_demo_library_and_shows_the_selected_motion() {
    let mut harness = harness(Source::Demo);
    let library = harness.state().library().unwrap();
    assert_eq!(library.clips.len(), 35);
    assert!(library.failures.is_empty());
    assert!(harness.query_all_by_label("Library").count() >= 1);
    harness.get_by_label_contains("embedded demo library — 35 motions, 0 failed");
    // The first motion is selected at once and its ten curves are listed.
    harness.get_by_label_contains("Motion: bow_big_001.bvh");
    select(&mut harness, "squat_big_001.bvh");
    let squat = motion_index(&harness, "squat_big_001.bvh");
    assert_eq!(harness.state().selected(), Some(squat));
    harness.get_by_label("Motion: squat_big_001.bvh");
    for bone in mocurve::curve::DEFAULT_BONE_NAMES {
        harness.get_by_role_and_label(Role::CheckBox, bone);
    }
    let band = harness.state().envelope_band().unwrap();
    assert_eq!(band.radius, 25, "epsilon 0.2 at length 128");
    assert!(band.mean_width > 0.0);
    // Hiding a curve is one click.
    harness
        .get_by_role_and_label(Role::CheckBox, "r_thigh")
        .click();
    harness.run_steps(2);
    assert!(!harness.state().curve_visible(8));
    harness
        .get_by_role_and_label(Role::CheckBox, "r_thigh")
        .click();
    harness.run_steps(2);
    harness.snapshot("explorer_library_and_motion");
}

#[test]
fn a_query_ranks_matches_as_the_engine_does() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "walk_normal_001.bvh");
    let state = harness.state();
    let results = state.results().expect("the query ran");
    assert!(results.result.exact);
    let library = state.library().unwrap();
    let query = motion_index(&harness, "walk_normal_001.bvh");
    // The engine's own answer with the same settings.
    let settings = Settings::default();
    let index = SearchIndex::build(&library.curves, settings.params).unwrap();
    let features = MotionFeatures::new(&library.curves[query], &settings.params);
    let engine = scan(
        &index,
        &features,
        &settings.scan_options(vec![query]),
        &AtomicBool::new(false),
        &NoSink,
    )
    .unwrap();
    let ui_order: Vec<usize> = results.result.matches.iter().map(|m| m.motion).collect();
    let engine_order: Vec<usize> = engine.matches.iter().map(|m| m.motion).collect();
    assert_eq!(ui_order.len(), 10);
    assert_eq!(ui_order, engine_order);
    // The list shows them, ranked, and the nearest are walks.
    for m in &engine.matches {
        let name = library.clips.info(m.motion).unwrap().name.clone();
        // The library list is filtered to the query's name: what shows is the match list.
        assert!(
            harness.query_all_by_label(&name).count() >= 1,
            "{name} not listed"
        );
    }
    assert_eq!(
        library
            .clips
            .info(engine_order[0])
            .unwrap()
            .label
            .as_deref(),
        Some("walk")
    );
    harness.get_by_label_contains("Exact: the same answer");
    // The first match of another action: its curves leave the query's envelope.
    let other = *engine_order
        .iter()
        .find(|&&m| library.clips.info(m).unwrap().label.as_deref() != Some("walk"))
        .unwrap();
    let other_name = library.clips.info(other).unwrap().name.clone();
    mask_timings(&mut harness);
    harness.snapshot("explorer_matches");
    // Clicking a match opens the comparison: the outlier area is LB_Keogh_Lowe (paper form).
    harness
        .get_all_by_role_and_label(Role::Button, &other_name)
        .last()
        .unwrap()
        .click();
    settle(&mut harness);
    assert_eq!(harness.state().view(), View::Comparison);
    assert_eq!(harness.state().compare_with(), Some(other));
    let area = harness.state().outlier_area().unwrap();
    assert!(area > 0.0 && area.is_finite(), "outlier area {area}");
    harness.get_by_label_contains("outlier area S(V', U', L')");
    mask_timings(&mut harness);
    harness.snapshot("explorer_comparison");
}

#[test]
fn the_epsilon_slider_widens_the_envelope_band() {
    let mut harness = harness(Source::Demo);
    let before = harness.state().envelope_band().unwrap();
    assert_eq!(harness.state().envelope_radius(), 25);
    harness
        .get_by_role_and_label(Role::Slider, "epsilon")
        .set_value_accesskit(0.5);
    settle(&mut harness);
    assert!((harness.state().settings().params.epsilon - 0.5).abs() < 1e-9);
    assert_eq!(harness.state().envelope_radius(), 64);
    let after = harness.state().envelope_band().unwrap();
    assert_eq!(after.radius, 64);
    assert!(
        after.mean_width > before.mean_width,
        "band {} -> {}",
        before.mean_width,
        after.mean_width
    );
    harness.get_by_label("band radius r = 64");
}

#[test]
fn the_paper_mode_labels_its_results_approximate_and_reruns_by_itself() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "kick_normal_001.bvh");
    assert!(harness.state().results().unwrap().result.exact);
    harness
        .get_by_role_and_label(Role::ComboBox, "bound")
        .click();
    harness.run_steps(2);
    harness
        .get_by_role_and_label(Role::Button, "lowe-paper (approximate, the paper's)")
        .click();
    settle(&mut harness);
    assert_eq!(harness.state().settings().bound, BoundMode::LowePaper);
    let results = harness.state().results().unwrap();
    assert_eq!(
        results.settings.bound,
        BoundMode::LowePaper,
        "the query re-ran"
    );
    assert!(!results.result.exact);
    harness.get_by_label("Approximate (paper mode): LB_Keogh_Lowe may drop true matches.");
}

#[test]
fn a_folder_with_a_corrupt_file_lists_its_error_and_loads_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    common::write_demo_files(
        dir.path(),
        &[
            "walk_normal_001.bvh",
            "run_fast_001.bvh",
            "bow_slow_001.bvh",
        ],
    );
    std::fs::write(
        dir.path().join("corrupt.bvh"),
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n}\n",
    )
    .unwrap();
    let harness = harness(Source::Path(dir.path().to_path_buf()));
    let library = harness.state().library().unwrap();
    assert_eq!(library.clips.len(), 3);
    assert_eq!(library.failures.len(), 1);
    let error = library.failures[0].error.to_string();
    assert!(
        error.contains("corrupt.bvh:5:"),
        "names the file and line 5: {error}"
    );
    harness.get_by_label("1 file failed to load");
    harness.get_by_label("corrupt.bvh");
    harness.get_by_label(&error);
    for name in [
        "walk_normal_001.bvh",
        "run_fast_001.bvh",
        "bow_slow_001.bvh",
    ] {
        harness.get_by_role_and_label(Role::Button, name);
    }
}

#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn dropping_a_file_on_the_window_opens_it() {
    let dir = tempfile::tempdir().unwrap();
    common::write_demo_files(dir.path(), &["jump_big_001.bvh"]);
    let mut harness = harness(Source::Demo);
    let file = dir.path().join("jump_big_001.bvh");
    harness
        .input_mut()
        .dropped_files
        .push(Arc::new(Dropped(file.clone())));
    settle(&mut harness);
    let library = harness.state().library().unwrap();
    assert_eq!(library.source, Source::Path(file.clone()));
    assert_eq!(library.clips.len(), 1);
    assert_eq!(harness.state().settings().last_path, Some(file));
}

#[test]
fn space_plays_and_pauses_the_motion() {
    let mut harness = harness(Source::Demo);
    assert!(!harness.state().player().playing);
    harness.key_press(egui::Key::Space);
    harness.run_steps(4);
    assert!(harness.state().player().playing);
    assert!(harness.state().player().frame > 0, "playback advances");
    harness.key_press(egui::Key::Space);
    harness.run_steps(1);
    assert!(!harness.state().player().playing);
}

#[test]
fn a_frame_range_dragged_on_the_plot_becomes_the_query() {
    let mut harness = harness(Source::Demo);
    select(&mut harness, "run_normal_001.bvh");
    let rect = harness.get_by_label("curves plot").rect();
    let at = |f: f32| egui::pos2(rect.left() + f * rect.width(), rect.center().y);
    harness.hover_at(at(0.3));
    harness.step();
    harness.drag_at(at(0.3));
    harness.step();
    for f in [0.35, 0.45, 0.55, 0.65] {
        harness.hover_at(at(f));
        harness.step();
    }
    harness.drop_at(at(0.65));
    settle(&mut harness);
    let (a, b) = harness
        .state()
        .selection()
        .expect("the drag selected frames");
    assert!(a > 0 && b > a + 20, "selected {a}..{b}");
    harness.get_by_label(&format!("selected frames {a}..{b}"));
    harness
        .get_by_role_and_label(Role::Button, "Use as query")
        .click();
    settle(&mut harness);
    let state = harness.state();
    let query = state.query().unwrap();
    assert_eq!(query.frames, (a, b));
    // The engine's answer for that slice.
    let library = state.library().unwrap();
    let settings = Settings::default();
    let index = SearchIndex::build(&library.curves, settings.params).unwrap();
    let features = MotionFeatures::new(&library.curves[query.motion].slice(a..b), &settings.params);
    let engine = scan(
        &index,
        &features,
        &settings.scan_options(vec![query.motion]),
        &AtomicBool::new(false),
        &NoSink,
    )
    .unwrap();
    let results = state.results().unwrap();
    assert_eq!(results.query.frames, (a, b));
    assert_eq!(results.result.matches, engine.matches);
    // Export gives the same list, as CSV and as the CLI's JSON.
    let csv = state
        .export_text(mocurve::app::export::Format::Csv)
        .unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), engine.matches.len());
    for (row, m) in rows.iter().zip(&engine.matches) {
        assert!(
            row.contains(&library.clips.info(m.motion).unwrap().name.clone()),
            "{row}"
        );
    }
    let json: serde_json::Value = serde_json::from_str(
        &state
            .export_text(mocurve::app::export::Format::Json)
            .unwrap(),
    )
    .unwrap();
    assert_eq!(json["query"]["frames"], serde_json::json!([a, b]));
    assert_eq!(
        json["matches"].as_array().unwrap().len(),
        engine.matches.len()
    );
    assert_eq!(json["stats"]["exact"], true);
}

#[test]
fn the_heading_option_adds_four_curves_and_reruns_the_query() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "walk_fast_001.bvh");
    assert_eq!(
        harness.state().library().unwrap().curves[0].curve_count(),
        10
    );
    harness
        .get_by_role_and_label(Role::CheckBox, "heading curves (beyond the paper)")
        .click();
    settle(&mut harness);
    let state = harness.state();
    assert!(state.settings().heading);
    let library = state.library().unwrap();
    assert!(library.curves.iter().all(|c| c.curve_count() == 14));
    let results = state.results().unwrap();
    assert!(
        results.settings.heading,
        "the query re-ran with the heading curves"
    );
    for name in mocurve::curve::heading::HEADING_NAMES {
        harness.get_by_role_and_label(Role::CheckBox, name);
    }
}

#[test]
fn a_folder_reopens_through_the_feature_index_and_parses_clips_when_shown() {
    let data = tempfile::tempdir().unwrap();
    let names = [
        "walk_normal_001.bvh",
        "run_fast_001.bvh",
        "bow_slow_001.bvh",
        "kick_slow_001.bvh",
    ];
    common::write_demo_files(data.path(), &names);
    let before: Vec<_> = std::fs::read_dir(data.path()).unwrap().collect();
    let cache = tempfile::tempdir().unwrap();
    let open = || {
        let mut app = Explorer::new(Source::Path(data.path().to_path_buf()), Settings::default());
        app.set_cache(Some(mocurve::library::cache::FeatureCache::new(
            cache.path(),
        )));
        let mut harness = Harness::builder()
            .with_size([1500.0, 950.0])
            .build_ui_state(|ui, app: &mut Explorer| app.ui(ui), app);
        settle(&mut harness);
        harness
    };
    // The first open parses every file and writes the index (in the cache folder only).
    let first = open();
    let report = first.state().library().unwrap().report.clone().unwrap();
    assert_eq!((report.reused, report.parsed, report.written), (0, 4, true));
    assert!(
        first
            .state()
            .status()
            .contains("0 reused, 4 parsed, new index"),
        "{}",
        first.state().status()
    );
    assert_eq!(
        std::fs::read_dir(data.path()).unwrap().count(),
        before.len()
    );
    assert_eq!(std::fs::read_dir(cache.path()).unwrap().count(), 1);
    drop(first);
    // The second reuses it: nothing parsed to list and search; only the shown clip is.
    let mut harness = open();
    let library = harness.state().library().unwrap();
    let report = library.report.clone().unwrap();
    assert_eq!(
        (report.reused, report.parsed, report.written),
        (4, 0, false)
    );
    assert_eq!(library.clips.len(), 4);
    assert_eq!(library.clips.parsed_count(), 1, "only the selected clip");
    for name in names {
        harness.get_by_role_and_label(Role::Button, name);
    }
    assert!(
        harness.state().status().contains("4 reused, 0 parsed"),
        "{}",
        harness.state().status()
    );
    // Its lazily parsed clip is the clip itself, and the query answers what the engine does.
    let walk = motion_index(&harness, "walk_normal_001.bvh");
    let parsed = harness.state().library().unwrap().clips.clip(walk).unwrap();
    let fresh = mocurve::library::load_clip(
        &data.path().join("walk_normal_001.bvh"),
        &mocurve::library::LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(parsed.motion, fresh.motion);
    assert_eq!(parsed.curves, fresh.curves);
    select(&mut harness, "walk_normal_001.bvh");
    harness
        .get_by_role_and_label(Role::Button, "Use as query")
        .click();
    settle(&mut harness);
    let state = harness.state();
    let results = state.results().expect("the query ran");
    let library = state.library().unwrap();
    let index = SearchIndex::build(&library.curves, state.settings().params).unwrap();
    let query = MotionFeatures::new(&library.curves[walk], &state.settings().params);
    let options = state.settings().scan_options(vec![walk]);
    let engine = scan(&index, &query, &options, &AtomicBool::new(false), &NoSink).unwrap();
    let ids = |m: &[mocurve::search::Match]| m.iter().map(|m| m.motion).collect::<Vec<_>>();
    assert_eq!(ids(&results.result.matches), ids(&engine.matches));
    assert!(!results.result.matches.is_empty());
    // The heading curves need every skeleton: turning them on parses the rest, and they are
    // the clips' own.
    harness
        .get_by_role_and_label(Role::CheckBox, "heading curves (beyond the paper)")
        .click();
    settle(&mut harness);
    let library = harness.state().library().unwrap();
    assert!(library.heading);
    assert_eq!(library.clips.parsed_count(), 4);
    assert_eq!(library.curves[walk], fresh.with_heading());
    assert!(harness.state().results().unwrap().settings.heading);
}

/// Frame time of the comparison view at working length 1024 while playing (a measurement, not
/// an assertion): prints the median and the worst `harness.step()` over 120 frames.
/// `cargo test --release --test explorer -- --ignored --nocapture comparison_frame_time`
#[test]
#[ignore = "a measurement: run by hand"]
fn comparison_frame_time_at_length_1024() {
    let mut harness = harness(Source::Demo);
    harness.state_mut().settings_mut().params.length = 1024;
    settle(&mut harness);
    run_query_on(&mut harness, "walk_normal_001.bvh");
    let first = harness.state().results().unwrap().result.matches[0].motion;
    harness.state_mut().compare(first);
    settle(&mut harness);
    assert_eq!(harness.state().view(), View::Comparison);
    assert!(harness.state().outlier_area().is_some(), "computed");
    harness.state_mut().player_mut().playing = true;
    harness.run_steps(3);
    let frames = 120;
    let mut times: Vec<f64> = (0..frames)
        .map(|_| {
            let started = Instant::now();
            harness.step();
            started.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    assert!(harness.state().player().playing);
    times.sort_by(f64::total_cmp);
    println!(
        "comparison view, length 1024, playing: {frames} frames, median {:.2} ms, worst {:.2} ms",
        times[frames / 2],
        times[frames - 1]
    );
}

#[test]
fn the_comparison_is_computed_once_per_match_and_parameters() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "run_normal_001.bvh");
    let matches: Vec<usize> = harness
        .state()
        .results()
        .unwrap()
        .result
        .matches
        .iter()
        .map(|m| m.motion)
        .collect();
    harness.state_mut().compare(matches[0]);
    settle(&mut harness);
    let computed = |h: &Harness<'static, Explorer>| {
        std::ptr::from_ref(h.state().comparison().expect("computed"))
    };
    let first = computed(&harness);
    assert_eq!(
        harness.state().comparison().unwrap().key.candidate,
        matches[0]
    );
    // Playing redraws every frame from the same comparison.
    harness.state_mut().player_mut().playing = true;
    harness.run_steps(10);
    assert_eq!(computed(&harness), first, "not recomputed while playing");
    harness.state_mut().player_mut().playing = false;
    // Another match, then other parameters: each a new comparison.
    harness.state_mut().compare(matches[1]);
    settle(&mut harness);
    assert_eq!(
        harness.state().comparison().unwrap().key.candidate,
        matches[1]
    );
    assert_ne!(computed(&harness), first);
    let second = computed(&harness);
    harness
        .get_by_role_and_label(Role::Slider, "epsilon")
        .set_value_accesskit(0.3);
    settle(&mut harness);
    let comparison = harness.state().comparison().unwrap();
    assert_ne!(std::ptr::from_ref(comparison), second);
    assert_eq!(
        comparison.key.params.band(),
        38,
        "epsilon 0.3 at length 128"
    );
    assert_eq!(comparison.key.candidate, matches[1]);
}

#[test]
fn a_job_runs_on_a_named_thread_and_dropping_it_cancels_and_joins() {
    use mocurve::app::jobs::Job;
    use std::sync::atomic::{AtomicBool, Ordering};
    // Answers at once, from a thread with the job's name.
    let mut job = Job::spawn(
        "mocurve-test",
        |_| std::thread::current().name().map(str::to_string),
        || {},
    )
    .unwrap();
    let started = Instant::now();
    let name = loop {
        if let Some(name) = job.poll() {
            break name;
        }
        assert!(started.elapsed() < Duration::from_secs(10));
        std::thread::sleep(Duration::from_millis(1));
    };
    assert_eq!(name.as_deref(), Some("mocurve-test"));
    // Works until cancelled: the drop cancels it and waits for it.
    let finished = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&finished);
    let job = Job::spawn(
        "mocurve-test",
        move |cancel: &AtomicBool| {
            while !cancel.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(1));
            }
            flag.store(true, Ordering::Relaxed);
        },
        || {},
    )
    .unwrap();
    assert!(!finished.load(Ordering::Relaxed));
    drop(job);
    assert!(finished.load(Ordering::Relaxed), "joined after the cancel");
}
