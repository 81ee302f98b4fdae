//! Curves: bone angles from motions, resampling, envelopes, simplification and polygon areas
//! (SPEC §1–2, §4–6).

pub mod bones;
pub mod envelope;
pub mod geometry;
pub mod heading;
pub mod mirror;
pub mod resample;
pub mod simplify;

pub use bones::{Bone, BoneAngleCurves, BoneSet, DEFAULT_BONE_NAMES, ZeroLengthBone};
pub use envelope::Envelope;
pub use geometry::Polyline;
pub use simplify::Simplified;
