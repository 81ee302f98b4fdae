//! The query and its matches: run (button or Enter) on a background thread with a progress bar
//! (in a row that keeps its height, so the table does not move while a search runs) and
//! cancel; ranked matches with rank, name, label, distance, lower bound and the stage that
//! decided each, sortable by any column ([`super::matches_grid`]); a note when the motion
//! compared is not among them; P1 of the index and P2 of the scan; export as CSV or JSON.

use super::Results;
use super::clips::Clips;
use super::export::Format;
use super::matches_grid::matches_grid;
use super::query::Search;
use super::units;
use crate::search::Stage;
use egui::Ui;

/// What the matches panel asks of the explorer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MatchesAction {
    /// Run the query (the selected motion becomes it if there is none).
    Run,
    Cancel,
    /// Compare the query with this motion.
    Compare(usize),
    Export(Format),
}

/// The query controls and the ranked matches.
#[derive(Debug, Default)]
pub struct MatchesPanel;

impl MatchesPanel {
    /// Shows the query and its results; `can_run` when there is a query or a motion to make
    /// one of, `compare_with` the match compared.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        clips: Option<&Clips>,
        search: &Search,
        can_run: bool,
        compare_with: Option<usize>,
    ) -> Option<MatchesAction> {
        ui.heading("Query");
        let Some(clips) = clips else {
            ui.label("Open a library first.");
            return None;
        };
        let mut action = query_controls(ui, clips, search, can_run);
        // Before the first answer, Run is all there is to ask for.
        let Some(results) = search.results() else {
            return action;
        };
        summary(ui, results);
        ui.horizontal(|ui| {
            if ui.button("Export CSV").clicked() {
                action = Some(MatchesAction::Export(Format::Csv));
            }
            if ui.button("Export JSON").clicked() {
                action = Some(MatchesAction::Export(Format::Json));
            }
        });
        if let Some(first) = compared_elsewhere(ui, clips, results, compare_with) {
            action = Some(MatchesAction::Compare(first));
        }
        let clicked = matches_grid(ui, clips, results, compare_with);
        outcomes(ui, clips, results);
        clicked.map(MatchesAction::Compare).or(action)
    }
}

fn query_controls(
    ui: &mut Ui,
    clips: &Clips,
    search: &Search,
    can_run: bool,
) -> Option<MatchesAction> {
    let mut action = None;
    match &search.query {
        Some(q) => {
            let name = clips
                .info(q.motion)
                .map_or_else(String::new, |c| c.name.clone());
            ui.label(format!(
                "Query: {name}, frames {}..{}",
                q.frames.0, q.frames.1
            ));
        }
        None => {
            ui.label("No query yet: select a motion and press “Use as query”.");
        }
    }
    ui.horizontal(|ui| {
        if ui
            .add_enabled(can_run, egui::Button::new("Run query"))
            .on_hover_text("Run the query (Enter)")
            .clicked()
        {
            action = Some(MatchesAction::Run);
        }
        if search.job().is_some() && ui.button("Cancel").on_hover_text("Esc").clicked() {
            action = Some(MatchesAction::Cancel);
        }
    });
    progress_row(ui, search);
    if let Some(error) = search.error() {
        ui.colored_label(ui.visuals().error_fg_color, error);
    }
    if let Some(p1) = search.p1() {
        ui.label(format!(
            "P1 (points kept by simplification): curves {:.1}%, upper {:.1}%, lower {:.1}%",
            p1.curves, p1.upper, p1.lower
        ));
    }
    action
}

/// The search's progress, in a row of the same height whether a search runs or not, so that
/// the matches below keep their place while a new search runs.
fn progress_row(ui: &mut Ui, search: &Search) {
    let size = egui::vec2(ui.available_width(), ui.spacing().interact_size.y);
    match search.job() {
        Some(job) => {
            let (done, total) = job.progress.counts();
            ui.add_sized(
                size,
                egui::ProgressBar::new(job.progress.fraction())
                    .text(format!("searching: {done} / {total} candidates"))
                    .animate(true),
            );
        }
        None => {
            let idle = if search.results().is_some() {
                "no search running: the matches below are the last answer"
            } else {
                "no search running"
            };
            let layout = egui::Layout::left_to_right(egui::Align::Center);
            ui.allocate_ui_with_layout(size, layout, |ui| {
                ui.add(egui::Label::new(egui::RichText::new(idle).weak()).truncate());
            });
        }
    }
}

