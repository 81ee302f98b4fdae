//! From a file on disk to motions: reading (size-limited; text as UTF-8, else Latin-1), BVH,
//! ASF/AMC, FBX and glTF, clip paths (`FILE#NAME`),
//! `.asf` discovery for AMC files; and the up axis of a mapped motion.

use super::error::{LoadError, LoadErrorKind};
use super::kinematics::pose_frame;
use super::mapping::{CanonicalJoint, JointMapping};
use super::text::as_text;
use super::{Motion, MotionFormat, acclaim, bvh, fbx, gltf};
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
    /// The rate FBX and glTF animations are sampled at (else the file's own: FBX's time mode,
    /// glTF's regular keys, else 30 fps).
    pub sample_fps: Option<f64>,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            skeleton: None,
            amc_fps: 120.0,
            sample_fps: None,
        }
    }
}

/// The file extensions mocurve reads, lower case.
pub const MOTION_EXTENSIONS: [&str; 5] = ["bvh", "amc", "fbx", "glb", "gltf"];

/// Whether a path names a motion file mocurve reads (by extension; `.asf` skeletons are found
/// by their AMC files).
pub fn is_motion_file(path: &Path) -> bool {
    MOTION_EXTENSIONS.iter().any(|ext| has_extension(path, ext))
}

/// A clip path as a file and the clip inside it: `walk.glb#Run` is the animation `Run` of
/// `walk.glb` (a path that exists as written is a file, whatever its name).
pub fn split_clip_path(path: &Path) -> (PathBuf, Option<String>) {
    let text = path.to_string_lossy();
    let name_start = text.rfind(['/', '\\']).map_or(0, |i| i + 1);
    // Only a name with a '#' costs a look at the disk.
    match text.get(name_start..).and_then(|name| name.find('#')) {
        Some(hash) if !path.exists() => {
            let at = name_start + hash;
            (
                PathBuf::from(text.get(..at).unwrap_or("")),
                text.get(at + 1..).map(str::to_string),
            )
        }
        _ => (path.to_path_buf(), None),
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
    parse_acclaim_text(&asf_path, &asf_text, amc_path, &amc_text, options.amc_fps)
}

/// Parses an FBX or glTF file held in memory as if it came from `path` (its extension picks
/// the format; a glTF's external buffers are read beside it): one motion per animation.
pub fn parse_binary_motions(
    path: &Path,
    bytes: &[u8],
    options: &ReadOptions,
) -> Result<Vec<Motion>, LoadError> {
    let result = if has_extension(path, "fbx") {
        fbx::parse(path, bytes, options.sample_fps)
    } else {
        gltf::parse(path, bytes, options.sample_fps)
    };
    result.map_err(|kind| LoadError::new(path, None, kind))
}

/// Reads every motion of a file: one for `.bvh` and `.amc` (with its `.asf`), one per
/// animation stack or animation for `.fbx`, `.glb` and `.gltf`, each then named `FILE#NAME`
/// when there are several; for a clip path `FILE#NAME`, that clip alone.
pub fn load_motions(path: &Path, options: &ReadOptions) -> Result<Vec<Motion>, LoadError> {
    if split_clip_path(path).1.is_some() {
        return load_motion(path, options).map(|m| vec![m]);
    }
    if has_extension(path, "amc") {
        return load_acclaim(path, options).map(|m| vec![m]);
    }
    if has_extension(path, "bvh") {
        let bytes = read_file(path)?;
        let text = as_text(&bytes).map_err(|e| e.in_file(path))?;
        return parse_bvh_text(path, &text).map(|m| vec![m]);
    }
    if ["fbx", "glb", "gltf"]
        .iter()
        .any(|e| has_extension(path, e))
    {
        let bytes = read_file(path)?;
        return parse_binary_motions(path, &bytes, options);
    }
    Err(LoadError::new(path, None, LoadErrorKind::UnsupportedFormat))
}

/// Reads one motion: a file's only motion, or the clip `FILE#NAME` names (see
/// [`split_clip_path`]); a file of several animations named without one is an error listing
/// them.
pub fn load_motion(path: &Path, options: &ReadOptions) -> Result<Motion, LoadError> {
    let (file, clip) = split_clip_path(path);
    let mut motions = load_motions(&file, options)?;
    let name_of = |m: &Motion| {
        m.source
            .to_string_lossy()
            .rsplit_once('#')
            .map(|(_, n)| n.to_string())
            .unwrap_or_default()
    };
    match clip {
        Some(name) => match motions.iter().position(|m| name_of(m) == name) {
            Some(at) => Ok(motions.swap_remove(at)),
            None => Err(LoadError::new(
                &file,
                None,
                LoadErrorKind::UnknownAnimation {
                    name,
                    // A file of one animation names none.
                    names: motions
                        .iter()
                        .map(name_of)
                        .filter(|n| !n.is_empty())
                        .collect(),
                },
            )),
        },
        None if motions.len() == 1 => Ok(motions.swap_remove(0)),
        None => Err(LoadError::new(
            &file,
            None,
            LoadErrorKind::SeveralAnimations {
                names: motions.iter().map(name_of).collect(),
            },
        )),
    }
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
