//! The explorer's plots, driven headless with egui_kittest: a quick drag on the curve plot
//! selects every frame it covers, zoom (the wheel), pan (the right button) and the reset (the
//! button, a double-click) on the curve, comparison and warping-path plots, picking exact
//! frames on a long take after zooming in, the palette's roles, a legend entry hiding its
//! items, and a snapshot of the comparison. Create or refresh it with UPDATE_SNAPSHOTS=1.

#![cfg(feature = "gui")]
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use common::ui::{mask_timings, select, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use egui_plot::PlotTransform;
use mocurve::app::jobs::Source;
use mocurve::app::plot_style::{self, Role as PlotRole};
use mocurve::app::{Explorer, View};

/// An explorer at `size`, stepping as a 60 Hz display (two clicks in a row are a double-click).
fn harness_at(source: Source, size: [f32; 2]) -> Harness<'static, Explorer> {
    common::ui::harness_with(source, size, Some(1.0 / 60.0))
}

fn curves_transform(harness: &Harness<'static, Explorer>) -> PlotTransform {
    *harness
        .state()
        .curves_plot_transform()
        .expect("the curves plot was drawn")
}

/// The screen point of frame `frame` on the curves plot, at the plot's middle height.
fn at_frame(t: &PlotTransform, frame: f64) -> egui::Pos2 {
    egui::pos2(t.position_from_point_x(frame), t.frame().center().y)
}

fn x_range(t: &PlotTransform) -> (f64, f64) {
    let b = t.bounds();
    (b.min()[0], b.max()[0])
}

fn y_range(t: &PlotTransform) -> (f64, f64) {
    let b = t.bounds();
    (b.min()[1], b.max()[1])
}

/// Scrolls the mouse wheel over `pos` (`lines` lines up: zoom in) and lets it play out.
fn wheel(harness: &mut Harness<'static, Explorer>, pos: egui::Pos2, lines: f32) {
    harness.hover_at(pos);
    harness.step();
    harness.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Line,
        delta: egui::vec2(0.0, lines),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
        modifiers: egui::Modifiers::NONE,
    });
    // egui spreads a wheel step over a few frames.
    harness.run_steps(30);
}

/// A press at `press`, one pointer move to `moved`, the release at `release`, a frame each.
fn quick_drag(
    harness: &mut Harness<'static, Explorer>,
    press: egui::Pos2,
    moved: egui::Pos2,
    release: egui::Pos2,
) {
    harness.hover_at(press);
    harness.step();
    harness.drag_at(press);
    harness.step();
    harness.hover_at(moved);
    harness.step();
    harness.drop_at(release);
    harness.step();
    settle(harness);
}

/// Presses or releases `button` at `pos`, then steps a frame.
fn button(
    harness: &mut Harness<'static, Explorer>,
    pos: egui::Pos2,
    button: egui::PointerButton,
    pressed: bool,
) {
    harness.event(egui::Event::PointerButton {
        pos,
        button,
        pressed,
        modifiers: egui::Modifiers::NONE,
    });
    harness.step();
}

fn assert_close(a: (f64, f64), b: (f64, f64), what: &str) {
    let tol = 1e-6 * (b.1 - b.0).abs().max(1.0);
    assert!(
        (a.0 - b.0).abs() < tol && (a.1 - b.1).abs() < tol,
        "{what}: {a:?} against {b:?}"
    );
}

/// A long take (3,000 frames of the demo's walk) in a folder of its own.
fn long_take() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let variation = mocurve::synth::pose::Variation {
        speed: 1.0,
        amplitude: 1.0,
        noise: 0.0,
        mirrored: false,
        seed: 7,
    };
    let text = mocurve::synth::procedural::motion_bvh("walk", &variation, 3000);
    std::fs::write(dir.path().join("long_walk.bvh"), text).unwrap();
    dir
}

