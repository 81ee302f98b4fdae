//! The comparison's two plots. The curve plot: the query's envelope U/L, the outlier area
//! S(V', U', L') shaded, the simplified envelopes, the query, the candidate and its simplified
//! curve, against the query's time (the working length's samples mapped back to the query's
//! frames), with the playing frame. The warping-path plot: the path as match frame against
//! query frame inside its band, with the playing pair marked. Both zoom and pan like every
//! plot (the wheel, a drag), reset by a double-click or "Reset view"; legends sit above them.

use super::comparison::{ComparisonKey, CurveView};
use super::plot_style::{self, LegendEntry, PlotView, Role, TimeAxis};
use crate::library::Clip;
use egui::{PointerButton, Ui};
use egui_plot::{
    AxisHints, Corner, FilledArea, HoverPosition, Legend, Line, Plot, PlotPoint, PlotPoints,
    PlotTransform, Points, VLine,
};
use std::collections::BTreeSet;

const HINT: &str = "wheel: zoom time · drag: pan · Ctrl+wheel: zoom both axes";

/// Where the query sits in time: its clip's frames and frame time, the frame playing.
pub struct QueryTime {
    /// The query's frames (end exclusive).
    pub frames: (usize, usize),
    pub frame_time: f64,
    /// The working length m.
    pub length: usize,
    /// The frame playing, of the query's clip.
    pub playing: usize,
}

impl QueryTime {
    /// x = sample at the working length -> frame of the query's clip.
    fn axis(&self) -> TimeAxis {
        let (a, b) = self.frames;
        let span = b.saturating_sub(a).max(1);
        TimeAxis {
            first_frame: a as f64,
            frames_per_x: span.saturating_sub(1) as f64
                / self.length.saturating_sub(1).max(1) as f64,
            frame_time: self.frame_time,
        }
    }

    fn playing_frame(&self) -> f64 {
        let (a, b) = self.frames;
        self.playing.clamp(a, b.saturating_sub(1).max(a)) as f64
    }
}

/// What the warping-path plot needs beyond the curve: the comparison, both clips, and the
/// pair of frames playing (query frame, aligned match frame).
pub struct PathContext<'a> {
    pub key: &'a ComparisonKey,
    pub query: &'a Clip,
    pub candidate: &'a Clip,
    pub playing: (usize, usize),
}

/// The views and hidden legend entries of both plots.
#[derive(Default)]
pub struct ComparePlots {
    curve_view: PlotView,
    path_view: PlotView,
    curve_hidden: BTreeSet<&'static str>,
}

fn entry(role: Role, name: &'static str, area: bool) -> LegendEntry {
    LegendEntry { role, name, area }
}

impl ComparePlots {
    /// The curve plot's transform as last drawn (x in samples at the working length).
    pub fn curve_transform(&self) -> Option<&PlotTransform> {
        self.curve_view.transform()
    }

    /// Whether the curve plot's legend hides the items named `name`.
    pub fn curve_item_hidden(&self, name: &str) -> bool {
        self.curve_hidden.contains(name)
    }

    /// The warping-path plot's transform as last drawn (x query frame, y match frame).
    pub fn path_transform(&self) -> Option<&PlotTransform> {
        self.path_view.transform()
    }

