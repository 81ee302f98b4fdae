//! `mocurve query`: the nearest motions to a query clip (or a frame range of one).

use super::{EXIT_OK, EXIT_SOME_FAILED, UsageError};
use crate::library::cache::{CacheError, FeatureCache};
use crate::library::{Library, LoadOptions, load_clip};
use crate::search::{
    BoundMode, CostMode, IndexParams, MotionFeatures, NoSink, QueryKind, ScanOptions, SearchError,
    SearchIndex, scan,
};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Everything `query` was asked.
#[derive(Debug, Clone)]
pub struct QueryArgs {
    pub library: PathBuf,
    pub query: PathBuf,
    pub frames: Option<(usize, usize)>,
    pub kind: QueryKind,
    pub params: IndexParams,
    pub delta: f64,
    pub bound: BoundMode,
    pub cost: CostMode,
    pub threads: usize,
    pub include_self: bool,
    /// Add the heading curves (`curve::heading`) to the ten bone angles.
    pub heading: bool,
    /// Where the feature index lives (None: no index, load every file).
    pub cache_dir: Option<PathBuf>,
}

#[derive(Debug, Serialize)]
pub struct QueryReport {
    pub query: QueryInfo,
    pub params: ParamsInfo,
    pub matches: Vec<MatchInfo>,
    pub stats: StatsInfo,
}

#[derive(Debug, Serialize)]
pub struct QueryInfo {
    pub file: String,
    pub frames: [usize; 2],
}

#[derive(Debug, Serialize)]
pub struct ParamsInfo {
    pub length: usize,
    pub epsilon: f64,
    pub band: usize,
    pub sigma_envelope: f64,
    pub sigma_curve: f64,
    pub delta: f64,
    pub k: Option<usize>,
    pub range: bool,
    pub bound: &'static str,
    pub cost: &'static str,
    pub threads: usize,
    pub include_self: bool,
    pub heading: bool,
}

#[derive(Debug, Serialize)]
pub struct MatchInfo {
    pub rank: usize,
    pub file: String,
    pub label: Option<String>,
    pub distance: f64,
    pub lower_bound: f64,
}

#[derive(Debug, Serialize)]
pub struct StatsInfo {
    pub motions: usize,
    pub full_dtw: usize,
    pub pruned_by_bound: usize,
    pub abandoned: usize,
    pub pruning_power: f64,
    pub elapsed_ms: f64,
    pub exact: bool,
    pub failed_files: Vec<String>,
    /// What the feature index did: null without one.
    pub index: Option<IndexInfo>,
}

#[derive(Debug, Serialize)]
pub struct IndexInfo {
    pub reused: usize,
    pub parsed: usize,
    pub rebuilt: Option<String>,
}