#[test]
fn a_quick_drag_selects_from_the_press_to_the_release() {
    let mut harness = harness_at(Source::Demo, [1500.0, 950.0]);
    select(&mut harness, "run_normal_001.bvh");
    let t = curves_transform(&harness);
    // Press at frame 30, one move, release at frame 90.
    let at = |f: f64| at_frame(&t, f);
    // Then quicker still: the one move stops short (frame 50), the release is at frame 90.
    let mut selected = Vec::new();
    for moved in [90.0, 50.0] {
        quick_drag(&mut harness, at(30.0), at(moved), at(90.0));
        selected.push(
            harness
                .state()
                .selection()
                .expect("the drag selected frames"),
        );
    }
    // Quickest: press, move and release all in one frame (a busy machine batches them).
    harness
        .get_by_role_and_label(Role::Button, "Clear selection")
        .click();
    harness.run_steps(2);
    assert_eq!(harness.state().selection(), None);
    harness.hover_at(at(30.0));
    harness.step();
    harness.drag_at(at(30.0));
    harness.hover_at(at(60.0));
    harness.drop_at(at(90.0));
    harness.step();
    settle(&mut harness);
    selected.push(
        harness
            .state()
            .selection()
            .expect("the one-frame drag selected frames"),
    );
    for &(a, b) in &selected {
        // End exclusive: frames 30 to 90, both included.
        assert!(
            a.abs_diff(30) <= 1 && b.abs_diff(91) <= 1,
            "selected {selected:?}"
        );
    }
    let (a, b) = selected[1];
    // And it becomes the query.
    harness
        .get_by_role_and_label(Role::Button, "Use as query")
        .click();
    settle(&mut harness);
    let query = harness.state().query().unwrap();
    assert_eq!(query.frames, (a, b));
}

#[test]
fn the_wheel_zooms_the_curve_plot_and_reset_or_a_double_click_restores_it() {
    let mut harness = harness_at(Source::Demo, [1500.0, 950.0]);
    select(&mut harness, "walk_normal_001.bvh");
    let full = curves_transform(&harness);
    let centre = full.frame().center();
    wheel(&mut harness, centre, 5.0);
    let zoomed = curves_transform(&harness);
    let (w0, w1) = (x_range(&full), x_range(&zoomed));
    assert!(
        w1.1 - w1.0 < 0.8 * (w0.1 - w0.0),
        "the wheel zoomed the time axis: {w0:?} -> {w1:?}"
    );
    assert_close(
        y_range(&zoomed),
        y_range(&full),
        "the wheel keeps the values",
    );
    // A right-drag pans the time axis.
    harness.hover_at(centre);
    harness.step();
    let right = egui::PointerButton::Secondary;
    button(&mut harness, centre, right, true);
    for dx in [20.0, 40.0, 60.0] {
        harness.hover_at(centre + egui::vec2(dx, 0.0));
        harness.step();
    }
    button(&mut harness, centre + egui::vec2(60.0, 0.0), right, false);
    harness.run_steps(3);
    let panned = x_range(&curves_transform(&harness));
    // The view follows the pointer: 60 points of drag, 60 points' worth of frames earlier.
    let moved = w1.0 - panned.0;
    let expected = 60.0 * zoomed.dvalue_dpos()[0];
    assert!(
        (moved - expected).abs() < 0.05 * expected,
        "dragging right by 60 points shows earlier frames: {w1:?} -> {panned:?}, {expected:.1} frames expected"
    );
    assert!(
        harness.state().selection().is_none(),
        "a pan is not a selection"
    );
    harness
        .get_by_role_and_label(Role::Button, "Reset view")
        .click();
    harness.run_steps(3);
    assert_close(x_range(&curves_transform(&harness)), w0, "Reset view");
    // Zoom again, then double-click.
    wheel(&mut harness, centre, 5.0);
    assert!(x_range(&curves_transform(&harness)).1 < w0.1 - 1.0);
    for pressed in [true, false, true, false] {
        button(&mut harness, centre, egui::PointerButton::Primary, pressed);
    }
    harness.run_steps(3);
    assert_close(x_range(&curves_transform(&harness)), w0, "double-click");
}

#[test]
fn on_a_long_take_zooming_in_lets_a_drag_pick_exact_frames() {
    let dir = long_take();
    let mut harness = harness_at(Source::Path(dir.path().to_path_buf()), [1500.0, 950.0]);
    select(&mut harness, "long_walk.bvh");
    let full = curves_transform(&harness);
    let per_point = |t: &PlotTransform| t.dvalue_dpos()[0];
    assert!(
        per_point(&full) > 2.0,
        "a long take: {} frames a point",
        per_point(&full)
    );
    // Zoom in around frame 1500 until a frame is several points wide.
    for _ in 0..6 {
        let t = curves_transform(&harness);
        wheel(&mut harness, at_frame(&t, 1500.0), 8.0);
        if per_point(&curves_transform(&harness)) < 0.25 {
            break;
        }
    }
    let t = curves_transform(&harness);
    assert!(
        per_point(&t) < 0.25,
        "zoomed to {} frames a point",
        per_point(&t)
    );
    let at = |f: f64| at_frame(&t, f);
    quick_drag(&mut harness, at(1500.0), at(1510.0), at(1520.0));
    assert_eq!(harness.state().selection(), Some((1500, 1521)));
}

