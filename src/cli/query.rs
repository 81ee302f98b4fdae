//! `mocurve query`: the nearest motions to a query clip (or a frame range of one).

use super::{CacheArgs, CliError, EXIT_OK, EXIT_SOME_FAILED, LoadArgs};
use crate::curve::mirror::mirrored;
use crate::library::cache::{CacheError, FeatureCache};
use crate::library::{Clip, Library, LoadFailure, LoadOptions, load_clip};
use crate::search::scan::mirror::scan_mirrored;
use crate::search::{
    BoundMode, CostMode, IndexParams, MotionFeatures, NoSink, QueryKind, ScanOptions, ScanResult,
    SearchError, SearchIndex, scan,
};
use clap::Args;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// `mocurve query --library PATH --query FILE`: everything `query` is asked.
#[derive(Args, Debug)]
pub struct QueryCommand {
    /// The library: a folder (searched recursively) or one file.
    #[arg(long, value_name = "PATH", required_unless_present = "index")]
    pub library: Option<PathBuf>,
    /// A saved index (`scale --save-index DIR` writes DIR/index.arrow; a library's index file
    /// in the cache folder works too), searched directly with its own length, epsilon and
    /// sigmas; its motions' curves are read as the scan needs them.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["library", "heading"])]
    pub index: Option<PathBuf>,
    /// The query clip.
    #[arg(long, value_name = "FILE", required_unless_present = "query_motion")]
    pub query: Option<PathBuf>,
    /// With --index: motion N of the index (from 0) as the query, left out of the results
    /// unless --include-self.
    #[arg(long, value_name = "N", requires = "index", conflicts_with_all = ["query", "query_frames"])]
    pub query_motion: Option<usize>,
    /// Use frames A..B of the query (end exclusive).
    #[arg(long, value_name = "A..B", value_parser = parse_frames)]
    pub query_frames: Option<(usize, usize)>,
    /// How many nearest motions (the same default as the explorer's k).
    #[arg(short = 'k', default_value_t = 10, conflicts_with = "range")]
    pub k: usize,
    /// Every motion within delta instead of the k nearest.
    #[arg(long)]
    pub range: bool,
    /// Working length m.
    #[arg(long, default_value_t = 128)]
    pub length: usize,
    /// Band: r = floor(epsilon * m).
    #[arg(long, default_value_t = 0.2)]
    pub epsilon: f64,
    /// Envelope simplification threshold, degrees.
    #[arg(long, default_value_t = 5.0)]
    pub sigma_envelope: f64,
    /// Curve simplification threshold, degrees.
    #[arg(long, default_value_t = 10.0)]
    pub sigma_curve: f64,
    /// Range threshold, degrees per frame and curve.
    #[arg(long, default_value_t = 10.0)]
    pub delta: f64,
    /// The lower bounds that prune (all exact but lowe-paper).
    #[arg(long, value_enum, default_value_t = BoundMode::Cascade)]
    pub bound: BoundMode,
    /// The cost of matching two samples (SPEC §3).
    #[arg(long, value_enum, default_value_t = CostMode::Paper)]
    pub cost: CostMode,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Keep the query's own file among the results.
    #[arg(long)]
    pub include_self: bool,
    /// Add four heading curves (travel direction against the body's facing and left, turn
    /// rate, heading change since the first frame) to the ten bone angles, so a sidestep, a
    /// walk backwards and a turning walk differ from a straight walk; like the bone angles
    /// they do not depend on where the take faced (beyond the paper).
    #[arg(long)]
    pub heading: bool,
    /// Also compare the query's mirror image (left and right swapped) and keep, per motion, the
    /// nearer of the two, so a left-hand wave finds right-hand waves too (exact; twice the
    /// work; beyond the paper).
    #[arg(long)]
    pub mirror: bool,
    #[command(flatten)]
    pub cache: CacheArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

/// A library ready to scan, with what the report needs of each motion.
pub(super) struct Opened {
    pub(super) files: Vec<PathBuf>,
    pub(super) labels: Vec<Option<String>>,
    pub(super) failures: Vec<LoadFailure>,
    pub(super) index: SearchIndex,
    pub(super) index_info: Option<IndexInfo>,
}

/// The query as scanned: its features (and its mirror image's with --mirror), the motions
/// left out, its name and frames.
pub(super) struct Query {
    pub(super) features: MotionFeatures,
    pub(super) image: Option<MotionFeatures>,
    pub(super) exclude: Vec<usize>,
    pub(super) name: String,
    pub(super) frames: [usize; 2],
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
    pub mirror: bool,
}

#[derive(Debug, Serialize)]
pub struct MatchInfo {
    pub rank: usize,
    pub file: String,
    pub label: Option<String>,
    pub distance: f64,
    pub lower_bound: f64,
    /// With --mirror: whether the query's mirror image was the nearer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mirrored: Option<bool>,
}

#[derive(Debug, Serialize)]
pub struct StatsInfo {
    pub motions: usize,
    pub full_dtw: usize,
    pub pruned_by_bound: usize,
    pub abandoned: usize,
    pub pruning_power: f64,
    pub elapsed_ms: f64,
    /// Opening the library or index (reading, checking, parsing what changed), wall time.
    pub open_ms: f64,
    /// The scan alone (reading on demand the curves it visits, with --index), wall time.
    pub scan_ms: f64,
    /// First-pass tables this process built (0 when the index brought its own).
    pub first_pass_builds: usize,
    pub exact: bool,
    pub failed_files: Vec<String>,
    /// What the feature index did: null without one.
    pub index: Option<IndexInfo>,
}

#[derive(Debug, Clone, Serialize)]
pub struct IndexInfo {
    pub reused: usize,
    pub parsed: usize,
    pub rebuilt: Option<String>,
    /// With --index: the index file, its bytes and the motions whose curves the scan read.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file_bytes: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motions_read: Option<usize>,
}

/// Parses `A..B` (end exclusive).
pub fn parse_frames(text: &str) -> Result<(usize, usize), String> {
    let bad = || format!("expected A..B, e.g. 10..120, not {text:?}");
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    Ok((
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ))
}

/// Whether two paths name the same clip: the same file (compared canonical where they
/// exist) and, for a clip `FILE#NAME` of a file of several animations, the same name.
pub(super) fn same_file(a: &Path, b: &Path) -> bool {
    let ((file_a, clip_a), (file_b, clip_b)) = (
        crate::motion::split_clip_path(a),
        crate::motion::split_clip_path(b),
    );
    clip_a == clip_b
        && match (file_a.canonicalize(), file_b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => file_a == file_b,
        }
}

impl QueryCommand {
    pub fn run(&self, out: &mut dyn Write) -> Result<u8, CliError> {
        let options = self.load.options()?;
        let (report, code) = self.report(&options)?;
        print(&report, self.json, out).map_err(CliError::stdout)?;
        Ok(code)
    }

