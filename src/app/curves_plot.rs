//! The motion view's curve plot: the curves against time (ticks in seconds, the frame in the
//! hover label), the focus curve's envelope U/L and simplifications, the playing frame, and
//! the frames selected for the query. A drag selects frames (from the press to the last
//! pointer position, so a quick drag selects all it covers); the wheel zooms the time axis,
//! the right or middle button pans, a double-click or "Reset view" shows the whole motion.

use super::motion_panel::Player;
use super::plot_style::{
    self, BONE_TITLE, HEADING_TITLE, LegendEntry, PlotView, Role, TimeAxis, is_heading,
};
use super::skeleton_view::curve_color;
use crate::curve::BoneAngleCurves;
use crate::search::index::CurveFeatures;
use egui::{PointerButton, Pos2, Ui};
use egui_plot::{
    AxisHints, FilledArea, HPlacement, HoverPosition, Line, Plot, PlotPoints, PlotTransform,
    PlotUi, Span, VLine,
};
use std::collections::BTreeSet;

/// How to zoom, pan and select, shown above the plot.
const HINT: &str =
    "drag: select frames · wheel: zoom time · right-drag: pan · Ctrl+wheel: zoom both axes";

/// What the plot draws this frame.
pub struct CurvesInput<'a> {
    pub curves: &'a BoneAngleCurves,
    pub visible: &'a [bool],
    pub focus: usize,
    /// The focus curve's features at the working length, when the envelope shows.
    pub envelope: Option<&'a CurveFeatures>,
    /// Seconds per frame of the clip.
    pub frame_time: f64,
    /// Which motion this is (a new one resets the view).
    pub motion: usize,
}

/// The plot's state: the selection, a drag in progress, the view, the hidden legend entries.
#[derive(Default)]
pub struct CurvesPlot {
    selection: Option<(usize, usize)>,
    /// Where a primary press on the plot began, until its release.
    press: Option<Pos2>,
    view: PlotView,
    hidden: BTreeSet<&'static str>,
}

impl CurvesPlot {
    /// The frames selected (end exclusive).
    pub fn selection(&self) -> Option<(usize, usize)> {
        self.selection
    }

    pub fn clear_selection(&mut self) {
        self.selection = None;
        self.press = None;
    }

    /// The plot's transform as last drawn: its visible bounds (x in frames) and rectangle.
    pub fn transform(&self) -> Option<&PlotTransform> {
        self.view.transform()
    }

