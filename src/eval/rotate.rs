//! `evaluate --rotate-takes SEED`: every take moved in the capture space before its features are
//! computed, in memory (nothing is written): turned about its up axis by a seeded angle in
//! [0°, 360°) and shifted sideways by up to five trunk lengths. A method whose features do not
//! depend on where a take faced or stood scores the same with and without it.

use crate::library::{Clip, LoadOptions};
use crate::motion::CanonicalJoint;
use crate::motion::transform::move_take;
use crate::rng::SplitMix64;
use glam::{DQuat, DVec3};
use std::path::PathBuf;

/// A take that could not be moved or re-read.
#[derive(Debug, thiserror::Error)]
#[error("{}: cannot rotate the take: {reason}", file.display())]
pub struct RotateError {
    pub file: PathBuf,
    pub reason: String,
}

/// One take's move: degrees about the up axis, then a horizontal shift in trunk lengths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TakeMove {
    pub degrees: f64,
    /// Direction of the shift, degrees about the up axis from the rig's horizontal basis.
    pub shift_direction: f64,
    pub shift_trunks: f64,
}

/// The seeded moves, one per take in order.
pub fn take_moves(seed: u64, count: usize) -> Vec<TakeMove> {
    let mut rng = SplitMix64::new(seed);
    let mut unit = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    (0..count)
        .map(|_| TakeMove {
            degrees: 360.0 * unit(),
            shift_direction: 360.0 * unit(),
            shift_trunks: 5.0 * unit(),
        })
        .collect()
}

/// `clip` moved by `m`, its features computed anew (the label kept).
pub fn moved_clip(clip: &Clip, m: TakeMove, options: &LoadOptions) -> Result<Clip, RotateError> {
    let error = |reason: String| RotateError {
        file: clip.motion.source.clone(),
        reason,
    };
    let up = clip.up_axis.vector().normalize_or(DVec3::Y);
    let trunk = {
        let positions = clip.motion.joint_positions();
        if positions.frame_count() == 0 {
            return Err(error("it has no frames".into()));
        }
        let p = positions.frame(0);
        (clip.mapping.position(CanonicalJoint::Chest, p)
            - clip.mapping.position(CanonicalJoint::Root, p))
        .length()
    };
    let direction =
        DQuat::from_axis_angle(up, m.shift_direction.to_radians()) * up.any_orthonormal_vector();
    let shift = direction * m.shift_trunks * trunk;
    let motion = move_take(&clip.motion, clip.up_axis, m.degrees, shift)
        .map_err(|e| error(e.to_string()))?;
    let mut moved = Clip::from_motion(motion, options).map_err(|e| error(e.to_string()))?;
    moved.label.clone_from(&clip.label);
    Ok(moved)
}

/// Every clip moved by its seeded move.
pub fn rotate_takes(
    clips: &[Clip],
    seed: u64,
    options: &LoadOptions,
) -> Result<Vec<Clip>, RotateError> {
    clips
        .iter()
        .zip(take_moves(seed, clips.len()))
        .map(|(clip, m)| moved_clip(clip, m, options))
        .collect()
}
