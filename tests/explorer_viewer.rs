//! The explorer's skeleton view and playback, driven headless with egui_kittest: framing to the
//! body (a walk fills the view, a new clip is framed afresh), the camera's F, Home and
//! double-click, the arrow keys (every press a frame), the loop range, the time on the
//! scrubber, the ghost overlay of the comparison, and playback asking for repaints at the clip's
//! frame rate rather than every frame. Real clips (bandai1) where the framing matters: its rig
//! keeps a reference node at the origin while the hips travel.

#![cfg(feature = "gui")]
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use common::ui::{harness_at, select, settle};
use egui::accesskit::Role;
use egui::{Event, Key, Modifiers, PointerButton, Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use mocurve::app::jobs::Source;
use mocurve::app::skeleton_view::{self, Camera, Drawn};
use mocurve::app::{Explorer, View};
use std::path::PathBuf;
use std::time::Duration;

const WALK: &str = "dataset-1_walk_normal_001.bvh";
const PUNCH: &str = "dataset-1_punch_normal_001.bvh";

/// A folder of a few bandai1 clips (walks, a run, a punch), or None without the real data.
fn bandai_folder() -> Option<(tempfile::TempDir, PathBuf)> {
    let bandai = common::mocap_dir()?.join("bandai1");
    let dir = tempfile::tempdir().unwrap();
    for name in [
        WALK,
        "dataset-1_walk_happy_001.bvh",
        "dataset-1_walk_sad_001.bvh",
        "dataset-1_walk_tired_001.bvh",
        "dataset-1_run_normal_001.bvh",
        PUNCH,
    ] {
        std::fs::copy(bandai.join(name), dir.path().join(name)).unwrap();
    }
    let path = dir.path().to_path_buf();
    Some((dir, path))
}

/// The explorer on a few bandai1 clips with the walk shown (None without the real data).
fn on_the_walk(size: [f32; 2]) -> Option<(tempfile::TempDir, Harness<'static, Explorer>)> {
    let (dir, folder) = bandai_folder()?;
    let mut harness = harness_at(Source::Path(folder), size);
    select(&mut harness, WALK);
    Some((dir, harness))
}

/// `n` presses of `key`, each pressed and released, all arriving within one frame (as quick
/// presses do in a real window between two repaints).
fn presses_in_one_frame(harness: &mut Harness<'static, Explorer>, key: Key, n: usize) {
    keys_in_one_frame(harness, &vec![key; n]);
}

/// `keys` pressed and released in this order, all within one frame.
fn keys_in_one_frame(harness: &mut Harness<'static, Explorer>, keys: &[Key]) {
    for &key in keys {
        for pressed in [true, false] {
            harness.input_mut().events.push(Event::Key {
                key,
                physical_key: None,
                pressed,
                repeat: false,
                modifiers: Modifiers::NONE,
            });
        }
    }
    harness.step();
}

/// Hides what changes from run to run before a snapshot: timings and the temporary folder's
/// name, from each such label's left edge, a fixed width.
fn mask_changing(harness: &mut Harness<'static, Explorer>) {
    let rects: Vec<egui::Rect> = harness
        .query_all_by_label_contains(" ms")
        .chain(harness.query_all_by_label_contains("motions, 0 failed"))
        .map(|n| egui::Rect::from_min_size(n.rect().min, egui::vec2(420.0, n.rect().height())))
        .collect();
    for rect in rects {
        harness.mask(rect);
    }
}

fn drawn(harness: &Harness<'static, Explorer>, label: &str) -> Drawn {
    skeleton_view::drawn(&harness.ctx)
        .into_iter()
        .find(|d| d.label == label)
        .unwrap_or_else(|| panic!("no view {label} drawn"))
}

/// The body's height on screen over the view's.
fn filled(d: &Drawn) -> f32 {
    d.body.height() / d.canvas.height()
}

/// The body lies inside its view (not cropped).
fn inside(d: &Drawn) -> bool {
    d.canvas.expand(1.0).contains_rect(d.body)
}

/// Drags on the skeleton view from its centre by `by`, with `button`.
/// What the library lists of its first clip.
fn first_clip(harness: &Harness<'static, Explorer>) -> mocurve::app::clips::ClipInfo {
    harness
        .state()
        .library()
        .unwrap()
        .clips
        .info(0)
        .unwrap()
        .clone()
}

/// Presses and releases `key`, then lets egui settle.
fn press(harness: &mut Harness<'static, Explorer>, key: Key) {
    harness.key_press(key);
    harness.run_steps(2);
}

/// Clicks the widget of `role` named `label`, then runs `steps` frames.
fn click(harness: &mut Harness<'static, Explorer>, role: Role, label: &str, steps: usize) {
    harness.get_by_role_and_label(role, label).click();
    harness.run_steps(steps);
}

/// Puts the pointer on the middle of the view named `label`; returns where that is.
fn hover_view(harness: &mut Harness<'static, Explorer>, label: &str) -> Pos2 {
    let at = harness
        .get_by_role_and_label(Role::Canvas, label)
        .rect()
        .center();
    harness.hover_at(at);
    harness.step();
    at
}

fn drag_view(
    harness: &mut Harness<'static, Explorer>,
    label: &str,
    button: PointerButton,
    by: Vec2,
) {
    let at = hover_view(harness, label);
    let button_event = |pos: Pos2, pressed| Event::PointerButton {
        pos,
        button,
        pressed,
        modifiers: Modifiers::NONE,
    };
    harness.event(button_event(at, true));
    harness.step();
    for k in 1..=4 {
        harness.hover_at(at + by * (k as f32 / 4.0));
        harness.step();
    }
    harness.event(button_event(at + by, false));
    harness.run_steps(2);
}

/// Drags on the motion view's skeleton: orbits.
fn orbit(harness: &mut Harness<'static, Explorer>, by: Vec2) {
    drag_view(harness, "skeleton view", PointerButton::Primary, by);
}

/// Right-drags on the motion view's skeleton: pans.
fn pan(harness: &mut Harness<'static, Explorer>, by: Vec2) {
    drag_view(harness, "skeleton view", PointerButton::Secondary, by);
}

fn scroll_over(harness: &mut Harness<'static, Explorer>, label: &str, lines: f32) {
    hover_view(harness, label);
    harness.event(Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: Vec2::new(0.0, 40.0 * lines),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
        modifiers: Modifiers::NONE,
    });
    harness.run_steps(6);
}