#[test]
fn the_comparison_plots_zoom_and_reset_and_the_snapshot_shows_them() {
    let mut harness = harness_at(Source::Demo, [1500.0, 950.0]);
    select(&mut harness, "walk_normal_001.bvh");
    harness
        .get_by_role_and_label(Role::Button, "Use as query")
        .click();
    settle(&mut harness);
    let results = harness.state().results().unwrap();
    let first = results.result.matches[0].motion;
    let name = harness
        .state()
        .library()
        .unwrap()
        .clips
        .info(first)
        .unwrap()
        .name
        .clone();
    harness
        .get_all_by_role_and_label(Role::Button, &name)
        .last()
        .unwrap()
        .click();
    settle(&mut harness);
    assert_eq!(harness.state().view(), View::Comparison);
    // The time cursor at a frame of its own, so the snapshot shows it and the path's marker.
    harness.state_mut().player_mut().frame = 40;
    harness.run_steps(3);
    let plots = harness.state().comparison_plots();
    let curve = *plots
        .curve_transform()
        .expect("the comparison plot was drawn");
    let path = *plots.path_transform().expect("the warping path was drawn");
    // The warping path's axes are frames of both clips: the query's 0..n, the match's 0..n'.
    let frames = |i: usize| {
        harness
            .state()
            .library()
            .unwrap()
            .clips
            .info(i)
            .unwrap()
            .frames
    };
    let query_frames = frames(harness.state().results().unwrap().query.motion) as f64;
    assert!(
        path.bounds().max()[0] >= query_frames - 1.0 && path.bounds().max()[0] < query_frames * 1.2
    );
    assert!(path.bounds().max()[1] >= frames(first) as f64 - 1.0);
    mask_timings(&mut harness);
    harness.snapshot("explorer_plots_comparison");
    // A click on a legend entry hides its items, another shows them again.
    for hidden in [true, false] {
        harness
            .get_by_role_and_label(Role::Button, "outlier area")
            .click();
        harness.run_steps(2);
        let plots = harness.state().comparison_plots();
        assert_eq!(plots.curve_item_hidden("outlier area"), hidden);
    }
    let full = x_range(&curve);
    wheel(&mut harness, curve.frame().center(), 5.0);
    let zoomed = x_range(
        harness
            .state()
            .comparison_plots()
            .curve_transform()
            .unwrap(),
    );
    assert!(
        zoomed.1 - zoomed.0 < 0.8 * (full.1 - full.0),
        "{full:?} -> {zoomed:?}"
    );
    // The first "Reset view" is the curve plot's (the warping path's is below it).
    harness
        .get_all_by_role_and_label(Role::Button, "Reset view")
        .next()
        .unwrap()
        .click();
    harness.run_steps(3);
    let reset = x_range(
        harness
            .state()
            .comparison_plots()
            .curve_transform()
            .unwrap(),
    );
    assert_close(reset, full, "Reset view on the comparison plot");
    // The warping path zooms (both axes are frames) and resets with its own button.
    let path_full = x_range(&path);
    let inside = path.frame().left_top() + egui::vec2(path.frame().width() * 0.6, 30.0);
    wheel(&mut harness, inside, 5.0);
    let path_zoomed = x_range(harness.state().comparison_plots().path_transform().unwrap());
    assert!(
        path_zoomed.1 - path_zoomed.0 < 0.8 * (path_full.1 - path_full.0),
        "{path_full:?} -> {path_zoomed:?}"
    );
    harness
        .get_all_by_role_and_label(Role::Button, "Reset view")
        .nth(1)
        .unwrap()
        .click();
    harness.run_steps(3);
    let path_reset = x_range(harness.state().comparison_plots().path_transform().unwrap());
    assert_close(path_reset, path_full, "Reset view on the warping path");
}

#[test]
fn every_role_of_the_palette_has_its_own_colour() {
    let roles = PlotRole::ALL;
    for (i, a) in roles.iter().enumerate() {
        for b in &roles[i + 1..] {
            let (ca, cb) = (a.color(), b.color());
            let d = |x: u8, y: u8| (f64::from(x) - f64::from(y)).powi(2);
            let distance = (d(ca.r(), cb.r()) + d(ca.g(), cb.g()) + d(ca.b(), cb.b())).sqrt();
            assert!(distance > 60.0, "{a:?} and {b:?} look alike: {ca:?} {cb:?}");
            assert_ne!(a.fill(), b.fill(), "{a:?} and {b:?} fill alike");
        }
    }
    // The heading curves have axis titles of their own.
    for name in mocurve::curve::heading::HEADING_NAMES {
        assert_ne!(
            plot_style::value_title(name),
            plot_style::BONE_TITLE,
            "{name}"
        );
    }
    assert_eq!(plot_style::value_title("l_thigh"), plot_style::BONE_TITLE);
}
