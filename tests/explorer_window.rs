//! The explorer as the window runs it: the start script of `--query … --screenshot`, small
//! windows, the dialogs that cannot open, quitting and coming back (kittest, headless).

#![cfg(feature = "gui")]
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use egui_kittest::Harness;
use mocurve::app::jobs::Source;
use mocurve::app::script::{Script, ScriptState, StartQuery};
use mocurve::app::{Explorer, Settings, View};
use std::path::PathBuf;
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
