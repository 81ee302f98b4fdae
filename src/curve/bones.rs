//! Bone-angle curves (SPEC §1): per frame, the angle in degrees between each limb bone and the
//! central bone root -> chest.

use crate::motion::kinematics::pose_frame;
use crate::motion::mapping::{CanonicalJoint, JointMapping};
use crate::motion::skeleton::Skeleton;
use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// A bone of the 14-joint model: the vector from `from` to `to`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Bone {
    pub name: String,
    pub from: CanonicalJoint,
    pub to: CanonicalJoint,
}

impl Bone {
    pub fn new(name: &str, from: CanonicalJoint, to: CanonicalJoint) -> Self {
        Self {
            name: name.to_string(),
            from,
            to,
        }
    }
}

/// The bones whose angles to the central bone make a motion's curves.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct BoneSet {
    pub bones: Vec<Bone>,
}

/// The names of the ten default curves, in their fixed order.
pub const DEFAULT_BONE_NAMES: [&str; 10] = [
    "l_girdle",
    "l_upper_arm",
    "l_forearm",
    "l_thigh",
    "l_shin",
    "r_girdle",
    "r_upper_arm",
    "r_forearm",
    "r_thigh",
    "r_shin",
];

impl Default for BoneSet {
    /// The paper's ten limb bones (SPEC §1).
    fn default() -> Self {
        use CanonicalJoint as C;
        let pairs = [
            (C::Chest, C::LShoulder),
            (C::LShoulder, C::LElbow),
            (C::LElbow, C::LWrist),
            (C::LHip, C::LKnee),
            (C::LKnee, C::LAnkle),
            (C::Chest, C::RShoulder),
            (C::RShoulder, C::RElbow),
            (C::RElbow, C::RWrist),
            (C::RHip, C::RKnee),
            (C::RKnee, C::RAnkle),
        ];
        Self {
            bones: DEFAULT_BONE_NAMES
                .iter()
                .zip(pairs)
                .map(|(name, (from, to))| Bone::new(name, from, to))
                .collect(),
        }
    }
}

impl BoneSet {
    /// The default bones whose names are listed, in the default order; None if a name is unknown.
    pub fn subset(names: &[&str]) -> Option<Self> {
        let all = Self::default();
        if names.iter().any(|n| !DEFAULT_BONE_NAMES.contains(n)) {
            return None;
        }
        Some(Self {
            bones: all
                .bones
                .into_iter()
                .filter(|b| names.contains(&b.name.as_str()))
                .collect(),
        })
    }

    /// This set with one more bone.
    pub fn with(mut self, bone: Bone) -> Self {
        self.bones.push(bone);
        self
    }

    pub fn len(&self) -> usize {
        self.bones.len()
    }

    pub fn is_empty(&self) -> bool {
        self.bones.is_empty()
    }
}

/// K curves of equal length, in degrees: curve k is `values[k*n .. (k+1)*n]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoneAngleCurves {
    names: Vec<String>,
    len: usize,
    values: Vec<f64>,
}

/// A bone of zero length: no angle can be measured.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("bone {bone} has zero length in frame {frame}")]
pub struct ZeroLengthBone {
    pub bone: String,
    pub frame: usize,
}

/// The angle in degrees between two vectors, in [0, 180]. atan2 of the cross and dot products
/// equals acos of the normalised dot product (SPEC §1) and stays accurate near 0 and 180.
pub fn angle_between_deg(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

impl BoneAngleCurves {
    /// Builds curves from named columns of equal length.
    pub fn from_curves(names: Vec<String>, curves: &[Vec<f64>]) -> Option<Self> {
        let len = curves.first().map_or(0, Vec::len);
        if names.len() != curves.len() || curves.iter().any(|c| c.len() != len) {
            return None;
        }
        Some(Self {
            names,
            len,
            values: curves.concat(),
        })
    }

    /// Computes the curves of a motion: forward kinematics frame by frame, the 14 joints, and the
    /// angle of each bone of the set to root -> chest.
    pub fn compute(
        skeleton: &Skeleton,
        values: &[f64],
        mapping: &JointMapping,
        bones: &BoneSet,
    ) -> Result<Self, ZeroLengthBone> {
        let per_frame = skeleton.values_per_frame.max(1);
        let frames = values.len() / per_frame;
        let k = bones.len();
        let mut out = vec![0.0; k * frames];
        let mut positions: Vec<DVec3> = Vec::new();
        let mut rotations: Vec<DQuat> = Vec::new();
        for (frame, frame_values) in values.chunks_exact(per_frame).enumerate() {
            pose_frame(skeleton, frame_values, &mut positions, &mut rotations);
            let root = mapping.position(CanonicalJoint::Root, &positions);
            let chest = mapping.position(CanonicalJoint::Chest, &positions);
            let central = chest - root;
            if central.length_squared() <= f64::MIN_POSITIVE {
                return Err(ZeroLengthBone {
                    bone: "root->chest".into(),
                    frame,
                });
            }
            for (index, bone) in bones.bones.iter().enumerate() {
                let vector =
                    mapping.position(bone.to, &positions) - mapping.position(bone.from, &positions);
                if vector.length_squared() <= f64::MIN_POSITIVE {
                    return Err(ZeroLengthBone {
                        bone: bone.name.clone(),
                        frame,
                    });
                }
                if let Some(slot) = out.get_mut(index * frames + frame) {
                    *slot = angle_between_deg(vector, central);
                }
            }
        }
        Ok(Self {
            names: bones.bones.iter().map(|b| b.name.clone()).collect(),
            len: frames,
            values: out,
        })
    }

    /// Number of curves (K).
    pub fn curve_count(&self) -> usize {
        self.names.len()
    }

    /// Points per curve.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Curve k (empty past the end).
    pub fn curve(&self, k: usize) -> &[f64] {
        let start = k.saturating_mul(self.len);
        self.values
            .get(start..start.saturating_add(self.len))
            .unwrap_or(&[])
    }

    /// The curve with this name.
    pub fn by_name(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|k| self.curve(k))
    }

    /// Every curve brought to `m` points by linear resampling in time (SPEC §2).
    pub fn resampled(&self, m: usize) -> Self {
        let mut values = Vec::with_capacity(m * self.curve_count());
        for k in 0..self.curve_count() {
            values.extend(super::resample::resample_linear(self.curve(k), m));
        }
        Self {
            names: self.names.clone(),
            len: m,
            values,
        }
    }

    /// Frames `range` of every curve (clamped to the curves' length).
    pub fn slice(&self, range: std::ops::Range<usize>) -> Self {
        let end = range.end.min(self.len);
        let start = range.start.min(end);
        let mut values = Vec::with_capacity((end - start) * self.curve_count());
        for k in 0..self.curve_count() {
            values.extend_from_slice(self.curve(k).get(start..end).unwrap_or(&[]));
        }
        Self {
            names: self.names.clone(),
            len: end - start,
            values,
        }
    }
}
