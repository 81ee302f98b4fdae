//! What the explorer's plots share: one palette (a colour per role, used by the motion view's
//! curve plot and by the comparison's plots alike), the time axis (ticks in seconds at the
//! clip's frame rate, the frame in the hover label), value ticks at 1-2-5 steps, the axis title
//! of a curve (bone angles and heading curves differ), a legend drawn outside the plot, and
//! zoom and pan with a reset ([`PlotView`]).

use crate::curve::heading::HEADING_NAMES;
use egui::{Color32, PointerButton, Ui, Vec2};
use egui_plot::{GridInput, GridMark, Plot, PlotTransform, PlotUi};
use std::collections::BTreeSet;
use std::ops::RangeInclusive;

/// What a plotted item stands for; each role has its own colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Role {
    /// The query's curve.
    Query,
    /// The query's envelope band U/L (SPEC §4).
    Envelope,
    /// The envelope's simplifications U'/L' (SPEC §6.2).
    SimplifiedEnvelope,
    /// The candidate's curve.
    Candidate,
    /// A curve's Lowe simplification (SPEC §6.1): the simplified candidate V'.
    SimplifiedCurve,
    /// The outlier area S(V', U', L') (SPEC §7, the paper's form).
    OutlierArea,
    /// The exact form (a)'s area S(V, U', L'), of the full candidate curve (SPEC §7).
    ExactArea,
    /// The playing frame.
    TimeCursor,
    /// The frames selected for the query.
    Selection,
    /// The warping path (SPEC §3).
    WarpingPath,
    /// The band |i - j| <= r the path keeps to.
    WarpingWindow,
}

impl Role {
    pub const ALL: [Role; 11] = [
        Role::Query,
        Role::Envelope,
        Role::SimplifiedEnvelope,
        Role::Candidate,
        Role::SimplifiedCurve,
        Role::OutlierArea,
        Role::ExactArea,
        Role::TimeCursor,
        Role::Selection,
        Role::WarpingPath,
        Role::WarpingWindow,
    ];

    /// The role's colour (opaque; areas use [`Role::fill`]).
    pub fn color(self) -> Color32 {
        match self {
            Role::Query => Color32::from_rgb(66, 135, 245),
            Role::Envelope => Color32::from_rgb(150, 160, 180),
            Role::SimplifiedEnvelope => Color32::from_rgb(60, 200, 110),
            Role::Candidate => Color32::from_rgb(255, 150, 30),
            Role::SimplifiedCurve => Color32::from_rgb(190, 100, 255),
            Role::OutlierArea => Color32::from_rgb(235, 50, 50),
            Role::ExactArea => Color32::from_rgb(140, 90, 30),
            Role::TimeCursor => Color32::from_rgb(255, 235, 60),
            Role::Selection => Color32::from_rgb(0, 200, 210),
            Role::WarpingPath => Color32::from_rgb(235, 80, 200),
            Role::WarpingWindow => Color32::from_rgb(110, 110, 110),
        }
    }

    /// The role's colour for a filled area.
    pub fn fill(self) -> Color32 {
        let alpha = match self {
            Role::OutlierArea => 0.55,
            Role::ExactArea => 0.45,
            Role::Selection => 0.18,
            _ => 0.22,
        };
        self.color().gamma_multiply(alpha)
    }
}

/// The smallest step 1, 2 or 5 × 10^k not below `at_least` (positive and finite).
pub fn nice_step(at_least: f64) -> f64 {
    if !(at_least.is_finite() && at_least > 0.0) {
        return 1.0;
    }
    let power = 10f64.powf(at_least.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * power)
        .find(|&s| s >= at_least * (1.0 - 1e-12))
        .unwrap_or(10.0 * power)
}

/// The nice step below `step` (1 -> 0.5, 2 -> 1, 5 -> 2).
fn smaller_step(step: f64) -> f64 {
    let mantissa = step / 10f64.powf(step.log10().floor());
    if (mantissa - 2.0).abs() < 1e-6 {
        step / 2.0
    } else if (mantissa - 5.0).abs() < 1e-6 {
        step * 0.4
    } else {
        step / 2.0
    }
}

