//! Forward kinematics: the world position of every joint in every frame (SPEC §1).
//!
//! world = parent_world * T(translation) * R, with R = pre * (rotation channels in order) * post
//! and the translation a joint's position channels where it has them (they replace the OFFSET),
//! else its OFFSET.

use super::skeleton::{Channel, Skeleton};
use glam::{DQuat, DVec3};

/// World positions of all joints, frame after frame.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPositions {
    joints: usize,
    positions: Vec<DVec3>,
}

impl JointPositions {
    pub fn frame_count(&self) -> usize {
        self.positions.len().checked_div(self.joints).unwrap_or(0)
    }

    pub fn joint_count(&self) -> usize {
        self.joints
    }

    /// The positions of every joint in one frame (empty past the end).
    pub fn frame(&self, frame: usize) -> &[DVec3] {
        let start = frame.saturating_mul(self.joints);
        self.positions
            .get(start..start.saturating_add(self.joints))
            .unwrap_or(&[])
    }

    /// The position of one joint in one frame.
    pub fn get(&self, frame: usize, joint: usize) -> Option<DVec3> {
        self.frame(frame).get(joint).copied()
    }
}

/// The local rotation and translation of every joint for one frame's values.
pub(super) fn local_transform(skeleton: &Skeleton, joint: usize, frame: &[f64]) -> (DQuat, DVec3) {
    let Some(j) = skeleton.joints.get(joint) else {
        return (DQuat::IDENTITY, DVec3::ZERO);
    };
    let values = frame
        .get(j.first_value..j.first_value + j.channels.len())
        .unwrap_or(&[]);
    let mut translation = j.offset;
    for (channel, &value) in j.channels.iter().zip(values) {
        match channel {
            Channel::Xposition => translation.x = value,
            Channel::Yposition => translation.y = value,
            Channel::Zposition => translation.z = value,
            _ => {}
        }
    }
    let mut rotation = j.pre;
    for &index in &j.rotation_order {
        if let (Some(channel), Some(&value)) = (j.channels.get(index), values.get(index)) {
            rotation *= channel.rotation(value.to_radians());
        }
    }
    (rotation * j.post, translation)
}

/// Poses one frame: writes the world position of each joint into `positions` and uses
/// `rotations` as scratch space (both resized to the joint count).
pub fn pose_frame(
    skeleton: &Skeleton,
    frame: &[f64],
    positions: &mut Vec<DVec3>,
    rotations: &mut Vec<DQuat>,
) {
    let n = skeleton.joints.len();
    positions.clear();
    positions.resize(n, DVec3::ZERO);
    rotations.clear();
    rotations.resize(n, DQuat::IDENTITY);
    for index in 0..n {
        let (local_rotation, translation) = local_transform(skeleton, index, frame);
        let parent = skeleton.joints.get(index).and_then(|j| j.parent);
        let (parent_rotation, parent_position) = match parent {
            Some(p) => (
                rotations.get(p).copied().unwrap_or(DQuat::IDENTITY),
                positions.get(p).copied().unwrap_or(DVec3::ZERO),
            ),
            None => (DQuat::IDENTITY, DVec3::ZERO),
        };
        if let (Some(position), Some(rotation)) =
            (positions.get_mut(index), rotations.get_mut(index))
        {
            *position = parent_position + parent_rotation * translation;
            // Renormalise so that long chains over many frames do not drift.
            *rotation = (parent_rotation * local_rotation).normalize();
        }
    }
}

/// Forward kinematics over every frame.
pub fn forward_kinematics(skeleton: &Skeleton, values: &[f64]) -> JointPositions {
    let joints = skeleton.joints.len();
    let per_frame = skeleton.values_per_frame.max(1);
    let frames = values.len() / per_frame;
    let mut all = Vec::with_capacity(frames * joints);
    let mut positions = Vec::new();
    let mut rotations = Vec::new();
    for frame in values.chunks_exact(per_frame) {
        pose_frame(skeleton, frame, &mut positions, &mut rotations);
        all.extend_from_slice(&positions);
    }
    JointPositions {
        joints,
        positions: all,
    }
}
