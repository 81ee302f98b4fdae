//! The motion view: the skeleton with play/pause (space), a frame scrubber and speed; the ten
//! bone-angle curves in egui_plot, each toggleable, with a time cursor synced to the skeleton,
//! the envelope U/L (SPEC §4) and simplified curve (SPEC §6) of one curve at the working length,
//! and a frame range selected by dragging on the plot, to use as the query.

use super::Loaded;
use super::curves_plot::{CurvesInput, CurvesPlot};
use super::skeleton_view::{self, Camera, curve_color};
use crate::curve::BoneAngleCurves;
use crate::search::IndexParams;
use crate::search::index::CurveFeatures;
use egui::{Ui, Vec2};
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
    /// Find the motion (its selected frames or loop range, if any) inside every take.
    FindInTakes,
}

/// The motion view: which curves show, the envelope's curve, the selected frames.
pub struct MotionPanel {
    visible: Vec<bool>,
    show_envelope: bool,
    focus: usize,
    plot: CurvesPlot,
    envelope: Option<Envelope>,
}

impl Default for MotionPanel {
    fn default() -> Self {
        Self {
            visible: Vec::new(),
            show_envelope: true,
            focus: 0,
            plot: CurvesPlot::default(),
            envelope: None,
        }
    }
}

impl MotionPanel {
    /// A newly selected motion: no frames selected, the envelope on curve `focus` (if given).
    pub fn new_motion(&mut self, focus: Option<usize>) {
        self.plot.clear_selection();
        if let Some(focus) = focus {
            self.focus = focus;
        }
    }

    /// The frames selected on the plot (end exclusive).
    pub fn selection(&self) -> Option<(usize, usize)> {
        self.plot.selection()
    }

    /// The curve plot's transform as last drawn (visible bounds, x in frames, and rectangle).
    pub fn plot_transform(&self) -> Option<&egui_plot::PlotTransform> {
        self.plot.transform()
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
        // Wrapped: a narrow centre (an 800 x 600 window) keeps its width.
        ui.horizontal_wrapped(|ui| {
            ui.strong(format!("Motion: {}", clip.file_name()));
            ui.label(clip.label.as_deref().unwrap_or("no label"));
            if ui
                .button("Use as query")
                .on_hover_text("The whole motion, or the frames selected on the plot")
                .clicked()
            {
                action = Some(MotionAction::UseAsQuery);
            }
            if ui
                .button("Find in takes")
                .on_hover_text(
                    "Where, in every take of the library, the selected frames (or the loop \
                     range, or the whole motion) happen (Ctrl+F)",
                )
                .clicked()
            {
                action = Some(MotionAction::FindInTakes);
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
        let input = CurvesInput {
            curves,
            visible: &self.visible,
            focus: self.focus.min(curves.curve_count().saturating_sub(1)),
            envelope: self
                .envelope
                .as_ref()
                .filter(|_| envelope)
                .map(|e| &e.features),
            frame_time: clip.motion.frame_time_secs,
            motion: index,
        };
        self.plot.show(ui, input, cx.player);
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
                 its Lowe simplification and the envelope's simplified U'/L' (both \
                 dashed; their colours in the legend above the plot)",
            );
        egui::ComboBox::from_label("of curve")
            .selected_text(names.get(self.focus).map_or("", String::as_str))
            .show_ui(ui, |ui| {
                for (k, name) in names.iter().enumerate() {
                    ui.selectable_value(&mut self.focus, k, name);
                }
            });
        match self.plot.selection() {
            Some((a, b)) => {
                ui.label(format!("selected frames {a}..{b}"));
                if ui.button("Clear selection").clicked() {
                    self.plot.clear_selection();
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
}
