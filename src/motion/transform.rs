//! Moving a whole take in the capture space: a rotation about the vertical axis and a
//! translation, applied to the root joint's channels frame by frame, so that every joint moves
//! rigidly and the motion itself is unchanged. Features that claim invariance to where a take
//! faced or stood are tested with it (and `evaluate --rotate-takes` uses it).
//!
//! The root's world transform is T(t) · pre · R(channels) · post; the moved take has
//! T(G t + d) · G · pre · R · post, whose rotation channels are re-derived as
//! R' = pre⁻¹ · G · pre · R and split again into the root's own rotation order.

use super::Motion;
use super::load::UpAxis;
use super::skeleton::{Channel, Joint};
use glam::{DMat3, DQuat, DVec3};

/// Why a take cannot be moved.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TransformError {
    #[error(
        "root joint {0:?} has {1} rotation channels; moving a take needs three on distinct axes"
    )]
    RotationChannels(String, usize),
    #[error("root joint {0:?} has {1} position channels; moving a take needs none or three")]
    PositionChannels(String, usize),
}

/// The axis (0 x, 1 y, 2 z) a rotation channel turns about.
fn axis_of(channel: Channel) -> Option<usize> {
    match channel {
        Channel::Xrotation => Some(0),
        Channel::Yrotation => Some(1),
        Channel::Zrotation => Some(2),
        _ => None,
    }
}

/// Element (row, column) of a matrix.
fn at(m: &DMat3, row: usize, col: usize) -> f64 {
    m.col(col)[row]
}

/// Angles (radians) α, β, γ with R_i(α) · R_j(β) · R_k(γ) = `m`, for distinct axes i, j, k (a
/// Tait-Bryan product, as a joint's rotation channels compose).
pub fn split_rotation(m: &DMat3, [i, j, k]: [usize; 3]) -> [f64; 3] {
    // +1 when (i, j, k) runs x -> y -> z cyclically, else -1.
    let s = if (j + 3 - i) % 3 == 1 { 1.0 } else { -1.0 };
    let beta = (s * at(m, i, k)).clamp(-1.0, 1.0).asin();
    let alpha = (-s * at(m, j, k)).atan2(at(m, k, k));
    let gamma = (-s * at(m, i, j)).atan2(at(m, i, i));
    [alpha, beta, gamma]
}

/// The rotation about `up` by `degrees`.
fn about(up: UpAxis, degrees: f64) -> DQuat {
    DQuat::from_axis_angle(up.vector(), degrees.to_radians())
}

/// The root's rotation axes in product order, or an error.
fn rotation_axes(joint: &Joint) -> Result<[usize; 3], TransformError> {
    let axes: Vec<usize> = joint
        .rotation_order
        .iter()
        .filter_map(|&c| joint.channels.get(c).copied().and_then(axis_of))
        .collect();
    match axes[..] {
        [a, b, c] if a != b && b != c && a != c => Ok([a, b, c]),
        _ => Err(TransformError::RotationChannels(
            joint.name.clone(),
            axes.len(),
        )),
    }
}

/// `motion` rotated about `up` by `degrees` (about the world origin) and then moved by
/// `translation`, through its root joints' channels.
pub fn move_take(
    motion: &Motion,
    up: UpAxis,
    degrees: f64,
    translation: DVec3,
) -> Result<Motion, TransformError> {
    let g = about(up, degrees);
    let mut moved = motion.clone();
    let per_frame = motion.skeleton.values_per_frame;
    for (index, joint) in motion.skeleton.joints.iter().enumerate() {
        if joint.parent.is_some() || joint.channels.is_empty() {
            continue;
        }
        let axes = rotation_axes(joint)?;
        let positions: Vec<usize> = (0..joint.channels.len())
            .filter(|&c| axis_of(joint.channels[c]).is_none())
            .collect();
        if !positions.is_empty() && positions.len() != 3 {
            return Err(TransformError::PositionChannels(
                joint.name.clone(),
                positions.len(),
            ));
        }
        if positions.is_empty() {
            let offset = &mut moved.skeleton.joints[index].offset;
            *offset = g * *offset + translation;
        }
        let first = joint.first_value;
        for frame in moved.values_mut().chunks_exact_mut(per_frame.max(1)) {
            let Some(values) = frame.get_mut(first..first + joint.channels.len()) else {
                continue;
            };
            move_root_frame(joint, values, g, axes, translation);
        }
    }
    Ok(moved)
}

/// One frame of a root joint's channel `values`, moved by G and `translation`.
fn move_root_frame(joint: &Joint, values: &mut [f64], g: DQuat, axes: [usize; 3], d: DVec3) {
    let mut rotation = DQuat::IDENTITY;
    for &c in &joint.rotation_order {
        if let (Some(channel), Some(&v)) = (joint.channels.get(c), values.get(c)) {
            rotation *= channel.rotation(v.to_radians());
        }
    }
    let moved = joint.pre.inverse() * g * joint.pre * rotation;
    let angles = split_rotation(&DMat3::from_quat(moved), axes);
    for (&c, angle) in joint.rotation_order.iter().zip(angles) {
        if let Some(v) = values.get_mut(c) {
            *v = angle.to_degrees();
        }
    }
    let mut t = joint.offset;
    for (c, channel) in joint.channels.iter().enumerate() {
        match channel {
            Channel::Xposition => t.x = values[c],
            Channel::Yposition => t.y = values[c],
            Channel::Zposition => t.z = values[c],
            _ => {}
        }
    }
    let t = g * t + d;
    for (c, channel) in joint.channels.iter().enumerate() {
        match channel {
            Channel::Xposition => values[c] = t.x,
            Channel::Yposition => values[c] = t.y,
            Channel::Zposition => values[c] = t.z,
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    #[test]
    fn split_rotation_inverts_every_tait_bryan_order() {
        let mut rng = SplitMix64::new(9);
        let turn = |axis: usize, a: f64| match axis {
            0 => DQuat::from_rotation_x(a),
            1 => DQuat::from_rotation_y(a),
            _ => DQuat::from_rotation_z(a),
        };
        for axes in [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ] {
            for _ in 0..200 {
                let mut angle = || (rng.below(20001) as f64 / 10000.0 - 1.0) * 3.0;
                let (a, b, c) = (angle(), angle() / 2.0, angle());
                let q = turn(axes[0], a) * turn(axes[1], b) * turn(axes[2], c);
                let [x, y, z] = split_rotation(&DMat3::from_quat(q), axes);
                let back = turn(axes[0], x) * turn(axes[1], y) * turn(axes[2], z);
                assert!(back.dot(q).abs() > 1.0 - 1e-12, "{axes:?} {a} {b} {c}");
            }
        }
    }
}
