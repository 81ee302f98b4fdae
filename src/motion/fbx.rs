//! FBX skeletal animation (binary and ASCII, 6.x–7.x) through the ufbx loader.
//!
//! The skeleton is the file's bone nodes (LimbNode / skeleton attributes), else the nodes its
//! skins deform with; each bone's parent is its nearest bone ancestor. Each animation stack is
//! one clip, sampled at the file's own frame rate (its time mode; `fps` overrides it) from the
//! stack's begin time to its end, both included. ufbx evaluates the whole scene at each frame
//! (pivots, pre- and post-rotations, inherit modes, the file's units and axes as written), and
//! every bone's world pose becomes the motion's channels ([`super::sampled`]).

use super::error::LoadErrorKind;
use super::sampled::{
    JointTree, MotionBuilder, check_size, chosen_tree, clip_source, frame_count, parents_first,
    unique_names,
};
use super::{Motion, MotionFormat};
use glam::{DMat3, DQuat, DVec3};
use std::path::{Path, PathBuf};

/// The frame rate used when the file's time mode gives none.
pub const DEFAULT_FPS: f64 = 30.0;

fn malformed(message: impl Into<String>) -> LoadErrorKind {
    LoadErrorKind::Malformed {
        format: "FBX".into(),
        message: message.into(),
    }
}

/// What ufbx may allocate for a file of `len` bytes (each of its two allocators).
fn memory_limit(len: usize) -> usize {
    len.saturating_mul(64)
        .saturating_add(256 << 20)
        .min(8 << 30)
}

/// An allocator of ufbx's that stops at `memory_limit(len)` bytes.
fn allocator(len: usize) -> ufbx::AllocatorOpts {
    ufbx::AllocatorOpts {
        memory_limit: memory_limit(len),
        ..Default::default()
    }
}

fn load_opts(len: usize) -> ufbx::LoadOpts<'static> {
    ufbx::LoadOpts {
        ignore_geometry: true,
        ignore_embedded: true,
        load_external_files: false,
        temp_allocator: allocator(len),
        result_allocator: allocator(len),
        ..Default::default()
    }
}

fn error_text(e: &ufbx::Error) -> String {
    let text = e.description.to_string();
    if text.is_empty() {
        format!("{:?}", e.type_)
    } else {
        text
    }
}

/// Every clip (animation stack) of an FBX file held in memory as `bytes`.
pub fn parse(path: &Path, bytes: &[u8], fps: Option<f64>) -> Result<Vec<Motion>, LoadErrorKind> {
    let scene =
        ufbx::load_memory(bytes, load_opts(bytes.len())).map_err(|e| malformed(error_text(&e)))?;
    let (tree, joints) = skeleton(&scene)?;
    let fps = fps
        .filter(|f| f.is_finite() && *f > 0.0)
        .or(Some(scene.settings.frames_per_second).filter(|f| f.is_finite() && *f > 0.0))
        .unwrap_or(DEFAULT_FPS);
    let joint_ids: std::collections::HashSet<u32> = joints
        .iter()
        .filter_map(|&i| scene.nodes.get(i).map(|n| n.element.element_id))
        .collect();
    let stacks: Vec<&ufbx::AnimStack> = scene
        .anim_stacks
        .iter()
        .map(|s| &**s)
        .filter(|stack| moves_a_joint(stack, &joint_ids))
        .collect();
    if stacks.is_empty() {
        return Err(LoadErrorKind::NoAnimation {
            detail: format!(
                "{} animation stacks, none moving a bone",
                scene.anim_stacks.len()
            ),
        });
    }
    let raw: Vec<String> = stacks.iter().map(|s| s.element.name.to_string()).collect();
    let raw: Vec<&str> = raw.iter().map(String::as_str).collect();
    let names = unique_names(&raw, |index| format!("stack {index}"));
    let several = stacks.len() > 1;
    stacks
        .iter()
        .zip(&names)
        .map(|(stack, name)| {
            let source = clip_source(path, name, several);
            sample(source, &scene, stack, &tree, &joints, fps, bytes.len())
        })
        .collect()
}

