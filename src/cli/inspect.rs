//! `mocurve inspect`: what each motion file holds, as a table or as JSON.

use super::{CliError, EXIT_OK, EXIT_SOME_FAILED, LoadArgs};
use crate::library::motion_files;
use crate::library::{Clip, Library, LoadFailure, LoadOptions, LoadProgress};
use clap::Args;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

/// Summary of one curve.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CurveSummary {
    pub bone: String,
    pub min_deg: f64,
    pub max_deg: f64,
    pub mean_deg: f64,
}

/// What `inspect` says of one file.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct InspectRecord {
    pub file: String,
    pub format: Option<&'static str>,
    pub frames: Option<usize>,
    pub frame_time_secs: Option<f64>,
    pub joints: Option<usize>,
    pub up_axis: Option<String>,
    pub mapping: Option<BTreeMap<String, String>>,
    pub curves: Vec<CurveSummary>,
    pub error: Option<String>,
}

impl InspectRecord {
    pub fn from_clip(clip: &Clip) -> Self {
        let skeleton = &clip.motion.skeleton;
        let curves = (0..clip.curves.curve_count())
            .map(|k| {
                let c = clip.curves.curve(k);
                let (min, max, sum) = c.iter().fold(
                    (f64::INFINITY, f64::NEG_INFINITY, 0.0),
                    |(lo, hi, s), &v| (lo.min(v), hi.max(v), s + v),
                );
                CurveSummary {
                    bone: clip.curves.names().get(k).cloned().unwrap_or_default(),
                    min_deg: min,
                    max_deg: max,
                    mean_deg: sum / c.len().max(1) as f64,
                }
            })
            .collect();
        Self {
            file: clip.motion.source.display().to_string(),
            format: Some(clip.motion.format.name()),
            frames: Some(clip.motion.frame_count()),
            frame_time_secs: Some(clip.motion.frame_time_secs),
            joints: Some(skeleton.joints.iter().filter(|j| !j.end_site).count()),
            up_axis: Some(clip.up_axis.to_string()),
            mapping: Some(
                clip.mapping
                    .describe(skeleton)
                    .into_iter()
                    .map(|(joint, name)| (joint.name().to_string(), name))
                    .collect(),
            ),
            curves,
            error: None,
        }
    }

    pub fn from_failure(failure: &LoadFailure) -> Self {
        Self::failed(&failure.file, failure.to_string())
    }

    fn failed(file: &std::path::Path, error: String) -> Self {
        Self {
            file: file.display().to_string(),
            format: None,
            frames: None,
            frame_time_secs: None,
            joints: None,
            up_axis: None,
            mapping: None,
            curves: Vec::new(),
            error: Some(error),
        }
    }
}

/// `mocurve inspect PATH...`.
#[derive(Args, Debug)]
pub struct InspectCommand {
    /// Files (.bvh, .amc, .fbx, .glb, .gltf; FILE#NAME for one animation of several) or
    /// folders (searched recursively).
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Print JSON: one object per file.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

impl InspectCommand {
    pub fn run(&self, out: &mut dyn Write) -> Result<u8, CliError> {
        let options = self.load.options()?;
        let records = inspect_paths(&self.paths, &options);
        print(&records, self.json, out).map_err(CliError::stdout)
    }
}

/// Loads every path (files and folders) and returns one record per motion file, in order.
pub fn inspect_paths(paths: &[PathBuf], options: &LoadOptions) -> Vec<InspectRecord> {
    let show_progress = std::io::stderr().is_terminal();
    let progress = |p: &LoadProgress| {
        if show_progress && p.total > 1 {
            eprint!("\rloading {}/{}", p.done, p.total);
            if p.done == p.total {
                eprint!("\r\x1b[K");
            }
        }
    };
    let mut records = Vec::new();
    for path in paths {
        let library = Library::load(path, options, &progress);
        let mut entries: Vec<InspectRecord> = library
            .clips
            .iter()
            .map(InspectRecord::from_clip)
            .chain(library.failures.iter().map(InspectRecord::from_failure))
            .collect();
        entries.sort_by(|a, b| a.file.cmp(&b.file));
        if entries.is_empty() && motion_files(path).is_ok_and(|f| f.is_empty()) {
            entries.push(InspectRecord::failed(
                path,
                crate::library::no_motion_files(path),
            ));
        }
        records.extend(entries);
    }
    records
}

/// Prints the records as JSON or as a readable table; returns the exit code.
pub fn print(records: &[InspectRecord], json: bool, out: &mut dyn Write) -> std::io::Result<u8> {
    if json {
        serde_json::to_writer_pretty(&mut *out, records).map_err(std::io::Error::other)?;
        writeln!(out)?;
    } else {
        for record in records {
            if let Some(error) = &record.error {
                writeln!(out, "{}\n  error: {error}\n", record.file)?;
                continue;
            }
            let frames = record.frames.unwrap_or(0);
            let dt = record.frame_time_secs.unwrap_or(0.0);
            writeln!(
                out,
                "{}\n  {} · {} frames · {:.1} fps · {:.2} s · {} joints · up {}",
                record.file,
                record.format.unwrap_or("?"),
                frames,
                if dt > 0.0 { 1.0 / dt } else { 0.0 },
                frames as f64 * dt,
                record.joints.unwrap_or(0),
                record.up_axis.as_deref().unwrap_or("?"),
            )?;
            if let Some(mapping) = &record.mapping {
                let pairs: Vec<String> = mapping.iter().map(|(k, v)| format!("{k}={v}")).collect();
                writeln!(out, "  mapping: {}", pairs.join(", "))?;
            }
            writeln!(
                out,
                "  {:<12} {:>8} {:>8} {:>8}",
                "curve", "min°", "max°", "mean°"
            )?;
            for c in &record.curves {
                writeln!(
                    out,
                    "  {:<12} {:>8.1} {:>8.1} {:>8.1}",
                    c.bone, c.min_deg, c.max_deg, c.mean_deg
                )?;
            }
            writeln!(out)?;
        }
    }
    let failed = records.iter().filter(|r| r.error.is_some()).count();
    if failed > 0 && !json {
        writeln!(out, "{failed} of {} files failed", records.len())?;
    }
    Ok(if failed > 0 {
        EXIT_SOME_FAILED
    } else {
        EXIT_OK
    })
}
