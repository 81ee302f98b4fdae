//! `mocurve synth OUT_DIR`: writes the procedural demo library (BVH files and labels.csv).

use super::{CliError, EXIT_OK, LoadArgs, load_clips, print_files};
use crate::curve::BoneAngleCurves;
use crate::library::LoadOptions;
use crate::search::IndexParams;
use crate::synth::{DEMO_SEED, demo_library, labels_csv};
use clap::Args;
use std::io::Write;
use std::path::{Path, PathBuf};

/// `mocurve synth OUT [--from DIR [--takes N --minutes M]]`.
#[derive(Args, Debug)]
pub struct SynthCommand {
    /// Folder to write (created; must hold nothing but an earlier demo), or with --from the
    /// .npy or .csv file.
    pub out: PathBuf,
    /// Seed of every random choice (the embedded demo uses the default).
    #[arg(long, default_value_t = DEMO_SEED)]
    pub seed: u64,
    /// Build a large library of curves from the clips of this folder.
    #[arg(long, value_name = "DIR")]
    pub from: Option<PathBuf>,
    /// Variants to write (with --from).
    #[arg(long, default_value_t = 1000, requires = "from")]
    pub count: usize,
    /// Working length of the variants (with --from).
    #[arg(long, default_value_t = 128, requires = "from")]
    pub length: usize,
    /// Write this many long takes of DIR's BVH clips instead (with --from): OUT is a folder
    /// of take_NNN.bvh files and a segments.csv.
    #[arg(long, value_name = "N", requires = "from")]
    pub takes: Option<usize>,
    /// Minutes of each take at least (with --takes).
    #[arg(long, default_value_t = 10.0, requires = "takes")]
    pub minutes: f64,
    #[command(flatten)]
    pub load: LoadArgs,
}

impl SynthCommand {
    pub fn run(&self, out: &mut dyn Write) -> Result<u8, CliError> {
        if let (Some(dir), Some(takes)) = (&self.from, self.takes) {
            let (files, skipped) =
                super::synth_takes::run_takes(dir, takes, self.minutes, self.seed, &self.out)?;
            for why in &skipped {
                eprintln!("mocurve: skipped {why}");
            }
            return print_files(out, &files);
        }
        if let Some(dir) = &self.from {
            let options = self.load.options()?;
            let files = run_from(dir, self.count, self.length, self.seed, &options, &self.out)?;
            return print_files(out, &files);
        }
        let count = run(&self.out, self.seed)?;
        writeln!(
            out,
            "wrote {count} clips and labels.csv to {}",
            self.out.display()
        )
        .map_err(CliError::stdout)?;
        Ok(EXIT_OK)
    }
}

/// Writes the demo library generated from `seed` into `out` (created if missing); returns the
/// number of clips written. Refuses to write into a folder that holds other files.
pub fn run(out: &Path, seed: u64) -> Result<usize, CliError> {
    let clips = demo_library(seed);
    let ours: Vec<String> = clips
        .iter()
        .map(|c| c.file.clone())
        .chain(["labels.csv".to_string()])
        .collect();
    prepare_folder(out, &ours, "synth")?;
    let fail = CliError::io("write into", out);
    for clip in &clips {
        std::fs::write(out.join(&clip.file), &clip.bvh).map_err(&fail)?;
    }
    std::fs::write(out.join("labels.csv"), labels_csv(&clips)).map_err(&fail)?;
    Ok(clips.len())
}

/// Creates `out` (if missing) for `command` to write the files `ours` into; refuses a folder
/// that holds any other file, so that nothing of the user's is overwritten or mixed in.
pub(super) fn prepare_folder(out: &Path, ours: &[String], command: &str) -> Result<(), CliError> {
    let fail = CliError::io("write into", out);
    std::fs::create_dir_all(out).map_err(&fail)?;
    for entry in std::fs::read_dir(out).map_err(&fail)? {
        let name = entry
            .map_err(&fail)?
            .file_name()
            .to_string_lossy()
            .to_string();
        if !ours.contains(&name) {
            return Err(CliError::usage(format!(
                "{}: holds {name}, which {command} did not write; choose an empty folder",
                out.display()
            )));
        }
    }
    Ok(())
}

/// The curves of every clip of `dir`, for the variant generator; skipped files are reported.
pub fn sources(
    dir: &Path,
    options: &LoadOptions,
) -> Result<(Vec<BoneAngleCurves>, Vec<String>), CliError> {
    let library = load_clips(dir, options)?;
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
    options: &LoadOptions,
    out: &Path,
) -> Result<Vec<PathBuf>, CliError> {
    use crate::synth::variants::{VariantParams, variant};
    IndexParams {
        length,
        ..IndexParams::default()
    }
    .validate()?;
    if count == 0 {
        return Err(CliError::usage("--count must be at least 1"));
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
