//! From a file on disk to a motion: reading (size-limited, text only), BVH and ASF/AMC parsing,
//! `.asf` discovery for AMC files; and the up axis of a mapped motion.

use super::error::{LoadError, LoadErrorKind};
use super::kinematics::pose_frame;
use super::mapping::{CanonicalJoint, JointMapping};
use super::text::as_text;
use super::{Motion, MotionFormat, acclaim, bvh};
use glam::DVec3;
use std::fmt;
use std::path::{Path, PathBuf};

/// Files larger than this are refused before they are read.
pub const MAX_FILE_BYTES: u64 = 4 << 30;

/// How motion files are read: what AMC files need besides their own text.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadOptions {
    /// The ASF skeleton for AMC files (else found beside them).
    pub skeleton: Option<PathBuf>,
    /// Frame rate of AMC files, which carry none.
    pub amc_fps: f64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            skeleton: None,
            amc_fps: 120.0,
        }
    }
}

/// The world axis closest to root -> chest in the first frame, with its sign.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UpAxis {
    /// 0 = x, 1 = y, 2 = z.
    pub axis: usize,
    pub positive: bool,
}

impl UpAxis {
    pub fn from_vector(v: DVec3) -> Self {
        let a = v.abs();
        let axis = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        Self {
            axis,
            positive: v[axis] >= 0.0,
        }
    }

    /// The unit vector of this axis.
    pub fn vector(self) -> DVec3 {
        let mut v = DVec3::ZERO;
        v[self.axis] = if self.positive { 1.0 } else { -1.0 };
        v
    }
}

impl fmt::Display for UpAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sign = if self.positive { '+' } else { '-' };
        let name = ["x", "y", "z"].get(self.axis).copied().unwrap_or("?");
        write!(f, "{sign}{name}")
    }
}

fn read_file(path: &Path) -> Result<Vec<u8>, LoadError> {
    let io = |e: std::io::Error| LoadError::new(path, None, LoadErrorKind::Io(e.to_string()));
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > MAX_FILE_BYTES {
        return Err(LoadError::new(
            path,
            None,
            LoadErrorKind::Io(format!(
                "file of {size} bytes is larger than {MAX_FILE_BYTES}"
            )),
        ));
    }
    let bytes = std::fs::read(path).map_err(io)?;
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(LoadError::new(path, None, LoadErrorKind::Empty));
    }
    Ok(bytes)
}

/// Parses BVH text as if it came from `source`.
pub fn parse_bvh_text(source: &Path, text: &str) -> Result<Motion, LoadError> {
    let data = bvh::parse(text).map_err(|e| e.in_file(source))?;
    Ok(Motion::new(
        source.to_path_buf(),
        MotionFormat::Bvh,
        data.skeleton,
        data.frame_time_secs,
        data.values,
    ))
}

/// Finds the skeleton of an AMC file: the one `.asf` in its folder, else the `.asf` whose stem
/// begins the AMC's stem (`02.asf` for `02_01.amc`), the longest such stem first.
pub fn find_skeleton(amc: &Path) -> Option<PathBuf> {
    let folder = amc.parent().unwrap_or(Path::new("."));
    let folder = if folder.as_os_str().is_empty() {
        Path::new(".")
    } else {
        folder
    };
    let mut asfs: Vec<PathBuf> = std::fs::read_dir(folder)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| has_extension(p, "asf"))
        .collect();
    asfs.sort();
    if asfs.len() == 1 {
        return asfs.pop();
    }
    let stem = amc.file_stem()?.to_string_lossy().to_lowercase();
    asfs.into_iter()
        .filter(|p| {
            p.file_stem()
                .is_some_and(|s| stem.starts_with(&s.to_string_lossy().to_lowercase()))
        })
        .max_by_key(|p| p.file_stem().map_or(0, |s| s.len()))
}

pub fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension()
        .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case(ext))
}

/// Parses an ASF skeleton and an AMC motion held in memory, as if they came from `asf_path` and
/// `amc_path` (for tools and fuzzing; files go through [`load_motion`]).
pub fn parse_acclaim_text(
    asf_path: &Path,
    asf_text: &str,
    amc_path: &Path,
    amc_text: &str,
    fps: f64,
) -> Result<Motion, LoadError> {
    let asf = acclaim::parse_asf(asf_text).map_err(|e| e.in_file(asf_path))?;
    let rig = asf.rig().map_err(|e| e.in_file(asf_path))?;
    let values = rig.parse_amc(amc_text).map_err(|e| e.in_file(amc_path))?;
    let fps = if fps.is_finite() && fps > 0.0 {
        fps
    } else {
        120.0
    };
    Ok(Motion::new(
        amc_path.to_path_buf(),
        MotionFormat::AsfAmc,
        rig.skeleton,
        1.0 / fps,
        values,
    ))
}

/// Reads an ASF/AMC pair.
fn load_acclaim(amc_path: &Path, options: &ReadOptions) -> Result<Motion, LoadError> {
    let asf_path = match &options.skeleton {
        Some(p) => p.clone(),
        None => find_skeleton(amc_path).ok_or_else(|| {
            LoadError::new(
                amc_path,
                None,
                LoadErrorKind::Skeleton(
                    "no skeleton (.asf) found beside this AMC file; pass --skeleton FILE".into(),
                ),
            )
        })?,
    };
    let asf_bytes = read_file(&asf_path)?;
    let asf_text = as_text(&asf_bytes).map_err(|e| e.in_file(&asf_path))?;
    let amc_bytes = read_file(amc_path)?;
    let amc_text = as_text(&amc_bytes).map_err(|e| e.in_file(amc_path))?;
    parse_acclaim_text(&asf_path, asf_text, amc_path, amc_text, options.amc_fps)
}

/// Reads a motion file (`.bvh`, or `.amc` with its `.asf`).
pub fn load_motion(path: &Path, options: &ReadOptions) -> Result<Motion, LoadError> {
    if has_extension(path, "amc") {
        return load_acclaim(path, options);
    }
    if !has_extension(path, "bvh") {
        return Err(LoadError::new(path, None, LoadErrorKind::UnsupportedFormat));
    }
    let bytes = read_file(path)?;
    let text = as_text(&bytes).map_err(|e| e.in_file(path))?;
    parse_bvh_text(path, text)
}

/// The axis closest to root -> chest in the first frame.
pub fn up_axis(motion: &Motion, mapping: &JointMapping) -> UpAxis {
    let mut positions = Vec::new();
    let mut rotations = Vec::new();
    pose_frame(
        &motion.skeleton,
        motion.frame(0),
        &mut positions,
        &mut rotations,
    );
    UpAxis::from_vector(
        mapping.position(CanonicalJoint::Chest, &positions)
            - mapping.position(CanonicalJoint::Root, &positions),
    )
}
