//! Writes a BVH motion as glTF 2.0 (written here, independently of the reader under test):
//! one node per joint with its local translation and rotation, animations over frame ranges,
//! as a GLB, as a .gltf with its buffer in a .bin beside it, or with the buffer embedded.

use glam::{DQuat, DVec3};
use mocurve::motion::{Channel, Motion};
use serde_json::{Value, json};

/// One animation: a name, the frames it covers, its interpolation ("LINEAR", "STEP" or
/// "CUBICSPLINE").
pub struct Clip<'a> {
    pub name: &'a str,
    pub frames: std::ops::Range<usize>,
    pub interpolation: &'a str,
}

/// How the buffer is stored.
pub enum Storage {
    Glb,
    /// The .gltf JSON and the .bin bytes, the JSON naming the .bin as `uri`.
    External(&'static str),
    Embedded,
}

/// A joint's local rotation and translation in one frame of a BVH motion.
fn local(motion: &Motion, joint: usize, frame: usize) -> (DQuat, DVec3) {
    let j = &motion.skeleton.joints[joint];
    let values = &motion.frame(frame)[j.first_value..j.first_value + j.channels.len()];
    let mut t = j.offset;
    for (c, &v) in j.channels.iter().zip(values) {
        match c {
            Channel::Xposition => t.x = v,
            Channel::Yposition => t.y = v,
            Channel::Zposition => t.z = v,
            _ => {}
        }
    }
    let mut r = j.pre;
    for &i in &j.rotation_order {
        r *= j.channels[i].rotation(values[i].to_radians());
    }
    (r * j.post, t)
}

fn push_f32(bin: &mut Vec<u8>, values: impl IntoIterator<Item = f64>) -> (usize, usize) {
    let start = bin.len();
    for v in values {
        bin.extend_from_slice(&(v as f32).to_le_bytes());
    }
    (start, bin.len() - start)
}

/// The glTF JSON and its binary buffer.
pub fn document(motion: &Motion, clips: &[Clip<'_>]) -> (Value, Vec<u8>) {
    let skeleton = &motion.skeleton;
    let children = skeleton.children();
    let nodes: Vec<Value> = skeleton
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let (r, t) = local(motion, i, 0);
            let mut node = json!({
                "name": j.name,
                "translation": [t.x, t.y, t.z],
                "rotation": [r.x, r.y, r.z, r.w],
            });
            if !children[i].is_empty() {
                node["children"] = json!(children[i]);
            }
            node
        })
        .collect();
    let roots: Vec<usize> = (0..skeleton.joints.len())
        .filter(|&i| skeleton.joints[i].parent.is_none())
        .collect();
    let mut bin = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut add = |bin: &mut Vec<u8>, values: Vec<f64>, kind: &str, count: usize| {
        let bounds = (kind == "SCALAR").then(|| {
            let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (lo as f32, hi as f32)
        });
        let (offset, length) = push_f32(bin, values);
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": length}));
        let mut accessor = json!({
            "bufferView": views.len() - 1, "componentType": 5126, "count": count, "type": kind
        });
        if let Some((lo, hi)) = bounds {
            accessor["min"] = json!([lo]);
            accessor["max"] = json!([hi]);
        }
        accessors.push(accessor);
        accessors.len() - 1
    };
    let dt = motion.frame_time_secs;
    let mut animations = Vec::new();
    for clip in clips {
        let frames: Vec<usize> = clip.frames.clone().collect();
        let times: Vec<f64> = (0..frames.len()).map(|k| k as f64 * dt).collect();
        let input = add(&mut bin, times.clone(), "SCALAR", times.len());
        let cubic = clip.interpolation == "CUBICSPLINE";
        let mut samplers = Vec::new();
        let mut channels = Vec::new();
        for joint in 0..skeleton.joints.len() {
            for (path, dims) in [("translation", 3), ("rotation", 4)] {
                let mut values = Vec::new();
                let mut previous = DQuat::IDENTITY;
                for &f in &frames {
                    let (mut r, t) = local(motion, joint, f);
                    // Keep neighbouring quaternions on one side, as exporters do.
                    if r.dot(previous) < 0.0 {
                        r = -r;
                    }
                    previous = r;
                    let value: Vec<f64> = if dims == 3 {
                        vec![t.x, t.y, t.z]
                    } else {
                        vec![r.x, r.y, r.z, r.w]
                    };
                    if cubic {
                        values.extend(std::iter::repeat_n(0.0, dims));
                        values.extend(value);
                        values.extend(std::iter::repeat_n(0.0, dims));
                    } else {
                        values.extend(value);
                    }
                }
                let per_key = if cubic { 3 } else { 1 };
                let kind = if dims == 3 { "VEC3" } else { "VEC4" };
                let output = add(&mut bin, values, kind, frames.len() * per_key);
                samplers.push(json!({
                    "input": input, "output": output, "interpolation": clip.interpolation
                }));
                channels.push(json!({
                    "sampler": samplers.len() - 1, "target": {"node": joint, "path": path}
                }));
            }
        }
        animations.push(json!({"name": clip.name, "samplers": samplers, "channels": channels}));
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": "mocurve tests"},
        "scene": 0,
        "scenes": [{"nodes": roots}],
        "nodes": nodes,
        "animations": animations,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}],
    });
    (doc, bin)
}

/// The file's bytes (and, for an external buffer, the .bin's).
pub fn write(motion: &Motion, clips: &[Clip<'_>], storage: Storage) -> (Vec<u8>, Vec<u8>) {
    use base64::Engine as _;
    let (mut doc, bin) = document(motion, clips);
    match storage {
        Storage::Glb => (glb(&doc, &bin), Vec::new()),
        Storage::External(uri) => {
            doc["buffers"][0]["uri"] = json!(uri);
            (serde_json::to_vec_pretty(&doc).unwrap(), bin)
        }
        Storage::Embedded => {
            let data = base64::engine::general_purpose::STANDARD.encode(&bin);
            doc["buffers"][0]["uri"] =
                json!(format!("data:application/octet-stream;base64,{data}"));
            (serde_json::to_vec_pretty(&doc).unwrap(), Vec::new())
        }
    }
}

/// A GLB of a glTF document and its binary chunk.
pub fn glb(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut text = serde_json::to_vec(doc).unwrap();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let mut padded = bin.to_vec();
    while !padded.len().is_multiple_of(4) {
        padded.push(0);
    }
    let total = 12 + 8 + text.len() + 8 + padded.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(padded.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&padded);
    out
}