    fn params(&self) -> IndexParams {
        IndexParams {
            length: self.length,
            epsilon: self.epsilon,
            sigma_envelope: self.sigma_envelope,
            sigma_curve: self.sigma_curve,
        }
    }

    pub(super) fn kind(&self) -> QueryKind {
        if self.range {
            QueryKind::Range
        } else {
            QueryKind::Nearest(self.k)
        }
    }

    /// The curves of a clip that this query compares: the bone angles, and the heading curves
    /// when asked.
    pub(super) fn curves_of(&self, clip: &Clip) -> crate::curve::BoneAngleCurves {
        clip.curves_for(self.heading)
    }

    /// Runs the query; returns its report and the exit code (1 when some files failed).
    pub fn report(&self, options: &LoadOptions) -> Result<(QueryReport, u8), CliError> {
        if let Some(file) = &self.index {
            return super::query_index::report(self, file, options);
        }
        let params = self.params();
        params.validate()?;
        let (Some(library), Some(query_file)) = (&self.library, &self.query) else {
            return Err(CliError::usage(
                "--library and --query are needed without --index",
            ));
        };
        let query_clip = load_clip(query_file, options)?;
        let frames = query_clip.curves.len();
        let (start, end) = self.query_frames.unwrap_or((0, frames));
        if start >= end || end > frames || end - start < 2 {
            return Err(SearchError::QueryRange { start, end, frames }.into());
        }
        if !library.exists() {
            return Err(CliError::usage(format!(
                "{}: no such file or directory",
                library.display()
            )));
        }
        let started = Instant::now();
        let opened = self.open(library, options, params)?;
        let open_ms = started.elapsed().as_secs_f64() * 1e3;
        if opened.index.is_empty() {
            return Err(CliError::usage(format!(
                "{}: {} ({} files failed)",
                library.display(),
                SearchError::EmptyLibrary,
                opened.failures.len()
            )));
        }
        let curves = self.curves_of(&query_clip).slice(start..end);
        let query = Query {
            features: MotionFeatures::new(&curves, &params),
            image: self
                .mirror
                .then(|| MotionFeatures::new(&mirrored(&curves), &params)),
            exclude: self.exclude_file(&opened, query_file),
            name: query_file.display().to_string(),
            frames: [start, end],
        };
        self.answer(&opened, &query, params, open_ms)
    }

