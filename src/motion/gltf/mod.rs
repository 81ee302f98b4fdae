//! glTF 2.0 skeletal animation (`.glb`, `.gltf` with external or embedded buffers) through the
//! `gltf` crate's validated document; the buffers and accessors are read here with every
//! length checked against the bytes present.
//!
//! The skeleton is the joints of the file's skins, else the node trees under the animated
//! nodes (cameras, lights and meshes left out). Each animation is one clip: its channels are
//! sampled (LINEAR, with quaternions by slerp; STEP; CUBICSPLINE as the glTF specification's
//! Hermite spline, quaternions normalised) at the keys' own rate when they lie on a regular grid,
//! else at 30 fps (or the rate asked for), from the first key to the last, and every joint's
//! world pose becomes the motion's channels ([`super::sampled`]).

mod data;
mod tracks;

use super::error::LoadErrorKind;
use super::sampled::{
    JointTree, MotionBuilder, WorldPose, check_size, chosen_tree, clip_source, frame_count,
    unique_names,
};
use super::{Motion, MotionFormat};
use ::gltf::Document;
use ::gltf::animation::Property;
use data::{buffers, check_json};
use glam::{DMat4, DQuat, DVec3};
use std::path::{Path, PathBuf};
use tracks::{Track, evaluate, key_rate, tracks};

/// The rate of keys that lie on no regular grid.
pub const DEFAULT_FPS: f64 = 30.0;

fn malformed(message: impl Into<String>) -> LoadErrorKind {
    LoadErrorKind::Malformed {
        format: "glTF".into(),
        message: message.into(),
    }
}

/// Every clip of a glTF file held in memory as `bytes` (external buffers are read beside
/// `path`); `fps` overrides the sampling rate.
pub fn parse(path: &Path, bytes: &[u8], fps: Option<f64>) -> Result<Vec<Motion>, LoadErrorKind> {
    check_glb_header(path, bytes)?;
    let file = ::gltf::Gltf::from_slice(bytes).map_err(|e| malformed(e.to_string()))?;
    check_json(file.document.as_json())?;
    let buffers = buffers(path, &file.document, file.blob.as_deref())?;
    let input_bytes = bytes.len() + buffers.iter().map(Vec::len).sum::<usize>();
    let nodes = Nodes::of(&file.document)?;
    let tree = skeleton(&file.document, &nodes)?;
    let mut clips = Vec::new();
    let mut names: Vec<(usize, String)> = Vec::new();
    for animation in file.document.animations() {
        let tracks = tracks(&animation, &buffers)?;
        if tracks.is_empty() {
            continue;
        }
        names.push((
            animation.index(),
            animation.name().unwrap_or("").to_string(),
        ));
        clips.push(tracks);
    }
    if clips.is_empty() {
        return Err(LoadErrorKind::NoAnimation {
            detail: format!(
                "{} animations, none moving a node",
                file.document.animations().count()
            ),
        });
    }
    let raw: Vec<&str> = names.iter().map(|(_, n)| n.as_str()).collect();
    let names = unique_names(&raw, |i| {
        format!("animation {}", names.get(i).map_or(i, |(index, _)| *index))
    });
    let several = clips.len() > 1;
    clips
        .iter()
        .zip(&names)
        .map(|(tracks, name)| {
            let source = clip_source(path, name, several);
            sample(source, &nodes, &tree, tracks, fps, input_bytes)
        })
        .collect()
}

/// A GLB's header, checked before the crate reads it: the magic (a `.glb` without it is no GLB,
/// rather than JSON that does not parse), a declared length of at least its own 12 bytes (the
/// crate subtracts it unchecked; found by the fuzzer) and no more than the file holds.
fn check_glb_header(path: &Path, bytes: &[u8]) -> Result<(), LoadErrorKind> {
    if !bytes.starts_with(b"glTF") {
        let glb = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("glb"));
        if glb && !bytes.trim_ascii_start().starts_with(b"{") {
            return Err(malformed(
                "no GLB header (the file does not begin with \"glTF\")",
            ));
        }
        return Ok(());
    }
    let length = bytes
        .get(8..12)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(u32::from_le_bytes)
        .ok_or_else(|| malformed("GLB header truncated"))?;
    if length < 12 {
        return Err(malformed(format!(
            "GLB header declares {length} bytes, fewer than the header's 12"
        )));
    }
    if u64::from(length) > bytes.len() as u64 {
        return Err(malformed(format!(
            "truncated: the GLB header declares {length} bytes, the file has {}",
            bytes.len()
        )));
    }
    Ok(())
}

/// The node hierarchy: each node's parent, its rest transform, and an order parents first.
struct Nodes {
    parents: Vec<Option<usize>>,
    rest: Vec<Trs>,
    order: Vec<usize>,
    names: Vec<String>,
    leaf_object: Vec<bool>,
}

/// A translation, rotation and scale.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Trs {
    t: DVec3,
    r: DQuat,
    s: DVec3,
}

impl Trs {
    fn matrix(self) -> DMat4 {
        DMat4::from_scale_rotation_translation(self.s, self.r, self.t)
    }
}

