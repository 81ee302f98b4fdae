//! The explorer as the window runs it: the start script of `--query … --screenshot`, small
//! windows, the dialogs that cannot open, quitting and coming back (kittest, headless).

#![cfg(feature = "gui")]
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use common::ui::{WithDialogs, harness_at, settle, settle_dialogs};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use mocurve::app::jobs::Source;
use mocurve::app::script::{Script, ScriptState, StartQuery};
use mocurve::app::{Explorer, Settings, View};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The explorer with its start script, as the shell steps them.
struct Started {
    explorer: Explorer,
    script: Script,
    state: ScriptState,
}

fn started(query: Option<StartQuery>, view: Option<View>) -> Harness<'static, Started> {
    let app = Started {
        explorer: Explorer::new(Source::Demo, Settings::default()),
        script: Script::new(query, view),
        state: ScriptState::Running,
    };
    Harness::builder()
        .with_size([1500.0, 950.0])
        .build_ui_state(
            |ui, s: &mut Started| {
                s.explorer.ui(ui);
                s.state = s.script.step(&mut s.explorer);
            },
            app,
        )
}

/// Steps until the script has settled or failed.
fn run_script(harness: &mut Harness<'static, Started>) -> ScriptState {
    let started = Instant::now();
    loop {
        harness.step();
        if harness.state().state != ScriptState::Running {
            return harness.state().state.clone();
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "never settled"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn the_start_query_runs_and_opens_the_first_match_before_settling() {
    let query = StartQuery {
        file: PathBuf::from("walk_normal_001.bvh"),
        frames: Some((10, 90)),
    };
    let mut harness = started(Some(query), None);
    assert_eq!(run_script(&mut harness), ScriptState::Settled);
    let explorer = &harness.state().explorer;
    assert!(!explorer.is_busy(), "nothing runs once settled");
    let spec = explorer.query().unwrap();
    let library = explorer.library().unwrap();
    assert_eq!(
        library.clips.info(spec.motion).unwrap().name,
        "walk_normal_001.bvh"
    );
    assert_eq!(spec.frames, (10, 90));
    let results = explorer.results().expect("the query ran");
    assert_eq!(results.query.frames, (10, 90));
    let first = results.result.matches[0].motion;
    assert_eq!(explorer.view(), View::Comparison);
    assert_eq!(explorer.compare_with(), Some(first));
    let comparison = explorer.comparison().expect("the comparison was computed");
    assert_eq!(comparison.key.candidate, first);
    assert!(explorer.outlier_area().is_some());
}

#[test]
fn the_start_script_can_end_on_the_motion_view() {
    let query = StartQuery {
        file: PathBuf::from("kick_big_001.bvh"),
        frames: None,
    };
    let mut harness = started(Some(query), Some(View::Motion));
    assert_eq!(run_script(&mut harness), ScriptState::Settled);
    let explorer = &harness.state().explorer;
    assert_eq!(explorer.view(), View::Motion);
    let spec = explorer.query().unwrap();
    assert_eq!(explorer.selected(), Some(spec.motion));
    assert!(explorer.results().is_some());
}

#[test]
fn a_start_query_outside_the_library_or_its_frames_fails_with_a_message() {
    let outside = StartQuery {
        file: PathBuf::from("/nowhere/not_a_clip.bvh"),
        frames: None,
    };
    let mut harness = started(Some(outside), None);
    let ScriptState::Failed(message) = run_script(&mut harness) else {
        panic!("a clip that is not in the library cannot be the query");
    };
    assert!(message.contains("not_a_clip.bvh"), "{message}");
    assert!(message.contains("not a clip of the library"), "{message}");
    let beyond = StartQuery {
        file: PathBuf::from("walk_normal_001.bvh"),
        frames: Some((0, 100_000)),
    };
    let mut harness = started(Some(beyond), None);
    let ScriptState::Failed(message) = run_script(&mut harness) else {
        panic!("frames beyond the clip cannot be the query");
    };
    assert!(message.contains("0..100000"), "{message}");
}

/// The motion view's plots and the query controls lie inside a window of `size`, the plots
/// left of the query panel; with `all_matches`, so does every match's row.
fn assert_usable(harness: &Harness<'static, Explorer>, size: egui::Vec2, all_matches: bool) {
    let window = egui::Rect::from_min_size(egui::Pos2::ZERO, size);
    let query = harness.get_by_label("Query").rect();
    let run = harness
        .get_by_role_and_label(Role::Button, "Run query")
        .rect();
    let plot = harness.get_by_label("curves plot").rect();
    let skeleton = harness.get_by_label("skeleton view").rect();
    for (what, rect) in [
        ("query", query),
        ("run", run),
        ("plot", plot),
        ("skeleton", skeleton),
    ] {
        assert!(
            window.contains_rect(rect),
            "{what} {rect:?} outside {window:?}"
        );
    }
    assert!(
        plot.width() >= 250.0 && plot.height() >= 120.0,
        "plot {plot:?}"
    );
    assert!(skeleton.width() >= 100.0, "skeleton {skeleton:?}");
    assert!(
        plot.right() <= query.left() && skeleton.right() <= query.left(),
        "plot {plot:?} skeleton {skeleton:?} query {query:?}"
    );
    if !all_matches {
        return;
    }
    // Every match's row shows in the query panel.
    let explorer = harness.state();
    let library = explorer.library().unwrap();
    for m in &explorer.results().unwrap().result.matches {
        let name = &library.clips.info(m.motion).unwrap().name;
        let shown = harness
            .get_all_by_role_and_label(Role::Button, name)
            .any(|n| n.rect().left() >= query.left() && window.contains_rect(n.rect()));
        assert!(shown, "match {name} not shown in the query panel");
    }
}

#[test]
fn at_800_by_600_the_query_controls_plots_and_matches_stay_usable() {
    let size = egui::vec2(800.0, 600.0);
    let mut harness = harness_at(Source::Demo, [size.x, size.y]);
    assert!(harness.state().results().is_none());
    // Run query works at this size: the selected motion becomes the query.
    harness
        .get_by_role_and_label(Role::Button, "Run query")
        .click();
    settle(&mut harness);
    assert_eq!(harness.state().results().unwrap().result.matches.len(), 10);
    assert_usable(&harness, size, true);
}

#[test]
fn a_window_resized_to_9000_and_back_keeps_its_state_and_layout() {
    let mut harness = harness_at(Source::Demo, [1500.0, 950.0]);
    harness
        .get_by_role_and_label(Role::Button, "Run query")
        .click();
    settle(&mut harness);
    let before = harness.state().query();
    harness.set_size(egui::vec2(9000.0, 9000.0));
    harness.run_steps(3);
    assert_usable(&harness, egui::vec2(9000.0, 9000.0), true);
    harness.set_size(egui::vec2(800.0, 600.0));
    harness.run_steps(3);
    assert_eq!(harness.state().query(), before);
    assert_eq!(harness.state().library().unwrap().clips.len(), 35);
    // The parameters were open at the larger size and stay open: the matches are below them,
    // in the panel's scroll area.
    assert_usable(&harness, egui::vec2(800.0, 600.0), false);
}

fn with_dialogs(
    opener: mocurve::app::dialogs::Opener,
    available: Result<(), String>,
) -> Harness<'static, WithDialogs> {
    common::ui::dialogs_harness(Source::Demo, None, opener, [1500.0, 950.0], available)
}

#[test]
fn with_no_desktop_portal_open_and_export_say_so_in_the_status_line() {
    let opened = Arc::new(AtomicUsize::new(0));
    let count = Arc::clone(&opened);
    let opener: mocurve::app::dialogs::Opener = Arc::new(move |_| {
        count.fetch_add(1, Ordering::Relaxed);
        None
    });
    let no_portal = mocurve::app::dialogs::availability(|_| None, |_| false);
    assert!(
        no_portal.is_err(),
        "no D-Bus session and no zenity: no dialog"
    );
    let mut harness = with_dialogs(opener, no_portal);
    // Ctrl+O.
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
    settle_dialogs(&mut harness);
    harness.get_by_label_contains("Cannot open a folder: no file dialog can open here");
    harness.get_by_label_contains("drop a file or folder on the window");
    // File › Open folder…
    harness.state_mut().explorer.set_status(String::new());
    harness.get_by_label("File").click();
    harness.run_steps(2);
    harness.get_by_label_contains("Open folder…").click();
    settle_dialogs(&mut harness);
    harness.get_by_label_contains("Cannot open a folder: no file dialog can open here");
    // Export CSV, once there are matches.
    harness
        .get_by_role_and_label(Role::Button, "Run query")
        .click();
    settle_dialogs(&mut harness);
    harness
        .get_by_role_and_label(Role::Button, "Export CSV")
        .click();
    settle_dialogs(&mut harness);
    harness.get_by_label_contains("Cannot export the matches: no file dialog can open here");
    assert_eq!(opened.load(Ordering::Relaxed), 0, "no dialog was tried");
}

#[test]
fn a_dialog_that_closes_without_a_path_says_nothing_was_chosen() {
    let opener: mocurve::app::dialogs::Opener = Arc::new(|_| None);
    let mut harness = with_dialogs(opener, Ok(()));
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
    settle_dialogs(&mut harness);
    harness.get_by_label_contains("Nothing chosen to open a folder");
    // A portal or zenity makes a dialog possible.
    let bus = |name: &str| (name == "DBUS_SESSION_BUS_ADDRESS").then(|| "unix:path=/b".into());
    assert!(mocurve::app::dialogs::availability(bus, |_| false).is_ok());
    let path = |name: &str| (name == "PATH").then(|| "/usr/bin".into());
    let zenity = |p: &std::path::Path| p == std::path::Path::new("/usr/bin/zenity");
    assert!(mocurve::app::dialogs::availability(path, zenity).is_ok());
}

/// Whether the last frame asked the window to close.
fn asked_to_close(harness: &Harness<'static, Explorer>) -> bool {
    harness
        .output()
        .viewport_output
        .values()
        .any(|v| v.commands.contains(&egui::ViewportCommand::Close))
}

/// Whether one of the next few frames asks the window to close.
fn closes_soon(harness: &mut Harness<'static, Explorer>) -> bool {
    (0..4).any(|_| {
        harness.step();
        asked_to_close(harness)
    })
}

#[test]
fn quit_closes_through_eframe_and_library_and_parameters_come_back() {
    let data = tempfile::tempdir().unwrap();
    common::write_demo_files(
        data.path(),
        &[
            "walk_normal_001.bvh",
            "run_fast_001.bvh",
            "bow_slow_001.bvh",
        ],
    );
    let mut harness = harness_at(Source::Path(data.path().to_path_buf()), [1500.0, 950.0]);
    harness
        .get_by_role_and_label(Role::Slider, "epsilon")
        .set_value_accesskit(0.35);
    settle(&mut harness);
    harness
        .get_by_role_and_label(Role::CheckBox, "heading curves (beyond the paper)")
        .click();
    settle(&mut harness);
    // Ctrl+Q (as winit sends it) asks eframe to close the window (which then saves, as below).
    assert!(!asked_to_close(&harness));
    harness.event(egui::Event::Key {
        key: egui::Key::Q,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers: egui::Modifiers::COMMAND,
    });
    assert!(closes_soon(&mut harness), "Ctrl+Q closes the window");
    harness.run_steps(2);
    // File › Quit too.
    harness.get_by_label("File").click();
    harness.run_steps(2);
    assert!(!asked_to_close(&harness));
    harness.get_by_label_contains("Quit").click();
    assert!(closes_soon(&mut harness), "File › Quit closes the window");
    let mut storage = common::storage::MemoryStorage::default();
    mocurve::app::save_settings(harness.state().settings(), &mut storage);
    drop(harness);
    // A new window: the same library, the same parameters.
    let settings = mocurve::app::load_settings(Some(&storage));
    assert!((settings.params.epsilon - 0.35).abs() < 1e-9);
    assert!(settings.heading);
    let source = mocurve::app::start_source(None, &settings);
    assert_eq!(source, Source::Path(data.path().to_path_buf()));
    let app = Explorer::new(source, settings);
    let mut harness = Harness::builder()
        .with_size([1500.0, 950.0])
        .build_ui_state(|ui, app: &mut Explorer| app.ui(ui), app);
    settle(&mut harness);
    let library = harness.state().library().unwrap();
    assert_eq!(library.clips.len(), 3);
    assert!(library.heading, "the heading curves are back on");
    assert_eq!(
        harness.state().envelope_radius(),
        44,
        "epsilon 0.35 at length 128"
    );
    harness.get_by_label("band radius r = 44");
    // Nothing stored: the demo and the defaults.
    let empty = common::storage::MemoryStorage::default();
    let defaults = mocurve::app::load_settings(Some(&empty));
    assert_eq!(defaults, Settings::default());
    assert_eq!(mocurve::app::start_source(None, &defaults), Source::Demo);
}

#[test]
fn an_empty_folder_says_no_motion_files_were_found_there() {
    let empty = tempfile::tempdir().unwrap();
    std::fs::write(empty.path().join("notes.txt"), "not a motion").unwrap();
    let harness = harness_at(Source::Path(empty.path().to_path_buf()), [1500.0, 950.0]);
    let library = harness.state().library().unwrap();
    assert_eq!(library.clips.len(), 0);
    let wanted = format!(
        "no motion files (.bvh, .amc, .fbx, .glb, .gltf) found in {}",
        empty.path().display()
    );
    // In the middle of the window and in the status line.
    assert!(
        harness.query_all_by_label_contains(&wanted).count() >= 2,
        "{wanted}"
    );
    assert!(harness.state().status().contains(&wanted));
    assert!(
        harness
            .query_by_label("Select a motion in the library.")
            .is_none()
    );
}

#[test]
fn one_failed_file_is_one_file_in_the_panel_and_the_status_line() {
    let dir = tempfile::tempdir().unwrap();
    common::write_demo_files(dir.path(), &["walk_normal_001.bvh"]);
    std::fs::write(dir.path().join("corrupt.bvh"), "HIERARCHY\nROOT Hips\n").unwrap();
    let harness = harness_at(Source::Path(dir.path().to_path_buf()), [1500.0, 950.0]);
    harness.get_by_label("1 file failed to load");
    let status = harness.state().status();
    assert!(status.contains("; 1 file failed"), "{status}");
    assert!(!status.contains("files failed"), "{status}");
}

#[test]
fn the_status_line_says_a_new_search_runs_until_its_results_arrive() {
    let mut harness = harness_at(Source::Demo, [1500.0, 950.0]);
    harness
        .get_by_role_and_label(Role::Button, "Run query")
        .click();
    settle(&mut harness);
    let first = harness.state().status().to_string();
    assert!(first.starts_with("10 matches in "), "{first}");
    // Again: from the frame the run starts until its answer, the line says it is searching.
    harness
        .get_by_role_and_label(Role::Button, "Run query")
        .click();
    let started = Instant::now();
    let mut seen = Vec::new();
    while {
        harness.step();
        let status = harness.state().status().to_string();
        if seen.last() != Some(&status) {
            seen.push(status);
        }
        harness.state().is_busy()
    } {
        assert!(started.elapsed() < Duration::from_secs(60));
    }
    let searching = "Searching for frames 0..109 of bow_big_001.bvh…";
    assert!(seen.iter().any(|s| s == searching), "{seen:?}");
    // The run's own answer may read the same as the first one (same count, same time): only
    // the statuses before it count here.
    assert!(
        !seen[..seen.len() - 1].contains(&first),
        "the old count never shows during the run: {seen:?}"
    );
    assert!(
        seen.last().unwrap().starts_with("10 matches in "),
        "{seen:?}"
    );
}

#[test]
fn a_screenshot_is_saved_as_an_rgb_png_of_the_window_pixels() {
    let pixels = vec![
        egui::Color32::from_rgb(255, 0, 0),
        egui::Color32::from_rgb(0, 255, 0),
        egui::Color32::from_rgb(0, 0, 255),
        egui::Color32::from_rgb(10, 20, 30),
        egui::Color32::WHITE,
        egui::Color32::BLACK,
    ];
    let image = egui::ColorImage::new([3, 2], pixels);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("shot.png");
    mocurve::app::script::save_png(&path, &image).unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buffer = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buffer).unwrap();
    assert_eq!((info.width, info.height), (3, 2));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(
        &buffer[..info.buffer_size()],
        &[
            255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30, 255, 255, 255, 0, 0, 0
        ]
    );
    // A folder that does not exist: an error naming the file (exit 3 in the binary).
    let error =
        mocurve::app::script::save_png(&dir.path().join("no/such/shot.png"), &image).unwrap_err();
    assert!(error.to_string().contains("shot.png"), "{error}");
    assert_eq!(error.exit_code(), mocurve::cli::EXIT_IO);
}

#[test]
fn view_performance_shows_the_frame_times_and_what_runs_in_the_background() {
    let mut harness = Harness::builder()
        .with_size([1500.0, 950.0])
        .build_ui_state(
            |ui, app: &mut Explorer| app.ui(ui),
            Explorer::new(Source::Demo, Settings::default()),
        );
    // Before its first frame the explorer has the demo library to load.
    assert_eq!(harness.state().background(), "loading the library");
    let started = Instant::now();
    while harness.state().is_busy() {
        harness.step();
        assert!(started.elapsed() < Duration::from_secs(60), "never settled");
    }
    assert_eq!(harness.state().background(), "idle");
    harness.get_by_label("View").click();
    harness.run_steps(2);
    harness
        .get_by_role_and_label(Role::CheckBox, "Performance")
        .click();
    harness.run_steps(4);
    harness.get_by_label_contains("frame time over the last 5 s");
    harness.get_by_label_contains(" ms, median ");
    harness.get_by_label_contains(" ms, worst ");
    harness.get_by_label_contains("background: idle");
}

/// Opening ../shared/mocap cold (no feature index) and warm, and an epsilon change to updated
/// results on bandai1 (a measurement, not an assertion):
/// `cargo test --release --test explorer_window -- --ignored --nocapture open_and_retune_times`
#[test]
#[ignore = "a measurement: run by hand"]
fn open_and_retune_times() {
    let Some(data) = common::mocap_dir() else {
        return;
    };
    let cache = tempfile::tempdir().unwrap();
    let open = |dir: PathBuf| {
        let mut app = Explorer::new(Source::Path(dir), Settings::default());
        app.set_cache(Some(mocurve::library::cache::FeatureCache::new(
            cache.path(),
        )));
        let mut harness = Harness::builder()
            .with_size([1500.0, 950.0])
            .build_ui_state(|ui, app: &mut Explorer| app.ui(ui), app);
        let started = Instant::now();
        while harness.state().library().is_none() {
            harness.step();
            assert!(started.elapsed() < Duration::from_secs(60), "never loaded");
        }
        (harness, started.elapsed().as_secs_f64())
    };
    let (_, cold) = open(data.clone());
    let (_, warm) = open(data.clone());
    println!("../shared/mocap until the list is usable: cold {cold:.3} s, warm {warm:.3} s");
    let (mut harness, _) = open(data.join("bandai1"));
    while harness.state().is_busy() {
        harness.step();
    }
    harness
        .get_by_role_and_label(Role::Button, "Use as query")
        .click();
    while harness.state().is_busy() || harness.state().results().is_none() {
        harness.step();
    }
    for epsilon in [0.3, 0.1, 0.25] {
        harness
            .get_by_role_and_label(Role::Slider, "epsilon")
            .set_value_accesskit(epsilon);
        let started = Instant::now();
        loop {
            harness.step();
            let done = harness
                .state()
                .results()
                .is_some_and(|r| (r.settings.params.epsilon - epsilon).abs() < 1e-9);
            if done && !harness.state().is_busy() {
                break;
            }
            assert!(started.elapsed() < Duration::from_secs(60), "never re-ran");
        }
        println!(
            "epsilon -> {epsilon}: results {:.3} s after the change, plus the {} s debounce",
            started.elapsed().as_secs_f64(),
            mocurve::app::DEBOUNCE_SECS
        );
    }
}
