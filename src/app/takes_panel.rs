//! The takes view: where, in every take of the library, something like the query happens.
//! The query (the motion view's selected frames, its loop range, or the whole motion) is found
//! with the exact subsequence search ([`super::takes_job`]) under its own parameters (k or a
//! range, exclusion, epsilon, cost, frame rate; `mocurve find`'s defaults); each take is a
//! timeline bar with the places found as coloured spans in rank order
//! ([`super::takes_timeline`]), beside a sortable list of them; a click on one opens the
//! comparison of the query with that window; the chosen take's curves are plotted with the
//! window shaded ([`super::takes_plot`]).

use super::Loaded;
use super::takes_find::Finder;
use super::takes_job::{FindAnswer, TakeMatch};
use super::takes_plot::TakePlot;
use super::takes_timeline::{self, Timeline};
use crate::search::CostMode;
use egui::Ui;
use std::cmp::Ordering;

/// What the takes view asks of the explorer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TakesAction {
    /// Find the motion view's selection (or the whole motion) in the takes.
    FindSelection,
    /// Re-run the current query (a parameter changed).
    Changed,
    Cancel,
    /// Compare the query with the match of this index (rank - 1).
    Open(usize),
}

/// A column of the matches list.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Column {
    #[default]
    Rank,
    Take,
    Start,
    Distance,
    Label,
}

/// The takes view's own state: the match chosen, the take plotted, the list's sort.
#[derive(Default)]
pub struct TakesPanel {
    /// The match chosen (an index of the answer's matches).
    pub selected: Option<usize>,
    /// The take plotted when no match is chosen (a click on its bar).
    pub shown_take: Option<usize>,
    sort: (Column, bool),
    only_matched: bool,
    /// A take the timeline scrolls to at its next draw.
    pub reveal: Option<usize>,
    plot: TakePlot,
}

impl TakesPanel {
    /// A new answer: nothing chosen yet.
    pub fn new_answer(&mut self) {
        self.selected = None;
    }

    /// The take plot's transform as last drawn.
    pub fn plot_transform(&self) -> Option<&egui_plot::PlotTransform> {
        self.plot.transform()
    }

