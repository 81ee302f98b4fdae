//! The motion view: the skeleton with play/pause (space), a frame scrubber and speed; the ten
//! bone-angle curves in egui_plot, each toggleable, with a time cursor synced to the skeleton,
//! the envelope U/L (SPEC §4) and simplified curve (SPEC §6) of one curve at the working length,
//! and a frame range selected by dragging on the plot, to use as the query.

use super::Loaded;
use super::skeleton_view::{self, Camera, curve_color};
use crate::curve::BoneAngleCurves;
use crate::search::IndexParams;
use crate::search::index::CurveFeatures;
use egui::{Color32, Ui, Vec2};
use egui_plot::{FilledArea, Line, Plot, PlotPoints, Span, VLine};
use std::sync::Arc;

pub use super::transport::{Player, transport};

/// The envelope band the motion view shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    pub curve: usize,
    pub radius: usize,
    /// Mean of U - L over the samples, degrees.
    pub mean_width: f64,
}

/// What the envelope of the focus curve depends on.
#[derive(Clone)]
struct EnvelopeKey {
    curves: Arc<Vec<BoneAngleCurves>>,
    motion: usize,
    curve: usize,
    params: IndexParams,
}

impl PartialEq for EnvelopeKey {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.curves, &other.curves)
            && self.motion == other.motion
            && self.curve == other.curve
            && self.params == other.params
    }
}

/// The focus curve's features at the working length, computed once per key.
struct Envelope {
    key: EnvelopeKey,
    features: CurveFeatures,
    band: Band,
}

impl Envelope {
    fn new(key: EnvelopeKey, curve: &[f64]) -> Self {
        let resampled = crate::curve::resample::resample_linear(curve, key.params.length);
        let features = CurveFeatures::new(resampled, &key.params);
        let m = features.values.len();
        let width: f64 = features
            .envelope
            .upper
            .iter()
            .zip(&features.envelope.lower)
            .map(|(u, l)| u - l)
            .sum::<f64>()
            / m.max(1) as f64;
        let band = Band {
            curve: key.curve,
            radius: key.params.band(),
            mean_width: width,
        };
        Self {
            key,
            features,
            band,
        }
    }
}

/// What the motion view shows of the explorer.
pub struct MotionContext<'a> {
    pub library: &'a Loaded,
    pub motion: usize,
    pub params: IndexParams,
    pub player: &'a mut Player,
    pub camera: &'a mut Camera,
}

/// What the motion view asks of the explorer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionAction {
    /// Make the motion (its selected frames, if any) the query and run it.
    UseAsQuery,
}

/// The motion view: which curves show, the envelope's curve, the selected frames.
pub struct MotionPanel {
    visible: Vec<bool>,
    show_envelope: bool,
    focus: usize,
    selection: Option<(usize, usize)>,
    drag_anchor: Option<usize>,
    envelope: Option<Envelope>,
}

impl Default for MotionPanel {
    fn default() -> Self {
        Self {
            visible: Vec::new(),
            show_envelope: true,
            focus: 0,
            selection: None,
            drag_anchor: None,
            envelope: None,
        }
    }
}

impl MotionPanel {
    /// A newly selected motion: no frames selected, the envelope on curve `focus` (if given).
    pub fn new_motion(&mut self, focus: Option<usize>) {
        self.selection = None;
        if let Some(focus) = focus {
            self.focus = focus;
        }
    }

    /// The frames selected on the plot (end exclusive).
    pub fn selection(&self) -> Option<(usize, usize)> {
        self.selection
    }

    /// Whether curve `k` is drawn.
    pub fn curve_visible(&self, k: usize) -> bool {
        self.visible.get(k).copied().unwrap_or(true)
    }

    /// The envelope band of the focus curve, as last computed.
    pub fn band(&self) -> Option<Band> {
        self.envelope.as_ref().map(|e| e.band)
    }

