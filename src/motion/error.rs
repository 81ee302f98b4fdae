//! Typed load errors that name the file and, where there is one, the line.

use std::fmt;
use std::path::{Path, PathBuf};

/// Why a motion file could not be turned into a motion.
#[derive(Debug, Clone, PartialEq, thiserror::Error, serde::Serialize, serde::Deserialize)]
pub enum LoadErrorKind {
    #[error("cannot read: {0}")]
    Io(String),
    #[error("not a text file (a binary byte at offset {byte})")]
    NotText { byte: usize },
    #[error("empty file")]
    Empty,
    #[error("expected {expected}, found {found}")]
    Syntax { expected: String, found: String },
    #[error("unexpected end of file: expected {expected}")]
    UnexpectedEof { expected: String },
    #[error("not a number: {token}")]
    BadNumber { token: String },
    #[error("not a finite number: {token}")]
    NonFinite { token: String },
    #[error("CHANNELS {count}: a joint has 3 or 6 channels")]
    ChannelCount { count: String },
    #[error("unknown channel {name}")]
    UnknownChannel { name: String },
    #[error("duplicate channel {name}")]
    DuplicateChannel { name: String },
    #[error("unbalanced braces: {0}")]
    UnbalancedBraces(String),
    #[error("no ROOT joint in the HIERARCHY")]
    NoRoot,
    #[error("too many joints (more than {limit})")]
    TooManyJoints { limit: usize },
    #[error("Frames: {value}: expected a frame count of at least 1")]
    BadFrameCount { value: String },
    #[error("Frame Time: {value}: expected a positive number of seconds")]
    BadFrameTime { value: String },
    #[error("frame line has {found} values, the hierarchy declares {expected}")]
    ValueCount { expected: usize, found: usize },
    #[error("truncated motion: Frames: declares {declared}, the file has {found}")]
    MissingFrames { declared: u64, found: u64 },
    #[error("more frame lines than Frames: declares ({declared})")]
    ExtraFrames { declared: u64 },
    #[error("no frames")]
    NoFrames,
    #[error("missing section {section}")]
    MissingSection { section: String },
    #[error("bone {name} is not in the skeleton")]
    UnknownBone { name: String },
    #[error("bone {name} is defined twice")]
    DuplicateBone { name: String },
    #[error("{0}")]
    Skeleton(String),
    #[error("bone {bone} has zero length in frame {frame}")]
    ZeroLengthBone { bone: String, frame: usize },
    #[error(
        "incomplete joint mapping: missing {}; the clip's joints are: {} (name them with \
         --mapping FILE, or in the explorer's View > Rig hierarchy on a clip of the same rig)",
        missing.join(", "),
        joints.join(", ")
    )]
    IncompleteMapping {
        missing: Vec<String>,
        joints: Vec<String>,
    },
    #[error("mapping names joint {name}, which the clip does not have; the clip's joints are: {}", joints.join(", "))]
    MappedJointMissing { name: String, joints: Vec<String> },
    #[error("bad mapping file: {0}")]
    MappingFile(String),
    #[error("unsupported file type (expected .bvh, .amc, .fbx, .glb or .gltf)")]
    UnsupportedFormat,
    #[error("not a valid {format} file: {message}")]
    Malformed { format: String, message: String },
    #[error("no skeletal animation in the file{}", if detail.is_empty() { String::new() } else { format!(" ({detail})") })]
    NoAnimation { detail: String },
    #[error("the file holds {} animations ({}); name one as FILE#NAME", names.len(), names.join(", "))]
    SeveralAnimations { names: Vec<String> },
    #[error("no animation named {name} in the file; it holds: {}", names.join(", "))]
    UnknownAnimation { name: String, names: Vec<String> },
    #[error(
        "animation of {frames} frames x {joints} joints is larger than mocurve reads ({limit} values)"
    )]
    TooLong {
        frames: u64,
        joints: usize,
        limit: u64,
    },
}

/// A load error: what went wrong, in which file, at which line (1-based).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LoadError {
    pub path: PathBuf,
    pub line: Option<usize>,
    pub kind: LoadErrorKind,
}

impl LoadError {
    pub fn new(path: &Path, line: Option<usize>, kind: LoadErrorKind) -> Self {
        Self {
            path: path.to_path_buf(),
            line,
            kind,
        }
    }
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}", self.path.display(), line, self.kind),
            None => write!(f, "{}: {}", self.path.display(), self.kind),
        }
    }
}

impl std::error::Error for LoadError {}

/// An error inside a parser before it knows the file's path.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ParseError {
    pub line: Option<usize>,
    pub kind: LoadErrorKind,
}

impl ParseError {
    pub fn at(line: usize, kind: LoadErrorKind) -> Self {
        Self {
            line: Some(line),
            kind,
        }
    }

    pub fn in_file(self, path: &Path) -> LoadError {
        LoadError::new(path, self.line, self.kind)
    }
}

/// A syntax error at a line: what was expected, and (an excerpt of) what was found.
pub(crate) fn syntax(line: usize, expected: &str, found: &str) -> ParseError {
    ParseError::at(
        line,
        LoadErrorKind::Syntax {
            expected: expected.into(),
            found: excerpt(found),
        },
    )
}

/// Shortens a token for an error message, so a 50 MB token does not become a 50 MB message.
pub(crate) fn excerpt(token: &str) -> String {
    const MAX: usize = 40;
    if token.len() <= MAX {
        return token.to_string();
    }
    let mut end = MAX;
    while !token.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}... ({} bytes)", &token[..end], token.len())
}
