//! The skeleton view's camera: orbit by dragging, zoom by the wheel (Ctrl + wheel in a scrolling
//! page), pan by dragging with the right or middle button (or with shift); it follows the root of a travelling motion or stays
//! put. F frames the skeleton, Home and a double-click reset the view, and a new clip is framed
//! afresh (see [`super::framing`] for what "framed" means).

use egui::{PointerButton, Response, Ui, Vec2};
use serde::{Deserialize, Serialize};

/// The view's camera.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Turn about the up axis, radians.
    pub yaw: f32,
    /// Tilt, radians.
    pub pitch: f32,
    /// Scale over the framing's (1: the body fits the view).
    pub zoom: f32,
    /// The picture moved on screen, points.
    pub pan: [f32; 2],
    /// Whether the view follows the root (None: the clip decides, on for a travelling motion).
    pub follow: Option<bool>,
    /// Where a camera that does not follow looks, on the ground (None: the middle of the path).
    pub anchor: Option<[f64; 3]>,
    /// Anchor the camera where the body is when the view next draws (F, follow turned off).
    pub anchor_pending: bool,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            yaw: 0.6,
            pitch: 0.25,
            zoom: 1.0,
            pan: [0.0; 2],
            follow: None,
            anchor: None,
            anchor_pending: false,
        }
    }
}

impl Camera {
    /// Home, double-click: the default orbit, zoom and place (whether to follow stays).
    pub fn reset(&mut self) {
        *self = Self {
            follow: self.follow,
            ..Self::default()
        };
    }

    /// F: the body fits the view again, where it is now; the orbit stays.
    pub fn frame_skeleton(&mut self) {
        self.zoom = 1.0;
        self.pan = [0.0; 2];
        self.anchor = None;
        self.anchor_pending = true;
    }

    /// A new clip: framed afresh (zoom, place, follow), the orbit kept.
    pub fn new_clip(&mut self) {
        *self = Self {
            yaw: self.yaw,
            pitch: self.pitch,
            ..Self::default()
        };
    }

    /// Whether the view follows the root of a clip that does (`travelling`) or does not travel.
    pub fn follows(&self, travelling: bool) -> bool {
        self.follow.unwrap_or(travelling)
    }

    /// Turns following on or off; turned off, the camera stays where the body is.
    pub fn set_follow(&mut self, follow: bool) {
        self.follow = Some(follow);
        self.anchor = None;
        self.anchor_pending = !follow;
    }

    /// The picture's offset on screen.
    pub fn pan(&self) -> Vec2 {
        Vec2::new(self.pan[0], self.pan[1])
    }
}

/// How the wheel acts on a view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wheel {
    /// The wheel zooms (a view that is not in a scrolling page).
    Zooms,
    /// The wheel scrolls the page; Ctrl + wheel (or a pinch) zooms.
    Scrolls,
}

/// Dragging orbits, a right, middle or shift drag pans, the wheel (or Ctrl + wheel, a pinch)
/// zooms, a double-click resets.
pub fn steer(ui: &Ui, response: &Response, camera: &mut Camera, wheel: Wheel) {
    if response.double_clicked() {
        camera.reset();
        return;
    }
    let d = response.drag_delta();
    let shift = ui.input(|i| i.modifiers.shift);
    let panning = response.dragged_by(PointerButton::Secondary)
        || response.dragged_by(PointerButton::Middle)
        || (shift && response.dragged_by(PointerButton::Primary));
    if panning {
        camera.pan[0] += d.x;
        camera.pan[1] += d.y;
    } else if response.dragged_by(PointerButton::Primary) {
        camera.yaw += d.x * 0.01;
        camera.pitch = (camera.pitch + d.y * 0.01).clamp(-1.5, 1.5);
    }
    if !response.hovered() {
        return;
    }
    // Ctrl + wheel and pinches arrive as a zoom factor, never as a scroll.
    let (pinch, scroll) = ui.input(|i| (i.zoom_delta(), i.smooth_scroll_delta.y));
    let mut factor = pinch;
    if wheel == Wheel::Zooms && scroll != 0.0 {
        factor *= 1.0 + scroll * 0.002;
        ui.ctx().input_mut(|i| i.smooth_scroll_delta = Vec2::ZERO);
    }
    if factor != 1.0 {
        camera.zoom = (camera.zoom * factor).clamp(0.2, 8.0);
    }
}
