//! The comparison of the query with one match, curve by curve: the query's envelope U/L as a
//! band (SPEC §4), its simplified envelopes Û/L̂ (SPEC §6.2), the candidate and its simplified
//! curve V̄ (SPEC §6.1), the outlier area S(V̄, Û, L̂) shaded — LB_Keogh_Lowe (SPEC §7) — with
//! its value beside LB_Keogh and cDTW; the warping path as alignment lines (SPEC §3); and both
//! skeletons played side by side, the match's frame following the query's through the path.
//!
//! The numbers and the plots' points come from a [`Comparison`] computed on a background job
//! once per (query, match, parameters); this panel only paints it.

use super::compare_numbers::numbers_grid;
use super::compare_playback::{self, Clips};
use super::comparison::{CompareJob, Comparison, ComparisonKey, CurveView};
use super::motion_panel::Player;
use super::skeleton_view::Camera;
use super::{Loaded, Results};
use egui::{Color32, Ui};
use egui_plot::{FilledArea, Legend, Line, Plot, PlotPoints};
use std::sync::Arc;

/// What the comparison view draws from.
pub struct CompareContext<'a> {
    pub library: &'a Loaded,
    pub results: &'a Results,
    /// The comparison the current match and parameters ask for (None: the parameters are not
    /// valid).
    pub key: Option<ComparisonKey>,
    pub player: &'a mut Player,
    pub camera: &'a mut Camera,
}

/// The comparison view: its chosen curve and the comparison, computed or being computed.
#[derive(Default)]
pub struct ComparePanel {
    /// The curve shown (None: the one with the largest outlier area, once computed).
    curve: Option<usize>,
    job: Option<CompareJob>,
    shown: Option<Arc<Comparison>>,
    /// A comparison whose job could not start, with why.
    failed: Option<(ComparisonKey, String)>,
}

impl ComparePanel {
    /// A new match: show its most telling curve first.
    pub fn pick_curve_automatically(&mut self) {
        self.curve = None;
    }

    /// The comparison on screen, if it is computed.
    pub fn comparison(&self) -> Option<&Comparison> {
        self.shown.as_deref()
    }

    /// The outlier area S(V̄, Û, L̂) of the curve shown (LB_Keogh_Lowe, paper form).
    pub fn outlier_area(&self) -> Option<f64> {
        let comparison = self.shown.as_ref()?;
        let k = self.curve?;
        Some(comparison.curves.get(k)?.numbers.lb_keogh_lowe_paper)
    }

    /// True while the comparison `key` asks for is not on screen yet (and can be computed).
    pub fn is_pending(&self, key: Option<&ComparisonKey>) -> bool {
        let Some(key) = key else {
            return false;
        };
        self.shown.as_ref().is_none_or(|c| &c.key != key)
            && self.failed.as_ref().is_none_or(|(k, _)| k != key)
    }

    /// Picks up a finished comparison and starts the one `key` asks for if it is neither shown
    /// nor running (a running one for other parameters is cancelled).
    fn update(&mut self, key: &ComparisonKey, ctx: &egui::Context) {
        if let Some(job) = &mut self.job
            && let Some(done) = job.poll()
        {
            match done {
                Some(comparison) => {
                    if self.curve.is_none() {
                        self.curve = Some(comparison.largest);
                    }
                    self.shown = Some(Arc::new(comparison));
                }
                // Only a cancelled job (never a live one) or missing curves get here.
                None => {
                    let error = "Nothing to compare: run the query again.".to_string();
                    self.failed = Some((job.key.clone(), error));
                }
            }
            self.job = None;
        }
        if !self.is_pending(Some(key)) || self.job.as_ref().is_some_and(|j| &j.key == key) {
            return;
        }
        // Dropping the old job cancels it.
        self.job = None;
        let wake = ctx.clone();
        match CompareJob::start(key.clone(), move || wake.request_repaint()) {
            Ok(job) => self.job = Some(job),
            Err(e) => self.failed = Some((key.clone(), e)),
        }
    }

    /// Shows the comparison of the query with the chosen match.
    pub fn ui(&mut self, ui: &mut Ui, cx: CompareContext<'_>) {
        egui::ScrollArea::vertical()
            .id_salt("comparison scroll")
            .show(ui, |ui| self.ui_inner(ui, cx));
    }