    pub fn ui(
        &mut self,
        ui: &mut Ui,
        library: &Loaded,
        finder: &mut Finder,
    ) -> Option<TakesAction> {
        let mut action = query_row(ui, library, finder);
        if parameters(ui, &mut finder.settings) {
            action = action.or(Some(TakesAction::Changed));
        }
        if let Some(e) = finder.error() {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
        let Some(answer) = finder.answer().cloned() else {
            ui.weak(
                "Select frames on the motion view's plot (or set its loop with I and O), then \
                 press Find in takes (Ctrl+F); the whole motion is the query without them.",
            );
            return action;
        };
        summary(ui, &answer);
        ui.checkbox(&mut self.only_matched, "only takes with places found");
        let clicked = if ui.available_width() >= 820.0 {
            let mut clicked = None;
            ui.columns(2, |cols| {
                clicked = self.timeline(&mut cols[0], library, &answer);
                clicked = self.list(&mut cols[1], library, &answer).or(clicked);
            });
            clicked
        } else {
            let c = self.timeline(ui, library, &answer);
            self.list(ui, library, &answer).or(c)
        };
        if let Some(i) = clicked {
            self.selected = Some(i);
            action = Some(TakesAction::Open(i));
        }
        ui.separator();
        let chosen = self.selected.and_then(|i| answer.matches.get(i));
        if let Some(take) = chosen.map(|m| m.take).or(self.shown_take) {
            let name = library.clips.info(take).map_or("?", |c| c.name.as_str());
            self.plot.show(ui, &answer, take, name, self.selected);
        }
        action
    }

    fn timeline(&mut self, ui: &mut Ui, library: &Loaded, answer: &FindAnswer) -> Option<usize> {
        let timeline = Timeline {
            names: library.clips.infos(),
            answer,
            selected: self.selected,
            only_matched: self.only_matched,
            reveal: self.reveal.take(),
        };
        let (clicked, bar) = takes_timeline::show(ui, &timeline);
        if let Some(take) = bar {
            self.shown_take = Some(take);
            self.selected = None;
        }
        clicked
    }

    /// The matches as a table sorted by a column (click a header; again: the other way);
    /// returns the match clicked.
    fn list(&mut self, ui: &mut Ui, library: &Loaded, answer: &FindAnswer) -> Option<usize> {
        let name = |m: &TakeMatch| library.clips.info(m.take).map_or("?", |c| c.name.as_str());
        let mut order: Vec<usize> = (0..answer.matches.len()).collect();
        let (column, descending) = self.sort;
        order.sort_by(|&a, &b| {
            let (x, y) = (&answer.matches[a], &answer.matches[b]);
            let by = match column {
                Column::Rank => Ordering::Equal,
                Column::Take => name(x).cmp(name(y)),
                Column::Start => x.seconds.0.total_cmp(&y.seconds.0),
                Column::Distance => x.distance.total_cmp(&y.distance),
                Column::Label => x.label.cmp(&y.label),
            };
            let by = by.then(x.rank.cmp(&y.rank));
            if descending { by.reverse() } else { by }
        });
        let mut clicked = None;
        egui::ScrollArea::vertical()
            .id_salt("takes matches scroll")
            .max_height(list_height(ui))
            .show(ui, |ui| {
                egui::Grid::new("takes matches")
                    .striped(true)
                    .num_columns(5)
                    .show(ui, |ui| {
                        self.headers(ui);
                        for i in order {
                            let m = &answer.matches[i];
                            let row = format!("#{}", m.rank);
                            if ui.selectable_label(self.selected == Some(i), row).clicked() {
                                clicked = Some(i);
                                self.reveal = Some(m.take);
                            }
                            ui.label(name(m));
                            ui.label(format!(
                                "{}–{} ({:.2}–{:.2} s)",
                                m.frames.0, m.frames.1, m.seconds.0, m.seconds.1
                            ));
                            ui.label(format!("{:.1}", m.distance));
                            ui.label(m.label.as_deref().unwrap_or("—"));
                            ui.end_row();
                        }
                    });
            });
        clicked
    }

    fn headers(&mut self, ui: &mut Ui) {
        let columns = [
            (
                Column::Rank,
                "#",
                "The rank, nearest first (it stays whatever the sort)",
            ),
            (Column::Take, "take", "The take the place is in"),
            (
                Column::Start,
                "frames (s)",
                "The take's own frames, end exclusive, and the seconds from its start",
            ),
            (
                Column::Distance,
                "distance",
                "cDTW summed over the curves, at the working rate",
            ),
            (
                Column::Label,
                "label",
                "The segment (segments.csv) the place overlaps most",
            ),
        ];
        for (column, text, help) in columns {
            let (current, descending) = self.sort;
            let arrow = match (current == column, descending) {
                (true, false) => " (up)",
                (true, true) => " (down)",
                _ => "",
            };
            if ui
                .button(egui::RichText::new(format!("{text}{arrow}")).strong())
                .on_hover_text(help)
                .clicked()
            {
                self.sort = (column, current == column && !descending);
            }
        }
        ui.end_row();
    }
}

fn list_height(ui: &Ui) -> f32 {
    (ui.ctx().content_rect().height() * 0.3).clamp(120.0, 360.0)
}

/// The query, the button that finds the motion view's selection, Cancel and the progress.
fn query_row(ui: &mut Ui, library: &Loaded, finder: &Finder) -> Option<TakesAction> {
    let mut action = None;
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Find in takes")
            .on_hover_text(
                "Find the motion view's selected frames (or its loop range, or the whole \
                 motion) in every take (Ctrl+F)",
            )
            .clicked()
        {
            action = Some(TakesAction::FindSelection);
        }
        if let Some(q) = finder.query {
            let name = library
                .clips
                .info(q.motion)
                .map_or("?", |c| c.name.as_str());
            ui.label(format!(
                "Query: {name} frames {}–{}",
                q.frames.0, q.frames.1
            ));
        }
        if let Some((phase, fraction)) = finder.progress() {
            if ui
                .button("Cancel")
                .on_hover_text("Stop the search (Esc)")
                .clicked()
            {
                action = Some(TakesAction::Cancel);
            }
            ui.add(
                egui::ProgressBar::new(fraction)
                    .desired_width(160.0)
                    .text(phase),
            );
        }
    });
    action
}

