//! The explorer's frame: keyboard and dropped files, playback, and the layout of its panels
//! (library on the left, parameters and matches on the right, the motion or the comparison in
//! the centre), each panel given what it needs and its answer applied here.

use super::compare_panel::CompareContext;
use super::export::Format;
use super::jobs::Source;
use super::matches_panel::MatchesAction;
use super::motion_panel::{MotionAction, MotionContext};
use super::{DialogRequest, Explorer, View};
use std::path::PathBuf;

impl Explorer {
    fn keyboard(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let (enter, escape, open, find) = ctx.input(|i| {
            (
                i.key_pressed(egui::Key::Enter),
                i.key_pressed(egui::Key::Escape),
                i.modifiers.command && i.key_pressed(egui::Key::O),
                i.modifiers.command && i.key_pressed(egui::Key::F),
            )
        });
        self.viewer_keys(ctx);
        if enter {
            if self.search.query.is_none() {
                self.set_query_from_selection();
            } else {
                self.run_query();
            }
        }
        if escape {
            self.cancel_query();
            self.finder.cancel();
        }
        if find {
            self.find_in_takes();
        }
        if open {
            self.dialog = Some(DialogRequest::OpenFolder);
        }
    }

    fn dropped_files(&mut self, ctx: &egui::Context) {
        let mut dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        // Several files or folders dropped at once: one library of all of them.
        match dropped.len() {
            0 => {}
            1 => self.open(Source::Path(dropped.remove(0))),
            _ => self.open(Source::Folders(dropped)),
        }
    }

