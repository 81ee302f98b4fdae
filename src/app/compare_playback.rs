//! The comparison's playback: the query and the match played together, the match's frame
//! following the query's through the warping path (SPEC §3), either side by side or overlaid
//! in one view with one camera, the match as a translucent ghost.

use super::comparison::{ComparisonKey, CurveView, aligned_frame};
use super::skeleton_view::{self, Camera, Canvas, Figure, Style, Wheel};
use super::transport::{Player, Span, transport};
use crate::library::Clip;
use egui::{Ui, Vec2};

/// The query's and the match's clips.
pub struct Clips<'a> {
    pub query: &'a Clip,
    pub candidate: &'a Clip,
}

/// How the two skeletons are shown.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Layout {
    #[default]
    SideBySide,
    /// One view, one camera, the match a ghost over the query.
    Ghost,
}

fn layout_id() -> egui::Id {
    egui::Id::unique("mocurve comparison skeleton layout")
}

/// The layout chosen (kept in egui's memory).
pub fn layout(ctx: &egui::Context) -> Layout {
    ctx.data(|d| d.get_temp(layout_id())).unwrap_or_default()
}

/// The transport over the query's frames and both skeletons at the frames the path aligns.
pub fn show(
    ui: &mut Ui,
    curve: &CurveView,
    clips: Clips<'_>,
    key: &ComparisonKey,
    player: &mut Player,
    camera: &mut Camera,
) {
    let m = key.params.length;
    let (a, b) = key.query.frames;
    let span = Span {
        frames: clips.query.motion.frame_count(),
        frame_time: clips.query.motion.frame_time_secs,
        range: a..b,
    };
    transport(ui, player, &span);
    let span_len = b.saturating_sub(a).max(1);
    let local = player.frame.clamp(a, a + span_len - 1) - a;
    let (ca, cb) = key.candidate_range(clips.candidate.motion.frame_count());
    let other = ca + aligned_frame(&curve.path, local, span_len, cb - ca, m);
    let mut chosen = layout(ui.ctx());
    ui.horizontal_wrapped(|ui| {
        ui.selectable_value(&mut chosen, Layout::SideBySide, "side by side");
        ui.selectable_value(&mut chosen, Layout::Ghost, "ghost overlay")
            .on_hover_text("The match drawn over the query in one view, translucent");
        ui.separator();
        let travelling = skeleton_view::travels(ui.ctx(), clips.query);
        skeleton_view::controls(ui, camera, travelling);
    });
    ui.ctx().data_mut(|d| d.insert_temp(layout_id(), chosen));
    let query = Figure {
        clip: clips.query,
        frame: a + local,
        style: Style::Solid,
    };
    let ghost = Figure {
        clip: clips.candidate,
        frame: other,
        style: Style::Ghost,
    };
    match chosen {
        Layout::SideBySide => side_by_side(ui, query, ghost, camera),
        Layout::Ghost => {
            ui.label(format!(
                "query frame {} (solid) with the match's aligned frame {other} (ghost)",
                a + local
            ));
            let width = visible_width(ui);
            let view = Canvas {
                size: Vec2::new(width.clamp(120.0, 760.0), (width * 0.7).clamp(160.0, 400.0)),
                label: "query and match overlaid",
                wheel: Wheel::Scrolls,
            };
            skeleton_view::canvas(ui, &[query, ghost], camera, view);
        }
    }
}

/// A square view in the scrolling comparison (Ctrl + wheel zooms it).
fn square(side: f32, label: &str) -> Canvas<'_> {
    Canvas {
        size: Vec2::splat(side),
        label,
        wheel: Wheel::Scrolls,
    }
}

/// The width left on screen (the scroll area's content can be wider than its view).
fn visible_width(ui: &Ui) -> f32 {
    ui.available_width()
        .min(ui.clip_rect().right() - ui.cursor().left())
        .max(0.0)
}

/// The query and the match in two views with one camera.
fn side_by_side(ui: &mut Ui, query: Figure<'_>, candidate: Figure<'_>, camera: &mut Camera) {
    let side = ((visible_width(ui) - 12.0) / 2.0).clamp(120.0, 380.0);
    ui.horizontal(|ui| {
        ui.vertical(|ui| {
            ui.label(format!("query, frame {}", query.frame));
            skeleton_view::canvas(ui, &[query], camera, square(side, "query skeleton"));
        });
        ui.vertical(|ui| {
            ui.label(format!("match, aligned frame {}", candidate.frame));
            let solid = Figure {
                style: Style::Solid,
                ..candidate
            };
            // The same camera, but a place kept for the query means nothing here.
            let mut own = Camera {
                anchor: None,
                anchor_pending: false,
                ..*camera
            };
            skeleton_view::canvas(ui, &[solid], &mut own, square(side, "match skeleton"));
            *camera = Camera {
                anchor: camera.anchor,
                anchor_pending: camera.anchor_pending,
                ..own
            };
        });
    });
}