impl Nodes {
    fn of(doc: &Document) -> Result<Self, LoadErrorKind> {
        let n = doc.nodes().count();
        let mut parents = vec![None; n];
        for node in doc.nodes() {
            for child in node.children() {
                if let Some(slot) = parents.get_mut(child.index()) {
                    *slot = Some(node.index());
                }
            }
        }
        let (order, _) = super::sampled::parents_first(&parents)
            .ok_or_else(|| malformed("the node hierarchy has a cycle"))?;
        let rest = doc
            .nodes()
            .map(|node| {
                let (t, r, s) = node.transform().decomposed();
                Trs {
                    t: DVec3::new(t[0].into(), t[1].into(), t[2].into()),
                    r: quat([r[0].into(), r[1].into(), r[2].into(), r[3].into()]),
                    s: DVec3::new(s[0].into(), s[1].into(), s[2].into()),
                }
            })
            .collect();
        let names = doc
            .nodes()
            .map(|node| {
                node.name()
                    .map_or_else(|| format!("node {}", node.index()), str::to_string)
            })
            .collect();
        let leaf_object = doc
            .nodes()
            .map(|node| {
                node.children().count() == 0 && (node.mesh().is_some() || node.camera().is_some())
            })
            .collect();
        Ok(Self {
            parents,
            rest,
            order,
            names,
            leaf_object,
        })
    }
}

/// A glTF quaternion (x, y, z, w), normalised; the identity for a zero one.
fn quat(q: [f64; 4]) -> DQuat {
    let q = DQuat::from_xyzw(q[0], q[1], q[2], q[3]);
    if q.length_squared() > 0.0 && q.is_finite() {
        q.normalize()
    } else {
        DQuat::IDENTITY
    }
}

/// The joints: the skins' joints, else every node under the topmost animated nodes; as a tree
/// (each joint's parent its nearest ancestor among them), parents first. Also the node of each.
fn skeleton(doc: &Document, nodes: &Nodes) -> Result<(JointTree, Vec<usize>), LoadErrorKind> {
    let n = nodes.parents.len();
    let mut chosen = vec![false; n];
    for skin in doc.skins() {
        for joint in skin.joints() {
            if let Some(c) = chosen.get_mut(joint.index()) {
                *c = true;
            }
        }
    }
    if !chosen.contains(&true) {
        let mut animated = vec![false; n];
        for animation in doc.animations() {
            for channel in animation.channels() {
                if channel.target().property() != Property::MorphTargetWeights
                    && let Some(a) = animated.get_mut(channel.target().node().index())
                {
                    *a = true;
                }
            }
        }
        // Every node under an animated one (itself included), in one pass parents first.
        let mut under = animated;
        for &i in &nodes.order {
            if let Some(p) = nodes.parents.get(i).copied().flatten()
                && under.get(p) == Some(&true)
                && let Some(u) = under.get_mut(i)
            {
                *u = true;
            }
        }
        for (i, c) in chosen.iter_mut().enumerate() {
            *c = under.get(i) == Some(&true) && nodes.leaf_object.get(i) != Some(&true);
        }
    }
    let (tree, joints) = chosen_tree(&nodes.order, &nodes.parents, &chosen, |i| {
        nodes.names.get(i).cloned().unwrap_or_default()
    });
    if joints.is_empty() {
        return Err(LoadErrorKind::NoAnimation {
            detail: "no skin joints and no animated node".into(),
        });
    }
    Ok((tree, joints))
}

/// Samples one animation into a motion of the skeleton's joints.
fn sample(
    source: PathBuf,
    nodes: &Nodes,
    (tree, joints): &(JointTree, Vec<usize>),
    tracks: &[Track],
    fps: Option<f64>,
    input_bytes: usize,
) -> Result<Motion, LoadErrorKind> {
    let fps = fps
        .filter(|f| f.is_finite() && *f > 0.0)
        .or_else(|| key_rate(tracks))
        .unwrap_or(DEFAULT_FPS);
    let start = tracks
        .iter()
        .filter_map(|t| t.times.first())
        .fold(f64::INFINITY, |a, &b| a.min(b));
    let end = tracks
        .iter()
        .filter_map(|t| t.times.last())
        .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    let frames = frame_count(end - start, fps);
    check_size(frames, tree.names.len(), input_bytes)?;
    let frames = usize::try_from(frames).unwrap_or(usize::MAX);
    let mut motion = MotionBuilder::new(tree, frames);
    let mut poses = Vec::with_capacity(tree.names.len());
    let mut local = nodes.rest.clone();
    let mut world = vec![DMat4::IDENTITY; local.len()];
    for frame in 0..frames {
        let time = start + frame as f64 / fps;
        for track in tracks {
            let Some(trs) = local.get_mut(track.node) else {
                continue;
            };
            match track.property {
                Property::Translation => {
                    let v = evaluate(track, time, 3);
                    trs.t = DVec3::new(v[0], v[1], v[2]);
                }
                Property::Rotation => {
                    let v = evaluate(track, time, 4);
                    trs.r = quat([v[0], v[1], v[2], v[3]]);
                }
                Property::Scale => {
                    let v = evaluate(track, time, 3);
                    trs.s = DVec3::new(v[0], v[1], v[2]);
                }
                Property::MorphTargetWeights => {}
            }
        }
        for &node in &nodes.order {
            let parent = nodes.parents.get(node).copied().flatten();
            let parent_world = parent
                .and_then(|p| world.get(p))
                .copied()
                .unwrap_or(DMat4::IDENTITY);
            let own = local.get(node).map_or(DMat4::IDENTITY, |t| t.matrix());
            if let Some(w) = world.get_mut(node) {
                *w = parent_world * own;
            }
        }
        for &node in joints {
            let m = world.get(node).copied().unwrap_or(DMat4::IDENTITY);
            let (_, rotation, position) = m.to_scale_rotation_translation();
            poses.push(WorldPose {
                position,
                rotation: if rotation.is_finite() {
                    rotation.normalize()
                } else {
                    DQuat::IDENTITY
                },
            });
        }
        motion.push_frame(&poses);
        poses.clear();
    }
    motion.finish(source, MotionFormat::Gltf, 1.0 / fps)
}