#[test]
fn a_walk_fills_the_view_and_a_new_clip_is_framed_afresh() {
    let Some((_dir, mut harness)) = on_the_walk([1500.0, 950.0]) else {
        return;
    };
    let walk = drawn(&harness, "skeleton view");
    // Framed to the body, not the path from the origin the rig's reference node stays at:
    // the issue measured about 40 of 360 points.
    assert!(
        filled(&walk) > 0.6 && inside(&walk),
        "walk: body {:?} in view {:?}",
        walk.body,
        walk.canvas
    );
    assert_eq!(harness.state().camera().follow, None);
    let follow = harness.get_by_role_and_label(Role::CheckBox, "follow");
    assert_eq!(
        follow.accesskit_node().toggled(),
        Some(egui::accesskit::Toggled::True),
        "a walk travels: the camera follows it"
    );
    // Still framed later in the walk, having travelled.
    presses_in_one_frame(&mut harness, Key::ArrowRight, 150);
    harness.run_steps(2);
    let later = drawn(&harness, "skeleton view");
    assert!(filled(&later) > 0.6 && inside(&later), "{later:?}");
    // Zoomed in, then another clip: framed afresh, not cropped.
    scroll_over(&mut harness, "skeleton view", 5.0);
    let zoom = harness.state().camera().zoom;
    assert!(zoom > 1.2, "scrolling zooms in: {zoom}");
    let zoomed = drawn(&harness, "skeleton view");
    assert!(filled(&zoomed) > filled(&later));
    // Follow turned off: the camera stays where the body was and the walk moves away from the
    // view's centre; F frames it again where it is now.
    press(&mut harness, Key::F);
    click(&mut harness, Role::CheckBox, "follow", 2);
    let camera = *harness.state().camera();
    assert_eq!(camera.follow, Some(false));
    assert!(camera.anchor.is_some(), "{camera:?}");
    let centre_gap = |d: &Drawn| (d.body.center() - d.canvas.center()).length();
    let stayed = drawn(&harness, "skeleton view");
    presses_in_one_frame(&mut harness, Key::ArrowLeft, 120);
    harness.run_steps(2);
    let away = drawn(&harness, "skeleton view");
    assert!(
        centre_gap(&away) > centre_gap(&stayed) + 20.0,
        "{stayed:?} -> {away:?}"
    );
    press(&mut harness, Key::F);
    let framed = drawn(&harness, "skeleton view");
    assert!(
        centre_gap(&framed) < centre_gap(&away) - 20.0 && inside(&framed),
        "{away:?} -> {framed:?}"
    );
    select(&mut harness, PUNCH);
    let camera = *harness.state().camera();
    assert_eq!((camera.zoom, camera.pan), (1.0, [0.0; 2]));
    let punch = drawn(&harness, "skeleton view");
    assert!(filled(&punch) > 0.5 && inside(&punch), "punch: {punch:?}");
    let follow = harness.get_by_role_and_label(Role::CheckBox, "follow");
    assert_eq!(
        follow.accesskit_node().toggled(),
        Some(egui::accesskit::Toggled::False),
        "a punch stays in place: the camera does not follow"
    );
}

