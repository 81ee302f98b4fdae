//! A 3D skeleton painted with egui's painter: orthographic, the loader's up axis drawn up, framed
//! to the body ([`super::framing`]) and steered by its [`Camera`] (orbit, zoom, pan, follow the
//! root; F frames, Home and a double-click reset). The rig's bones are grey; the 14-joint model's
//! trunk and ten limb bones are coloured, as the curves are. A second clip can be drawn in the
//! same view as a translucent ghost (the comparison's overlay).

use super::camera::steer;
pub use super::camera::{Camera, Wheel};
use super::framing::{Framing, Posed, framing, pose};
use super::transport::tool_button;
use crate::library::Clip;
use crate::motion::CanonicalJoint;
use egui::{Color32, Pos2, Rect, Sense, Stroke, Ui, Vec2};
use glam::DVec3;
use std::sync::Arc;

/// The colour of curve `k` of the default ten (shared by plots and the skeleton).
pub fn curve_color(k: usize) -> Color32 {
    const COLORS: [Color32; 14] = [
        Color32::from_rgb(230, 85, 13),
        Color32::from_rgb(49, 130, 189),
        Color32::from_rgb(49, 163, 84),
        Color32::from_rgb(117, 107, 177),
        Color32::from_rgb(214, 39, 40),
        Color32::from_rgb(253, 174, 107),
        Color32::from_rgb(107, 174, 214),
        Color32::from_rgb(116, 196, 118),
        Color32::from_rgb(158, 154, 200),
        Color32::from_rgb(255, 127, 127),
        Color32::from_rgb(140, 140, 140),
        Color32::from_rgb(188, 189, 34),
        Color32::from_rgb(23, 190, 207),
        Color32::from_rgb(227, 119, 194),
    ];
    COLORS[k % COLORS.len()]
}

// The ten limb bones of the default set, as canonical joint pairs, in curve order.
const LIMB_BONES: [(CanonicalJoint, CanonicalJoint); 10] = [
    (CanonicalJoint::Chest, CanonicalJoint::LShoulder),
    (CanonicalJoint::LShoulder, CanonicalJoint::LElbow),
    (CanonicalJoint::LElbow, CanonicalJoint::LWrist),
    (CanonicalJoint::LHip, CanonicalJoint::LKnee),
    (CanonicalJoint::LKnee, CanonicalJoint::LAnkle),
    (CanonicalJoint::Chest, CanonicalJoint::RShoulder),
    (CanonicalJoint::RShoulder, CanonicalJoint::RElbow),
    (CanonicalJoint::RElbow, CanonicalJoint::RWrist),
    (CanonicalJoint::RHip, CanonicalJoint::RKnee),
    (CanonicalJoint::RKnee, CanonicalJoint::RAnkle),
];

fn canonical_index(joint: CanonicalJoint) -> usize {
    CanonicalJoint::ALL
        .iter()
        .position(|&c| c == joint)
        .unwrap_or(0)
}

/// How a figure is painted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Solid,
    /// Translucent, behind the solid figures.
    Ghost,
}

/// A clip at one frame, to draw.
#[derive(Clone, Copy)]
pub struct Figure<'a> {
    pub clip: &'a Clip,
    pub frame: usize,
    pub style: Style,
}

/// What one view drew, for tests and measurements: the view's rectangle and that of the first
/// figure's body on screen.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawn {
    pub label: String,
    pub canvas: Rect,
    pub body: Rect,
}

/// The views drawn by the last frame that drew any.
pub fn drawn(ctx: &egui::Context) -> Vec<Drawn> {
    ctx.data(|d| d.get_temp::<(u64, Vec<Drawn>)>(drawn_id()))
        .map(|(_, v)| v)
        .unwrap_or_default()
}

fn drawn_id() -> egui::Id {
    egui::Id::unique("mocurve skeleton views drawn")
}

fn record(ctx: &egui::Context, drawn: Drawn) {
    let pass = ctx.cumulative_pass_nr();
    ctx.data_mut(|d| {
        let entry = d.get_temp_mut_or_default::<(u64, Vec<Drawn>)>(drawn_id());
        if entry.0 != pass {
            *entry = (pass, Vec::new());
        }
        entry.1.push(drawn);
    });
}

/// The view of one figure: its clip's axes and the centre it is seen about, with the scale and
/// orbit shared by every figure of the view.
struct Projection {
    basis: super::framing::Basis,
    centre: DVec3,
    scale: f64,
    yaw: (f64, f64),
    pitch: (f64, f64),
    screen_centre: Pos2,
}

impl Projection {
    fn project(&self, p: DVec3) -> Pos2 {
        let ((sy, cy), (sp, cp)) = (self.yaw, self.pitch);
        let b = &self.basis;
        let d = p - self.centre;
        let (x, y, z) = (d.dot(b.right), d.dot(b.up), d.dot(b.forward));
        let x1 = x * cy - z * sy;
        let z1 = x * sy + z * cy;
        let y1 = y * cp - z1 * sp;
        Pos2::new(
            self.screen_centre.x + (x1 * self.scale) as f32,
            self.screen_centre.y - (y1 * self.scale) as f32,
        )
    }

