//! The query and its matches: run (button or Enter) on a background thread with a progress bar
//! and cancel; ranked matches with rank, name, label, distance, lower bound and the stage that
//! decided each; P1 of the index and P2 of the scan; export as CSV or JSON.

use super::Results;
use super::clips::Clips;
use super::export::Format;
use super::query::Search;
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
    if let Some(job) = search.job() {
        let (done, total) = job.progress.counts();
        ui.add(
            egui::ProgressBar::new(job.progress.fraction())
                .text(format!("searching: {done} / {total} candidates"))
                .animate(true),
        );
    }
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
    ui.label(format!(
        "P2 {:.1}% · {} full cDTW of {} · {:.1} ms (index {:.1} ms)",
        stats.pruning_power * 100.0,
        stats.full_dtw,
        stats.motions,
        stats.elapsed_ms,
        results.index_ms
    ));
}

/// The ranked matches; returns the one clicked.
fn matches_grid(
    ui: &mut Ui,
    clips: &Clips,
    results: &Results,
    compare_with: Option<usize>,
) -> Option<usize> {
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
                    for h in ["#", "motion", "label", "distance", "bound", "stage"] {
                        ui.strong(h);
                    }
                    ui.end_row();
                    for (rank, m) in results.result.matches.iter().enumerate() {
                        let Some(clip) = clips.info(m.motion) else {
                            continue;
                        };
                        ui.label(format!("{}", rank + 1));
                        if ui
                            .selectable_label(compare_with == Some(m.motion), &clip.name)
                            .on_hover_text("Compare with the query")
                            .clicked()
                        {
                            clicked = Some(m.motion);
                        }
                        ui.label(clip.label.as_deref().unwrap_or(""));
                        ui.label(format!("{:.1}", m.distance));
                        ui.label(format!("{:.1}", m.lower_bound));
                        let stage = results
                            .result
                            .outcomes
                            .get(m.motion)
                            .map_or(Stage::Computed, |o| o.stage);
                        ui.label(stage_name(stage));
                        ui.end_row();
                    }
                });
        });
    clicked
}

/// Every candidate's stage, folded.
fn outcomes(ui: &mut Ui, clips: &Clips, results: &Results) {
    egui::CollapsingHeader::new("Every candidate's stage")
        .default_open(false)
        .show(ui, |ui| {
            egui::ScrollArea::vertical()
                .id_salt("outcomes")
                .max_height(240.0)
                .show(ui, |ui| {
                    for (i, o) in results.result.outcomes.iter().enumerate() {
                        let name = clips.info(i).map_or("", |c| c.name.as_str());
                        let distance = o.distance.map_or_else(|| "—".into(), |d| format!("{d:.1}"));
                        ui.small(format!(
                            "{name}: {} (bound {:.1}, distance {distance})",
                            stage_name(o.stage),
                            o.lower_bound
                        ));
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
