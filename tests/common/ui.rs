//! The explorer driven headless with egui_kittest, as the UI tests share it: a harness that has
//! opened its library, waiting until nothing runs, and what a person does first (pick a motion
//! by typing its name, run it as the query).

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use mocurve::app::jobs::Source;
use mocurve::app::{Explorer, Settings};
use std::time::{Duration, Instant};

/// An explorer window of `size` points opening `source`, settled; `step_dt` the seconds a step
/// stands for (Some(1/60): frames of a 60 Hz display, so two clicks in a row are a
/// double-click).
pub fn harness_with(
    source: Source,
    size: [f32; 2],
    step_dt: Option<f32>,
) -> Harness<'static, Explorer> {
    let app = Explorer::new(source, Settings::default());
    let mut builder = Harness::builder().with_size(size);
    if let Some(dt) = step_dt {
        builder = builder.with_step_dt(dt);
    }
    let mut harness = builder.build_ui_state(|ui, app: &mut Explorer| app.ui(ui), app);
    settle(&mut harness);
    harness
}

/// [`harness_with`] at the default step.
pub fn harness_at(source: Source, size: [f32; 2]) -> Harness<'static, Explorer> {
    harness_with(source, size, None)
}

/// [`harness_at`] 1500 × 950.
pub fn harness(source: Source) -> Harness<'static, Explorer> {
    harness_at(source, [1500.0, 950.0])
}

/// Steps until the explorer has nothing running or pending, then lets the layout settle.
pub fn settle(harness: &mut Harness<'static, Explorer>) {
    let started = Instant::now();
    loop {
        harness.step();
        if !harness.state().is_busy() {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "the explorer did not settle"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    harness.run_steps(3);
}

/// The library's index of the motion named `name`.
pub fn motion_index(harness: &Harness<'static, Explorer>, name: &str) -> usize {
    let library = harness.state().library().unwrap();
    library
        .clips
        .infos()
        .iter()
        .position(|c| c.name == name)
        .unwrap()
}

/// Selects a motion as a person would: types its name into the filter, clicks its row.
pub fn select(harness: &mut Harness<'static, Explorer>, name: &str) {
    harness
        .get_by_role_and_label(Role::TextInput, "Filter")
        .click();
    harness.run_steps(1);
    harness.state_mut().clear_filter();
    harness
        .get_by_role_and_label(Role::TextInput, "Filter")
        .type_text(name);
    harness.run_steps(2);
    harness
        .get_all_by_role_and_label(Role::Button, name)
        .next()
        .unwrap()
        .click();
    settle(harness);
}

/// Selects `name` and presses "Use as query", then waits for the answer.
pub fn run_query_on(harness: &mut Harness<'static, Explorer>, name: &str) {
    select(harness, name);
    harness
        .get_by_role_and_label(Role::Button, "Use as query")
        .click();
    settle(harness);
}

/// Hides what changes from run to run (timings) before a snapshot: from each such label's
/// left edge, a fixed width, so the mask does not move with the text's length.
pub fn mask_timings(harness: &mut Harness<'static, Explorer>) {
    let rects: Vec<egui::Rect> = harness
        .query_all_by_label_contains(" ms")
        .map(|n| egui::Rect::from_min_size(n.rect().min, egui::vec2(420.0, n.rect().height())))
        .collect();
    for rect in rects {
        harness.mask(rect);
    }
}

/// The explorer with dialogs as the window has them, but a test's opener and availability.
pub struct WithDialogs {
    pub explorer: Explorer,
    pub dialogs: mocurve::app::dialogs::Dialogs,
}

/// An explorer with dialogs of `size` points opening `source` (its feature index in `cache`),
/// settled.
pub fn dialogs_harness(
    source: Source,
    cache: Option<&std::path::Path>,
    opener: mocurve::app::dialogs::Opener,
    size: [f32; 2],
    available: Result<(), String>,
) -> Harness<'static, WithDialogs> {
    let mut explorer = Explorer::new(source, Settings::default());
    explorer.set_cache(cache.map(mocurve::library::cache::FeatureCache::new));
    let app = WithDialogs {
        explorer,
        dialogs: mocurve::app::dialogs::Dialogs::new(opener, available),
    };
    let mut harness = Harness::builder().with_size(size).build_ui_state(
        |ui, s: &mut WithDialogs| {
            s.explorer.ui(ui);
            s.dialogs.update(&mut s.explorer, ui.ctx());
        },
        app,
    );
    settle_dialogs(&mut harness);
    harness
}

/// Steps until nothing runs in the background and no dialog is open.
pub fn settle_dialogs(harness: &mut Harness<'static, WithDialogs>) {
    let started = Instant::now();
    while {
        harness.step();
        harness.state().explorer.is_busy() || harness.state().dialogs.is_open()
    } {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "never settled"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    harness.run_steps(3);
}
