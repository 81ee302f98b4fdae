//! The command line's error: what went wrong, the exit code it earns, and (through
//! `std::error::Error::source`) the chain of causes the binary prints once.

use crate::library::cache::{IndexFileError, OpenError};
use crate::motion::{LoadError, LoadErrorKind};
use crate::search::SearchError;
use std::path::{Path, PathBuf};

/// Exit code: the command did everything it was asked.
pub const EXIT_OK: u8 = 0;
/// Exit code: some inputs failed (named on stderr or in the output); the rest were done.
pub const EXIT_SOME_FAILED: u8 = 1;
/// Exit code: the command was used wrongly, or a parameter or input cannot work.
pub const EXIT_USAGE: u8 = 2;
/// Exit code: reading or writing a file failed (the message names the file).
pub const EXIT_IO: u8 = 3;

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Arguments that cannot work together, or an input that does not fit the command.
    #[error("{0}")]
    Usage(String),
    /// A parameter the engine refused.
    #[error(transparent)]
    Parameter(#[from] SearchError),
    /// A motion file that could not be loaded (the error names file and line).
    #[error(transparent)]
    Load(#[from] LoadError),
    /// The feature index refused the parameters.
    #[error(transparent)]
    Open(#[from] OpenError),
    /// A saved index that cannot be used (the error names the file).
    #[error(transparent)]
    Index(#[from] IndexFileError),
    /// Reading or writing a file failed.
    #[error("cannot {action} {}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl CliError {
    /// A usage error with this message.
    pub fn usage(message: impl Into<String>) -> Self {
        Self::Usage(message.into())
    }

    /// A function turning an I/O error on `path` into a `CliError` (for `map_err`).
    pub fn io<'a>(action: &'static str, path: &'a Path) -> impl Fn(std::io::Error) -> Self + 'a {
        move |source| Self::Io {
            action,
            path: path.to_path_buf(),
            source,
        }
    }

    /// An error writing the command's output to standard output.
    pub fn stdout(source: std::io::Error) -> Self {
        Self::Io {
            action: "write to",
            path: PathBuf::from("standard output"),
            source,
        }
    }

    /// The exit code this error earns: 3 when a file could not be read or written, else 2.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Io { .. } | Self::Index(_) => EXIT_IO,
            Self::Load(e) if matches!(e.kind, LoadErrorKind::Io(_)) => EXIT_IO,
            _ => EXIT_USAGE,
        }
    }

    /// True when the output was closed by its reader (e.g. `| head`): nothing to report.
    pub fn is_broken_pipe(&self) -> bool {
        matches!(self, Self::Io { source, .. } if source.kind() == std::io::ErrorKind::BrokenPipe)
    }
}
