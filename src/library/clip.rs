//! A clip: a motion read from a file, its 14-joint mapping, its bone-angle curves and its up
//! axis; the options that decide how files become clips.

use crate::curve::{BoneAngleCurves, BoneSet};
use crate::motion::{
    JointMapping, LoadError, LoadErrorKind, Motion, ReadOptions, UpAxis, UserMapping, load_motion,
    load_motions, map_joints, up_axis,
};
use std::path::{Path, PathBuf};

/// How files are read and turned into curves. Serialised into the feature index, which is
/// reused only for the same options.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LoadOptions {
    /// Overrides the automatic 14-joint mapping.
    pub mapping: Option<UserMapping>,
    /// The ASF skeleton for AMC files (else found beside them).
    pub skeleton: Option<PathBuf>,
    /// Frame rate of AMC files, which carry none.
    pub amc_fps: f64,
    /// The rate FBX and glTF animations are sampled at (None: the file's own).
    #[serde(default)]
    pub sample_fps: Option<f64>,
    /// The bones whose angles make the curves.
    pub bones: BoneSet,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            mapping: None,
            skeleton: None,
            amc_fps: 120.0,
            sample_fps: None,
            bones: BoneSet::default(),
        }
    }
}

impl LoadOptions {
    /// What reading a file needs of these options.
    pub fn read_options(&self) -> ReadOptions {
        ReadOptions {
            skeleton: self.skeleton.clone(),
            amc_fps: self.amc_fps,
            sample_fps: self.sample_fps,
        }
    }
}

/// A motion ready to search: its rig and frames, the 14-joint mapping, the curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    pub motion: Motion,
    pub mapping: JointMapping,
    pub curves: BoneAngleCurves,
    pub up_axis: UpAxis,
    pub label: Option<String>,
}

impl Clip {
    /// Maps a motion onto the 14-joint model and computes its curves.
    pub fn from_motion(motion: Motion, options: &LoadOptions) -> Result<Self, LoadError> {
        let path = motion.source.clone();
        let mapping = map_joints(&motion.skeleton, options.mapping.as_ref())
            .map_err(|kind| LoadError::new(&path, None, kind))?;
        let curves =
            BoneAngleCurves::compute(&motion.skeleton, motion.values(), &mapping, &options.bones)
                .map_err(|e| {
                LoadError::new(
                    &path,
                    None,
                    LoadErrorKind::ZeroLengthBone {
                        bone: e.bone,
                        frame: e.frame,
                    },
                )
            })?;
        let up_axis = up_axis(&motion, &mapping);
        Ok(Self {
            motion,
            mapping,
            curves,
            up_axis,
            label: None,
        })
    }

    /// The clip's curves with the heading curves after them (see [`crate::curve::heading`]).
    pub fn with_heading(&self) -> BoneAngleCurves {
        crate::curve::heading::with_heading(&self.curves, &self.motion, &self.mapping, self.up_axis)
    }

    /// The curves a search compares: the bone angles, with the heading curves after them when
    /// `heading`.
    pub fn curves_for(&self, heading: bool) -> BoneAngleCurves {
        if heading {
            self.with_heading()
        } else {
            self.curves.clone()
        }
    }

    /// The file's name (without its folder).
    pub fn file_name(&self) -> String {
        self.motion
            .source
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }
}

/// Reads a motion (a file, or a clip `FILE#NAME` of a file of several) and turns it into a clip.
pub fn load_clip(path: &Path, options: &LoadOptions) -> Result<Clip, LoadError> {
    Clip::from_motion(load_motion(path, &options.read_options())?, options)
}

/// Reads every motion of a file (several for FBX stacks and glTF animations) as clips; the
/// first that fails to map fails the file.
pub fn load_clips(path: &Path, options: &LoadOptions) -> Result<Vec<Clip>, LoadError> {
    load_motions(path, &options.read_options())?
        .into_iter()
        .map(|motion| Clip::from_motion(motion, options))
        .collect()
}
