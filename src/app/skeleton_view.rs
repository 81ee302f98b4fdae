//! A 3D skeleton painted with egui's painter: orthographic, orbit by dragging, zoom by
//! scrolling, the loader's up axis drawn up, the camera following the root. The rig's bones are
//! grey; the 14-joint model's trunk and ten limb bones are coloured, as the curves are.

use crate::library::Clip;
use crate::motion::CanonicalJoint;
use crate::motion::kinematics::pose_frame;
use egui::{Color32, Pos2, Sense, Stroke, Ui, Vec2};
use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// The view's camera: turn about the up axis, tilt, zoom.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    pub yaw: f32,
    pub pitch: f32,
    pub zoom: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            yaw: 0.6,
            pitch: 0.25,
            zoom: 1.0,
        }
    }
}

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

/// A clip posed at one frame, with what the painter needs.
struct Posed {
    joints: Vec<DVec3>,
    canonical: Vec<DVec3>,
}

fn pose(clip: &Clip, frame: usize) -> Posed {
    let mut joints = Vec::new();
    let mut rotations: Vec<DQuat> = Vec::new();
    let last = clip.motion.frame_count().saturating_sub(1);
    pose_frame(
        &clip.motion.skeleton,
        clip.motion.frame(frame.min(last)),
        &mut joints,
        &mut rotations,
    );
    let canonical = CanonicalJoint::ALL
        .iter()
        .map(|&c| clip.mapping.position(c, &joints))
        .collect();
    Posed { joints, canonical }
}

fn canonical_index(joint: CanonicalJoint) -> usize {
    CanonicalJoint::ALL
        .iter()
        .position(|&c| c == joint)
        .unwrap_or(0)
}

/// Dragging orbits, scrolling zooms.
fn steer(ui: &Ui, response: &egui::Response, camera: &mut Camera) {
    if response.dragged() {
        let d = response.drag_delta();
        camera.yaw += d.x * 0.01;
        camera.pitch = (camera.pitch + d.y * 0.01).clamp(-1.5, 1.5);
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            camera.zoom = (camera.zoom * (1.0 + scroll * 0.002)).clamp(0.2, 8.0);
        }
    }
}

/// The view of a posed clip: world axes (up, right, forward), the centre and the scale.
struct Projection {
    up: DVec3,
    right: DVec3,
    forward: DVec3,
    centre: DVec3,
    /// The root on the ground.
    ground_origin: DVec3,
    /// The rest pose's reach from the root (the grid's spacing follows it).
    radius: f64,
    scale: f64,
    yaw: (f64, f64),
    pitch: (f64, f64),
    screen_centre: Pos2,
}

impl Projection {
    fn new(clip: &Clip, posed: &Posed, camera: &Camera, rect: egui::Rect) -> Self {
        let rest = pose(clip, 0);
        let up = clip.up_axis.vector().normalize_or(DVec3::Y);
        let helper = if up.z.abs() < 0.9 { DVec3::Z } else { DVec3::X };
        let forward = (helper - up * helper.dot(up)).normalize_or(DVec3::Z);
        let right = up.cross(forward);
        let root = posed.canonical[canonical_index(CanonicalJoint::Root)];
        let height_of = |p: DVec3| p.dot(up);
        let ground = posed
            .joints
            .iter()
            .map(|&p| height_of(p))
            .fold(f64::INFINITY, f64::min);
        let rest_root = rest.canonical[canonical_index(CanonicalJoint::Root)];
        let radius = rest
            .joints
            .iter()
            .map(|p| (*p - rest_root).length())
            .fold(1e-6, f64::max);
        let scale =
            f64::from(rect.width().min(rect.height())) * 0.42 / radius * f64::from(camera.zoom);
        Self {
            up,
            right,
            forward,
            // The view centre: the root, at the body's middle height.
            centre: root - up * (height_of(root) - ground) * 0.1,
            ground_origin: root - up * (height_of(root) - ground),
            radius,
            scale,
            yaw: f64::from(camera.yaw).sin_cos(),
            pitch: f64::from(camera.pitch).sin_cos(),
            screen_centre: rect.center(),
        }
    }

