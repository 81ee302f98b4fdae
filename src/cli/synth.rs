//! `mocurve synth OUT_DIR`: writes the procedural demo library (BVH files and labels.csv).

use super::UsageError;
use crate::motion::synth::{demo_library, labels_csv};
use std::path::Path;

/// Writes the demo library generated from `seed` into `out` (created if missing); returns the
/// number of clips written. Refuses to write into a folder that holds other files.
pub fn run(out: &Path, seed: u64) -> Result<usize, UsageError> {
    let clips = demo_library(seed);
    let fail = |e: std::io::Error| UsageError(format!("{}: {e}", out.display()));
    std::fs::create_dir_all(out).map_err(fail)?;
    let ours: Vec<String> = clips
        .iter()
        .map(|c| c.file.clone())
        .chain(["labels.csv".to_string()])
        .collect();
    for entry in std::fs::read_dir(out).map_err(fail)? {
        let name = entry
            .map_err(fail)?
            .file_name()
            .to_string_lossy()
            .to_string();
        if !ours.contains(&name) {
            return Err(UsageError(format!(
                "{}: holds {name}, which synth did not write; choose an empty folder",
                out.display()
            )));
        }
    }
    for clip in &clips {
        std::fs::write(out.join(&clip.file), &clip.bvh).map_err(fail)?;
    }
    std::fs::write(out.join("labels.csv"), labels_csv(&clips)).map_err(fail)?;
    Ok(clips.len())
}
