//! `mocurve synth --from DIR --takes N --minutes M OUT_DIR`: long takes for the subsequence
//! search's tests and benchmarks, from the real BVH clips of DIR: the clips of the first clip's
//! rig (joint names, hierarchy and channels; others are skipped and listed), in an order drawn
//! with the seed (a new order each time the clips are used up), one after another into N
//! takes of at least M minutes each at the clips' frame rate, each written as BVH with the
//! first clip's offsets, and a `segments.csv` labelling every clip's frames (its label from the
//! labels.csv of its folder, else its file stem). The clips go in as they are (the variants of
//! `synth --from` are curves, which BVH cannot carry).

use super::CliError;
use crate::library::folder::motion_files;
use crate::library::labels::read_labels;
use crate::motion::Motion;
use crate::motion::load::parse_bvh_text;
use crate::motion::skeleton::{Channel, Skeleton};
use crate::rng::SplitMix64;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What must match for clips to be written into one take: per joint its name, parent, channels
/// and whether it is an end site.
type Layout = Vec<(String, Option<usize>, Vec<Channel>, bool)>;

fn layout(skeleton: &Skeleton) -> Layout {
    skeleton
        .joints
        .iter()
        .map(|j| (j.name.clone(), j.parent, j.channels.clone(), j.end_site))
        .collect()
}

/// The clips of one rig and one frame rate, with their labels; and why others were left out.
struct Sources {
    clips: Vec<(String, Motion)>,
    skipped: Vec<String>,
}

fn sources(dir: &Path) -> Result<Sources, CliError> {
    let files = motion_files(dir).map_err(CliError::Load)?;
    let mut labels: std::collections::HashMap<PathBuf, std::collections::HashMap<String, String>> =
        std::collections::HashMap::new();
    let mut clips: Vec<(String, Motion)> = Vec::new();
    let mut skipped = Vec::new();
    for path in files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("bvh")))
    {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) => {
                skipped.push(format!("{}: {e}", path.display()));
                continue;
            }
        };
        let motion = match parse_bvh_text(path, &text) {
            Ok(m) => m,
            Err(e) => {
                skipped.push(e.to_string());
                continue;
            }
        };
        if let Some((_, first)) = clips.first() {
            if layout(&first.skeleton) != layout(&motion.skeleton) {
                skipped.push(format!(
                    "{}: another rig than the first clip's",
                    path.display()
                ));
                continue;
            }
            if (first.frame_time_secs - motion.frame_time_secs).abs() > 1e-9 {
                skipped.push(format!(
                    "{}: another frame rate than the first clip's",
                    path.display()
                ));
                continue;
            }
        }
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let stem = path
            .file_stem()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let folder = path.parent().unwrap_or(dir).to_path_buf();
        let folder_labels = labels.entry(folder).or_insert_with_key(|f| read_labels(f));
        let label = folder_labels.get(&name).cloned().unwrap_or(stem);
        clips.push((label, motion));
    }
    Ok(Sources { clips, skipped })
}

/// Writes the takes and their segments.csv into `out` (created; it must not hold other files);
/// returns the files written and the clips left out.
pub fn run_takes(
    dir: &Path,
    takes: usize,
    minutes: f64,
    seed: u64,
    out: &Path,
) -> Result<(Vec<PathBuf>, Vec<String>), CliError> {
    if takes == 0 || takes > 10_000 {
        return Err(CliError::usage("--takes must lie in 1..=10000"));
    }
    if !(minutes.is_finite() && minutes > 0.0 && minutes <= 24.0 * 60.0) {
        return Err(CliError::usage(
            "--minutes must be a number above 0, at most a day",
        ));
    }
    let Sources { clips, skipped } = sources(dir)?;
    let Some((_, first)) = clips.first() else {
        return Err(CliError::usage(format!(
            "{}: no BVH clip to build takes from",
            dir.display()
        )));
    };
    let names: Vec<String> = (0..takes)
        .map(|t| format!("take_{:03}.bvh", t + 1))
        .collect();
    let ours: Vec<String> = names
        .iter()
        .cloned()
        .chain(["segments.csv".to_string()])
        .collect();
    super::synth::prepare_folder(out, &ours, "synth --takes")?;
    let wanted = (minutes * 60.0 / first.frame_time_secs).ceil() as usize;
    let mut rng = SplitMix64::new(seed);
    let mut order: Vec<usize> = Vec::new();
    let mut segments = String::from("file,start_frame,end_frame,label\n");
    let mut written = Vec::new();
    let fail = CliError::io("write into", out);
    for name in &names {
        let mut values: Vec<f64> = Vec::new();
        let mut frames = 0;
        while frames < wanted {
            if order.is_empty() {
                order = rng.permutation(clips.len());
            }
            let Some(c) = order.pop() else { break };
            let (label, motion) = &clips[c];
            let count = motion.frame_count();
            values.extend_from_slice(motion.values());
            let _ = writeln!(segments, "{name},{frames},{},{label}", frames + count);
            frames += count;
        }
        let take = Motion::new(
            out.join(name),
            first.format,
            first.skeleton.clone(),
            first.frame_time_secs,
            values,
        );
        std::fs::write(out.join(name), take.to_bvh()).map_err(&fail)?;
        written.push(out.join(name));
    }
    std::fs::write(out.join("segments.csv"), segments).map_err(&fail)?;
    written.push(out.join("segments.csv"));
    Ok((written, skipped))
}
