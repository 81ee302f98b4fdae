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
//! - `facing`: 90 plus half the body's heading about the up axis from the rig's rest facing
//!   (all rotations zero), so a take facing its capture space's left reads above 90 and one
//!   facing right below. On bandai1, walk-left and walk-right are straight walks towards the
//!   capture space's left and right: only this curve tells them apart well.
//!
//! Facing comes from the hips: left = the horizontal part of right hip -> left hip; forward =
//! left x up.

use super::bones::{BoneAngleCurves, angle_between_deg};
use crate::motion::kinematics::pose_frame;
use crate::motion::{CanonicalJoint, JointMapping, Motion, UpAxis};
use glam::DVec3;

/// The names of the heading curves, in order.
pub const HEADING_NAMES: [&str; 4] = ["travel_forward", "travel_left", "turn", "facing"];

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
    // The rest pose's facing: every channel zero.
    let mut rest = Vec::new();
    let mut scratch = Vec::new();
    let zeros = vec![0.0; motion.skeleton.values_per_frame];
    pose_frame(&motion.skeleton, &zeros, &mut rest, &mut scratch);
    let rest_left = flat(
        mapping.position(CanonicalJoint::LHip, &rest)
            - mapping.position(CanonicalJoint::RHip, &rest),
    )
    .normalize_or(DVec3::X);
    let rest_heading = heading(rest_left);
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
        let facing = wrap(heading(left[f]) - rest_heading);
        out[3].push((90.0 + 0.5 * facing).clamp(0.0, 180.0));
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