/// Parses `A..B` (end exclusive).
pub fn parse_frames(text: &str) -> Result<(usize, usize), UsageError> {
    let bad = || {
        UsageError(format!(
            "--query-frames {text}: expected A..B, e.g. 10..120"
        ))
    };
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    Ok((
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ))
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

/// Runs the query; the error is a usage error (bad parameters, unreadable query).
pub fn run(args: &QueryArgs, options: &LoadOptions) -> Result<(QueryReport, u8), UsageError> {
    args.params
        .validate()
        .map_err(|e| UsageError(e.to_string()))?;
    let query_clip = load_clip(&args.query, options).map_err(|e| UsageError(e.to_string()))?;
    let frames = query_clip.curves.len();
    let (start, end) = args.frames.unwrap_or((0, frames));
    if start >= end || end > frames || end - start < 2 {
        return Err(UsageError(
            SearchError::QueryRange { start, end, frames }.to_string(),
        ));
    }
    // The library: through the feature index when there is a cache (not with --heading, whose
    // curves need the motions), else loaded afresh.
    let cached = match (&args.cache_dir, args.heading) {
        (Some(dir), false) => Some(
            FeatureCache::new(dir)
                .open(&args.library, options, args.params)
                .map_err(|e| UsageError(e.to_string()))?,
        ),
        _ => None,
    };
    let index_info = cached.as_ref().map(|c| IndexInfo {
        reused: c.report.reused,
        parsed: c.report.parsed,
        rebuilt: c.report.rebuilt.as_ref().map(ToString::to_string),
    });
    let (files, labels, failures, index) = match cached {
        Some(c) => {
            if let Some(reason) = &c.report.rebuilt
                && *reason != CacheError::Missing
            {
                eprintln!("mocurve: feature index rebuilt: {reason}");
            }
            let files: Vec<PathBuf> = c.entries.iter().map(|e| e.path.clone()).collect();
            (files, c.labels, c.failures, c.index)
        }
        None => {
            let library = Library::load(&args.library, options, &|_| {});
            let curves: Vec<_> = library
                .clips
                .iter()
                .map(|clip| {
                    if args.heading {
                        clip.with_heading()
                    } else {
                        clip.curves.clone()
                    }
                })
                .collect();
            let index =
                SearchIndex::build(&curves, args.params).map_err(|e| UsageError(e.to_string()))?;
            let files = library
                .clips
                .iter()
                .map(|c| c.motion.source.clone())
                .collect();
            let labels = library.clips.iter().map(|c| c.label.clone()).collect();
            (files, labels, library.failures, index)
        }
    };
    if index.is_empty() {
        return Err(UsageError(format!(
            "{}: {} ({} files failed)",
            args.library.display(),
            SearchError::EmptyLibrary,
            failures.len()
        )));
    }
    let query_curves = if args.heading {
        query_clip.with_heading()
    } else {
        query_clip.curves.clone()
    };
    let query = MotionFeatures::new(&query_curves.slice(start..end), &args.params);
    let exclude = if args.include_self {
        Vec::new()
    } else {
        files
            .iter()
            .enumerate()
            .filter(|(_, f)| same_file(f, &args.query))
            .map(|(i, _)| i)
            .collect()
    };
    let scan_options = ScanOptions {
        kind: args.kind,
        bound: args.bound,
        cost: args.cost,
        delta: args.delta,
        threads: args.threads,
        exclude,
        ..ScanOptions::default()
    };
    let result = scan(
        &index,
        &query,
        &scan_options,
        &AtomicBool::new(false),
        &NoSink,
    )
    .map_err(|e| UsageError(e.to_string()))?;
    let matches = result
        .matches
        .iter()
        .enumerate()
        .filter_map(|(rank, m)| {
            Some(MatchInfo {
                rank: rank + 1,
                file: files.get(m.motion)?.display().to_string(),
                label: labels.get(m.motion).cloned().flatten(),
                distance: m.distance,
                lower_bound: m.lower_bound,
            })
        })
        .collect();
    let report = QueryReport {
        query: QueryInfo {
            file: args.query.display().to_string(),
            frames: [start, end],
        },
        params: ParamsInfo {
            length: args.params.length,
            epsilon: args.params.epsilon,
            band: args.params.band(),
            sigma_envelope: args.params.sigma_envelope,
            sigma_curve: args.params.sigma_curve,
            delta: args.delta,
            k: match args.kind {
                QueryKind::Nearest(k) => Some(k),
                QueryKind::Range => None,
            },
            range: args.kind == QueryKind::Range,
            bound: args.bound.name(),
            cost: args.cost.name(),
            threads: args.threads,
            include_self: args.include_self,
            heading: args.heading,
        },
        matches,
        stats: StatsInfo {
            motions: result.stats.motions,
            full_dtw: result.stats.full_dtw,
            pruned_by_bound: result.stats.pruned_by_order + result.stats.pruned_by_bound,
            abandoned: result.stats.abandoned,
            pruning_power: result.stats.pruning_power,
            elapsed_ms: result.stats.elapsed_ms,
            exact: result.exact,
            failed_files: failures.iter().map(|f| f.to_string()).collect(),
            index: index_info,
        },
    };
    let code = if failures.is_empty() {
        EXIT_OK
    } else {
        EXIT_SOME_FAILED
    };
    Ok((report, code))
}

/// Prints a report as JSON or as a table.
pub fn print(report: &QueryReport, json: bool, out: &mut dyn Write) -> std::io::Result<()> {
    if json {
        serde_json::to_writer_pretty(&mut *out, report).map_err(std::io::Error::other)?;
        return writeln!(out);
    }
    let p = &report.params;
    writeln!(
        out,
        "query {} frames {}..{} · length {} · epsilon {} (band {}) · cost {} · bound {}{}",
        report.query.file,
        report.query.frames[0],
        report.query.frames[1],
        p.length,
        p.epsilon,
        p.band,
        p.cost,
        p.bound,
        if report.stats.exact {
            ""
        } else {
            " (APPROXIMATE: may miss true matches)"
        }
    )?;
    writeln!(
        out,
        "{:>4}  {:>12}  {:>12}  {:<12} file",
        "rank", "distance", "lower bound", "label"
    )?;
    for m in &report.matches {
        writeln!(
            out,
            "{:>4}  {:>12.2}  {:>12.2}  {:<12} {}",
            m.rank,
            m.distance,
            m.lower_bound,
            m.label.as_deref().unwrap_or("-"),
            m.file
        )?;
    }
    let s = &report.stats;
    writeln!(
        out,
        "{} motions · {} full cDTW · {} pruned by bounds · {} abandoned · pruning power {:.1}% · {:.2} ms",
        s.motions,
        s.full_dtw,
        s.pruned_by_bound,
        s.abandoned,
        100.0 * s.pruning_power,
        s.elapsed_ms
    )?;
    for failure in &s.failed_files {
        writeln!(out, "failed: {failure}")?;
    }
    Ok(())
}