#[test]
fn f_home_and_double_click_reset_the_camera() {
    let mut harness = harness_at(Source::Demo, [1500.0, 950.0]);
    let default = Camera::default();
    // Orbit, zoom and pan, each through the pointer.
    orbit(&mut harness, Vec2::new(80.0, 30.0));
    let orbited = *harness.state().camera();
    assert!(
        (orbited.yaw - default.yaw - 0.8).abs() < 0.05,
        "{orbited:?}"
    );
    assert!(
        (orbited.pitch - default.pitch - 0.3).abs() < 0.05,
        "{orbited:?}"
    );
    scroll_over(&mut harness, "skeleton view", 5.0);
    pan(&mut harness, Vec2::new(-40.0, 25.0));
    let moved = *harness.state().camera();
    assert!(moved.zoom > 1.2, "{moved:?}");
    assert_eq!(moved.pan, [-40.0, 25.0], "a right drag pans");
    assert_eq!((moved.yaw, moved.pitch), (orbited.yaw, orbited.pitch));
    let before = drawn(&harness, "skeleton view");
    // F frames the skeleton: zoom and pan undone, the orbit kept.
    press(&mut harness, Key::F);
    let framed = *harness.state().camera();
    assert_eq!((framed.zoom, framed.pan), (1.0, [0.0; 2]));
    assert_eq!((framed.yaw, framed.pitch), (orbited.yaw, orbited.pitch));
    let after = drawn(&harness, "skeleton view");
    assert!(
        inside(&after) && filled(&after) > 0.5,
        "{before:?} -> {after:?}"
    );
    // Home resets the orbit too.
    press(&mut harness, Key::Home);
    assert_eq!(*harness.state().camera(), default);
    // So does a double-click on the view.
    orbit(&mut harness, Vec2::new(-50.0, 10.0));
    scroll_over(&mut harness, "skeleton view", 3.0);
    assert_ne!(*harness.state().camera(), default);
    let at = hover_view(&mut harness, "skeleton view");
    for pressed in [true, false, true, false] {
        harness.input_mut().events.push(Event::PointerButton {
            pos: at,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        });
    }
    harness.run_steps(2);
    assert_eq!(*harness.state().camera(), default, "double-click resets");
    // The buttons do the same as the keys.
    pan(&mut harness, Vec2::new(30.0, 0.0));
    click(&mut harness, Role::Button, "Frame", 2);
    assert_eq!(harness.state().camera().pan, [0.0; 2]);
    orbit(&mut harness, Vec2::new(30.0, 0.0));
    click(&mut harness, Role::Button, "Reset", 2);
    assert_eq!(*harness.state().camera(), default);
}