/// Grid marks at multiples of three nice steps of a quantity `unit(x) = offset + x * scale`
/// (`scale` > 0): labelled ticks about `label_px` points apart, closer (down to `min_px`)
/// when that leaves fewer than four in view.
fn marks(input: &GridInput, offset: f64, scale: f64, label_px: f64, min_px: f64) -> Vec<GridMark> {
    // base_step_size is the value of 8 points (egui_plot's smallest grid spacing).
    let per_point = input.base_step_size / 8.0 * scale;
    let (lo, hi) = (
        offset + input.bounds.0 * scale,
        offset + input.bounds.1 * scale,
    );
    let mut major = nice_step(per_point * label_px);
    while (hi - lo) / major < 4.0 && smaller_step(major) >= per_point * min_px {
        major = smaller_step(major);
    }
    // Both divide into each other: 1 -> 0.2 and 5; 2 -> 0.5 and 10; 5 -> 1 and 10.
    let mantissa = major / 10f64.powf(major.log10().floor());
    let (minor, big) = if (mantissa - 2.0).abs() < 1e-6 {
        (major / 4.0, major * 5.0)
    } else if (mantissa - 5.0).abs() < 1e-6 {
        (major / 5.0, major * 2.0)
    } else {
        (major / 5.0, major * 5.0)
    };
    let mut out: Vec<GridMark> = Vec::new();
    for step in [big, major, minor] {
        if step.is_nan() || step <= 0.0 || (hi - lo) / step > 2000.0 {
            continue;
        }
        let mut k = (lo / step).ceil();
        while k * step <= hi {
            let value = (k * step - offset) / scale;
            if !out
                .iter()
                .any(|m| (m.value - value).abs() < 1e-9 * step / scale)
            {
                out.push(GridMark {
                    value,
                    step_size: step / scale,
                });
            }
            k += 1.0;
        }
    }
    out
}

/// Value ticks at 1-2-5 steps about 30 points apart (at least four labelled on a plot of
/// 80 points or more, as closer ones are taken then).
pub fn value_spacer() -> impl Fn(GridInput) -> Vec<GridMark> {
    |input: GridInput| marks(&input, 0.0, 1.0, 30.0, f64::from(VALUE_LABELS.max))
}

/// Value ticks on an x axis, about 70 points apart (egui_plot shows x labels from 60).
pub fn value_spacer_x() -> impl Fn(GridInput) -> Vec<GridMark> {
    |input: GridInput| marks(&input, 0.0, 1.0, 70.0, 62.0)
}

/// The spacing at which value tick labels start to show and show fully (egui_plot's default
/// is 20..30 points; 14 points of text fit in 20).
pub const VALUE_LABELS: egui::Rangef = egui::Rangef {
    min: 14.0,
    max: 20.0,
};

/// A value axis: its title, ticks formatted by [`value_formatter`], labels from 20 points.
pub fn value_axis(title: &str) -> egui_plot::AxisHints<'static> {
    egui_plot::AxisHints::new_y()
        .label(title)
        .formatter(value_formatter)
        .label_spacing(VALUE_LABELS)
}

/// A value tick with the decimals its step needs ("0", not "-0").
pub fn value_formatter(mark: GridMark, _range: &RangeInclusive<f64>) -> String {
    let step = mark.step_size.abs();
    let decimals = if step >= 1.0 || step <= 0.0 {
        0
    } else {
        (-step.log10().floor()).clamp(0.0, 6.0) as usize
    };
    let value = if mark.value.abs() < step * 1e-6 {
        0.0
    } else {
        mark.value
    };
    format!("{value:.decimals$}")
}

/// A plot's x axis in time: x maps to frame `first_frame + x * frames_per_x` of a clip of
/// `frame_time` seconds per frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeAxis {
    pub first_frame: f64,
    pub frames_per_x: f64,
    pub frame_time: f64,
}

impl TimeAxis {
    /// x is the frame.
    pub fn frames(frame_time: f64) -> Self {
        Self {
            first_frame: 0.0,
            frames_per_x: 1.0,
            frame_time,
        }
    }

