//! Motions: files in (BVH, ASF/AMC, FBX, glTF), skeletons, forward kinematics and the 14-joint model
//! (SPEC §1). Knows nothing of curves, search or user interfaces.

pub mod acclaim;
pub mod bvh;
pub mod error;
pub mod export;
pub mod fbx;
pub mod gltf;
pub mod kinematics;
pub mod load;
pub mod mapping;
pub mod sampled;
pub mod skeleton;
mod text;
pub mod transform;

pub use error::{LoadError, LoadErrorKind};
pub use kinematics::{JointPositions, forward_kinematics};
pub use load::{
    MOTION_EXTENSIONS, ReadOptions, UpAxis, find_skeleton, is_motion_file, load_motion,
    load_motions, parse_acclaim_text, parse_binary_motions, parse_bvh_text, split_clip_path,
    up_axis,
};
pub use mapping::{CanonicalJoint, JointMapping, JointSource, UserMapping, map_joints};
pub use skeleton::{Channel, Joint, Skeleton};

use std::path::PathBuf;

/// The file format a motion came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum MotionFormat {
    #[serde(rename = "bvh")]
    Bvh,
    #[serde(rename = "asf-amc")]
    AsfAmc,
    #[serde(rename = "fbx")]
    Fbx,
    #[serde(rename = "gltf")]
    Gltf,
}

impl MotionFormat {
    pub fn name(self) -> &'static str {
        match self {
            MotionFormat::Bvh => "bvh",
            MotionFormat::AsfAmc => "asf-amc",
            MotionFormat::Fbx => "fbx",
            MotionFormat::Gltf => "gltf",
        }
    }
}

/// A loaded motion: its rig and the channel values of every frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    pub source: PathBuf,
    pub format: MotionFormat,
    pub skeleton: Skeleton,
    pub frame_time_secs: f64,
    values: Vec<f64>,
}

impl Motion {
    /// A motion from its parts; `values` holds whole frames (a partial last frame is dropped).
    pub fn new(
        source: PathBuf,
        format: MotionFormat,
        skeleton: Skeleton,
        frame_time_secs: f64,
        mut values: Vec<f64>,
    ) -> Self {
        let per_frame = skeleton.values_per_frame.max(1);
        values.truncate(values.len() / per_frame * per_frame);
        Self {
            source,
            format,
            skeleton,
            frame_time_secs,
            values,
        }
    }

    pub fn frame_count(&self) -> usize {
        self.values.len() / self.skeleton.values_per_frame.max(1)
    }

    pub fn duration_secs(&self) -> f64 {
        self.frame_count() as f64 * self.frame_time_secs
    }

    /// All channel values, frame after frame (rotations in degrees).
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Mutable channel values, for tools that edit a take (rotate, retime).
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    /// One frame's channel values (empty past the end).
    pub fn frame(&self, frame: usize) -> &[f64] {
        let n = self.skeleton.values_per_frame;
        let start = frame.saturating_mul(n);
        self.values
            .get(start..start.saturating_add(n))
            .unwrap_or(&[])
    }

    /// World positions of every joint in every frame.
    pub fn joint_positions(&self) -> JointPositions {
        forward_kinematics(&self.skeleton, &self.values)
    }

    /// The motion as BVH text (exact for BVH-loaded motions; see `bvh::write`).
    pub fn to_bvh(&self) -> String {
        bvh::write(&self.skeleton, self.frame_time_secs, &self.values)
    }
}
