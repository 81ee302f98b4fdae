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
use super::compare_plots::{ComparePlots, PathContext, QueryTime};
use super::comparison::{CompareJob, Comparison, ComparisonKey, aligned_frame};
use super::motion_panel::Player;
use super::skeleton_view::Camera;
use super::{Loaded, QuerySpec, Results};
use egui::Ui;
use std::sync::Arc;

/// What the comparison view draws from.
pub struct CompareContext<'a> {
    pub library: &'a Loaded,
    /// The ranked list the match came from (None: a window found in the takes view).
    pub results: Option<&'a Results>,
    /// The query compared.
    pub query: QuerySpec,
    /// What the view says of a window found in the takes view (its find's distance).
    pub note: Option<String>,
    /// The comparison the current match and parameters ask for (None: the parameters are not
    /// valid).
    pub key: Option<ComparisonKey>,
    pub player: &'a mut Player,
    pub camera: &'a mut Camera,
}

/// The comparison view: its chosen curve and the comparison, computed or being computed.
#[derive(Default)]
pub struct ComparePanel {
    plots: ComparePlots,
    /// The curve shown (None: the one with the largest outlier area, once computed).
    curve: Option<usize>,
    job: Option<CompareJob>,
    shown: Option<Arc<Comparison>>,
    /// A comparison whose job could not start, with why.
    failed: Option<(ComparisonKey, String)>,
}

impl ComparePanel {
    /// The curve and warping-path plots (their views).
    pub fn plots(&self) -> &ComparePlots {
        &self.plots
    }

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
        let (Some(query_clip), Some(match_clip)) =
            (clips.clip(cx.query.motion), clips.clip(key.candidate))
        else {
            ui.label("The query's or the match's file no longer parses.");
            return;
        };
        let k = self
            .curve
            .unwrap_or(comparison.largest)
            .min(comparison.curves.len().saturating_sub(1));
        // Wrapped, so a long pair of names does not widen the plots below past the view.
        let title = match key.candidate_frames {
            Some((fa, fb)) => format!(
                "Query {} frames {}–{} against {} frames {fa}–{fb}",
                query_clip.file_name(),
                key.query.frames.0,
                key.query.frames.1,
                match_clip.file_name()
            ),
            None => format!(
                "Query {} against {}",
                query_clip.file_name(),
                match_clip.file_name()
            ),
        };
        ui.add(egui::Label::new(egui::RichText::new(title).strong()).wrap());
        if let Some(note) = &cx.note {
            ui.add(egui::Label::new(note.as_str()).wrap());
        }
        if let Some(clicked) = numbers_grid(ui, &comparison, k, cx.results) {
            self.curve = Some(clicked);
        }
        let Some(curve) = comparison.curves.get(k) else {
            return;
        };
        let time = QueryTime {
            frames: key.query.frames,
            frame_time: query_clip.motion.frame_time_secs,
            length: key.params.length,
            playing: cx.player.frame,
        };
        self.plots
            .curve_plot(ui, &comparison.names[k], curve, &time);
        // The warping path, with a marker at the cell the skeletons below show.
        let (a, b) = key.query.frames;
        let span = b.saturating_sub(a).max(1);
        let local = cx.player.frame.clamp(a, a + span - 1) - a;
        let (ca, cb) = key.candidate_range(match_clip.motion.frame_count());
        let other = ca + aligned_frame(&curve.path, local, span, cb - ca, key.params.length);
        let path = PathContext {
            key: &key,
            query: &query_clip,
            candidate: &match_clip,
            playing: (a + local, other),
        };
        self.plots.alignment_plot(ui, curve, &path);
        let clips = Clips {
            query: &query_clip,
            candidate: &match_clip,
        };
        compare_playback::show(ui, curve, clips, &key, cx.player, cx.camera);
    }
}
