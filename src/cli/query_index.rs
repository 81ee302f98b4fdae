//! `mocurve query --index FILE`: a saved index searched directly. The header, the motions'
//! identity and the first-pass table are read at open; each motion's curves when the scan
//! first visits it (so a cold query reads a fraction of the file).

use super::CliError;
use super::query::{IndexInfo, Opened, Query, QueryCommand, QueryReport};
use crate::curve::mirror::mirrored;
use crate::library::cache::IndexFile;
use crate::library::{LoadOptions, load_clip};
use crate::search::{BoundMode, MotionFeatures, SearchError};
use std::path::Path;
use std::time::Instant;

/// Opens `file`, scans it for the query and reports (see [`QueryCommand::report`]).
pub(super) fn report(
    command: &QueryCommand,
    file: &Path,
    options: &LoadOptions,
) -> Result<(QueryReport, u8), CliError> {
    let started = Instant::now();
    let simplified = matches!(
        command.bound,
        BoundMode::Lowe | BoundMode::LoweSeg | BoundMode::LowePaper
    );
    let saved = IndexFile::open(file, simplified)?;
    let open_ms = started.elapsed().as_secs_f64() * 1e3;
    let params = saved.header.params;
    let opened = Opened {
        files: saved.files,
        labels: saved.labels,
        failures: Vec::new(),
        index: saved.index,
        index_info: Some(IndexInfo {
            reused: saved.frames.len(),
            parsed: 0,
            rebuilt: None,
            file: Some(file.display().to_string()),
            file_bytes: Some(saved.file_bytes),
            motions_read: None,
        }),
    };
    if opened.index.is_empty() {
        return Err(CliError::usage(format!(
            "{}: {}",
            file.display(),
            SearchError::EmptyLibrary
        )));
    }
    let query = match (command.query_motion, &command.query) {
        (Some(n), _) => motion_query(command, &opened, n, params.length)?,
        (None, Some(path)) => file_query(command, &opened, path, options, &params)?,
        (None, None) => return Err(CliError::usage("--query FILE or --query-motion N")),
    };
    let (mut report, code) = command.answer(&opened, &query, params, open_ms)?;
    if let Some(error) = opened.index.motions.load_error() {
        return Err(CliError::Io {
            action: "read the index",
            path: file.to_path_buf(),
            source: std::io::Error::other(error),
        });
    }
    if let Some(info) = report.stats.index.as_mut() {
        info.motions_read = Some(opened.index.motions.capacity());
    }
    Ok((report, code))
}

/// Motion `n` of the index as the query.
fn motion_query(
    command: &QueryCommand,
    opened: &Opened,
    n: usize,
    length: usize,
) -> Result<Query, CliError> {
    let count = opened.index.len();
    let features = opened.index.motions.get(n).cloned().ok_or_else(|| {
        CliError::usage(format!(
            "--query-motion {n}: the index has {count} motions (0 to {})",
            count.saturating_sub(1)
        ))
    })?;
    let image = command.mirror.then(|| {
        let names = opened.index.curve_names.clone();
        let curves: Vec<Vec<f64>> = features.curves.iter().map(|c| c.values.clone()).collect();
        crate::curve::BoneAngleCurves::from_curves(names, &curves)
            .map(|c| MotionFeatures::from_resampled(&mirrored(&c), &opened.index.params))
    });
    Ok(Query {
        features,
        image: image.flatten(),
        exclude: if command.include_self {
            Vec::new()
        } else {
            vec![n]
        },
        name: opened
            .files
            .get(n)
            .map_or_else(|| format!("motion {n}"), |f| f.display().to_string()),
        frames: [0, length],
    })
}

/// A motion file (or frames of one) as the query, at the index's parameters.
fn file_query(
    command: &QueryCommand,
    opened: &Opened,
    path: &Path,
    options: &LoadOptions,
    params: &crate::search::IndexParams,
) -> Result<Query, CliError> {
    let clip = load_clip(path, options)?;
    let frames = clip.curves.len();
    let (start, end) = command.query_frames.unwrap_or((0, frames));
    if start >= end || end > frames || end - start < 2 {
        return Err(SearchError::QueryRange { start, end, frames }.into());
    }
    let curves = command.curves_of(&clip).slice(start..end);
    if curves.names() != opened.index.curve_names.as_slice() {
        return Err(SearchError::CurveMismatch {
            query: curves.names().join(","),
            library: opened.index.curve_names.join(","),
        }
        .into());
    }
    Ok(Query {
        features: MotionFeatures::new(&curves, params),
        image: command
            .mirror
            .then(|| MotionFeatures::new(&mirrored(&curves), params)),
        exclude: command.exclude_file(opened, path),
        name: path.display().to_string(),
        frames: [start, end],
    })
}
