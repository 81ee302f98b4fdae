//! What the explorer does for the takes view: the motion view's selection (its dragged frames,
//! else its loop range, else the whole motion) made the find's query, the find's answers
//! picked up, and a window found opened in the comparison view — the query against the
//! window's curves at the find's rate and band, the take's skeleton played from the window's
//! start.

use super::compare_panel::CompareContext;
use super::comparison::ComparisonKey;
use super::takes_panel::TakesAction;
use super::{Explorer, QuerySpec, View, WindowCompare};
use crate::search::IndexParams;
use std::sync::Arc;

impl Explorer {
    /// Finds the selected motion's selected frames (else its loop range, else all of it) in
    /// every take, and shows the takes view.
    pub fn find_in_takes(&mut self) {
        let (Some(library), Some(motion)) = (&self.library, self.selected) else {
            self.status = "Select a motion to find in the takes.".into();
            return;
        };
        let Some(info) = library.clips.info(motion) else {
            return;
        };
        let looped = match (self.player.loop_in, self.player.loop_out) {
            (None, None) => None,
            (a, b) => Some((a.unwrap_or(0), b.unwrap_or(info.frames).min(info.frames))),
        };
        let frames = self
            .motion_panel
            .selection()
            .or(looped.filter(|(a, b)| a < b))
            .unwrap_or((0, info.frames));
        self.finder.query = Some(QuerySpec { motion, frames });
        self.finder.run();
        self.takes_panel.new_answer();
        self.status = format!(
            "Finding frames {}..{} of {} in the takes…",
            frames.0, frames.1, info.name
        );
        self.view = View::Takes;
    }

    /// Finds the ranked list's query (as `--query` set it) in every take.
    pub fn find_the_query_in_takes(&mut self) {
        if let Some(query) = self.search.query {
            self.finder.query = Some(query);
            self.finder.run();
            self.takes_panel.new_answer();
        }
    }

    /// Compares the find's query with its match `i` (rank i + 1) in the comparison view and
    /// plays it from the window's start.
    pub fn open_window_match(&mut self, i: usize) {
        let Some(answer) = self.finder.answer().cloned() else {
            return;
        };
        let Some(m) = answer.matches.get(i) else {
            return;
        };
        self.compare_window = Some(WindowCompare {
            query: answer.query,
            take: m.take,
            frames: m.frames,
            length: answer.n,
            epsilon: answer.settings.epsilon,
            cost: answer.settings.cost,
            fps: answer.settings.fps,
            rank: m.rank,
            distance: m.distance,
        });
        self.takes_panel.selected = Some(i);
        self.compare_panel.pick_curve_automatically();
        self.view = View::Comparison;
        self.camera.new_clip();
        self.player.frame = answer.query.frames.0;
        self.player.playing = true;
    }

    /// The comparison of a window with its query: at the find's rate (the working length is
    /// the query's frames at that rate) and band, so its cDTW total is the find's distance.
    pub(super) fn window_key(&self, w: &WindowCompare) -> Option<ComparisonKey> {
        let library = self.library.as_ref()?;
        library.curves.get(w.query.motion)?;
        library.curves.get(w.take)?;
        let params = IndexParams {
            length: w.length,
            epsilon: w.epsilon,
            ..self.settings.params
        };
        params.validate().ok()?;
        Some(ComparisonKey {
            curves: Arc::clone(&library.curves),
            query: w.query,
            candidate: w.take,
            candidate_frames: Some(w.frames),
            params,
            cost: w.cost,
        })
    }

    /// A new answer of the find arrived.
    pub(super) fn find_arrived(&mut self) {
        self.takes_panel.new_answer();
        if let Some(a) = self.finder.answer() {
            // The nearest place is the current window until another is clicked.
            self.takes_panel.selected = (!a.matches.is_empty()).then_some(0);
            self.takes_panel.reveal = a.matches.first().map(|m| m.take);
            let n = a.matches.len();
            let places = format!("{n} place{}", if n == 1 { "" } else { "s" });
            let ms = a.result.stats.elapsed_ms;
            self.status = if a.result.exact {
                format!("{places} found in the takes in {ms:.1} ms")
            } else {
                format!("Find cancelled after {ms:.1} ms: the {places} found so far are not exact")
            };
        }
    }

    pub(super) fn takes_view(&mut self, ui: &mut egui::Ui, now: f64) {
        let Some(library) = &self.library else {
            return;
        };
        if let Some(empty) = library.empty_message() {
            ui.label(empty);
            return;
        }
        let action = egui::ScrollArea::vertical()
            .id_salt("takes view scroll")
            .show(ui, |ui| self.takes_panel.ui(ui, library, &mut self.finder))
            .inner;
        match action {
            Some(TakesAction::FindSelection) => self.find_in_takes(),
            Some(TakesAction::Changed) => self.finder.parameters_changed(now),
            Some(TakesAction::Cancel) => self.finder.cancel(),
            Some(TakesAction::Open(i)) => self.open_window_match(i),
            None => {}
        }
    }

    /// The comparison of the query with a window of a take.
    pub(super) fn window_comparison_view(&mut self, ui: &mut egui::Ui, w: &WindowCompare) {
        let key = self.comparison_key();
        let Some(library) = &self.library else {
            return;
        };
        let band = crate::search::params::band_radius(w.epsilon, w.length);
        let note = format!(
            "Match {} of the takes view, at distance {:.1}: the sum over the curves of cDTW at \
             {} fps ({} frames, band {band}, cost {}), as compared here (the cDTW total in the \
             table).",
            w.rank,
            w.distance,
            w.fps,
            w.length,
            w.cost.name()
        );
        let cx = CompareContext {
            library,
            results: None,
            query: w.query,
            note: Some(note),
            key,
            player: &mut self.player,
            camera: &mut self.camera,
        };
        self.compare_panel.ui(ui, cx);
    }
}