/// The find's parameters; true when one changed.
fn parameters(ui: &mut Ui, s: &mut super::takes_job::FindSettings) -> bool {
    let mut changed = false;
    ui.horizontal_wrapped(|ui| {
        changed |= ui.checkbox(&mut s.range, "range").changed();
        if s.range {
            ui.label("delta");
            changed |= ui
                .add(
                    egui::DragValue::new(&mut s.delta)
                        .range(0.0..=180.0)
                        .speed(0.1),
                )
                .on_hover_text("Every place within delta degrees per frame and curve")
                .changed();
        } else {
            ui.label("k");
            changed |= ui
                .add(egui::DragValue::new(&mut s.k).range(1..=100))
                .on_hover_text("How many places, nearest first")
                .changed();
        }
        ui.label("exclusion");
        changed |= ui
            .add(
                egui::DragValue::new(&mut s.exclusion)
                    .range(0.0..=1.0)
                    .speed(0.01),
            )
            .on_hover_text(
                "Two places conflict when they overlap by more than this share of the query",
            )
            .changed();
        ui.label("epsilon");
        changed |= ui
            .add(
                egui::DragValue::new(&mut s.epsilon)
                    .range(0.0..=1.0)
                    .speed(0.01),
            )
            .on_hover_text("Band r = floor(epsilon · n), n the query's frames at the rate")
            .changed();
        ui.label("fps");
        changed |= ui
            .add(
                egui::DragValue::new(&mut s.fps)
                    .range(1.0..=240.0)
                    .speed(0.5),
            )
            .on_hover_text("The working frame rate every take and the query are resampled to")
            .changed();
        egui::ComboBox::new("takes cost", "cost")
            .selected_text(s.cost.name())
            .show_ui(ui, |ui| {
                for cost in [CostMode::Paper, CostMode::Abs, CostMode::Squared] {
                    changed |= ui
                        .selectable_value(&mut s.cost, cost, cost.name())
                        .changed();
                }
            });
    });
    changed
}

/// How many places, where, and what the search did.
fn summary(ui: &mut Ui, answer: &FindAnswer) {
    let s = &answer.result.stats;
    let takes: std::collections::BTreeSet<usize> = answer.matches.iter().map(|m| m.take).collect();
    let exact = if answer.result.exact {
        "exact"
    } else {
        "cancelled: not exact"
    };
    let places = match answer.matches.len() {
        1 => "1 place".to_string(),
        n => format!("{n} places"),
    };
    ui.horizontal_wrapped(|ui| {
        ui.label(format!(
            "{places} in {} take{} · {} windows of {} frames at {} fps · {} pruned by bounds · \
             {} abandoned · {} full cDTW · {exact}",
            takes.len(),
            if takes.len() == 1 { "" } else { "s" },
            s.windows,
            answer.n,
            answer.settings.fps,
            s.pruned_by_bound,
            s.abandoned,
            s.full_dtw,
        ));
        ui.label(format!("{:.1} ms", s.elapsed_ms));
    });
    for e in answer.takes.segment_errors.iter().take(3) {
        ui.colored_label(ui.visuals().warn_fg_color, format!("segments: {e}"));
    }
}