/// Whether a stack animates a property of one of the joints.
fn moves_a_joint(stack: &ufbx::AnimStack, joint_ids: &std::collections::HashSet<u32>) -> bool {
    stack.layers.iter().any(|layer| {
        layer
            .anim_props
            .iter()
            .any(|prop| joint_ids.contains(&prop.element.element_id))
    })
}

/// The bone nodes (else the skins' bone nodes) as a tree, parents first; also the index in
/// `scene.nodes` of each joint.
fn skeleton(scene: &ufbx::Scene) -> Result<(JointTree, Vec<usize>), LoadErrorKind> {
    let n = scene.nodes.len();
    let mut chosen: Vec<bool> = scene.nodes.iter().map(|node| node.bone.is_some()).collect();
    if !chosen.contains(&true) {
        for cluster in scene.skin_clusters.iter() {
            if let Some(bone) = &cluster.bone_node
                && let Some(c) = chosen.get_mut(bone.element.typed_id as usize)
            {
                *c = true;
            }
        }
    }
    if !chosen.contains(&true) {
        return Err(LoadErrorKind::NoAnimation {
            detail: "no bones and no skin".into(),
        });
    }
    let parents: Vec<Option<usize>> = scene
        .nodes
        .iter()
        .map(|node| {
            node.parent
                .as_ref()
                .map(|p| p.element.typed_id as usize)
                .filter(|&p| p < n)
        })
        .collect();
    let (order, _) =
        parents_first(&parents).ok_or_else(|| malformed("the node hierarchy has a cycle"))?;
    let (tree, joints) = chosen_tree(&order, &parents, &chosen, |i| {
        scene
            .nodes
            .get(i)
            .map(|node| node.element.name.to_string())
            .unwrap_or_default()
    });
    check_size(1, joints.len(), 0)?;
    Ok((tree, joints))
}

/// The world pose of a node of an evaluated scene: its position, and the rotation of its
/// unscaled world matrix.
fn world_pose(node: &ufbx::Node) -> super::sampled::WorldPose {
    let m = &node.node_to_world;
    let position = DVec3::new(m.m03, m.m13, m.m23);
    let u = &node.unscaled_node_to_world;
    let mut x = DVec3::new(u.m00, u.m10, u.m20).normalize_or_zero();
    let y = DVec3::new(u.m01, u.m11, u.m21).normalize_or_zero();
    let z = DVec3::new(u.m02, u.m12, u.m22).normalize_or_zero();
    if x.cross(y).dot(z) < 0.0 {
        x = -x;
    }
    let rotation = DQuat::from_mat3(&DMat3::from_cols(x, y, z));
    super::sampled::WorldPose {
        position,
        rotation: if rotation.is_finite() && rotation.length_squared() > 0.0 {
            rotation.normalize()
        } else {
            DQuat::IDENTITY
        },
    }
}

/// Samples one stack into a motion of the joints.
fn sample(
    source: PathBuf,
    scene: &ufbx::Scene,
    stack: &ufbx::AnimStack,
    tree: &JointTree,
    joints: &[usize],
    fps: f64,
    file_len: usize,
) -> Result<Motion, LoadErrorKind> {
    let frames = frame_count(stack.time_end - stack.time_begin, fps);
    check_size(frames, joints.len(), file_len)?;
    let frames = usize::try_from(frames).unwrap_or(usize::MAX);
    let mut motion = MotionBuilder::new(tree, frames);
    let mut poses = Vec::with_capacity(joints.len());
    for frame in 0..frames {
        let time = stack.time_begin + frame as f64 / fps;
        let opts = ufbx::EvaluateOpts {
            temp_allocator: allocator(file_len),
            result_allocator: allocator(file_len),
            ..Default::default()
        };
        let evaluated = ufbx::evaluate_scene(scene, &stack.anim, time, opts)
            .map_err(|e| malformed(format!("at {time} s: {}", error_text(&e))))?;
        for &joint in joints {
            let node = evaluated
                .nodes
                .get(joint)
                .ok_or_else(|| malformed("a bone vanished in evaluation"))?;
            poses.push(world_pose(node));
        }
        motion.push_frame(&poses);
        poses.clear();
    }
    motion.finish(source, MotionFormat::Fbx, 1.0 / fps)
}