    fn frame_time(&self) -> f64 {
        if self.frame_time > 0.0 && self.frame_time.is_finite() {
            self.frame_time
        } else {
            1.0 / 30.0
        }
    }

    fn scale(&self) -> f64 {
        if self.frames_per_x > 0.0 {
            self.frames_per_x
        } else {
            1.0
        }
    }

    /// The frame at x.
    pub fn frame(&self, x: f64) -> f64 {
        self.first_frame + x * self.scale()
    }

    /// The x of a frame.
    pub fn x_of_frame(&self, frame: f64) -> f64 {
        (frame - self.first_frame) / self.scale()
    }

    /// Seconds from the clip's start at x.
    pub fn seconds(&self, x: f64) -> f64 {
        self.frame(x) * self.frame_time()
    }

    /// Ticks at round seconds, about 70 points apart.
    pub fn spacer(self) -> impl Fn(GridInput) -> Vec<GridMark> {
        let dt = self.frame_time();
        let (offset, scale) = (self.first_frame * dt, self.scale() * dt);
        move |input: GridInput| marks(&input, offset, scale, 70.0, 62.0)
    }

    /// "2.0 s", "2.5 s", "2.25 s": one decimal at least (none when over 20 s show), more when
    /// the tick needs them.
    pub fn formatter(self) -> impl Fn(GridMark, &RangeInclusive<f64>) -> String {
        move |mark, range| {
            let seconds = self.seconds(mark.value);
            let shown = (self.seconds(*range.end()) - self.seconds(*range.start())).abs();
            let least = usize::from(shown <= 20.0);
            let decimals = (least..3)
                .find(|&d| {
                    let scaled = seconds * 10f64.powi(d as i32);
                    (scaled - scaled.round()).abs() < 1e-6
                })
                .unwrap_or(3);
            format!("{seconds:.decimals$} s")
        }
    }

    /// "frame 62 · 2.07 s" for the hover label.
    pub fn describe(&self, x: f64) -> String {
        format!("frame {:.0} · {:.2} s", self.frame(x), self.seconds(x))
    }
}

/// Whether a curve is one of the heading curves (not a bone angle).
pub fn is_heading(name: &str) -> bool {
    HEADING_NAMES.contains(&name)
}

/// The bone angles' axis title.
pub const BONE_TITLE: &str = "bone angle to the trunk, °";
/// The axis title of several heading curves together.
pub const HEADING_TITLE: &str = "heading curves, ° (each one's meaning in the hover)";

/// The value axis title of one curve.
pub fn value_title(name: &str) -> &'static str {
    match name {
        "travel_forward" => "travel to facing, ° (0 forward, 180 back)",
        "travel_left" => "travel to the left side, ° (0 left, 180 right)",
        "turn" => "turn: 90 + ½ turn rate (°/s), above 90 left",
        "heading_change" => "heading change since the first frame: 90 + ½ change, °, above 90 left",
        _ => BONE_TITLE,
    }
}

/// One entry of a legend: a role's swatch and its name.
pub struct LegendEntry {
    pub role: Role,
    pub name: &'static str,
    /// Drawn as an area (else as a line).
    pub area: bool,
}

/// A legend above a plot, outside its data, laid out in the caller's (horizontal) row: a click
/// on an entry hides or shows it (its name is kept in `hidden`).
pub fn legend(ui: &mut Ui, entries: &[LegendEntry], hidden: &mut BTreeSet<&'static str>) {
    for e in entries {
        let shown = !hidden.contains(e.name);
        let mut text = egui::RichText::new(e.name).small();
        if !shown {
            text = text.weak().strikethrough();
        }
        let galley = egui::WidgetText::from(text).into_galley(
            ui,
            Some(egui::TextWrapMode::Extend),
            f32::INFINITY,
            egui::TextStyle::Small,
        );
        // One widget for the swatch and its name, so a wrapping row keeps them together.
        let size = Vec2::new(20.0 + galley.size().x, galley.size().y.max(SWATCH.y));
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click());
        let swatch = egui::Rect::from_min_size(
            egui::pos2(rect.left(), rect.center().y - SWATCH.y / 2.0),
            SWATCH,
        );
        paint_swatch(ui, swatch, e, shown);
        let text_pos = egui::pos2(rect.left() + 20.0, rect.center().y - galley.size().y / 2.0);
        ui.painter()
            .galley(text_pos, galley, ui.visuals().text_color());
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, e.name));
        if response.on_hover_text("Click to hide or show").clicked() {
            if shown {
                hidden.insert(e.name);
            } else {
                hidden.remove(e.name);
            }
        }
    }
}

