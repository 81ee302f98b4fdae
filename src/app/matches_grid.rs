//! The ranked matches as a table: every column header says what it holds (tooltip) and sorts
//! the rows by it when clicked (again: the other way); the rank column stays the engine's rank.
//! The sort lives in egui's memory, so it holds across re-runs of the query.

use super::Results;
use super::clips::Clips;
use super::matches_panel::stage_name;
use super::units::{self, Scale};
use crate::search::{BoundMode, Match, Stage};
use egui::{RichText, Ui};
use std::cmp::Ordering;

/// A column of the table.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Column {
    #[default]
    Rank,
    Motion,
    Label,
    Distance,
    Bound,
    Stage,
}

/// The column the rows are sorted by, and which way.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Sort {
    pub column: Column,
    pub descending: bool,
}

impl Sort {
    /// A click on `column`'s header: sort by it, or the other way if it sorts already.
    pub fn clicked(self, column: Column) -> Self {
        if self.column == column {
            Self {
                column,
                descending: !self.descending,
            }
        } else {
            Self {
                column,
                descending: false,
            }
        }
    }
}

fn sort_id() -> egui::Id {
    egui::Id::unique("matches sort")
}

/// One row's cells, in the order of [`Column`].
struct Row<'a> {
    rank: usize,
    m: &'a Match,
    name: &'a str,
    label: &'a str,
    stage: Stage,
}

fn compare(a: &Row<'_>, b: &Row<'_>, column: Column) -> Ordering {
    let by = match column {
        Column::Rank => Ordering::Equal,
        Column::Motion => a.name.cmp(b.name),
        Column::Label => a.label.cmp(b.label),
        Column::Distance => a.m.distance.total_cmp(&b.m.distance),
        Column::Bound => a.m.lower_bound.total_cmp(&b.m.lower_bound),
        Column::Stage => stage_name(a.stage).cmp(stage_name(b.stage)),
    };
    // Ties keep the engine's order.
    by.then(a.rank.cmp(&b.rank))
}

/// The rows of `results` in the order `sort` asks for.
fn rows<'a>(clips: &'a Clips, results: &'a Results, sort: Sort) -> Vec<Row<'a>> {
    let mut rows: Vec<Row<'a>> = results
        .result
        .matches
        .iter()
        .enumerate()
        .filter_map(|(rank, m)| {
            let clip = clips.info(m.motion)?;
            let stage = results
                .result
                .outcomes
                .get(m.motion)
                .map_or(Stage::Computed, |o| o.stage);
            Some(Row {
                rank: rank + 1,
                m,
                name: &clip.name,
                label: clip.label.as_deref().unwrap_or(""),
                stage,
            })
        })
        .collect();
    rows.sort_by(|a, b| {
        let order = compare(a, b, sort.column);
        if sort.descending {
            order.reverse()
        } else {
            order
        }
    });
    rows
}

/// The headers' texts and tooltips.
fn headers(results: &Results) -> [(Column, String, String); 6] {
    let s = &results.settings;
    let scale = Scale {
        cost: s.cost,
        length: s.params.length,
        band: s.params.band(),
        curves: units::curve_count(s.heading),
    };
    let unit = units::unit(s.cost);
    [
        (
            Column::Rank,
            "#".into(),
            "The engine's rank, nearest first (it stays so whatever the sort)".into(),
        ),
        (
            Column::Motion,
            "motion".into(),
            "The matching clip; click one to compare it with the query".into(),
        ),
        (
            Column::Label,
            "label".into(),
            "The clip's label (from the library's labels.csv or its file name)".into(),
        ),
        (
            Column::Distance,
            format!("distance {unit}"),
            units::distance_help(scale),
        ),
        (
            Column::Bound,
            format!("{} {unit}", units::bound_name(s.bound)),
            units::bound_help(s.bound, s.cost),
        ),
        (
            Column::Stage,
            "stage".into(),
            "How the scan decided the candidate: full cDTW (computed to the end), abandoned \
             cDTW (cut short: it could not beat the k-th best), pruned (a bound ruled it out)"
                .into(),
        ),
    ]
}

/// A column's header: its text as a frameless button and, when the rows are sorted by it, a
/// triangle pointing up (ascending) or down (`Some(true)`: descending). Painted, since the
/// default fonts have no arrow glyphs.
fn header(ui: &mut Ui, text: String, sorted: Option<bool>) -> egui::Response {
    ui.horizontal(|ui| {
        ui.spacing_mut().item_spacing.x = 3.0;
        let response = ui.add(egui::Button::new(RichText::new(text).strong()).frame(false));
        let side = ui.text_style_height(&egui::TextStyle::Body) * 0.5;
        let (rect, _) = ui.allocate_exact_size(egui::vec2(side, side), egui::Sense::hover());
        if let Some(descending) = sorted {
            let (c, h) = (rect.center(), side * 0.5);
            let (tip, base) = if descending { (h, -h) } else { (-h, h) };
            let points = vec![
                egui::pos2(c.x, c.y + tip),
                egui::pos2(c.x - h, c.y + base),
                egui::pos2(c.x + h, c.y + base),
            ];
            let color = ui.visuals().strong_text_color();
            ui.painter().add(egui::Shape::convex_polygon(
                points,
                color,
                egui::Stroke::NONE,
            ));
        }
        response
    })
    .inner
}

/// The ranked matches; returns the one clicked.
pub fn matches_grid(
    ui: &mut Ui,
    clips: &Clips,
    results: &Results,
    compare_with: Option<usize>,
) -> Option<usize> {
    let mut sort: Sort = ui.data(|d| d.get_temp(sort_id())).unwrap_or_default();
    let no_bound = results.settings.bound == BoundMode::None;
    let mut clicked = None;
    // Scrolls both ways in a narrow panel; at least ten rows tall.
    egui::ScrollArea::both()
        .id_salt("matches")
        .max_height((ui.available_height() * 0.6).max(250.0))
        .show(ui, |ui| {
            egui::Grid::new("matches grid")
                .striped(true)
                .num_columns(6)
                .show(ui, |ui| {
                    for (column, text, help) in headers(results) {
                        let sorted = (sort.column == column).then_some(sort.descending);
                        if header(ui, text, sorted).on_hover_text(help).clicked() {
                            sort = sort.clicked(column);
                        }
                    }
                    ui.end_row();
                    for row in rows(clips, results, sort) {
                        ui.label(row.rank.to_string());
                        if ui
                            .selectable_label(compare_with == Some(row.m.motion), row.name)
                            .on_hover_text("Compare with the query")
                            .clicked()
                        {
                            clicked = Some(row.m.motion);
                        }
                        ui.label(row.label);
                        ui.label(format!("{:.1}", row.m.distance));
                        if no_bound {
                            ui.label("—");
                        } else {
                            ui.label(format!("{:.1}", row.m.lower_bound));
                        }
                        ui.label(stage_name(row.stage));
                        ui.end_row();
                    }
                });
        });
    ui.data_mut(|d| d.insert_temp(sort_id(), sort));
    clicked
}