#[test]
fn five_quick_arrow_presses_in_one_frame_step_five_frames() {
    let mut harness = harness_at(Source::Demo, [1500.0, 950.0]);
    assert_eq!(harness.state().player().frame, 0);
    presses_in_one_frame(&mut harness, Key::ArrowRight, 5);
    assert_eq!(harness.state().player().frame, 5);
    presses_in_one_frame(&mut harness, Key::ArrowLeft, 2);
    assert_eq!(harness.state().player().frame, 3);
    // One at a time, too.
    for _ in 0..4 {
        harness.key_press(Key::ArrowRight);
    }
    harness.run_steps(1);
    assert_eq!(harness.state().player().frame, 7);
    // Keys that came in one slow frame act in their order: → → → I → → O.
    use Key::{ArrowRight as R, I, O};
    keys_in_one_frame(&mut harness, &[R, R, R, I, R, R, O]);
    let player = *harness.state().player();
    assert_eq!(player.frame, 12);
    assert_eq!((player.loop_in, player.loop_out), (Some(10), Some(13)));
    // Never past either end.
    presses_in_one_frame(&mut harness, Key::ArrowLeft, 20);
    assert_eq!(harness.state().player().frame, 0);
    let frames = first_clip(&harness).frames;
    presses_in_one_frame(&mut harness, Key::ArrowRight, frames + 10);
    assert_eq!(harness.state().player().frame, frames - 1);
}

#[test]
fn the_scrubber_shows_seconds_and_frames() {
    let Some((_dir, mut harness)) = on_the_walk([1500.0, 950.0]) else {
        return;
    };
    harness.get_by_label("0.00 s · frame 0 / 195");
    presses_in_one_frame(&mut harness, Key::ArrowRight, 71);
    harness.run_steps(1);
    // 71 frames at 30 fps.
    harness.get_by_label("2.37 s · frame 71 / 195");
}

#[test]
fn the_loop_range_keeps_playback_inside_it() {
    let mut harness = harness_at(Source::Demo, [1500.0, 950.0]);
    presses_in_one_frame(&mut harness, Key::ArrowRight, 10);
    harness.key_press(Key::I);
    harness.run_steps(1);
    presses_in_one_frame(&mut harness, Key::ArrowRight, 10);
    harness.key_press(Key::O);
    harness.run_steps(1);
    let player = *harness.state().player();
    assert_eq!((player.loop_in, player.loop_out), (Some(10), Some(21)));
    harness.get_by_label_contains("loop 10..21");
    // Played from outside the loop: it jumps in and stays there, wrapping round.
    presses_in_one_frame(&mut harness, Key::ArrowLeft, 20);
    assert_eq!(harness.state().player().frame, 0);
    harness.key_press(Key::Space);
    let mut seen = Vec::new();
    for _ in 0..40 {
        harness.step();
        seen.push(harness.state().player().frame);
    }
    assert!(harness.state().player().playing);
    assert!(seen.iter().all(|f| (10..21).contains(f)), "{seen:?}");
    let wraps = seen.windows(2).filter(|w| w[1] < w[0]).count();
    assert!(wraps >= 5, "loops round: {seen:?}");
    harness.key_press(Key::Space);
    harness.run_steps(1);
    assert!(!harness.state().player().playing);
    // The buttons: clear, then an out point set by clicking.
    click(&mut harness, Role::Button, "Clear loop", 2);
    let player = *harness.state().player();
    assert_eq!((player.loop_in, player.loop_out), (None, None));
    harness.get_by_label("no loop");
    click(&mut harness, Role::Button, "Out", 2);
    let player = *harness.state().player();
    assert_eq!(
        (player.loop_in, player.loop_out),
        (None, Some(player.frame + 1))
    );
}