/// A short weak hint in a wrapping row: on a row of its own when it does not fit, except in
/// a small window, where it is left out (the "Reset view" tooltip still has it).
pub fn hint(ui: &mut Ui, hint: &str) {
    let galley = egui::WidgetText::from(egui::RichText::new(hint).small().weak()).into_galley(
        ui,
        Some(egui::TextWrapMode::Extend),
        f32::INFINITY,
        egui::TextStyle::Small,
    );
    if ui.available_size_before_wrap().x < galley.size().x + ui.spacing().item_spacing.x {
        if ui.ctx().content_rect().height() < 800.0 {
            return;
        }
        ui.end_row();
    }
    ui.add(egui::Label::new(galley));
}

/// The size of a legend entry's swatch.
const SWATCH: Vec2 = Vec2::new(16.0, 10.0);

fn paint_swatch(ui: &Ui, rect: egui::Rect, e: &LegendEntry, shown: bool) {
    let color = if shown {
        e.role.color()
    } else {
        ui.visuals().weak_text_color()
    };
    if e.area {
        let fill = if shown {
            e.role.fill()
        } else {
            Color32::TRANSPARENT
        };
        ui.painter().rect_filled(rect, 2.0, fill);
        ui.painter().rect_stroke(
            rect,
            2.0,
            egui::Stroke::new(1.0, color),
            egui::StrokeKind::Inside,
        );
    } else {
        ui.painter().line_segment(
            [rect.left_center(), rect.right_center()],
            egui::Stroke::new(2.5, color),
        );
    }
}

/// Zoom and pan of one plot, and its reset: the wheel zooms the time axis around the pointer,
/// Ctrl+wheel (or a pinch) zooms both axes, Shift+wheel pans the time axis, a drag with one of
/// the pan buttons pans; a double-click or "Reset view" shows everything again, and so does new
/// content (another motion, another match).
#[derive(Debug, Default)]
pub struct PlotView {
    reset: bool,
    content: Option<u64>,
    transform: Option<PlotTransform>,
    /// A pan in progress: where it was pressed and the bounds then.
    pan_from: Option<(egui::Pos2, egui_plot::PlotBounds)>,
}

impl PlotView {
    /// The transform of the plot as last drawn (its bounds and screen rectangle).
    pub fn transform(&self) -> Option<&PlotTransform> {
        self.transform.as_ref()
    }

    /// Shows everything again at the next draw.
    pub fn reset(&mut self) {
        self.reset = true;
    }

    /// "Reset view", with how to zoom and pan in its tooltip.
    pub fn controls(&mut self, ui: &mut Ui, hint: &str) {
        if ui
            .add(egui::Button::new("Reset view").small())
            .on_hover_text(format!(
                "Show the whole range again (or double-click the plot).\n{hint}"
            ))
            .clicked()
        {
            self.reset = true;
        }
    }