    /// The chosen curve: envelope, outlier area, simplified envelopes and curves.
    pub fn curve_plot(&mut self, ui: &mut Ui, name: &str, curve: &CurveView, time: &QueryTime) {
        let n = &curve.numbers;
        let p = &curve.plot;
        ui.label(format!(
            "{name}: outlier area S(V', U', L') = {:.1} (LB_Keogh_Lowe, paper), exact (a) \
             S(V, U', L') = {:.1}, exact (b) {:.1}, LB_Keogh {:.1}, cDTW {:.1}",
            n.lb_keogh_lowe_paper, n.lb_keogh_lowe, n.lb_keogh_lowe_seg, n.lb_keogh, n.cdtw
        ));
        let entries = [
            entry(Role::Envelope, "query envelope U/L", true),
            entry(Role::OutlierArea, "outlier area", true),
            entry(Role::ExactArea, "exact area (a)", true),
            entry(Role::SimplifiedEnvelope, "simplified envelope U'/L'", false),
            entry(Role::Query, "query", false),
            entry(Role::Candidate, "candidate", false),
            entry(Role::SimplifiedCurve, "simplified candidate V'", false),
            entry(Role::TimeCursor, "playing frame", false),
        ];
        ui.horizontal_wrapped(|ui| {
            self.curve_view.controls(ui, HINT);
            plot_style::legend(ui, &entries, &mut self.curve_hidden);
            plot_style::hint(ui, HINT);
        });
        let axis = time.axis();
        let (lo, hi) = p.range;
        let room = (hi - lo).max(1.0);
        let content = plot_style::content_id((name, time.frames, time.length, p.xs.len()));
        let cursor = axis.x_of_frame(time.playing_frame());
        let hidden = &self.curve_hidden;
        let view = &mut self.curve_view;
        let response = PlotView::configure(Plot::new("comparison plot"))
            .height(plot_height(ui, 0.3, 300.0))
            .include_y(hi + 0.05 * room)
            .include_y(lo - 0.05 * room)
            .x_grid_spacer(axis.spacer())
            .y_grid_spacer(plot_style::value_spacer())
            .custom_x_axes(vec![
                AxisHints::new_x()
                    .label("query time, s (sample and frame in the hover label)")
                    .formatter(axis.formatter()),
            ])
            .custom_y_axes(vec![plot_style::value_axis(plot_style::value_title(name))])
            .label_formatter(move |pos| sample_hover(&axis, pos))
            .show(ui, |plot| {
                view.apply(
                    plot,
                    content,
                    &[PointerButton::Primary, PointerButton::Secondary],
                );
                curve_items(plot, curve, cursor, hidden);
            });
        view.record(response.transform);
        response
            .response
            .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "comparison plot"));
    }

    /// The warping path: match frame against query frame, inside the band |i - j| <= r of the
    /// working length, with the pair playing marked.
    pub fn alignment_plot(&mut self, ui: &mut Ui, curve: &CurveView, cx: &PathContext<'_>) {
        let path = &curve.path;
        ui.label(format!(
            "Warping path: {} cells, cDTW {:.1}",
            path.cells.len(),
            path.distance
        ))
        .on_hover_text("Each cell pairs a query sample with a match sample (SPEC §3)");
        ui.horizontal(|ui| self.path_view.controls(ui, HINT));
        let frames = PathFrames::new(cx);
        let content = plot_style::content_id((
            cx.key.candidate,
            cx.key.candidate_frames,
            cx.key.query.frames,
            frames.m,
        ));
        let view = &mut self.path_view;
        let band = cx.key.params.band();
        let response = PlotView::configure(Plot::new("alignment plot"))
            .height(plot_height(ui, 0.22, 220.0))
            .x_grid_spacer(plot_style::value_spacer_x())
            .y_grid_spacer(plot_style::value_spacer())
            .legend(
                Legend::default()
                    .position(Corner::LeftTop)
                    .background_alpha(0.85),
            )
            .custom_x_axes(vec![
                AxisHints::new_x()
                    .label("query frame")
                    .formatter(plot_style::value_formatter),
            ])
            .custom_y_axes(vec![plot_style::value_axis("match frame")])
            .label_formatter(move |pos| frames.hover(pos))
            .show(ui, |plot| {
                view.apply(
                    plot,
                    content,
                    &[PointerButton::Primary, PointerButton::Secondary],
                );
                let (xs, lower, upper) = frames.window(band);
                plot.add(
                    FilledArea::new(format!("band |i - j| ≤ {band}"), &xs, &lower, &upper)
                        .fill_color(Role::WarpingWindow.fill()),
                );
                let points: Vec<PlotPoint> =
                    path.cells.iter().map(|&(i, j)| frames.cell(i, j)).collect();
                plot.add(
                    Line::new("warping path", PlotPoints::Owned(points))
                        .color(Role::WarpingPath.color())
                        .width(2.0),
                );
                let (q, c) = cx.playing;
                plot.add(
                    Points::new("playing frame", vec![[q as f64, c as f64]])
                        .color(Role::TimeCursor.color())
                        .radius(5.0),
                );
            });
        view.record(response.transform);
        response.response.widget_info(|| {
            egui::WidgetInfo::labeled(egui::Role::Canvas, true, "warping path plot")
        });
    }
}