/// When the motion compared is not among the matches (new results left it out), says so;
/// returns the first match if the person asks to compare it instead.
fn compared_elsewhere(
    ui: &mut Ui,
    clips: &Clips,
    results: &Results,
    compare_with: Option<usize>,
) -> Option<usize> {
    let compared = compare_with?;
    let matches = &results.result.matches;
    if matches.iter().any(|m| m.motion == compared) {
        return None;
    }
    let name = clips.info(compared).map_or("?", |c| c.name.as_str());
    ui.colored_label(
        ui.visuals().warn_fg_color,
        format!("Compared: {name}, not in the current results"),
    )
    .on_hover_text(
        "The comparison stays on the motion you chose; it does not switch to another match \
         by itself",
    );
    let first = matches.first()?;
    ui.button("Compare the first match instead")
        .clicked()
        .then_some(first.motion)
}

/// Exact or approximate, cancelled or not, and P2.
fn summary(ui: &mut Ui, results: &Results) {
    let stats = &results.result.stats;
    ui.separator();
    if results.result.exact {
        ui.label("Exact: the same answer as a brute-force cDTW scan.");
    } else {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            "Approximate (paper mode): LB_Keogh_Lowe may drop true matches.",
        );
    }
    if results.result.cancelled {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            "Cancelled: results are partial.",
        );
    }
    let s = &results.settings;
    if s.range {
        let curves = units::curve_count(s.heading);
        ui.label(format!(
            "Range: every motion with {}",
            units::range_words(s.delta, s.params.length, curves, s.cost)
        ))
        .on_hover_text("delta is per sample and per curve (SPEC §7): delta × m × K");
    }
    ui.label(format!(
        "P2 {:.1}% · {} full cDTW of {} · {:.1} ms (index {:.1} ms)",
        stats.pruning_power * 100.0,
        stats.full_dtw,
        stats.motions,
        stats.elapsed_ms,
        results.index_ms
    ));
}

/// Every candidate's stage, folded: one line each in the body font (not the small one), only
/// the lines in view laid out, so a library of 10,000 motions costs no more than one of 100.
fn outcomes(ui: &mut Ui, clips: &Clips, results: &Results) {
    let unit = units::unit(results.settings.cost);
    egui::CollapsingHeader::new("Every candidate's stage")
        .default_open(false)
        .show(ui, |ui| {
            let outcomes = &results.result.outcomes;
            let row = ui.text_style_height(&egui::TextStyle::Body);
            egui::ScrollArea::both()
                .id_salt("outcomes")
                .max_height(240.0)
                .auto_shrink([false, true])
                .show_rows(ui, row, outcomes.len(), |ui, rows| {
                    for i in rows {
                        let Some(o) = outcomes.get(i) else {
                            continue;
                        };
                        let name = clips.info(i).map_or("", |c| c.name.as_str());
                        let distance = o
                            .distance
                            .map_or_else(|| "—".into(), |d| format!("{d:.1} {unit}"));
                        let line = format!(
                            "{name}: {} (bound {:.1} {unit}, distance {distance})",
                            stage_name(o.stage),
                            o.lower_bound
                        );
                        ui.add(egui::Label::new(line).wrap_mode(egui::TextWrapMode::Extend));
                    }
                });
        });
}

/// How a stage reads in the UI.
pub fn stage_name(stage: Stage) -> &'static str {
    match stage {
        Stage::Excluded => "excluded (the query)",
        Stage::PrunedByOrder => "pruned by order bound",
        Stage::PrunedByBound => "pruned by bound",
        Stage::Abandoned => "abandoned cDTW",
        Stage::Computed => "full cDTW",
        Stage::Cancelled => "cancelled",
    }
}
