//! A motion's frames written back as BVH: trimmed to a frame range, the same rig (joints,
//! offsets, names), the source's frame time. A joint whose local rotation is its channels alone
//! (every BVH joint) is written as it was read, so the file re-reads to the same values (the
//! writer's floats round-trip). A joint with fixed rotations around its channels (an Acclaim
//! bone's ASF axis C: C · R · C⁻¹) has no such BVH form: its whole local rotation is written
//! instead, as Zrotation Yrotation Xrotation angles of each frame, which re-read to the same
//! rotation up to rounding (the positions and curves agree to about 1e-12).

use super::Motion;
use super::kinematics::local_transform;
use super::skeleton::{Channel, Joint, Skeleton};
use glam::{DQuat, EulerRot};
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
}

/// Where a written value comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Value {
    /// A value of the source frame, as it is.
    Copy(usize),
    /// A value that fills a channel BVH needs (3 or 6 per joint): a rest offset or a zero angle.
    Const(f64),
    /// The three ZYX angles of the whole local rotation of source joint `joint`.
    Euler(usize),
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
    let (skeleton, order) = bvh_rig(&motion.skeleton);
    let mut values = Vec::with_capacity(frames.len().saturating_mul(skeleton.values_per_frame));
    for frame in frames {
        let source = motion.frame(frame);
        let value = |i: usize| source.get(i).copied().unwrap_or(0.0);
        for v in &order {
            match *v {
                Value::Copy(i) => values.push(value(i)),
                Value::Const(v) => values.push(v),
                Value::Euler(joint) => {
                    let (rotation, _) = local_transform(&motion.skeleton, joint, source);
                    let (z, y, x) = rotation.to_euler(EulerRot::ZYX);
                    values.extend([z.to_degrees(), y.to_degrees(), x.to_degrees()]);
                }
            }
        }
    }
    Ok(super::bvh::write(
        &skeleton,
        motion.frame_time_secs,
        &values,
    ))
}

/// Whether a rig is written exactly: every joint's local rotation is its channels alone (else
/// some are re-expressed as ZYX angles, exact to rounding).
pub fn exact_for(skeleton: &Skeleton) -> bool {
    skeleton.joints.iter().all(|j| !has_fixed_rotation(j))
}

/// Whether a joint's local rotation has fixed parts around its channels.
fn has_fixed_rotation(joint: &Joint) -> bool {
    // An end site's rotation moves nothing.
    if joint.end_site {
        false
    } else if joint.rotation_order.is_empty() {
        !is_identity(joint.pre * joint.post)
    } else {
        !is_identity(joint.pre) || !is_identity(joint.post)
    }
}

fn is_identity(q: DQuat) -> bool {
    q.abs_diff_eq(DQuat::IDENTITY, 1e-15) || q.abs_diff_eq(-DQuat::IDENTITY, 1e-15)
}

/// The rig as BVH holds it (joints depth first, each joint's channels its positions then its
/// rotations in product order, no fixed rotations), with where each written value comes from.
fn bvh_rig(skeleton: &Skeleton) -> (Skeleton, Vec<Value>) {
    let children = skeleton.children();
    let mut stack: Vec<usize> = (0..skeleton.joints.len())
        .rev()
        .filter(|&j| skeleton.joints.get(j).is_some_and(|j| j.parent.is_none()))
        .collect();
    let mut new_index = vec![0usize; skeleton.joints.len()];
    let mut joints: Vec<Joint> = Vec::with_capacity(skeleton.joints.len());
    let mut order = Vec::with_capacity(skeleton.values_per_frame);
    let mut values_per_frame = 0;
    while let Some(index) = stack.pop() {
        let Some(joint) = skeleton.joints.get(index) else {
            continue;
        };
        let (channels, values) = joint_channels(joint, index);
        order.extend(values);
        if let Some(slot) = new_index.get_mut(index) {
            *slot = joints.len();
        }
        joints.push(Joint {
            name: joint.name.clone(),
            parent: joint.parent.and_then(|p| new_index.get(p).copied()),
            offset: joint.offset,
            rotation_order: (0..channels.len())
                .filter(|&c| channels.get(c).is_some_and(|ch| ch.is_rotation()))
                .collect(),
            first_value: values_per_frame,
            pre: DQuat::IDENTITY,
            post: DQuat::IDENTITY,
            end_site: joint.end_site,
            channels,
        });
        values_per_frame += joints.last().map_or(0, |j| j.channels.len());
        if let Some(kids) = children.get(index) {
            stack.extend(kids.iter().rev().copied());
        }
    }
    (
        Skeleton {
            joints,
            values_per_frame,
        },
        order,
    )
}

/// A joint's channels as BVH has them (none for an end site, else 3 rotations after 0 or 3
/// positions) and where each value comes from. Rotations are the joint's own in product order,
/// the missing axes added at zero (exact: a zero rotation is the identity), unless the joint
/// has fixed rotations or more than three (then its whole local rotation as ZYX angles);
/// missing positions are the offset's.
fn joint_channels(joint: &Joint, index: usize) -> (Vec<Channel>, Vec<Value>) {
    use Channel as C;
    if joint.end_site {
        return (Vec::new(), Vec::new());
    }
    let mut channels = Vec::with_capacity(6);
    let mut values = Vec::with_capacity(6);
    let position = |c: Channel| joint.channels.iter().position(|&ch| ch == c);
    if [C::Xposition, C::Yposition, C::Zposition]
        .into_iter()
        .any(|c| position(c).is_some())
    {
        let rest = [joint.offset.x, joint.offset.y, joint.offset.z];
        for (c, rest) in [C::Xposition, C::Yposition, C::Zposition]
            .into_iter()
            .zip(rest)
        {
            channels.push(c);
            values.push(
                position(c).map_or(Value::Const(rest), |i| Value::Copy(joint.first_value + i)),
            );
        }
    }
    let rotations: Vec<Channel> = joint
        .rotation_order
        .iter()
        .filter_map(|&c| joint.channels.get(c).copied())
        .collect();
    let distinct = rotations.len() <= 3
        && rotations
            .iter()
            .enumerate()
            .all(|(i, c)| !rotations[..i].contains(c));
    if has_fixed_rotation(joint) || !distinct {
        channels.extend([C::Zrotation, C::Yrotation, C::Xrotation]);
        values.push(Value::Euler(index));
        return (channels, values);
    }
    channels.extend(&rotations);
    values.extend(
        joint
            .rotation_order
            .iter()
            .map(|&c| Value::Copy(joint.first_value + c)),
    );
    for c in [C::Zrotation, C::Yrotation, C::Xrotation] {
        if !rotations.contains(&c) {
            channels.push(c);
            values.push(Value::Const(0.0));
        }
    }
    (channels, values)
}
