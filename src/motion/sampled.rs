//! Motions whose joints were sampled in world space frame by frame (FBX and glTF, whose rigs
//! carry scale, pivots and axis conversions that BVH has no channel for), turned into the same
//! [`Motion`] the BVH reader produces.
//!
//! Every joint gets six channels: a position (its world position expressed in its parent's
//! world rotation) and a rotation (its world rotation relative to its parent's, as ZYX Euler
//! angles). Forward kinematics (SPEC §1) then gives back each joint's world position exactly,
//! up to rounding, whatever scale or shear the file's transforms had, and the motion writes as
//! plain BVH.

use super::error::LoadErrorKind;
use super::skeleton::{Channel, Joint, Skeleton};
use super::{Motion, MotionFormat};
use glam::{DQuat, DVec3, EulerRot};
use std::path::PathBuf;

/// At most this many channel values (frames x joints x 6) are built from one animation: 1 GiB.
pub const MAX_VALUES: u64 = 1 << 27;

/// At most this many joints in a sampled rig.
pub const MAX_JOINTS: usize = 4096;

/// A joint tree, parents before children.
#[derive(Debug, Clone, PartialEq)]
pub struct JointTree {
    pub names: Vec<String>,
    pub parents: Vec<Option<usize>>,
}

/// One joint's world pose in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldPose {
    pub position: DVec3,
    /// A pure rotation (scale removed).
    pub rotation: DQuat,
}

/// A file's clip names made unique: an empty name becomes `fallback(index)`, a repeated one
/// gets its number (`Run (2)`).
pub fn unique_names(names: &[&str], fallback: impl Fn(usize) -> String) -> Vec<String> {
    let mut unique: Vec<String> = Vec::with_capacity(names.len());
    for (index, name) in names.iter().enumerate() {
        let base = if name.trim().is_empty() {
            fallback(index)
        } else {
            (*name).to_string()
        };
        let mut name = base.clone();
        let mut copy = 2;
        while unique.contains(&name) {
            name = format!("{base} ({copy})");
            copy += 1;
        }
        unique.push(name);
    }
    unique
}

/// The source of a file's clip: the file itself when it holds one animation, else `FILE#NAME`
/// (path separators in the name replaced, so the clip's folder stays the file's).
pub fn clip_source(path: &std::path::Path, name: &str, several: bool) -> PathBuf {
    if several {
        let name: String = name
            .chars()
            .map(|c| if matches!(c, '/' | '\\') { '_' } else { c })
            .collect();
        PathBuf::from(format!("{}#{name}", path.display()))
    } else {
        path.to_path_buf()
    }
}

/// The most channel values an input of `input_bytes` may become: 8 a byte (a baked key costs a
/// file 4 to 12 bytes a curve, and a joint has at most 6 values a frame; files of few keys
/// interpolated over a long time have the floor), at least 1 Mi, at most [`MAX_VALUES`]. A
/// corrupted time range then cannot make a small file a large allocation or a long loop.
pub fn value_budget(input_bytes: usize) -> u64 {
    (input_bytes as u64)
        .saturating_mul(8)
        .clamp(1 << 20, MAX_VALUES)
}

/// Checks that `frames` frames of `joints` joints stay within the budget of an input of
/// `input_bytes` ([`value_budget`]) and within [`MAX_JOINTS`].
pub fn check_size(frames: u64, joints: usize, input_bytes: usize) -> Result<(), LoadErrorKind> {
    let values = frames.saturating_mul(joints as u64).saturating_mul(6);
    let limit = value_budget(input_bytes);
    if values > limit || joints > MAX_JOINTS {
        return Err(LoadErrorKind::TooLong {
            frames,
            joints,
            limit,
        });
    }
    Ok(())
}

/// The frame count of `duration_secs` sampled at `fps` from its start, both ends included.
pub fn frame_count(duration_secs: f64, fps: f64) -> u64 {
    let frames = (duration_secs.max(0.0) * fps).round() + 1.0;
    if frames.is_finite() && frames >= 1.0 {
        frames.min(u64::MAX as f64) as u64
    } else {
        1
    }
}

/// The local rotation and translation of a joint against its parent's world pose.
fn local(pose: WorldPose, parent: Option<WorldPose>) -> (DQuat, DVec3) {
    match parent {
        Some(p) => {
            let inverse = p.rotation.inverse();
            (
                (inverse * pose.rotation).normalize(),
                inverse * (pose.position - p.position),
            )
        }
        None => (pose.rotation.normalize(), pose.position),
    }
}

