//! A take's curves at the working rate, plotted against its time with zoom and pan
//! ([`PlotView`]: the wheel zooms time, a drag pans, a double-click or "Reset view" shows it
//! all), the places found in it as shaded spans, the chosen one stronger. A long take has far
//! more frames than the plot has points across: each curve is drawn from the visible frames
//! only, at most two values (the least and the greatest) per point of width.

use super::curves_plot::hover;
use super::plot_style::{self, PlotView, Role, TimeAxis};
use super::skeleton_view::curve_color;
use super::takes_job::FindAnswer;
use super::takes_timeline::rank_color;
use crate::cli::find::working_frame;
use crate::library::takes::{Segment, Timing};
use egui::{PointerButton, Ui};
use egui_plot::{AxisHints, Line, Plot, PlotPoint, PlotPoints, PlotTransform, Span, Text, VLine};

/// Segments drawn at the most (a take of thousands would hide its curves).
const MAX_SEGMENTS: usize = 400;

fn ui_gray() -> egui::Color32 {
    egui::Color32::from_gray(150)
}

const HINT: &str = "wheel: zoom time · drag: pan · Ctrl+wheel: zoom both axes";

/// The take plot's view.
#[derive(Default)]
pub struct TakePlot {
    view: PlotView,
}

impl TakePlot {
    pub fn transform(&self) -> Option<&PlotTransform> {
        self.view.transform()
    }

    /// Plots take `take` (named `name`) of `answer`'s takes, with its places shaded and match
    /// `selected` stronger.
    pub fn show(
        &mut self,
        ui: &mut Ui,
        answer: &FindAnswer,
        take: usize,
        name: &str,
        selected: Option<usize>,
    ) {
        let takes = &answer.takes;
        let (Some(curves), Some(timing)) = (takes.takes.get(take), takes.timings.get(take)) else {
            return;
        };
        let w = curves.len();
        ui.horizontal_wrapped(|ui| {
            ui.strong(format!("Take {name}: {:.1} s", takes.seconds(take)));
            self.view.controls(ui, HINT);
            plot_style::hint(ui, HINT);
        });
        let axis = TimeAxis {
            first_frame: 0.0,
            frames_per_x: timing.frames.saturating_sub(1) as f64
                / w.saturating_sub(1).max(1) as f64,
            frame_time: timing.frame_time_secs,
        };
        let visible = self.view.transform().map_or((0.0, w as f64), |t| {
            let b = t.bounds();
            (b.min()[0], b.max()[0])
        });
        let points = self
            .view
            .transform()
            .map_or(1000.0, |t| t.frame().width())
            .max(50.0) as usize;
        let names = answer.takes.curves.first().map(|c| c.names().to_vec());
        // Plot units per point of width, as last drawn: labels closer than their width skip.
        let per_point = self
            .view
            .transform()
            .map_or(w as f64 / 1000.0, |t| t.dvalue_dpos()[0].abs());
        let content = plot_style::content_id((take, w, answer.n, answer.settings.fps.to_bits()));
        let view = &mut self.view;
        let height = (ui.ctx().content_rect().height() * 0.3).clamp(160.0, 360.0);
        let response = PlotView::configure(Plot::new("take plot"))
            .height(height.min(ui.available_height().max(160.0)))
            .x_grid_spacer(axis.spacer())
            .y_grid_spacer(plot_style::value_spacer())
            .custom_x_axes(vec![
                AxisHints::new_x()
                    .label("take time, s (frame in the hover label)")
                    .formatter(axis.formatter()),
            ])
            .custom_y_axes(vec![plot_style::value_axis("angle, °")])
            .label_formatter(move |pos| hover(&axis, pos))
            .show(ui, |plot| {
                view.apply(
                    plot,
                    content,
                    &[PointerButton::Primary, PointerButton::Secondary],
                );
                window_spans(plot, answer, take, selected);
                let lines: Vec<Vec<PlotPoint>> = curves
                    .curves
                    .iter()
                    .map(|values| decimate(values, visible, points))
                    .collect();
                let top = lines.iter().flatten().map(|p| p.y).fold(f64::MIN, f64::max);
                let segments = takes.segments.get(take).map_or(&[][..], Vec::as_slice);
                segment_items(plot, segments, timing, top, per_point);
                for (k, line) in lines.into_iter().enumerate() {
                    let name = names
                        .as_ref()
                        .and_then(|n| n.get(k).cloned())
                        .unwrap_or_else(|| format!("curve {k}"));
                    plot.add(
                        Line::new(name, PlotPoints::Owned(line))
                            .color(curve_color(k))
                            .width(1.2),
                    );
                }
            });
        view.record(response.transform);
        response
            .response
            .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "take plot"));
    }
}

