//! The bytes of a glTF file: what the crate's validation leaves unchecked, the buffers (GLB
//! chunk, data URI, file beside it) and accessors read with every offset checked.

use super::malformed;
use crate::motion::error::LoadErrorKind;
use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::{Accessor, Document};
use base64::Engine as _;
use std::path::Path;

/// An external buffer larger than this is refused.
const MAX_BUFFER_BYTES: u64 = 2 << 30;

/// What the crate's validation leaves unchecked and its accessors would panic on: each value of
/// a closed set (a channel's path, a sampler's interpolation, an accessor's component and element
/// types) is one of the set, and each index in range.
pub(super) fn check_json(root: &::gltf::json::Root) -> Result<(), LoadErrorKind> {
    use ::gltf::json::validation::Checked;
    let valid = |ok: bool, what: &str| {
        if ok {
            Ok(())
        } else {
            Err(malformed(what.to_string()))
        }
    };
    for (a, animation) in root.animations.iter().enumerate() {
        for channel in &animation.channels {
            valid(
                matches!(channel.target.path, Checked::Valid(_)),
                &format!("animation {a}: a channel's path is not a known property"),
            )?;
            valid(
                channel.sampler.value() < animation.samplers.len()
                    && channel.target.node.value() < root.nodes.len(),
                &format!("animation {a}: a channel names no such sampler or node"),
            )?;
        }
        for sampler in &animation.samplers {
            valid(
                matches!(sampler.interpolation, Checked::Valid(_)),
                &format!("animation {a}: unknown interpolation"),
            )?;
            valid(
                sampler.input.value() < root.accessors.len()
                    && sampler.output.value() < root.accessors.len(),
                &format!("animation {a}: a sampler names no such accessor"),
            )?;
        }
    }
    for (i, accessor) in root.accessors.iter().enumerate() {
        valid(
            matches!(accessor.component_type, Checked::Valid(_))
                && matches!(accessor.type_, Checked::Valid(_)),
            &format!("accessor {i}: unknown component or element type"),
        )?;
        valid(
            accessor
                .buffer_view
                .is_none_or(|v| v.value() < root.buffer_views.len()),
            &format!("accessor {i}: no such buffer view"),
        )?;
    }
    for (i, view) in root.buffer_views.iter().enumerate() {
        valid(
            view.buffer.value() < root.buffers.len(),
            &format!("buffer view {i}: no such buffer"),
        )?;
    }
    for (i, node) in root.nodes.iter().enumerate() {
        let children = node.children.as_deref().unwrap_or(&[]);
        valid(
            children.iter().all(|c| c.value() < root.nodes.len()),
            &format!("node {i}: no such child"),
        )?;
    }
    for (i, skin) in root.skins.iter().enumerate() {
        valid(
            skin.joints.iter().all(|j| j.value() < root.nodes.len()),
            &format!("skin {i}: no such joint"),
        )?;
    }
    Ok(())
}

/// The data of every buffer: the GLB's binary chunk, a data URI, or a file beside the glTF.
pub(super) fn buffers(
    path: &Path,
    doc: &Document,
    blob: Option<&[u8]>,
) -> Result<Vec<Vec<u8>>, LoadErrorKind> {
    doc.buffers()
        .map(|buffer| {
            let data = match buffer.source() {
                ::gltf::buffer::Source::Bin => blob
                    .ok_or_else(|| {
                        malformed(format!("buffer {} has no binary chunk", buffer.index()))
                    })?
                    .to_vec(),
                ::gltf::buffer::Source::Uri(uri) => read_uri(path, uri)?,
            };
            if data.len() < buffer.length() {
                return Err(malformed(format!(
                    "buffer {} declares {} bytes and holds {}",
                    buffer.index(),
                    buffer.length(),
                    data.len()
                )));
            }
            Ok(data)
        })
        .collect()
}

