//! `mocurve synth OUT_DIR`: writes the procedural demo library (BVH files and labels.csv).

use super::UsageError;
use crate::synth::{demo_library, labels_csv};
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

/// The curves of every clip of `dir`, for the variant generator; skipped files are reported.
pub fn sources(
    dir: &Path,
    options: &crate::library::LoadOptions,
) -> Result<(Vec<crate::curve::BoneAngleCurves>, Vec<String>), UsageError> {
    let library = crate::library::Library::load(dir, options, &|_| {});
    for failure in &library.failures {
        eprintln!("mocurve: skipped {}", failure.error);
    }
    if library.clips.is_empty() {
        return Err(UsageError(format!("{}: no motion loaded", dir.display())));
    }
    let names = library.clips.iter().map(|c| c.file_name()).collect();
    Ok((library.clips.into_iter().map(|c| c.curves).collect(), names))
}

/// `mocurve synth --from DIR --count N OUT.npy`: `count` variants of the clips of `dir`
/// (resampled, cropped, time-warped, mixed, noised; see [`crate::synth::variants`]) written as
/// curves (`.npy` with its `.files.txt`, or CSV), readable by `knn` and by peers.
pub fn run_from(
    dir: &Path,
    count: usize,
    length: usize,
    seed: u64,
    options: &crate::library::LoadOptions,
    out: &Path,
) -> Result<Vec<std::path::PathBuf>, UsageError> {
    use crate::synth::variants::{VariantParams, variant};
    if length < 2 {
        return Err(UsageError("--length must be at least 2".into()));
    }
    if count == 0 {
        return Err(UsageError("--count must be at least 1".into()));
    }
    let (clips, files) = sources(dir, options)?;
    let params = VariantParams {
        length,
        ..VariantParams::default()
    };
    let names = clips
        .first()
        .map(|c| c.names().to_vec())
        .unwrap_or_default();
    let mut set = super::curves_io::CurveSet {
        files: Vec::with_capacity(count),
        names,
        length,
        values: Vec::with_capacity(count * length * 10),
    };
    for i in 0..count as u64 {
        let Some((curves, from)) = variant(&clips, i, seed, &params) else {
            continue;
        };
        let source = files.get(from).map_or("?", String::as_str);
        set.files.push(format!("variant_{i:06}_of_{source}"));
        for k in 0..curves.curve_count() {
            set.values.extend_from_slice(curves.curve(k));
        }
    }
    super::curves_io::write(&set, out)
}