    pub fn show(&mut self, ui: &mut Ui, input: CurvesInput<'_>, player: &mut Player) {
        let axis = TimeAxis::frames(input.frame_time);
        let n = input.curves.len();
        let mut entries = Vec::new();
        if input.envelope.is_some() {
            entries.extend([
                area(Role::Envelope, "envelope U/L"),
                line(Role::SimplifiedCurve, "simplified curve"),
                line(Role::SimplifiedEnvelope, "simplified envelope U'/L'"),
            ]);
        }
        entries.extend([
            area(Role::Selection, "selected frames"),
            line(Role::TimeCursor, "playing frame"),
        ]);
        ui.horizontal_wrapped(|ui| {
            self.view.controls(ui, HINT);
            plot_style::legend(ui, &entries, &mut self.hidden);
            plot_style::hint(ui, HINT);
        });
        let hidden = &self.hidden;
        let view = &mut self.view;
        let selection = self.selection;
        let cursor = player.frame as f64;
        let names = input.curves.names();
        let shown: Vec<usize> = (0..input.curves.curve_count())
            .filter(|&k| input.visible.get(k).copied().unwrap_or(true))
            .collect();
        let plot = PlotView::configure(Plot::new("curves plot"))
            .include_y(0.0)
            .include_y(180.0)
            .x_grid_spacer(axis.spacer())
            .y_grid_spacer(plot_style::value_spacer())
            .custom_x_axes(vec![
                AxisHints::new_x()
                    .label("time, s (frame in the hover label)")
                    .formatter(axis.formatter()),
            ])
            .custom_y_axes(value_axes(&shown, names))
            .label_formatter(move |pos| hover(&axis, pos));
        let response = plot.show(ui, |plot| {
            view.apply(
                plot,
                input.motion as u64,
                &[PointerButton::Secondary, PointerButton::Middle],
            );
            if let Some(f) = input.envelope {
                envelope_items(plot, f, n, hidden);
            }
            for &k in &shown {
                let points: PlotPoints = input
                    .curves
                    .curve(k)
                    .iter()
                    .enumerate()
                    .map(|(i, &v)| [i as f64, v])
                    .collect();
                plot.add(
                    Line::new(names[k].clone(), points)
                        .color(curve_color(k))
                        .width(if k == input.focus { 2.5 } else { 1.5 }),
                );
            }
            if let Some((a, b)) = selection
                && !hidden.contains("selected frames")
            {
                plot.add(
                    Span::new("selected frames", a as f64..=b.saturating_sub(1) as f64)
                        .fill(Role::Selection.fill()),
                );
            }
            if !hidden.contains("playing frame") {
                plot.add(
                    VLine::new("playing frame", cursor)
                        .color(Role::TimeCursor.color())
                        .width(1.5),
                );
            }
        });
        view.record(response.transform);
        // Named for assistive technology (and for tests, which find it by this label).
        response
            .response
            .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "curves plot"));
        self.drag_frames(ui, &response.response, &response.transform, player, n);
    }

    /// A click moves the time cursor; a drag with the primary button selects the frames from
    /// where it was pressed to where the pointer is. Read from the frame's pointer events, not
    /// from egui's drag state: under load one frame can hold the press, the moves and the
    /// release, and a drag that never "started" must still select what it covered.
    fn drag_frames(
        &mut self,
        ui: &Ui,
        r: &egui::Response,
        transform: &PlotTransform,
        player: &mut Player,
        n: usize,
    ) {
        let frame_at = |pos: Pos2| {
            let x = transform.value_from_position(pos).x;
            x.round().clamp(0.0, n.saturating_sub(1) as f64) as usize
        };
        let on_plot = |pos: Pos2| {
            transform.frame().contains(pos) && ui.ctx().layer_id_at(pos) == Some(r.layer_id)
        };
        let presses: Vec<(Pos2, bool)> = ui.input(|i| {
            i.events
                .iter()
                .filter_map(|e| match e {
                    egui::Event::PointerButton {
                        pos,
                        button: PointerButton::Primary,
                        pressed,
                        ..
                    } => Some((*pos, *pressed)),
                    _ => None,
                })
                .collect()
        });
        for (pos, pressed) in presses {
            if pressed {
                self.press = on_plot(pos).then_some(pos);
            } else if let Some(from) = self.press.take() {
                self.select(from, pos, &frame_at, player);
            }
        }
        let (down, latest) = ui.input(|i| (i.pointer.primary_down(), i.pointer.latest_pos()));
        if let (true, Some(from), Some(to)) = (down, self.press, latest) {
            self.select(from, to, &frame_at, player);
        }
        if r.clicked()
            && let Some(p) = r.interact_pointer_pos()
        {
            player.frame = frame_at(p);
        }
    }

    /// The frames from a press at `from` to the pointer at `to` (nothing while it is still
    /// within a click's distance).
    fn select(
        &mut self,
        from: Pos2,
        to: Pos2,
        frame_at: &impl Fn(Pos2) -> usize,
        player: &mut Player,
    ) {
        if (to.x - from.x).abs() < CLICK_DISTANCE {
            return;
        }
        let (anchor, here) = (frame_at(from), frame_at(to));
        let (a, b) = (anchor.min(here), anchor.max(here) + 1);
        self.selection = (b - a >= 2).then_some((a, b));
        player.frame = here;
    }
}

