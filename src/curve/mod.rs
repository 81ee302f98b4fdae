//! Curves: bone angles from motions and their resampling (SPEC §1–2).

pub mod bones;
pub mod resample;

pub use bones::{Bone, BoneAngleCurves, BoneSet, DEFAULT_BONE_NAMES, ZeroLengthBone};