/// The curve plot's items, but those hidden in its legend.
fn curve_items<'a>(
    plot: &mut egui_plot::PlotUi<'a>,
    curve: &'a CurveView,
    cursor: f64,
    hidden: &BTreeSet<&'static str>,
) {
    let (p, r, q) = (&curve.plot, &curve.regions, &curve.numbers.query);
    let show = |name: &str| !hidden.contains(name);
    if show("query envelope U/L") {
        plot.add(
            FilledArea::new(
                "query envelope U/L",
                &p.xs,
                &q.envelope.lower,
                &q.envelope.upper,
            )
            .fill_color(Role::Envelope.fill()),
        );
    }
    if show("outlier area") {
        for (from, to) in [(&r.above_from, &r.above_to), (&r.below_from, &r.below_to)] {
            plot.add(
                FilledArea::new("outlier area", &r.xs, from, to)
                    .fill_color(Role::OutlierArea.fill()),
            );
        }
    }
    if show("exact area (a)") {
        let e = &curve.exact_regions;
        for (from, to) in [(&e.above_from, &e.above_to), (&e.below_from, &e.below_to)] {
            plot.add(
                FilledArea::new("exact area (a)", &e.xs, from, to)
                    .fill_color(Role::ExactArea.fill()),
            );
        }
    }
    if show("simplified envelope U'/L'") {
        for points in [&p.upper_simplified, &p.lower_simplified] {
            plot.add(
                Line::new("simplified envelope U'/L'", PlotPoints::Borrowed(points))
                    .color(Role::SimplifiedEnvelope.color())
                    .style(egui_plot::LineStyle::dashed_dense()),
            );
        }
    }
    let lines = [
        ("query", &p.query, Role::Query, 2.0),
        ("candidate", &p.candidate, Role::Candidate, 1.5),
        (
            "simplified candidate V'",
            &p.candidate_simplified,
            Role::SimplifiedCurve,
            2.0,
        ),
    ];
    for (name, points, role, width) in lines {
        if show(name) {
            plot.add(
                Line::new(name, PlotPoints::Borrowed(points))
                    .color(role.color())
                    .width(width),
            );
        }
    }
    if show("playing frame") {
        plot.add(
            VLine::new("playing frame", cursor)
                .color(Role::TimeCursor.color())
                .width(1.5),
        );
    }
}

/// A plot's height: a share of the window's, between 160 points and `most`.
fn plot_height(ui: &Ui, share: f32, most: f32) -> f32 {
    (ui.ctx().content_rect().height() * share).clamp(160.0, most)
}

/// The hover label of the curve plot: sample, query frame and time, value.
fn sample_hover(axis: &TimeAxis, pos: &HoverPosition<'_>) -> Option<String> {
    let (name, position) = match pos {
        HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } => (*plot_name, position),
        HoverPosition::Elsewhere { position } => ("", position),
    };
    Some(format!(
        "{name}\nsample {:.0} · query {}\n{:.1}°",
        position.x,
        axis.describe(position.x),
        position.y
    ))
}

/// From the working length's cells to both clips' frames.
#[derive(Clone, Copy)]
struct PathFrames {
    m: usize,
    first: f64,
    /// The candidate's first frame compared.
    first_match: f64,
    per_query_sample: f64,
    per_match_sample: f64,
    query_time: f64,
    match_time: f64,
}

impl PathFrames {
    fn new(cx: &PathContext<'_>) -> Self {
        let m = cx.key.params.length;
        let (a, b) = cx.key.query.frames;
        let last = m.saturating_sub(1).max(1) as f64;
        let (ca, cb) = cx.key.candidate_range(cx.candidate.motion.frame_count());
        Self {
            m,
            first: a as f64,
            per_query_sample: b.saturating_sub(a).saturating_sub(1) as f64 / last,
            first_match: ca as f64,
            per_match_sample: (cb - ca).saturating_sub(1) as f64 / last,
            query_time: cx.query.motion.frame_time_secs,
            match_time: cx.candidate.motion.frame_time_secs,
        }
    }

    fn cell(&self, i: usize, j: usize) -> PlotPoint {
        PlotPoint::new(
            self.first + i as f64 * self.per_query_sample,
            self.first_match + j as f64 * self.per_match_sample,
        )
    }

    /// The band |i - j| <= r as x and its lower and upper match frames.
    fn window(&self, r: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let last = self.m.saturating_sub(1);
        let mut out = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..self.m {
            out.0.push(self.cell(i, 0).x);
            out.1.push(self.cell(i, i.saturating_sub(r)).y);
            out.2.push(self.cell(i, (i + r).min(last)).y);
        }
        out
    }

    fn hover(&self, pos: &HoverPosition<'_>) -> Option<String> {
        let p = match pos {
            HoverPosition::NearDataPoint { position, .. }
            | HoverPosition::Elsewhere { position } => position,
        };
        Some(format!(
            "query frame {:.0} ({:.2} s)\nmatch frame {:.0} ({:.2} s)",
            p.x,
            p.x * self.query_time,
            p.y,
            p.y * self.match_time
        ))
    }
}