    fn project(&self, p: DVec3) -> Pos2 {
        let ((sy, cy), (sp, cp)) = (self.yaw, self.pitch);
        let d = p - self.centre;
        let (x, y, z) = (d.dot(self.right), d.dot(self.up), d.dot(self.forward));
        let x1 = x * cy - z * sy;
        let z1 = x * sy + z * cy;
        let y1 = y * cp - z1 * sp;
        Pos2::new(
            self.screen_centre.x + (x1 * self.scale) as f32,
            self.screen_centre.y - (y1 * self.scale) as f32,
        )
    }

    /// A ground grid under the root, fixed to the world so travel shows.
    fn grid(&self, painter: &egui::Painter, stroke: Stroke) {
        let (o, right, forward) = (self.ground_origin, self.right, self.forward);
        let spacing = self.radius * 0.5;
        let (gx, gz) = (
            (o.dot(right) / spacing).round(),
            (o.dot(forward) / spacing).round(),
        );
        let at_ground =
            |a: f64, b: f64| o + right * (a - o.dot(right)) + forward * (b - o.dot(forward));
        for n in -4..=4 {
            let n = f64::from(n);
            let (a0, a1) = ((gx - 4.0) * spacing, (gx + 4.0) * spacing);
            let (b0, b1) = ((gz - 4.0) * spacing, (gz + 4.0) * spacing);
            let a = (gx + n) * spacing;
            let b = (gz + n) * spacing;
            painter.line_segment(
                [
                    self.project(at_ground(a, b0)),
                    self.project(at_ground(a, b1)),
                ],
                stroke,
            );
            painter.line_segment(
                [
                    self.project(at_ground(a0, b)),
                    self.project(at_ground(a1, b)),
                ],
                stroke,
            );
        }
    }
}

/// Shows `clip` at `frame` in a square of `size` points; dragging orbits, scrolling zooms.
pub fn show(ui: &mut Ui, clip: &Clip, frame: usize, camera: &mut Camera, size: Vec2) {
    let (response, painter) = ui.allocate_painter(size, Sense::drag());
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "skeleton view"));
    let rect = response.rect;
    painter.rect_filled(rect, 4.0, ui.visuals().extreme_bg_color);
    steer(ui, &response, camera);
    let posed = pose(clip, frame);
    let view = Projection::new(clip, &posed, camera, rect);
    let project = |p: DVec3| view.project(p);
    view.grid(
        &painter,
        Stroke::new(1.0, ui.visuals().weak_text_color().gamma_multiply(0.5)),
    );
    // The rig's own bones.
    let rig_stroke = Stroke::new(1.5, Color32::from_gray(150));
    for (i, joint) in clip.motion.skeleton.joints.iter().enumerate() {
        if let (Some(parent), Some(&p)) = (joint.parent, posed.joints.get(i))
            && let Some(&q) = posed.joints.get(parent)
        {
            painter.line_segment([project(q), project(p)], rig_stroke);
        }
    }
    // The trunk axis and the ten limb bones of the model.
    let c = |j: CanonicalJoint| project(posed.canonical[canonical_index(j)]);
    painter.line_segment(
        [c(CanonicalJoint::Root), c(CanonicalJoint::Chest)],
        Stroke::new(4.0, ui.visuals().strong_text_color()),
    );
    for (k, (from, to)) in LIMB_BONES.iter().enumerate() {
        painter.line_segment([c(*from), c(*to)], Stroke::new(3.5, curve_color(k)));
    }
    for &p in &posed.canonical {
        painter.circle_filled(project(p), 3.0, ui.visuals().strong_text_color());
    }
    painter.text(
        rect.left_top() + Vec2::new(6.0, 4.0),
        egui::Align2::LEFT_TOP,
        format!("frame {frame}"),
        egui::FontId::proportional(12.0),
        ui.visuals().text_color(),
    );
}