    /// Shows motion `cx.motion`.
    pub fn ui(&mut self, ui: &mut Ui, cx: MotionContext<'_>) -> Option<MotionAction> {
        let library = cx.library;
        let index = cx.motion;
        let all_curves = Arc::clone(&library.curves);
        // Parsed on first use when the library came through the feature index.
        let clip = match library.clips.get(index)? {
            Ok(clip) => clip,
            Err(e) => {
                ui.colored_label(ui.visuals().error_fg_color, e.to_string());
                return None;
            }
        };
        let curves = all_curves.get(index)?;
        let frames = clip.motion.frame_count();
        cx.player.frame = cx.player.frame.min(frames.saturating_sub(1));
        let mut action = None;
        ui.horizontal(|ui| {
            ui.strong(format!("Motion: {}", clip.file_name()));
            ui.label(clip.label.as_deref().unwrap_or("no label"));
            if ui
                .button("Use as query")
                .on_hover_text("The whole motion, or the frames selected on the plot")
                .clicked()
            {
                action = Some(MotionAction::UseAsQuery);
            }
        });
        // The skeleton's square leaves room for the curve toggles beside it.
        let side = (ui.available_height() * 0.42)
            .min(ui.available_width() - 215.0)
            .clamp(100.0, 420.0);
        ui.horizontal(|ui| {
            skeleton_view::show(ui, &clip, cx.player.frame, cx.camera, Vec2::splat(side));
            ui.vertical(|ui| self.curve_controls(ui, curves.names()));
        });
        let span = super::transport::Span::whole(frames, clip.motion.frame_time_secs);
        transport(ui, cx.player, &span);
        let envelope = self.envelope(&all_curves, index, cx.params);
        self.curves_plot(ui, cx.player, curves, envelope);
        action
    }

    fn curve_controls(&mut self, ui: &mut Ui, names: &[String]) {
        ui.label("Curves");
        self.visible.resize(names.len(), true);
        egui::Grid::new("curve toggles")
            .num_columns(2)
            .show(ui, |ui| {
                for (k, name) in names.iter().enumerate() {
                    let text = egui::RichText::new(name).color(curve_color(k));
                    ui.checkbox(&mut self.visible[k], text);
                    if k % 2 == 1 {
                        ui.end_row();
                    }
                }
            });
        ui.checkbox(&mut self.show_envelope, "envelope and simplifications")
            .on_hover_text(
                "The band U/L of radius r around one curve at the working length, \
                 its Lowe simplification (grey, dashed) and the envelope's simplified \
                 U'/L' (dashed, the curve's colour)",
            );
        egui::ComboBox::from_label("of curve")
            .selected_text(names.get(self.focus).map_or("", String::as_str))
            .show_ui(ui, |ui| {
                for (k, name) in names.iter().enumerate() {
                    ui.selectable_value(&mut self.focus, k, name);
                }
            });
        match self.selection {
            Some((a, b)) => {
                ui.label(format!("selected frames {a}..{b}"));
                if ui.button("Clear selection").clicked() {
                    self.selection = None;
                }
            }
            None => {
                ui.weak("Drag on the plot to select a frame range.");
            }
        }
    }

    /// Whether the envelope shows; if so its features, computed when the key changed.
    fn envelope(
        &mut self,
        curves: &Arc<Vec<BoneAngleCurves>>,
        motion: usize,
        params: IndexParams,
    ) -> bool {
        let Some(clip_curves) = curves.get(motion) else {
            return false;
        };
        if !(self.show_envelope && clip_curves.len() >= 2 && params.validate().is_ok()) {
            return false;
        }
        let curve = self.focus.min(clip_curves.curve_count().saturating_sub(1));
        let key = EnvelopeKey {
            curves: Arc::clone(curves),
            motion,
            curve,
            params,
        };
        if self.envelope.as_ref().is_none_or(|e| e.key != key) {
            self.envelope = Some(Envelope::new(key, clip_curves.curve(curve)));
        }
        true
    }