    /// A ground grid under the centre, fixed to the world so travel shows.
    fn grid(&self, painter: &egui::Painter, ground: f64, spacing: f64, stroke: Stroke) {
        let b = &self.basis;
        let o = b.at_height(self.centre, ground);
        let (gx, gz) = (
            (o.dot(b.right) / spacing).round(),
            (o.dot(b.forward) / spacing).round(),
        );
        let at = |a: f64, c: f64| {
            o + b.right * (a - o.dot(b.right)) + b.forward * (c - o.dot(b.forward))
        };
        let (a0, a1) = ((gx - 4.0) * spacing, (gx + 4.0) * spacing);
        let (c0, c1) = ((gz - 4.0) * spacing, (gz + 4.0) * spacing);
        for n in -4..=4 {
            let n = f64::from(n);
            let (a, c) = ((gx + n) * spacing, (gz + n) * spacing);
            painter.line_segment([self.project(at(a, c0)), self.project(at(a, c1))], stroke);
            painter.line_segment([self.project(at(a0, c)), self.project(at(a1, c))], stroke);
        }
    }
}

/// The scale at which a body `height` tall reaching `reach` from its root fits `rect` at any
/// turn, at the camera's tilt and zoom.
fn fit_scale(rect: Rect, height: f64, reach: f64, camera: &Camera) -> f64 {
    const MARGIN: f64 = 1.1;
    let (sp, cp) = f64::from(camera.pitch).sin_cos();
    let tall = (height * cp.abs() + 2.0 * reach * sp.abs()) * MARGIN;
    let wide = 2.0 * reach * MARGIN;
    let scale =
        (f64::from(rect.height()) / tall.max(1e-9)).min(f64::from(rect.width()) / wide.max(1e-9));
    scale * f64::from(camera.zoom)
}

/// A figure with its framing and pose.
struct Placed<'a> {
    figure: Figure<'a>,
    framing: Arc<Framing>,
    posed: Posed,
}

/// Where each figure is seen from: the first leads (it follows its root, or stays on its
/// anchor); the others keep the same place relative to their own root, so they overlay it.
fn projections(placed: &[Placed<'_>], camera: &mut Camera, rect: Rect) -> Vec<Projection> {
    let height = placed.iter().map(|p| p.framing.height).fold(1e-6, f64::max);
    let reach = placed.iter().map(|p| p.framing.reach).fold(1e-6, f64::max);
    let scale = fit_scale(rect, height, reach, camera);
    let Some(lead) = placed.first() else {
        return Vec::new();
    };
    let follow = camera.follows(lead.framing.travelling);
    let lead_root = lead.posed.root();
    if camera.anchor_pending {
        camera.anchor_pending = false;
        camera.anchor = (!follow).then(|| lead_root.to_array());
    }
    let anchor = camera.anchor.map(DVec3::from_array);
    let lead_centre = match (follow, anchor) {
        (false, Some(a)) => lead
            .framing
            .basis
            .at_height(a, lead.framing.ground + height * 0.5),
        _ => lead.framing.centre(lead_root, follow, height),
    };
    // The lead's centre as an offset from its root along its ground axes.
    let lb = lead.framing.basis;
    let off = lead_centre - lb.at_height(lead_root, lead_centre.dot(lb.up));
    let (dx, dz) = (off.dot(lb.right), off.dot(lb.forward));
    let screen_centre = rect.center() + camera.pan();
    placed
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let b = p.framing.basis;
            let centre = if i == 0 {
                lead_centre
            } else {
                let root = p.posed.root() + b.right * dx + b.forward * dz;
                b.at_height(root, p.framing.ground + height * 0.5)
            };
            Projection {
                basis: b,
                centre,
                scale,
                yaw: f64::from(camera.yaw).sin_cos(),
                pitch: f64::from(camera.pitch).sin_cos(),
                screen_centre,
            }
        })
        .collect()
}

