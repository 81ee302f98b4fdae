//! The command line's commands; `main.rs` only parses arguments and calls these.

pub mod curves_io;
pub mod evaluate;
pub mod experiment;
pub mod inspect;
pub mod query;
pub mod scale;
pub mod synth;

use crate::library::LoadOptions;
use crate::motion::UserMapping;
use std::path::Path;

/// Exit codes: every file loaded, some failed, the command was used wrongly.
pub const EXIT_OK: u8 = 0;
pub const EXIT_SOME_FAILED: u8 = 1;
pub const EXIT_USAGE: u8 = 2;

/// A usage error: printed once, exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// Builds load options from the common flags.
pub fn load_options(
    mapping: Option<&Path>,
    skeleton: Option<&Path>,
    fps: Option<f64>,
) -> Result<LoadOptions, UsageError> {
    let mut options = LoadOptions::default();
    if let Some(path) = mapping {
        let text = std::fs::read_to_string(path)
            .map_err(|e| UsageError(format!("{}: cannot read mapping: {e}", path.display())))?;
        options.mapping = Some(
            UserMapping::parse(&text)
                .map_err(|e| UsageError(format!("{}: {e}", path.display())))?,
        );
    }
    if let Some(path) = skeleton {
        if !path.is_file() {
            return Err(UsageError(format!(
                "{}: no such skeleton file",
                path.display()
            )));
        }
        options.skeleton = Some(path.to_path_buf());
    }
    if let Some(fps) = fps {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(UsageError(format!(
                "--fps {fps}: expected a positive frame rate"
            )));
        }
        options.amc_fps = fps;
    }
    Ok(options)
}