    /// Draws the whole explorer into `ui` and does the frame's work.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let started = std::time::Instant::now();
        self.frame(ui);
        let ctx = ui.ctx().clone();
        let jobs = self.background();
        self.performance.ui(&ctx, &jobs);
        let now = ctx.input(|i| i.time);
        self.performance
            .record(now, started.elapsed().as_secs_f64() * 1e3);
    }

    /// What the background jobs are doing, in a few words.
    pub fn background(&self) -> String {
        let mut doing = Vec::new();
        if self.load_job.is_some() || self.pending_open.is_some() {
            doing.push("loading the library");
        }
        if self.search.is_busy() {
            doing.push("searching");
        }
        if self.finder.is_busy() {
            doing.push("finding in the takes");
        }
        if self.view == View::Comparison
            && self
                .compare_panel
                .is_pending(self.comparison_key().as_ref())
        {
            doing.push("computing the comparison");
        }
        if doing.is_empty() {
            "idle".into()
        } else {
            doing.join(", ")
        }
    }

    /// The frame's work and layout.
    fn frame(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if self.load_job.is_none()
            && let Some(source) = self.pending_open.take()
        {
            self.start_load(source, &ctx);
        }
        self.poll_load();
        if self.search.update(self.library.as_ref(), &ctx) {
            self.results_arrived();
        }
        self.announce_search(&ctx);
        let now = ctx.input(|i| i.time);
        if self.finder.update(self.library.as_ref(), now, &ctx) {
            self.find_arrived();
        }
        self.keyboard(&ctx);
        self.dropped_files(&ctx);
        self.play(&ctx);
        self.top_bar(ui);
        // Side panels at most a fifth and a third of the window, so the centre keeps nearly
        // half of a small one (800 x 600: 160 + 272 of 800 points), also after a shrink.
        let width = ui.available_width();
        egui::Panel::left("library panel")
            .resizable(true)
            .default_size(290.0f32.min(width * 0.2))
            .max_size((width * 0.2).max(120.0))
            .show(ui, |ui| {
                let load = self.load_job.as_ref();
                let library = self.library.as_ref();
                if let Some(i) = self.library_panel.ui(ui, library, load, self.selected) {
                    self.select(i);
                }
            });
        egui::Panel::right("query panel")
            .resizable(true)
            .default_size(520.0f32.min(width * 0.34))
            .max_size((width * 0.34).max(200.0))
            .show(ui, |ui| self.query_panel(ui, now));
        egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.selectable_value(&mut self.view, View::Motion, "Motion");
                ui.selectable_value(&mut self.view, View::Comparison, "Comparison");
                ui.selectable_value(&mut self.view, View::Takes, "Takes")
                    .on_hover_text("The query found inside every take (Find in takes, Ctrl+F)");
            });
            ui.separator();
            match self.view {
                View::Motion => self.motion_view(ui),
                View::Comparison => self.comparison_view(ui),
                View::Takes => self.takes_view(ui, now),
            }
        });
        self.rig_window(&ctx);
        self.search.debounce(now, &self.settings, &ctx);
        self.announce_search(&ctx);
        if self.load_job.is_some() || self.search.is_busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
    }

    /// A run of the query was asked for since the status line last said so: it says so now
    /// (until the results arrive), not the count of the last run.
    fn announce_search(&mut self, ctx: &egui::Context) {
        if self.search.requested() != self.announced_search {
            self.announced_search = self.search.requested();
            self.status = self.searching_status();
            // Drawn by the next frame (the top bar of this one is drawn already).
            ctx.request_repaint();
        }
    }

    /// The status line while a run of the query is under way.
    fn searching_status(&self) -> String {
        let name = self
            .search
            .query
            .and_then(|q| Some((self.library.as_ref()?.clips.info(q.motion)?.name.clone(), q)));
        match name {
            Some((name, q)) => format!(
                "Searching for frames {}..{} of {name}…",
                q.frames.0, q.frames.1
            ),
            None => "Searching…".into(),
        }
    }

    /// The parameters and the query with its matches.
    fn query_panel(&mut self, ui: &mut egui::Ui, now: f64) {
        let mut action = None;
        egui::ScrollArea::vertical()
            .id_salt("query panel scroll")
            .show(ui, |ui| {
                // Folded at first in a small window, so the query and its matches show.
                let roomy = ui.ctx().content_rect().height() >= 800.0;
                egui::CollapsingHeader::new("Parameters")
                    .default_open(roomy)
                    .show(ui, |ui| {
                        if self.params_panel.ui(ui, &mut self.settings) {
                            self.parameters_changed(now);
                        }
                        ui.checkbox(&mut self.search.include_self, "include the query itself");
                    });
                ui.separator();
                let can_run = self.search.query.is_some() || self.selected.is_some();
                let clips = self.library.as_ref().map(|l| l.clips.as_ref());
                action = self
                    .matches_panel
                    .ui(ui, clips, &self.search, can_run, self.compare_with);
            });
        match action {
            Some(MatchesAction::Run) => {
                if self.search.query.is_none() {
                    self.set_query_from_selection();
                }
                self.run_query();
            }
            Some(MatchesAction::Cancel) => self.cancel_query(),
            Some(MatchesAction::Compare(motion)) => self.compare(motion),
            Some(MatchesAction::Export(format)) => {
                self.dialog = Some(DialogRequest::Export(format))
            }
            None => {}
        }
    }

    /// The parameters changed: the query re-runs after the debounce; the heading curves are
    /// added or dropped.
    fn parameters_changed(&mut self, now: f64) {
        self.search.parameters_changed(now);
        if let Some(library) = &mut self.library
            && library.heading != self.settings.heading
        {
            if let Err(e) = library.set_heading(self.settings.heading) {
                self.settings.heading = false;
                self.status = e;
            }
            self.search.curves_changed();
        }
    }

    fn motion_view(&mut self, ui: &mut egui::Ui) {
        let Some(library) = &self.library else {
            return;
        };
        if let Some(empty) = library.empty_message() {
            ui.label(empty);
            return;
        }
        let Some(motion) = self.selected.filter(|&i| i < library.clips.len()) else {
            ui.label("Select a motion in the library.");
            return;
        };
        let cx = MotionContext {
            library,
            motion,
            params: self.settings.params,
            player: &mut self.player,
            camera: &mut self.camera,
        };
        match self.motion_panel.ui(ui, cx) {
            Some(MotionAction::UseAsQuery) => self.set_query_from_selection(),
            Some(MotionAction::FindInTakes) => self.find_in_takes(),
            None => {}
        }
    }

    fn comparison_view(&mut self, ui: &mut egui::Ui) {
        if let Some(w) = self.compare_window.clone() {
            self.window_comparison_view(ui, &w);
            return;
        }
        if self.compare_with.is_none() {
            ui.label("Run a query and click a match to compare it with the query.");
            return;
        }
        let key = self.comparison_key();
        let (Some(library), Some(results)) = (&self.library, self.search.results()) else {
            ui.label("Nothing to compare: run the query again.");
            return;
        };
        let (query, candidate) = (results.query.motion, self.compare_with);
        if library.curves.get(query).is_none()
            || candidate.is_none_or(|c| library.curves.get(c).is_none())
        {
            ui.label("Nothing to compare: run the query again.");
            return;
        }
        let cx = CompareContext {
            library,
            results: Some(results),
            query: results.query,
            note: None,
            key,
            player: &mut self.player,
            camera: &mut self.camera,
        };
        self.compare_panel.ui(ui, cx);
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        egui::Panel::top("top bar").show(ui, |ui| {
            egui::MenuBar::new().ui(ui, |ui| {
                ui.menu_button("File", |ui| self.file_menu(ui));
                ui.menu_button("View", |ui| {
                    ui.checkbox(&mut self.performance.open, "Performance");
                    ui.checkbox(&mut self.rig.open, "Rig hierarchy");
                });
                ui.separator();
                ui.label(&self.status);
            });
        });
    }

    fn file_menu(&mut self, ui: &mut egui::Ui) {
        if ui.button("Open file…").clicked() {
            self.dialog = Some(DialogRequest::OpenFile);
        }
        if ui.button("Open folder…  (Ctrl+O)").clicked() {
            self.dialog = Some(DialogRequest::OpenFolder);
        }
        if ui.button("Open the demo library").clicked() {
            self.open(Source::Demo);
        }
        if ui.button("Add folder…").clicked() {
            self.dialog = Some(DialogRequest::AddFolder);
        }
        ui.separator();
        self.bvh_menu(ui);
        let has_results = self.search.results().is_some();
        for (format, label) in [
            (Format::Csv, "Export matches as CSV…"),
            (Format::Json, "Export matches as JSON…"),
        ] {
            if ui
                .add_enabled(has_results, egui::Button::new(label))
                .clicked()
            {
                self.dialog = Some(DialogRequest::Export(format));
            }
        }
        ui.separator();
        if ui.button("Quit  (Ctrl+Q)").clicked() {
            self.quit(ui.ctx());
        }
    }

    /// Closes the window through eframe, which saves the settings first (as closing it does).
    /// Ctrl+Q does the same: egui's default quit shortcut sends the same command.
    pub fn quit(&mut self, ctx: &egui::Context) {
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }
}