    /// The motions of `opened` that are the query's own file, unless --include-self.
    pub(super) fn exclude_file(&self, opened: &Opened, query_file: &Path) -> Vec<usize> {
        if self.include_self {
            return Vec::new();
        }
        (0..opened.files.len())
            .filter(|&i| same_file(&opened.files[i], query_file))
            .collect()
    }

    /// Scans `opened` for `query` and reports; the exit code is 1 when some files failed.
    pub(super) fn answer(
        &self,
        opened: &Opened,
        query: &Query,
        params: IndexParams,
        open_ms: f64,
    ) -> Result<(QueryReport, u8), CliError> {
        let scan_options = ScanOptions {
            kind: self.kind(),
            bound: self.bound,
            cost: self.cost,
            delta: self.delta,
            threads: self.threads,
            exclude: query.exclude.clone(),
            ..ScanOptions::default()
        };
        let started = Instant::now();
        let cancel = AtomicBool::new(false);
        let (result, mirrored) = match &query.image {
            Some(image) => {
                let r = scan_mirrored(
                    &opened.index,
                    &query.features,
                    image,
                    &scan_options,
                    &cancel,
                    &NoSink,
                )?;
                (r.result, Some(r.mirrored))
            }
            None => {
                let r = scan(
                    &opened.index,
                    &query.features,
                    &scan_options,
                    &cancel,
                    &NoSink,
                )?;
                (r, None)
            }
        };
        let scan_ms = started.elapsed().as_secs_f64() * 1e3;
        let code = if opened.failures.is_empty() {
            EXIT_OK
        } else {
            EXIT_SOME_FAILED
        };
        let mut report = self.report_of(opened, &result, query, params);
        report.stats.open_ms = open_ms;
        report.stats.scan_ms = scan_ms;
        if let Some(mirrored) = mirrored {
            for (m, from_mirror) in report.matches.iter_mut().zip(mirrored) {
                m.mirrored = Some(from_mirror);
            }
        }
        Ok((report, code))
    }