    /// The plot with egui_plot's own pan and wheel off (this view does them) and its zoom by
    /// Ctrl+wheel, pinch and double-click reset on.
    pub fn configure<'a>(plot: Plot<'a>) -> Plot<'a> {
        plot.allow_drag(false)
            .allow_scroll(false)
            .allow_boxed_zoom(false)
            .allow_zoom(true)
            .allow_double_click_reset(true)
    }

    /// Inside the plot's closure: the reset, new content, the wheel and the pan drag.
    pub fn apply(&mut self, plot: &mut PlotUi<'_>, content: u64, pan: &[PointerButton]) {
        if self.content != Some(content) {
            self.content = Some(content);
            self.reset = true;
        }
        if std::mem::take(&mut self.reset) {
            plot.set_auto_bounds(true);
            return;
        }
        self.pan(plot, pan);
        let response = plot.response().clone();
        if !response.contains_pointer() {
            return;
        }
        let (scroll, ctrl) = plot
            .ctx()
            .input(|i| (i.smooth_scroll_delta, i.modifiers.command));
        if scroll == Vec2::ZERO || ctrl {
            return;
        }
        // Taken from the input so a scroll area around the plot does not scroll as well.
        plot.ctx().input_mut(|i| i.smooth_scroll_delta = Vec2::ZERO);
        if scroll.y != 0.0 {
            plot.zoom_bounds_around_hovered(Vec2::new((scroll.y * 0.004).exp(), 1.0));
        }
        if scroll.x != 0.0 {
            let per_point = plot.transform().dvalue_dpos()[0];
            plot.translate_bounds(Vec2::new((-f64::from(scroll.x) * per_point) as f32, 0.0));
        }
    }

    /// A drag with a pan button moves the bounds with the pointer, from where it was pressed
    /// (so no movement is lost, however the frames fall).
    fn pan(&mut self, plot: &mut PlotUi<'_>, pan: &[PointerButton]) {
        let response = plot.response();
        let (origin, latest, down, released) = plot.ctx().input(|i| {
            let down = pan.iter().any(|&b| i.pointer.button_down(b));
            let released = pan.iter().any(|&b| i.pointer.button_released(b));
            (
                i.pointer.press_origin(),
                i.pointer.latest_pos(),
                down,
                released,
            )
        });
        let on_plot =
            response.is_pointer_button_down_on() || pan.iter().any(|&b| response.dragged_by(b));
        // The release's frame may carry the last moves too.
        let ending = released && !down && self.pan_from.is_some();
        let origin = origin.or(self.pan_from.map(|(o, _)| o));
        let (true, Some(origin), Some(latest)) = ((down && on_plot) || ending, origin, latest)
        else {
            self.pan_from = None;
            return;
        };
        if self.pan_from.is_none() && (latest - origin).length() < 3.0 {
            return;
        }
        let bounds = *plot.transform().bounds();
        let (origin, start) = *self.pan_from.get_or_insert((origin, bounds));
        let per_point = plot.transform().dvalue_dpos();
        let dx = f64::from(latest.x - origin.x) * per_point[0];
        let dy = f64::from(latest.y - origin.y) * per_point[1];
        plot.set_plot_bounds_x(start.min()[0] - dx..=start.max()[0] - dx);
        plot.set_plot_bounds_y(start.min()[1] - dy..=start.max()[1] - dy);
        if ending {
            self.pan_from = None;
        }
    }

    /// After the plot: keeps its transform.
    pub fn record(&mut self, transform: PlotTransform) {
        self.transform = Some(transform);
    }
}

/// A hash of what a plot shows, for [`PlotView::apply`].
pub fn content_id(parts: impl std::hash::Hash) -> u64 {
    use std::hash::Hasher;
    let mut h = std::collections::hash_map::DefaultHasher::new();
    parts.hash(&mut h);
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps_are_one_two_five() {
        assert_eq!(nice_step(0.7), 1.0);
        assert_eq!(nice_step(1.0), 1.0);
        assert_eq!(nice_step(1.3), 2.0);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(6.0), 10.0);
        assert!((nice_step(0.031) - 0.05).abs() < 1e-12);
    }

    #[test]
    fn seconds_ticks_fall_on_round_seconds() {
        let axis = TimeAxis::frames(1.0 / 30.0);
        // 3000 frames over 600 points: 40 frames per 8 points.
        let spacer = axis.spacer();
        let marks = spacer(GridInput {
            bounds: (0.0, 3000.0),
            base_step_size: 40.0,
        });
        let labelled: Vec<f64> = marks
            .iter()
            .filter(|m| m.step_size >= 300.0 - 1e-9)
            .map(|m| axis.seconds(m.value))
            .collect();
        assert!(labelled.len() >= 4, "{labelled:?}");
        for s in labelled {
            assert!((s - s.round()).abs() < 1e-9, "{s}");
        }
        let format = axis.formatter();
        assert_eq!(
            format(
                GridMark {
                    value: 60.0,
                    step_size: 15.0
                },
                &(0.0..=1.0)
            ),
            "2.0 s"
        );
    }
}