#[test]
fn playback_asks_for_a_repaint_when_the_next_frame_is_due() {
    let mut harness = harness_at(Source::Demo, [1500.0, 950.0]);
    let frame_time = first_clip(&harness).frame_time_secs;
    let delay = |h: &Harness<'static, Explorer>| {
        h.output().viewport_output[&egui::ViewportId::ROOT].repaint_delay
    };
    assert_eq!(delay(&harness), Duration::MAX, "idle: no repaint asked for");
    harness.key_press(Key::Space);
    harness.run_steps(3);
    assert!(harness.state().player().playing);
    for _ in 0..5 {
        harness.step();
        let wait = delay(&harness).as_secs_f64();
        // Never sooner than the display rate, never later than the next frame of the clip.
        assert!(
            (1.0 / 61.0..=frame_time + 1e-3).contains(&wait),
            "waits {wait} s at {frame_time} s a frame"
        );
    }
    harness.key_press(Key::Space);
    // Egui repaints once or twice after the key itself.
    harness.run_steps(3);
    assert_eq!(
        delay(&harness),
        Duration::MAX,
        "paused: no repaint asked for"
    );
}

#[test]
fn the_comparison_shows_large_skeletons_side_by_side_or_overlaid_as_a_ghost() {
    let Some((_dir, mut harness)) = on_the_walk([1600.0, 1000.0]) else {
        return;
    };
    harness
        .get_by_role_and_label(Role::Button, "Use as query")
        .click();
    settle(&mut harness);
    let first = harness.state().results().unwrap().result.matches[0].motion;
    let name = harness
        .state()
        .library()
        .unwrap()
        .clips
        .info(first)
        .unwrap()
        .name
        .clone();
    harness.get_by_role_and_label(Role::Button, &name).click();
    settle(&mut harness);
    assert_eq!(harness.state().view(), View::Comparison);
    assert_eq!(harness.state().compare_with(), Some(first));
    for label in ["query skeleton", "match skeleton"] {
        let d = drawn(&harness, label);
        assert!(d.canvas.height() >= 250.0, "{label}: {d:?}");
        assert!(filled(&d) > 0.55 && inside(&d), "{label}: {d:?}");
    }
    // In the scrolling comparison the wheel scrolls the page; Ctrl + wheel (a zoom) zooms.
    harness
        .get_by_role_and_label(Role::Canvas, "query skeleton")
        .scroll_to_me();
    harness.run_steps(3);
    scroll_over(&mut harness, "query skeleton", -3.0);
    assert_eq!(harness.state().camera().zoom, 1.0);
    hover_view(&mut harness, "query skeleton");
    harness.event(Event::Zoom(1.25));
    harness.run_steps(2);
    let zoom = harness.state().camera().zoom;
    assert!((zoom - 1.25).abs() < 1e-4, "zoom {zoom}");
    press(&mut harness, Key::F);
    click(&mut harness, Role::Button, "ghost overlay", 3);
    harness.get_by_role_and_label(Role::Canvas, "query and match overlaid");
    assert!(harness.query_by_label("query skeleton").is_none());
    let overlay = drawn(&harness, "query and match overlaid");
    assert!(filled(&overlay) > 0.55 && inside(&overlay), "{overlay:?}");
    harness.get_by_label_contains("(ghost)");
    // Both play in step: the match's frame follows the query's through the path.
    harness.key_press(Key::Space);
    harness.run_steps(6);
    assert!(harness.state().player().playing);
    let overlay = drawn(&harness, "query and match overlaid");
    assert!(inside(&overlay), "{overlay:?}");
    press(&mut harness, Key::Space);
    harness
        .get_by_role_and_label(Role::Canvas, "query and match overlaid")
        .scroll_to_me();
    harness.run_steps(3);
    mask_changing(&mut harness);
    harness.snapshot("viewer_comparison_ghost");
}