    /// The library: through the feature index when there is a cache (not with --heading, whose
    /// curves need the motions), else loaded afresh.
    fn open(
        &self,
        library: &Path,
        options: &LoadOptions,
        params: IndexParams,
    ) -> Result<Opened, CliError> {
        if let (Some(dir), false) = (self.cache.dir(), self.heading) {
            let c = FeatureCache::new(dir).open(library, options, params)?;
            if let Some(reason) = &c.report.rebuilt
                && *reason != CacheError::Missing
            {
                eprintln!("mocurve: feature index rebuilt: {reason}");
            }
            return Ok(Opened {
                files: c.entries.iter().map(|e| e.path.clone()).collect(),
                labels: c.labels,
                failures: c.failures,
                index: c.index,
                index_info: Some(IndexInfo {
                    reused: c.report.reused,
                    parsed: c.report.parsed,
                    rebuilt: c.report.rebuilt.as_ref().map(ToString::to_string),
                    file: None,
                    file_bytes: None,
                    motions_read: None,
                }),
            });
        }
        let library = Library::load(library, options, &|_| {});
        let curves: Vec<_> = library.clips.iter().map(|c| self.curves_of(c)).collect();
        Ok(Opened {
            index: SearchIndex::build(&curves, params)?,
            files: library
                .clips
                .iter()
                .map(|c| c.motion.source.clone())
                .collect(),
            labels: library.clips.iter().map(|c| c.label.clone()).collect(),
            failures: library.failures,
            index_info: None,
        })
    }

    /// The report of a finished scan (its times are set by the caller).
    fn report_of(
        &self,
        opened: &Opened,
        result: &ScanResult,
        query: &Query,
        params: IndexParams,
    ) -> QueryReport {
        let matches = result
            .matches
            .iter()
            .enumerate()
            .filter_map(|(rank, m)| {
                Some(MatchInfo {
                    rank: rank + 1,
                    file: opened.files.get(m.motion)?.display().to_string(),
                    label: opened.labels.get(m.motion).cloned().flatten(),
                    distance: m.distance,
                    lower_bound: m.lower_bound,
                    mirrored: None,
                })
            })
            .collect();
        QueryReport {
            query: QueryInfo {
                file: query.name.clone(),
                frames: query.frames,
            },
            params: ParamsInfo {
                length: params.length,
                epsilon: params.epsilon,
                band: params.band(),
                sigma_envelope: params.sigma_envelope,
                sigma_curve: params.sigma_curve,
                delta: self.delta,
                k: (!self.range).then_some(self.k),
                range: self.range,
                bound: self.bound.name(),
                cost: self.cost.name(),
                threads: self.threads,
                include_self: self.include_self,
                heading: self.heading,
                mirror: self.mirror,
            },
            matches,
            stats: StatsInfo {
                motions: result.stats.motions,
                full_dtw: result.stats.full_dtw,
                pruned_by_bound: result.stats.pruned_by_order + result.stats.pruned_by_bound,
                abandoned: result.stats.abandoned,
                pruning_power: result.stats.pruning_power,
                elapsed_ms: result.stats.elapsed_ms,
                open_ms: 0.0,
                scan_ms: 0.0,
                first_pass_builds: crate::search::index::first_pass_builds(),
                exact: result.exact,
                failed_files: opened.failures.iter().map(|f| f.to_string()).collect(),
                index: opened.index_info.clone(),
            },
        }
    }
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
            "{:>4}  {:>12.2}  {:>12.2}  {:<12} {}{}",
            m.rank,
            m.distance,
            m.lower_bound,
            m.label.as_deref().unwrap_or("-"),
            m.file,
            if m.mirrored == Some(true) {
                "  (mirrored)"
            } else {
                ""
            }
        )?;
    }
    let s = &report.stats;
    writeln!(
        out,
        "{} motions · {} full cDTW · {} pruned by bounds · {} abandoned · pruning power {:.1}% · {:.2} ms (open {:.1} ms, scan {:.1} ms)",
        s.motions,
        s.full_dtw,
        s.pruned_by_bound,
        s.abandoned,
        100.0 * s.pruning_power,
        s.elapsed_ms,
        s.open_ms,
        s.scan_ms
    )?;
    for failure in &s.failed_files {
        writeln!(out, "failed: {failure}")?;
    }
    Ok(())
}
