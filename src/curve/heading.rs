//! Curves that see heading, beyond the paper. The ten bone angles are measured against the
//! trunk, so a walk to the left and a walk to the right, or a left and a right turn, give the
//! same curves. Four extra curves, in degrees like the bone angles:
//!
//! - `travel_forward`: the angle between the root's horizontal velocity and the body's facing
//!   direction (0 forward, 180 backward);
//! - `travel_left`: the angle between that velocity and the body's left (0 to the left, 180 to
//!   the right); both are 90 while the root barely moves (under half a trunk length per second);
//! - `turn`: 90 plus half the turn rate about the up axis in degrees per second, clamped to
//!   [0, 180] (above 90 turning left, below turning right);
//! - `heading_change`: 90 plus half the body's heading about the up axis relative to its heading
//!   at the motion's first frame, wrapped to [-180, 180] degrees (so [0, 180] in the curve;
//!   above 90 the body has turned left since the start, below right).
//!
//! All four are invariant to a rotation of the whole take about the up axis and to any
//! translation of it: each compares two directions that rotate together (velocity against the
//! body's facing, facing against facing one frame or the motion's start apart). The capture
//! space's own directions (a walk towards the stage's left against one towards its right) are
//! deliberately not seen: libraries mix sessions and stages. On bandai1, walk-left and
//! walk-right are straight walks towards the capture space's left and right, so under these
//! curves they are one action, as they are to the ten bone angles.
//!
//! Facing comes from the hips: left = the horizontal part of right hip -> left hip; forward =
//! left x up.

use super::bones::{BoneAngleCurves, angle_between_deg};
use crate::motion::{CanonicalJoint, JointMapping, Motion, UpAxis};
use glam::DVec3;

/// The names of the heading curves, in order.
pub const HEADING_NAMES: [&str; 4] = ["travel_forward", "travel_left", "turn", "heading_change"];

/// The heading curves of a motion (mapped onto the 14-joint model, `up` its up axis), one value
/// per frame.
pub fn heading_curves(motion: &Motion, mapping: &JointMapping, up: UpAxis) -> [Vec<f64>; 4] {
    let positions = motion.joint_positions();
    let frames = positions.frame_count();
    let up = up.vector().normalize_or(DVec3::Y);
    let flat = |v: DVec3| v - up * v.dot(up);
    let mut root = Vec::with_capacity(frames);
    let mut left = Vec::with_capacity(frames);
    let mut trunk = 0.0;
    for f in 0..frames {
        let p = positions.frame(f);
        let r = mapping.position(CanonicalJoint::Root, p);
        let chest = mapping.position(CanonicalJoint::Chest, p);
        trunk += (chest - r).length();
        let hips =
            mapping.position(CanonicalJoint::LHip, p) - mapping.position(CanonicalJoint::RHip, p);
        left.push(flat(hips).normalize_or(DVec3::X));
        root.push(r);
    }
    let trunk = trunk / frames.max(1) as f64;
    let dt = motion.frame_time_secs.max(1e-6);
    let mut out: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(frames));
    // A fixed horizontal basis to measure the heading angle in.
    let e1 = flat(if up.x.abs() < 0.9 { DVec3::X } else { DVec3::Z }).normalize_or(DVec3::X);
    let e2 = up.cross(e1);
    let heading = |l: DVec3| {
        let forward = l.cross(up);
        forward.dot(e2).atan2(forward.dot(e1)).to_degrees()
    };
    let wrap = |mut a: f64| {
        while a > 180.0 {
            a -= 360.0;
        }
        while a < -180.0 {
            a += 360.0;
        }
        a
    };
    // The heading every frame is measured from.
    let start_heading = left.first().map_or(0.0, |l| heading(*l));
    // Heading grows counter-clockwise about up, from forward towards left (left = up x
    // forward), whatever the rig's axes.
    for f in 0..frames {
        let (a, b) = (f.saturating_sub(1), (f + 1).min(frames.saturating_sub(1)));
        let span = (b - a).max(1) as f64 * dt;
        let velocity = flat(root[b] - root[a]) / span;
        let forward = left[f].cross(up);
        let moving = velocity.length() > 0.5 * trunk;
        out[0].push(if moving {
            angle_between_deg(velocity, forward)
        } else {
            90.0
        });
        out[1].push(if moving {
            angle_between_deg(velocity, left[f])
        } else {
            90.0
        });
        let turn = wrap(heading(left[b]) - heading(left[a]));
        out[2].push((90.0 + 0.5 * turn / span).clamp(0.0, 180.0));
        let change = wrap(heading(left[f]) - start_heading);
        out[3].push((90.0 + 0.5 * change).clamp(0.0, 180.0));
    }
    out
}

/// `curves` (the motion's bone angles, one value per frame) with the heading curves after them.
pub fn with_heading(
    curves: &BoneAngleCurves,
    motion: &Motion,
    mapping: &JointMapping,
    up: UpAxis,
) -> BoneAngleCurves {
    let mut names = curves.names().to_vec();
    let mut all: Vec<Vec<f64>> = (0..curves.curve_count())
        .map(|k| curves.curve(k).to_vec())
        .collect();
    for (name, curve) in HEADING_NAMES
        .iter()
        .zip(heading_curves(motion, mapping, up))
    {
        names.push((*name).to_string());
        all.push(curve);
    }
    BoneAngleCurves::from_curves(names, &all).unwrap_or_else(|| curves.clone())
}