    fn ui_inner(&mut self, ui: &mut Ui, cx: CompareContext<'_>) {
        let Some(key) = cx.key.clone() else {
            ui.label("The parameters are not valid.");
            return;
        };
        self.update(&key, ui.ctx());
        if let Some((k, error)) = &self.failed
            && k == &key
        {
            ui.colored_label(ui.visuals().error_fg_color, error);
            return;
        }
        let comparison = match &self.shown {
            Some(c) if c.key == key => Arc::clone(c),
            _ => {
                ui.horizontal(|ui| {
                    ui.spinner();
                    ui.label("Computing the comparison…");
                });
                ui.ctx()
                    .request_repaint_after(std::time::Duration::from_millis(50));
                return;
            }
        };
        let clips = &cx.library.clips;
        let (Some(query_clip), Some(match_clip)) = (
            clips.clip(cx.results.query.motion),
            clips.clip(key.candidate),
        ) else {
            ui.label("The query's or the match's file no longer parses.");
            return;
        };
        let k = self
            .curve
            .unwrap_or(comparison.largest)
            .min(comparison.curves.len().saturating_sub(1));
        ui.horizontal(|ui| {
            ui.strong(format!(
                "Query {} against {}",
                query_clip.file_name(),
                match_clip.file_name()
            ));
        });
        if let Some(clicked) = numbers_grid(ui, &comparison, k, cx.results) {
            self.curve = Some(clicked);
        }
        let Some(curve) = comparison.curves.get(k) else {
            return;
        };
        curve_plot(ui, &comparison.names[k], curve);
        let clips = Clips {
            query: &query_clip,
            candidate: &match_clip,
        };
        compare_playback::show(ui, curve, clips, &key, cx.player, cx.camera);
        alignment_plot(ui, curve);
    }
}

/// The chosen curve: envelope, outlier area, simplified envelopes and curves.
fn curve_plot(ui: &mut Ui, name: &str, curve: &CurveView) {
    let n = &curve.numbers;
    let (p, r) = (&curve.plot, &curve.regions);
    let q = &n.query;
    ui.label(format!(
        "{name}: outlier area S(V', U', L') = {:.1} (LB_Keogh_Lowe, paper), exact form {:.1}, LB_Keogh {:.1}, cDTW {:.1}",
        n.lb_keogh_lowe_paper, n.lb_keogh_lowe, n.lb_keogh, n.cdtw
    ));
    let (lo, hi) = p.range;
    let room = (hi - lo).max(1.0);
    let outlier = Color32::from_rgba_unmultiplied(230, 60, 40, 120);
    let blue = Color32::from_rgb(30, 80, 180);
    Plot::new("comparison plot")
        .legend(Legend::default())
        .height(300.0)
        .include_y(hi + 0.45 * room)
        .include_y(lo - 0.05 * room)
        .x_axis_label("sample at working length")
        .y_axis_label("°")
        .show(ui, |plot| {
            plot.add(
                FilledArea::new(
                    "query envelope U/L",
                    &p.xs,
                    &q.envelope.lower,
                    &q.envelope.upper,
                )
                .fill_color(Color32::from_rgba_unmultiplied(70, 130, 220, 50)),
            );
            plot.add(
                FilledArea::new("outlier area", &r.xs, &r.above_from, &r.above_to)
                    .fill_color(outlier),
            );
            plot.add(
                FilledArea::new("outlier area", &r.xs, &r.below_from, &r.below_to)
                    .fill_color(outlier),
            );
            for points in [&p.upper_simplified, &p.lower_simplified] {
                plot.add(
                    Line::new("simplified envelope U'/L'", PlotPoints::Borrowed(points))
                        .color(blue)
                        .style(egui_plot::LineStyle::dashed_dense()),
                );
            }
            plot.add(
                Line::new("query", PlotPoints::Borrowed(&p.query))
                    .color(blue)
                    .width(2.0),
            );
            plot.add(
                Line::new("candidate", PlotPoints::Borrowed(&p.candidate))
                    .color(Color32::from_rgb(200, 120, 0))
                    .width(1.5),
            );
            plot.add(
                Line::new(
                    "simplified candidate V'",
                    PlotPoints::Borrowed(&p.candidate_simplified),
                )
                .color(Color32::from_rgb(160, 40, 20))
                .width(2.0),
            );
        });
}

fn alignment_plot(ui: &mut Ui, curve: &CurveView) {
    let (p, path) = (&curve.plot, &curve.path);
    let shift = p.shift;
    ui.label(format!(
        "Warping path: {} cells, cDTW {:.1}",
        path.cells.len(),
        path.distance
    ))
    .on_hover_text(format!(
        "Lines join the samples the path aligns; the candidate is drawn {shift:.0}° lower"
    ));
    Plot::new("alignment plot")
        .height(190.0)
        .show_axes([true, false])
        .show(ui, |plot| {
            for &line in &p.alignment {
                plot.add(
                    Line::new("alignment", PlotPoints::from(line.to_vec()))
                        .color(Color32::from_gray(150))
                        .width(0.8),
                );
            }
            plot.add(
                Line::new("query", PlotPoints::Borrowed(&p.query))
                    .color(Color32::from_rgb(30, 80, 180))
                    .width(2.0),
            );
            plot.add(
                Line::new("candidate", PlotPoints::Borrowed(&p.candidate_shifted))
                    .color(Color32::from_rgb(200, 120, 0))
                    .width(2.0),
            );
        });
}
