//! The motion view: the skeleton with play/pause (space), a frame scrubber and speed; the ten
//! bone-angle curves in egui_plot, each toggleable, with a time cursor synced to the skeleton,
//! the envelope U/L (SPEC §4) and simplified curve (SPEC §6) of one curve at the working length,
//! and a frame range selected by dragging on the plot, to use as the query.

use super::skeleton_view::{self, curve_color};
use super::{DrawnBand, Explorer};
use crate::search::index::CurveFeatures;
use egui::{Color32, Ui, Vec2};
use egui_plot::{FilledArea, Line, Plot, PlotPoints, Span, VLine};

/// Playback state of the selected motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Player {
    pub frame: usize,
    pub playing: bool,
    pub speed: f32,
    /// Time carried between frames, seconds.
    pub carry: f64,
}

impl Default for Player {
    fn default() -> Self {
        Self {
            frame: 0,
            playing: false,
            speed: 1.0,
            carry: 0.0,
        }
    }
}

impl Player {
    /// Advances by `dt` seconds of wall time on a clip of `frames` frames at `frame_time` s.
    pub fn advance(&mut self, dt: f64, frames: usize, frame_time: f64) {
        if !self.playing || frames == 0 || frame_time <= 0.0 {
            return;
        }
        self.carry += dt * f64::from(self.speed);
        let steps = (self.carry / frame_time).floor();
        self.carry -= steps * frame_time;
        self.frame = (self.frame + steps as usize) % frames;
    }
}

/// The transport row: play/pause, scrubber, speed.
pub fn transport(ui: &mut Ui, player: &mut Player, frames: usize) {
    ui.horizontal(|ui| {
        let label = if player.playing { "Pause" } else { "Play" };
        if ui
            .button(label)
            .on_hover_text("Play or pause (space)")
            .clicked()
        {
            player.playing = !player.playing;
        }
        let last = frames.saturating_sub(1);
        ui.add(egui::Slider::new(&mut player.frame, 0..=last).text("frame"));
        ui.add(
            egui::Slider::new(&mut player.speed, 0.1..=4.0)
                .logarithmic(true)
                .text("speed")
                .suffix("×"),
        );
    });
}

/// Shows the selected motion.
pub fn show(ui: &mut Ui, app: &mut Explorer) {
    let Some(library) = &app.library else {
        return;
    };
    let Some(index) = app.selected.filter(|&i| i < library.clips.len()) else {
        ui.label("Select a motion in the library.");
        return;
    };
    let all_curves = std::sync::Arc::clone(&library.curves);
    // Parsed on first use when the library came through the feature index.
    let clip = match library.clips.get(index) {
        Some(Ok(clip)) => clip,
        Some(Err(e)) => {
            ui.colored_label(ui.visuals().error_fg_color, e.to_string());
            return;
        }
        None => return,
    };
    let clip = clip.as_ref();
    let Some(curves) = all_curves.get(index) else {
        return;
    };
    let frames = clip.motion.frame_count();
    app.player.frame = app.player.frame.min(frames.saturating_sub(1));
    ui.horizontal(|ui| {
        ui.strong(format!("Motion: {}", clip.file_name()));
        ui.label(clip.label.as_deref().unwrap_or("no label"));
        if ui
            .button("Use as query")
            .on_hover_text("The whole motion, or the frames selected on the plot")
            .clicked()
        {
            app.set_query_from_selection();
        }
    });
    let side = (ui.available_height() * 0.42).clamp(160.0, 420.0);
    ui.horizontal(|ui| {
        skeleton_view::show(
            ui,
            clip,
            app.player.frame,
            &mut app.camera,
            Vec2::splat(side),
        );
        ui.vertical(|ui| {
            ui.label("Curves");
            let names = curves.names().to_vec();
            app.visible_curves.resize(names.len(), true);
            egui::Grid::new("curve toggles")
                .num_columns(2)
                .show(ui, |ui| {
                    for (k, name) in names.iter().enumerate() {
                        let text = egui::RichText::new(name).color(curve_color(k));
                        ui.checkbox(&mut app.visible_curves[k], text);
                        if k % 2 == 1 {
                            ui.end_row();
                        }
                    }
                });
            ui.checkbox(&mut app.show_envelope, "envelope and simplified curve")
                .on_hover_text(
                    "The band U/L of radius r around one curve at the working length, \
                     and its Lowe simplification (dashed)",
                );
            egui::ComboBox::from_label("of curve")
                .selected_text(names.get(app.focus_curve).map_or("", String::as_str))
                .show_ui(ui, |ui| {
                    for (k, name) in names.iter().enumerate() {
                        ui.selectable_value(&mut app.focus_curve, k, name);
                    }
                });
            match app.selection {
                Some((a, b)) => {
                    ui.label(format!("selected frames {a}..{b}"));
                    if ui.button("Clear selection").clicked() {
                        app.selection = None;
                    }
                }
                None => {
                    ui.weak("Drag on the plot to select a frame range.");
                }
            }
        });
    });
    transport(ui, &mut app.player, frames);
    curves_plot(ui, app, curves);
}

fn curves_plot(ui: &mut Ui, app: &mut Explorer, curves: &crate::curve::BoneAngleCurves) {
    let n = curves.len();
    let params = app.settings.params;
    let to_frame = |i: usize, m: usize| -> f64 {
        if m <= 1 {
            0.0
        } else {
            i as f64 * (n.saturating_sub(1)) as f64 / (m - 1) as f64
        }
    };
    let focus = app.focus_curve.min(curves.curve_count().saturating_sub(1));
    let features = (app.show_envelope && n >= 2 && params.validate().is_ok()).then(|| {
        let resampled = crate::curve::resample::resample_linear(curves.curve(focus), params.length);
        CurveFeatures::new(resampled, &params)
    });
    if let Some(f) = &features {
        let m = f.values.len();
        let width: f64 = f
            .envelope
            .upper
            .iter()
            .zip(&f.envelope.lower)
            .map(|(u, l)| u - l)
            .sum::<f64>()
            / m.max(1) as f64;
        app.drawn_band = Some(DrawnBand {
            curve: focus,
            radius: params.band(),
            mean_width: width,
        });
    }
    let cursor = app.player.frame as f64;
    let selection = app.selection;
    let visible = app.visible_curves.clone();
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
            if let Some(f) = &features {
                let m = f.values.len();
                let xs: Vec<f64> = (0..m).map(|i| to_frame(i, m)).collect();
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
                    .map(|(&t, &p)| [to_frame(t as usize, m), p])
                    .collect();
                plot.add(
                    Line::new("simplified curve", simplified)
                        .color(Color32::from_gray(90))
                        .style(egui_plot::LineStyle::dashed_loose())
                        .width(1.5),
                );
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
    let pointer = response.inner;
    let r = &response.response;
    app.curves_plot_rect = Some(r.rect);
    let frame_at = |x: f64| x.round().clamp(0.0, n.saturating_sub(1) as f64) as usize;
    if let Some(p) = pointer {
        if r.clicked() {
            app.player.frame = frame_at(p.x);
        }
        if r.drag_started() {
            app.drag_anchor = Some(frame_at(p.x));
        }
        if r.dragged()
            && let Some(anchor) = app.drag_anchor
        {
            let here = frame_at(p.x);
            let (a, b) = (anchor.min(here), anchor.max(here) + 1);
            app.selection = (b - a >= 2).then_some((a, b));
            app.player.frame = here;
        }
    }
    if r.drag_stopped() {
        app.drag_anchor = None;
    }
}