/// A buffer's URI: base64 data, or a file relative to the glTF's folder.
fn read_uri(path: &Path, uri: &str) -> Result<Vec<u8>, LoadErrorKind> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest
            .split_once(";base64,")
            .ok_or_else(|| malformed("a data URI that is not base64"))?;
        return base64::engine::general_purpose::STANDARD
            .decode(data)
            .map_err(|e| malformed(format!("data URI: {e}")));
    }
    let relative = percent_decode(uri);
    let file = path.parent().unwrap_or(Path::new("")).join(&relative);
    let io = |e: std::io::Error| LoadErrorKind::Io(format!("buffer {}: {e}", file.display()));
    let size = std::fs::metadata(&file).map_err(io)?.len();
    if size > MAX_BUFFER_BYTES {
        return Err(LoadErrorKind::Io(format!(
            "buffer {}: {size} bytes, more than {MAX_BUFFER_BYTES}",
            file.display()
        )));
    }
    std::fs::read(&file).map_err(io)
}

/// `%20` and the like in a relative URI.
fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (b, hex) {
            (b'%', Some(value)) => {
                out.push(value);
                i += 3;
            }
            _ => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// An accessor's values as f64, `dims` a key; normalised integers as the glTF specification
/// maps them. Every offset is checked against the view and the buffer.
pub(super) fn read_floats(
    accessor: &Accessor<'_>,
    buffers: &[Vec<u8>],
    dims: usize,
) -> Result<Vec<f64>, LoadErrorKind> {
    let bad = |what: &str| malformed(format!("accessor {}: {what}", accessor.index()));
    let want = match dims {
        1 => Dimensions::Scalar,
        3 => Dimensions::Vec3,
        _ => Dimensions::Vec4,
    };
    if accessor.dimensions() != want {
        return Err(bad("unexpected element type"));
    }
    if accessor.sparse().is_some() {
        return Err(bad("sparse accessors are not read"));
    }
    let component = accessor.data_type().size();
    let element = component * dims;
    let count = accessor.count();
    let Some(view) = accessor.view() else {
        return Ok(vec![0.0; count.min(1 << 20) * dims]);
    };
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| bad("no such buffer"))?;
    let view_bytes = view
        .offset()
        .checked_add(view.length())
        .and_then(|end| buffer.get(view.offset()..end))
        .ok_or_else(|| bad("view outside its buffer"))?;
    let stride = view.stride().unwrap_or(element).max(element);
    let needed = count
        .checked_sub(1)
        .map_or(Some(0), |last| {
            last.checked_mul(stride)
                .and_then(|b| b.checked_add(element))
                .and_then(|b| b.checked_add(accessor.offset()))
        })
        .ok_or_else(|| bad("size overflows"))?;
    if needed > view_bytes.len() {
        return Err(bad("elements outside their view"));
    }
    let data_type = accessor.data_type();
    let normalized = accessor.normalized();
    let mut out = Vec::with_capacity(count * dims);
    for index in 0..count {
        let start = accessor.offset() + index * stride;
        for d in 0..dims {
            let at = start + d * component;
            let bytes = view_bytes
                .get(at..at + component)
                .ok_or_else(|| bad("element outside its view"))?;
            out.push(component_value(data_type, bytes, normalized));
        }
    }
    Ok(out)
}

/// One component's value (normalised integers to [-1, 1] or [0, 1]).
fn component_value(data_type: DataType, b: &[u8], normalized: bool) -> f64 {
    let byte = |i: usize| b.get(i).copied().unwrap_or(0);
    let (raw, scale) = match data_type {
        DataType::I8 => (f64::from(byte(0) as i8), 127.0),
        DataType::U8 => (f64::from(byte(0)), 255.0),
        DataType::I16 => (f64::from(i16::from_le_bytes([byte(0), byte(1)])), 32767.0),
        DataType::U16 => (f64::from(u16::from_le_bytes([byte(0), byte(1)])), 65535.0),
        DataType::U32 => (
            f64::from(u32::from_le_bytes([byte(0), byte(1), byte(2), byte(3)])),
            4294967295.0,
        ),
        DataType::F32 => {
            return f64::from(f32::from_le_bytes([byte(0), byte(1), byte(2), byte(3)]));
        }
    };
    if normalized {
        (raw / scale).max(-1.0)
    } else {
        raw
    }
}