/// The skeleton of a sampled tree: six channels a joint, ZYX rotations; offsets from frame 0.
fn skeleton(tree: &JointTree, first: &[WorldPose]) -> Skeleton {
    let joints = tree
        .names
        .iter()
        .zip(&tree.parents)
        .enumerate()
        .map(|(index, (name, &parent))| {
            let offset = match (first.get(index), parent.and_then(|p| first.get(p))) {
                (Some(&pose), parent_pose) => local(pose, parent_pose.copied()).1,
                _ => DVec3::ZERO,
            };
            Joint {
                name: name.clone(),
                parent,
                offset,
                channels: vec![
                    Channel::Xposition,
                    Channel::Yposition,
                    Channel::Zposition,
                    Channel::Zrotation,
                    Channel::Yrotation,
                    Channel::Xrotation,
                ],
                rotation_order: vec![3, 4, 5],
                first_value: index * 6,
                pre: DQuat::IDENTITY,
                post: DQuat::IDENTITY,
                end_site: false,
            }
        })
        .collect();
    Skeleton {
        joints,
        values_per_frame: tree.names.len() * 6,
    }
}

/// A motion built frame by frame from world poses (each frame's channels appended as it comes,
/// so only one frame of poses is held).
pub struct MotionBuilder<'a> {
    tree: &'a JointTree,
    first: Vec<WorldPose>,
    values: Vec<f64>,
}

impl<'a> MotionBuilder<'a> {
    /// A builder for `frames` frames of `tree`'s joints.
    pub fn new(tree: &'a JointTree, frames: usize) -> Self {
        Self {
            tree,
            first: Vec::new(),
            values: Vec::with_capacity(frames.saturating_mul(tree.names.len() * 6)),
        }
    }

    /// Appends one frame: the world pose of every joint, in the tree's order.
    pub fn push_frame(&mut self, frame: &[WorldPose]) {
        if self.first.is_empty() {
            self.first = frame.to_vec();
        }
        for (index, &pose) in frame.iter().enumerate() {
            let parent = self.tree.parents.get(index).copied().flatten();
            let (rotation, translation) = local(pose, parent.and_then(|p| frame.get(p)).copied());
            let (z, y, x) = rotation.to_euler(EulerRot::ZYX);
            self.values.extend_from_slice(&[
                translation.x,
                translation.y,
                translation.z,
                z.to_degrees(),
                y.to_degrees(),
                x.to_degrees(),
            ]);
        }
    }

    /// The motion of the frames pushed.
    pub fn finish(
        self,
        source: PathBuf,
        format: MotionFormat,
        frame_time_secs: f64,
    ) -> Result<Motion, LoadErrorKind> {
        if self.tree.names.is_empty() || self.first.len() < self.tree.names.len() {
            return Err(LoadErrorKind::NoAnimation {
                detail: "no joints".into(),
            });
        }
        if let Some(bad) = self.values.iter().find(|v| !v.is_finite()) {
            return Err(LoadErrorKind::NonFinite {
                token: bad.to_string(),
            });
        }
        Ok(Motion::new(
            source,
            format,
            skeleton(self.tree, &self.first),
            frame_time_secs,
            self.values,
        ))
    }
}

/// The chosen nodes of a hierarchy as a joint tree, in `order` (parents first): each joint's
/// parent is its nearest chosen ancestor. Also the node of each joint. One pass.
pub fn chosen_tree(
    order: &[usize],
    parents: &[Option<usize>],
    chosen: &[bool],
    name: impl Fn(usize) -> String,
) -> (JointTree, Vec<usize>) {
    let n = parents.len();
    // The joint a node's subtree hangs from: itself when chosen, else its parent's.
    let mut hangs_from: Vec<Option<usize>> = vec![None; n];
    let mut tree = JointTree {
        names: Vec::new(),
        parents: Vec::new(),
    };
    let mut joints = Vec::new();
    for &node in order {
        let above = parents
            .get(node)
            .copied()
            .flatten()
            .and_then(|p| hangs_from.get(p).copied().flatten());
        let own = if chosen.get(node) == Some(&true) {
            tree.names.push(name(node));
            tree.parents.push(above);
            joints.push(node);
            Some(joints.len() - 1)
        } else {
            above
        };
        if let Some(slot) = hangs_from.get_mut(node) {
            *slot = own;
        }
    }
    (tree, joints)
}

