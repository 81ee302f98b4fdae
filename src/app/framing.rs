//! How the skeleton view frames a clip: the body's own size over the clip (its height above the
//! ground and its reach from the root), not the ground path it travels, so a walk fills the view
//! as a punch does; the camera follows the root of a travelling motion. Computed once per clip
//! from a sample of its frames and kept in egui's memory.

use crate::library::Clip;
use crate::motion::kinematics::pose_frame;
use crate::motion::{CanonicalJoint, JointSource, Skeleton};
use glam::{DQuat, DVec3};
use std::sync::Arc;

/// The most frames posed to frame a clip (evenly spaced over it).
const SAMPLED_FRAMES: usize = 240;

/// The world's axes as the view uses them: up (the loader's up axis), right and forward on the
/// ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Basis {
    pub up: DVec3,
    pub right: DVec3,
    pub forward: DVec3,
}

impl Basis {
    fn of(clip: &Clip) -> Self {
        let up = clip.up_axis.vector().normalize_or(DVec3::Y);
        let helper = if up.z.abs() < 0.9 { DVec3::Z } else { DVec3::X };
        let forward = (helper - up * helper.dot(up)).normalize_or(DVec3::Z);
        Self {
            up,
            right: up.cross(forward),
            forward,
        }
    }

    /// `p` moved along the up axis to height `h`.
    pub fn at_height(&self, p: DVec3, h: f64) -> DVec3 {
        p + self.up * (h - p.dot(self.up))
    }
}

/// What the view needs to frame one clip.
#[derive(Debug, Clone, PartialEq)]
pub struct Framing {
    pub basis: Basis,
    /// Joints of the body: all but the rig's nodes above the hips (a reference node left at the
    /// origin while the hips travel would otherwise frame the whole path).
    pub on_body: Vec<bool>,
    /// The lowest height of a body joint over the clip (the ground the grid is drawn on).
    pub ground: f64,
    /// The highest body joint above `ground` over the clip.
    pub height: f64,
    /// The farthest a body joint gets from the root along the ground, over the clip.
    pub reach: f64,
    /// The middle of the root's path on the ground (where a camera that does not follow looks).
    pub path_centre: DVec3,
    /// Whether the root strays more than a quarter of the body's height from the middle of its
    /// path (the camera then follows it unless told otherwise).
    pub travelling: bool,
}

/// A clip posed at one frame: every joint of the rig, and the 14 of the model.
pub struct Posed {
    pub joints: Vec<DVec3>,
    pub canonical: Vec<DVec3>,
}

impl Posed {
    pub fn root(&self) -> DVec3 {
        self.canonical.first().copied().unwrap_or(DVec3::ZERO)
    }
}

/// Poses `clip` at `frame` (clamped to its last frame).
pub fn pose(clip: &Clip, frame: usize) -> Posed {
    let mut joints = Vec::new();
    let mut rotations: Vec<DQuat> = Vec::new();
    let last = clip.motion.frame_count().saturating_sub(1);
    pose_frame(
        &clip.motion.skeleton,
        clip.motion.frame(frame.min(last)),
        &mut joints,
        &mut rotations,
    );
    // `CanonicalJoint::ALL` begins with the root.
    let canonical = CanonicalJoint::ALL
        .iter()
        .map(|&c| clip.mapping.position(c, &joints))
        .collect();
    Posed { joints, canonical }
}

/// The joints below (and including) the model's root: the root's own joint, or where its two
/// joints meet.
fn body_joints(skeleton: &Skeleton, root: JointSource) -> Vec<bool> {
    let top = match root {
        JointSource::Joint(j) => j,
        JointSource::Midpoint(a, b) => {
            let mut meet = a;
            while meet != b && !skeleton.is_ancestor(meet, b) {
                match skeleton.joints.get(meet).and_then(|j| j.parent) {
                    Some(parent) => meet = parent,
                    None => break,
                }
            }
            meet
        }
    };
    (0..skeleton.joints.len())
        .map(|j| !skeleton.is_ancestor(j, top))
        .collect()
}

impl Framing {
    /// Frames `clip` from up to [`SAMPLED_FRAMES`] of its frames.
    pub fn of(clip: &Clip) -> Self {
        let basis = Basis::of(clip);
        let on_body = body_joints(
            &clip.motion.skeleton,
            clip.mapping.source(CanonicalJoint::Root),
        );
        let frames = clip.motion.frame_count().max(1);
        let stride = frames.div_ceil(SAMPLED_FRAMES).max(1);
        let (mut low, mut high, mut reach) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        let mut roots = Vec::new();
        for frame in (0..frames).step_by(stride) {
            let posed = pose(clip, frame);
            let root = posed.root();
            let root_ground = basis.at_height(root, 0.0);
            for (p, _) in posed.joints.iter().zip(&on_body).filter(|(_, b)| **b) {
                let h = p.dot(basis.up);
                low = low.min(h);
                high = high.max(h);
                reach = reach.max((basis.at_height(*p, 0.0) - root_ground).length());
            }
            roots.push(root_ground);
        }
        if !low.is_finite() {
            (low, high) = (0.0, 1.0);
        }
        let height = (high - low).max(1e-6);
        let path_centre = roots.iter().copied().sum::<DVec3>() / roots.len().max(1) as f64;
        let travel = roots
            .iter()
            .map(|r| (*r - path_centre).length())
            .fold(0.0, f64::max);
        Self {
            basis,
            on_body,
            ground: low,
            height,
            reach: reach.max(height * 0.05),
            path_centre,
            travelling: travel > height * 0.25,
        }
    }

    /// The point the view centres on when the root is at `root`: above the root (or above the
    /// path's middle when not following), at the body's middle height.
    pub fn centre(&self, root: DVec3, follow: bool, height: f64) -> DVec3 {
        let on_ground = if follow { root } else { self.path_centre };
        self.basis.at_height(on_ground, self.ground + height * 0.5)
    }
}

/// The framing of `clip`, computed on first use and kept in egui's memory.
pub fn framing(ctx: &egui::Context, clip: &Clip) -> Arc<Framing> {
    let id = egui::Id::unique((
        "mocurve framing",
        std::ptr::from_ref(clip) as usize,
        clip.motion.frame_count(),
        &clip.motion.source,
    ));
    if let Some(known) = ctx.data(|d| d.get_temp::<Arc<Framing>>(id)) {
        return known;
    }
    let framing = Arc::new(Framing::of(clip));
    ctx.data_mut(|d| d.insert_temp(id, Arc::clone(&framing)));
    framing
}