/// Paints one figure; returns the rectangle its body covers on screen.
fn paint_figure(ui: &Ui, painter: &egui::Painter, p: &Placed<'_>, view: &Projection) -> Rect {
    let visuals = ui.visuals();
    let ghost = p.figure.style == Style::Ghost;
    let tint = |c: Color32| if ghost { c.gamma_multiply(0.35) } else { c };
    let project = |q: DVec3| view.project(q);
    let (posed, on_body) = (&p.posed, &p.framing.on_body);
    // The rig's own bones (not those from a reference node off the body, such as one left at
    // the origin while the hips travel).
    let rig_stroke = Stroke::new(1.5, tint(Color32::from_gray(150)));
    let mut body = Rect::NOTHING;
    for (i, joint) in p.figure.clip.motion.skeleton.joints.iter().enumerate() {
        let Some(&q) = posed.joints.get(i) else {
            continue;
        };
        if on_body.get(i).copied().unwrap_or(false) {
            body.extend_with(project(q));
        }
        if let Some(parent) = joint.parent
            && on_body.get(parent).copied().unwrap_or(false)
            && let Some(&r) = posed.joints.get(parent)
        {
            painter.line_segment([project(r), project(q)], rig_stroke);
        }
    }
    let c = |j: CanonicalJoint| project(posed.canonical[canonical_index(j)]);
    let trunk = if ghost {
        Color32::from_rgb(120, 160, 230).gamma_multiply(0.6)
    } else {
        visuals.strong_text_color()
    };
    painter.line_segment(
        [c(CanonicalJoint::Root), c(CanonicalJoint::Chest)],
        Stroke::new(4.0, trunk),
    );
    let width = if ghost { 5.0 } else { 3.5 };
    for (k, (from, to)) in LIMB_BONES.iter().enumerate() {
        painter.line_segment([c(*from), c(*to)], Stroke::new(width, tint(curve_color(k))));
    }
    for &q in &posed.canonical {
        painter.circle_filled(project(q), 3.0, trunk);
        body.extend_with(project(q));
    }
    body
}

/// A view's size (points), its name for assistive technology and tests, and what its wheel does.
#[derive(Debug, Clone, Copy)]
pub struct Canvas<'a> {
    pub size: Vec2,
    pub label: &'a str,
    pub wheel: Wheel,
}

/// One view of `figures` (the first leads: its framing, root and frame). Dragging orbits, the
/// wheel zooms, a right or shift drag pans, a double-click resets.
pub fn canvas(ui: &mut Ui, figures: &[Figure<'_>], camera: &mut Camera, view: Canvas<'_>) {
    let Canvas { size, label, wheel } = view;
    let (response, painter) = ui.allocate_painter(size, Sense::click_and_drag());
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, label));
    let rect = response.rect;
    painter.rect_filled(rect, 4.0, ui.visuals().extreme_bg_color);
    steer(ui, &response, camera, wheel);
    let painter = painter.with_clip_rect(rect);
    let placed: Vec<Placed<'_>> = figures
        .iter()
        .map(|&figure| Placed {
            figure,
            framing: framing(ui.ctx(), figure.clip),
            posed: pose(figure.clip, figure.frame),
        })
        .collect();
    let views = projections(&placed, camera, rect);
    let (Some(lead), Some(lead_view)) = (placed.first(), views.first()) else {
        return;
    };
    let height = placed.iter().map(|p| p.framing.height).fold(1e-6, f64::max);
    lead_view.grid(
        &painter,
        lead.framing.ground,
        height * 0.25,
        Stroke::new(1.0, ui.visuals().weak_text_color().gamma_multiply(0.5)),
    );
    // Ghosts first, behind.
    let order = (0..placed.len())
        .rev()
        .filter(|&i| placed[i].figure.style == Style::Ghost);
    let solid = (0..placed.len()).filter(|&i| placed[i].figure.style == Style::Solid);
    let mut body = Rect::NOTHING;
    for i in order.chain(solid) {
        let covered = paint_figure(ui, &painter, &placed[i], &views[i]);
        if i == 0 {
            body = covered;
        }
    }
    painter.text(
        rect.left_top() + Vec2::new(6.0, 4.0),
        egui::Align2::LEFT_TOP,
        format!("frame {}", lead.figure.frame),
        egui::FontId::proportional(12.0),
        ui.visuals().text_color(),
    );
    record(
        ui.ctx(),
        Drawn {
            label: label.to_string(),
            canvas: rect,
            body,
        },
    );
}

/// The camera's controls: follow the root, frame the skeleton (F), reset the view (Home).
pub fn controls(ui: &mut Ui, camera: &mut Camera, travelling: bool) {
    let mut follow = camera.follows(travelling);
    if ui
        .checkbox(&mut follow, "follow")
        .on_hover_text("The camera follows the root (on by default for a travelling motion)")
        .changed()
    {
        camera.set_follow(follow);
    }
    if tool_button(ui, "Frame", "Frame the skeleton (F)") {
        camera.frame_skeleton();
    }
    let reset = "Reset the view: orbit, zoom and place (Home, or double-click the view)";
    if tool_button(ui, "Reset", reset) {
        camera.reset();
    }
}

/// Whether `clip` travels (its camera then follows by default).
pub fn travels(ctx: &egui::Context, clip: &Clip) -> bool {
    framing(ctx, clip).travelling
}

/// Shows `clip` at `frame` in a square of `size` points with the camera's controls under it.
pub fn show(ui: &mut Ui, clip: &Clip, frame: usize, camera: &mut Camera, size: Vec2) {
    ui.vertical(|ui| {
        ui.set_max_width(size.x);
        let figure = Figure {
            clip,
            frame,
            style: Style::Solid,
        };
        let view = Canvas {
            size,
            label: "skeleton view",
            wheel: Wheel::Zooms,
        };
        canvas(ui, &[figure], camera, view);
        ui.horizontal_wrapped(|ui| controls(ui, camera, travels(ui.ctx(), clip)));
    });
}