/// Orders a tree parents first: `parents` indexes into the same list; returns the new order
/// (old indices) and the parents in it, or None when the parents form a cycle.
pub fn parents_first(parents: &[Option<usize>]) -> Option<(Vec<usize>, Vec<Option<usize>>)> {
    let n = parents.len();
    let mut children = vec![Vec::new(); n];
    let mut roots = Vec::new();
    for (index, &parent) in parents.iter().enumerate() {
        match parent.filter(|&p| p < n && p != index) {
            Some(p) => children.get_mut(p)?.push(index),
            None => roots.push(index),
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut stack: Vec<usize> = roots.into_iter().rev().collect();
    while let Some(index) = stack.pop() {
        order.push(index);
        if order.len() > n {
            return None;
        }
        stack.extend(children.get(index)?.iter().rev());
    }
    if order.len() != n {
        return None;
    }
    let mut position = vec![0; n];
    for (new, &old) in order.iter().enumerate() {
        *position.get_mut(old)? = new;
    }
    let new_parents = order
        .iter()
        .map(|&old| {
            parents
                .get(old)
                .copied()
                .flatten()
                .filter(|&p| p < n && p != old)
                .and_then(|p| position.get(p).copied())
        })
        .collect();
    Some((order, new_parents))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::forward_kinematics;

    #[test]
    fn poses_come_back_through_forward_kinematics() {
        let tree = JointTree {
            names: vec!["a".into(), "b".into(), "c".into()],
            parents: vec![None, Some(0), Some(1)],
        };
        let mut poses = Vec::new();
        for frame in 0..5 {
            let t = f64::from(frame) * 0.3;
            let r0 = DQuat::from_euler(EulerRot::XYZ, t, 0.2 - t, 1.1 * t);
            let r1 = r0 * DQuat::from_rotation_y(1.5 + t);
            let r2 = r1 * DQuat::from_rotation_x(-0.4 * t);
            let p0 = DVec3::new(t, 1.0, -2.0 * t);
            // A scaled parent: the child's offset is three times what it would be.
            let p1 = p0 + r0 * DVec3::new(0.0, 3.0, 0.0);
            let p2 = p1 + r1 * DVec3::new(0.0, 0.0, 6.0);
            for (position, rotation) in [(p0, r0), (p1, r1), (p2, r2)] {
                poses.push(WorldPose { position, rotation });
            }
        }
        let mut builder = MotionBuilder::new(&tree, 5);
        for frame in poses.chunks_exact(3) {
            builder.push_frame(frame);
        }
        let motion = builder
            .finish("x".into(), MotionFormat::Bvh, 0.1)
            .expect("motion");
        assert_eq!(motion.frame_count(), 5);
        let fk = forward_kinematics(&motion.skeleton, motion.values());
        for frame in 0..5 {
            for joint in 0..3 {
                let want = poses[frame * 3 + joint].position;
                let got = fk.get(frame, joint).expect("position");
                assert!(
                    (want - got).length() < 1e-9,
                    "{frame} {joint}: {want} {got}"
                );
            }
        }
    }

    #[test]
    fn chosen_nodes_hang_from_their_nearest_chosen_ancestor() {
        // 0 -> 1 -> 2 -> 3 and 1 -> 4; 1 is not chosen.
        let parents = [None, Some(0), Some(1), Some(2), Some(1)];
        let (order, _) = parents_first(&parents).expect("a tree");
        let chosen = [true, false, true, true, true];
        let (tree, joints) = chosen_tree(&order, &parents, &chosen, |i| format!("n{i}"));
        assert_eq!(joints, vec![0, 2, 3, 4]);
        assert_eq!(tree.parents, vec![None, Some(0), Some(1), Some(0)]);
        assert_eq!(tree.names, ["n0", "n2", "n3", "n4"]);
    }

    #[test]
    fn trees_are_put_parents_first_and_cycles_refused() {
        let (order, parents) = parents_first(&[Some(2), None, Some(1)]).expect("a tree");
        assert_eq!(order, vec![1, 2, 0]);
        assert_eq!(parents, vec![None, Some(0), Some(1)]);
        assert!(parents_first(&[Some(1), Some(0)]).is_none());
    }

    #[test]
    fn sizes_are_bounded() {
        assert!(check_size(1000, 100, 0).is_ok());
        assert!(check_size(u64::MAX, 2, 1 << 40).is_err());
        assert!(check_size(100_000, 22, 10_000).is_err());
        assert!(check_size(100_000, 22, 2 << 20).is_ok());
        assert_eq!(frame_count(1.0, 30.0), 31);
        assert_eq!(frame_count(f64::NAN, 30.0), 1);
    }
}