/// How far (points) the pointer moves before a press selects frames rather than clicks.
const CLICK_DISTANCE: f32 = 4.0;

fn area(role: Role, name: &'static str) -> LegendEntry {
    LegendEntry {
        role,
        name,
        area: true,
    }
}

fn line(role: Role, name: &'static str) -> LegendEntry {
    LegendEntry {
        role,
        name,
        area: false,
    }
}

/// The value axes: the bone angles' on the left; the heading curves' on the right when both
/// kinds show, on the left (with the one curve's own title) when only they show.
fn value_axes(shown: &[usize], names: &[String]) -> Vec<AxisHints<'static>> {
    let heading: Vec<&str> = shown
        .iter()
        .map(|&k| names[k].as_str())
        .filter(|n| is_heading(n))
        .collect();
    let heading_title = match heading.as_slice() {
        [one] => plot_style::value_title(one),
        _ => HEADING_TITLE,
    };
    let bones = heading.len() < shown.len() || shown.is_empty();
    let mut axes = Vec::new();
    if bones {
        axes.push(plot_style::value_axis(BONE_TITLE));
    }
    if !heading.is_empty() {
        let placement = if bones {
            HPlacement::Right
        } else {
            HPlacement::Left
        };
        axes.push(plot_style::value_axis(heading_title).placement(placement));
    }
    axes
}

/// The hover label: the curve, its frame and time, its value.
pub fn hover(axis: &TimeAxis, pos: &HoverPosition<'_>) -> Option<String> {
    match pos {
        HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } => {
            let what = if is_heading(plot_name) {
                plot_style::value_title(plot_name)
            } else {
                ""
            };
            Some(format!(
                "{plot_name} {what}\n{}\n{:.1}°",
                axis.describe(position.x),
                position.y
            ))
        }
        HoverPosition::Elsewhere { position } => Some(axis.describe(position.x)),
    }
}

/// The focus curve's envelope band and simplified curve, on the frame axis of `n` frames.
fn envelope_items(plot: &mut PlotUi<'_>, f: &CurveFeatures, n: usize, hidden: &BTreeSet<&str>) {
    let m = f.values.len();
    let per_sample = if m <= 1 {
        0.0
    } else {
        n.saturating_sub(1) as f64 / (m - 1) as f64
    };
    if !hidden.contains("envelope U/L") {
        let xs: Vec<f64> = (0..m).map(|i| i as f64 * per_sample).collect();
        plot.add(
            FilledArea::new("envelope U/L", &xs, &f.envelope.lower, &f.envelope.upper)
                .fill_color(Role::Envelope.fill()),
        );
    }
    if !hidden.contains("simplified curve") {
        let simplified: PlotPoints = f
            .lowe
            .curve
            .t
            .iter()
            .zip(&f.lowe.curve.p)
            .map(|(&t, &p)| [t * per_sample, p])
            .collect();
        plot.add(
            Line::new("simplified curve", simplified)
                .color(Role::SimplifiedCurve.color())
                .style(egui_plot::LineStyle::dashed_loose())
                .width(1.5),
        );
    }
    if hidden.contains("simplified envelope U'/L'") {
        return;
    }
    // The envelope's own simplifications U'/L' (SPEC §6, the modified Lowe), which the bound
    // LB_Keogh_Lowe compares candidates with.
    for (name, side) in [
        ("simplified envelope U'", &f.lowe.upper),
        ("simplified envelope L'", &f.lowe.lower),
    ] {
        let points: PlotPoints = side
            .t
            .iter()
            .zip(&side.p)
            .map(|(&t, &p)| [t * per_sample, p])
            .collect();
        plot.add(
            Line::new(name, points)
                .color(Role::SimplifiedEnvelope.color())
                .style(egui_plot::LineStyle::dashed_dense())
                .width(1.2),
        );
    }
}