/// The places found in take `take` as shaded spans, match `selected` outlined.
fn window_spans(
    plot: &mut egui_plot::PlotUi<'_>,
    answer: &FindAnswer,
    take: usize,
    selected: Option<usize>,
) {
    for (i, m) in answer.matches.iter().enumerate() {
        if m.take != take {
            continue;
        }
        let (x0, x1) = (
            m.start as f64,
            (m.start + answer.n).saturating_sub(1) as f64,
        );
        let chosen = selected == Some(i);
        let color = rank_color(m.rank);
        let span = Span::new(format!("match {}", m.rank), x0..=x1)
            .fill(color.gamma_multiply(if chosen { 0.35 } else { 0.12 }))
            .border_color(if chosen {
                Role::TimeCursor.color()
            } else {
                color
            })
            .border_width(if chosen { 2.0 } else { 1.0 });
        plot.add(span);
    }
}

/// The segments of segments.csv: a line where each starts, and its label at `top` unless the
/// one before still takes the room (`per_point`: plot units per point of width).
fn segment_items(
    plot: &mut egui_plot::PlotUi<'_>,
    segments: &[Segment],
    timing: &Timing,
    top: f64,
    per_point: f64,
) {
    let gray = ui_gray();
    let mut free_from = f64::MIN;
    for seg in segments.iter().take(MAX_SEGMENTS) {
        let x = working_frame(timing, seg.start) as f64;
        plot.add(VLine::new("segments", x).color(gray).width(0.5));
        if x < free_from {
            continue;
        }
        free_from = x + (seg.label.chars().count() as f64 * 6.0 + 8.0) * per_point;
        plot.add(
            Text::new(
                "segments",
                PlotPoint::new(x, top),
                egui::RichText::new(&seg.label).small().color(gray),
            )
            .anchor(egui::Align2::LEFT_BOTTOM),
        );
    }
}

/// The samples of `values` with x in `visible` (and one beyond each end), at most two per
/// bucket of `points` buckets: the least and the greatest, in the order they come.
pub fn decimate(values: &[f64], visible: (f64, f64), points: usize) -> Vec<PlotPoint> {
    let n = values.len();
    if n == 0 {
        return Vec::new();
    }
    let from = (visible.0.floor().max(0.0) as usize)
        .saturating_sub(1)
        .min(n - 1);
    let to = ((visible.1.ceil().max(0.0) as usize) + 2).clamp(from + 1, n);
    let per = (to - from).div_ceil(points.max(1));
    if per <= 2 {
        return (from..to)
            .map(|i| PlotPoint::new(i as f64, values[i]))
            .collect();
    }
    let mut out = Vec::with_capacity(2 * (to - from) / per + 2);
    let mut start = from;
    while start < to {
        let end = (start + per).min(to);
        let (mut lo, mut hi) = (start, start);
        for i in start..end {
            if values[i] < values[lo] {
                lo = i;
            }
            if values[i] > values[hi] {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(PlotPoint::new(a as f64, values[a]));
        if b != a {
            out.push(PlotPoint::new(b as f64, values[b]));
        }
        start = end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::decimate;

    #[test]
    fn decimation_keeps_every_extreme_of_each_bucket() {
        let values: Vec<f64> = (0..10_000).map(|i| ((i * 37) % 101) as f64).collect();
        let out = decimate(&values, (0.0, 10_000.0), 100);
        assert!(out.len() <= 2 * 100 + 2, "{}", out.len());
        let max = out.iter().map(|p| p.y).fold(f64::MIN, f64::max);
        let min = out.iter().map(|p| p.y).fold(f64::MAX, f64::min);
        assert_eq!((min, max), (0.0, 100.0));
        assert!(out.windows(2).all(|w| w[0].x < w[1].x));
        // Few samples visible: all of them, and one beyond each end.
        let near = decimate(&values, (10.0, 20.0), 100);
        assert_eq!(near.first().map(|p| p.x), Some(9.0));
        assert_eq!(near.last().map(|p| p.x), Some(21.0));
    }
}