    fn curves_plot(
        &mut self,
        ui: &mut Ui,
        player: &mut Player,
        curves: &BoneAngleCurves,
        show_envelope: bool,
    ) {
        let n = curves.len();
        let focus = self.focus.min(curves.curve_count().saturating_sub(1));
        let features = self
            .envelope
            .as_ref()
            .filter(|_| show_envelope)
            .map(|e| &e.features);
        let cursor = player.frame as f64;
        let selection = self.selection;
        let visible = &self.visible;
        let response = Plot::new("curves plot")
            .allow_drag(false)
            .allow_boxed_zoom(false)
            .allow_scroll(false)
            .allow_zoom(false)
            .include_y(0.0)
            .include_y(180.0)
            .x_axis_label("frame")
            .y_axis_label("angle to the trunk, °")
            .show(ui, |plot| {
                if let Some(f) = features {
                    envelope_items(plot, f, focus, n);
                }
                for k in 0..curves.curve_count() {
                    if !visible.get(k).copied().unwrap_or(true) {
                        continue;
                    }
                    let points: PlotPoints = curves
                        .curve(k)
                        .iter()
                        .enumerate()
                        .map(|(i, &v)| [i as f64, v])
                        .collect();
                    plot.add(
                        Line::new(curves.names()[k].clone(), points)
                            .color(curve_color(k))
                            .width(if k == focus { 2.5 } else { 1.5 }),
                    );
                }
                if let Some((a, b)) = selection {
                    plot.add(
                        Span::new("query frames", a as f64..=b.saturating_sub(1) as f64)
                            .fill(Color32::from_rgba_unmultiplied(255, 200, 0, 40)),
                    );
                }
                plot.add(VLine::new("time", cursor).color(Color32::from_rgb(200, 30, 30)));
                plot.pointer_coordinate()
            });
        // Named for assistive technology (and for tests, which find it by this label).
        response
            .response
            .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "curves plot"));
        self.drag_frames(&response.response, response.inner, player, n);
    }

    /// A click moves the time cursor; a drag selects frames.
    fn drag_frames(
        &mut self,
        r: &egui::Response,
        pointer: Option<egui_plot::PlotPoint>,
        player: &mut Player,
        n: usize,
    ) {
        let frame_at = |x: f64| x.round().clamp(0.0, n.saturating_sub(1) as f64) as usize;
        if let Some(p) = pointer {
            if r.clicked() {
                player.frame = frame_at(p.x);
            }
            if r.drag_started() {
                self.drag_anchor = Some(frame_at(p.x));
            }
            if r.dragged()
                && let Some(anchor) = self.drag_anchor
            {
                let here = frame_at(p.x);
                let (a, b) = (anchor.min(here), anchor.max(here) + 1);
                self.selection = (b - a >= 2).then_some((a, b));
                player.frame = here;
            }
        }
        if r.drag_stopped() {
            self.drag_anchor = None;
        }
    }
}

/// The focus curve's envelope band and simplified curve, on the frame axis of `n` frames.
fn envelope_items(plot: &mut egui_plot::PlotUi<'_>, f: &CurveFeatures, focus: usize, n: usize) {
    let m = f.values.len();
    let to_frame = |i: usize| -> f64 {
        if m <= 1 {
            0.0
        } else {
            i as f64 * (n.saturating_sub(1)) as f64 / (m - 1) as f64
        }
    };
    let xs: Vec<f64> = (0..m).map(to_frame).collect();
    let color = curve_color(focus);
    plot.add(
        FilledArea::new("envelope U/L", &xs, &f.envelope.lower, &f.envelope.upper)
            .fill_color(color.gamma_multiply(0.18)),
    );
    let simplified: PlotPoints = f
        .lowe
        .curve
        .t
        .iter()
        .zip(&f.lowe.curve.p)
        .map(|(&t, &p)| [to_frame(t as usize), p])
        .collect();
    plot.add(
        Line::new("simplified curve", simplified)
            .color(Color32::from_gray(90))
            .style(egui_plot::LineStyle::dashed_loose())
            .width(1.5),
    );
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
            .map(|(&t, &p)| [t * to_frame(1), p])
            .collect();
        plot.add(
            Line::new(name, points)
                .color(color.gamma_multiply(0.8))
                .style(egui_plot::LineStyle::dashed_dense())
                .width(1.2),
        );
    }
}
