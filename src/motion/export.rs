//! A motion's frames written back as BVH: trimmed to a frame range, the same rig, the source's
//! frame time. A BVH rig is written as it was read, so the file re-reads to the same values
//! (the writer's floats round-trip). An Acclaim rig goes through when no bone has a fixed axis
//! rotation (its ASF `axis` is zero): its rotations are then written in their product order,
//! which is BVH's channel order. A bone with an axis rotation cannot be: BVH has no fixed
//! rotation around a joint's channels, and re-expressing the angles would not be exact.

use super::skeleton::{Joint, Skeleton};
use super::{Motion, MotionFormat};
use glam::DQuat;
use std::ops::Range;

/// Why frames cannot be written as BVH.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BvhExportError {
    #[error("frames {start}..{end} are not a range within the motion's {frames} frames")]
    Frames {
        start: usize,
        end: usize,
        frames: usize,
    },
    #[error(
        "bone {joint} has a fixed axis rotation (its ASF `axis`), which BVH cannot hold: this \
         {format} rig does not convert to BVH exactly"
    )]
    Axis { joint: String, format: &'static str },
}

/// Frames `frames` (end exclusive) of `motion` as BVH text.
pub fn trimmed_bvh(motion: &Motion, frames: Range<usize>) -> Result<String, BvhExportError> {
    let count = motion.frame_count();
    if frames.start >= frames.end || frames.end > count {
        return Err(BvhExportError::Frames {
            start: frames.start,
            end: frames.end,
            frames: count,
        });
    }
    let (skeleton, order) = bvh_rig(&motion.skeleton, motion.format)?;
    let mut values = Vec::with_capacity(frames.len().saturating_mul(order.len()));
    for frame in frames {
        let source = motion.frame(frame);
        values.extend(order.iter().map(|&i| source.get(i).copied().unwrap_or(0.0)));
    }
    Ok(super::bvh::write(
        &skeleton,
        motion.frame_time_secs,
        &values,
    ))
}

fn is_identity(q: DQuat) -> bool {
    q.abs_diff_eq(DQuat::IDENTITY, 1e-15) || q.abs_diff_eq(-DQuat::IDENTITY, 1e-15)
}

/// The rig as BVH holds it (joints depth first, each joint's channels its positions then its
/// rotations in product order, no fixed rotations), with the index in a source frame of each
/// value it writes.
fn bvh_rig(
    skeleton: &Skeleton,
    format: MotionFormat,
) -> Result<(Skeleton, Vec<usize>), BvhExportError> {
    let children = skeleton.children();
    let mut stack: Vec<usize> = (0..skeleton.joints.len())
        .rev()
        .filter(|&j| skeleton.joints.get(j).is_some_and(|j| j.parent.is_none()))
        .collect();
    let mut new_index = vec![0usize; skeleton.joints.len()];
    let mut joints: Vec<Joint> = Vec::with_capacity(skeleton.joints.len());
    let mut order = Vec::with_capacity(skeleton.values_per_frame);
    while let Some(index) = stack.pop() {
        let Some(joint) = skeleton.joints.get(index) else {
            continue;
        };
        let rotates = !joint.rotation_order.is_empty();
        let fixed = if rotates {
            !is_identity(joint.pre) || !is_identity(joint.post)
        } else {
            !is_identity(joint.pre * joint.post)
        };
        if fixed {
            return Err(BvhExportError::Axis {
                joint: joint.name.clone(),
                format: format.name(),
            });
        }
        let positions = (0..joint.channels.len()).filter(|&c| {
            joint.channels.get(c).is_some_and(|ch| !ch.is_rotation())
                && !joint.rotation_order.contains(&c)
        });
        let written: Vec<usize> = positions
            .chain(joint.rotation_order.iter().copied())
            .collect();
        let first_value = order.len();
        let channels = written
            .iter()
            .filter_map(|&c| joint.channels.get(c).copied())
            .collect::<Vec<_>>();
        let rotations = channels.iter().filter(|c| c.is_rotation()).count();
        order.extend(written.iter().map(|&c| joint.first_value + c));
        if let Some(slot) = new_index.get_mut(index) {
            *slot = joints.len();
        }
        joints.push(Joint {
            name: joint.name.clone(),
            parent: joint.parent.and_then(|p| new_index.get(p).copied()),
            offset: joint.offset,
            rotation_order: (channels.len() - rotations..channels.len()).collect(),
            channels,
            first_value,
            pre: DQuat::IDENTITY,
            post: DQuat::IDENTITY,
            end_site: joint.end_site,
        });
        if let Some(kids) = children.get(index) {
            stack.extend(kids.iter().rev().copied());
        }
    }
    let values_per_frame = order.len();
    Ok((
        Skeleton {
            joints,
            values_per_frame,
        },
        order,
    ))
}
