//! `mocurve find`: where, in every take of a library, something like the query happens — the
//! take, the frames and the distance of each place ([`crate::search::subseq`]).

use super::{
    CacheArgs, CliError, EXIT_OK, EXIT_SOME_FAILED, LoadArgs, print_json,
    query::{parse_frames, same_file},
};
use crate::library::cache::FeatureCache;
use crate::library::takes::{Segment, Timing, at_rate, read_segments, take_of, take_of_entry};
use crate::library::{Library, LoadFailure, LoadOptions, load_clip};
use crate::search::subseq::{self, FindOptions, FindResult, Occurrence, Take};
use crate::search::{CostMode, NoSink, QueryKind, params::band_radius};
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::collections::HashMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// How `find` decides: brute force over every window, or the exact pruned search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FindBound {
    None,
    Cascade,
}

/// `mocurve find --library DIR --query FILE`.
#[derive(Args, Debug)]
pub struct FindCommand {
    /// The takes: a folder (searched recursively) or one file.
    #[arg(long, value_name = "PATH")]
    pub library: PathBuf,
    /// The query clip.
    #[arg(long, value_name = "FILE")]
    pub query: PathBuf,
    /// Use frames A..B of the query (its own numbering, end exclusive).
    #[arg(long, value_name = "A..B", value_parser = parse_frames)]
    pub query_frames: Option<(usize, usize)>,
    /// How many places.
    #[arg(short = 'k', default_value_t = 1, conflicts_with = "range")]
    pub k: usize,
    /// Every place within delta instead of the k nearest.
    #[arg(long)]
    pub range: bool,
    /// Range threshold, degrees per frame and curve.
    #[arg(long, default_value_t = 10.0)]
    pub delta: f64,
    /// The working frame rate every take and the query are resampled to.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Band: r = floor(epsilon * n), n the query's frames at the working rate.
    #[arg(long, default_value_t = 0.2)]
    pub epsilon: f64,
    #[arg(long, value_enum, default_value_t = CostMode::Paper)]
    pub cost: CostMode,
    /// none: cDTW of every window (brute force); cascade: the exact pruned search.
    #[arg(long, value_enum, default_value_t = FindBound::Cascade)]
    pub bound: FindBound,
    /// Two places conflict when they overlap by more than this share of the query; 1 reports
    /// overlapping windows too.
    #[arg(long, default_value_t = 0.5)]
    pub exclusion: f64,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub cache: CacheArgs,
    /// A TOML or JSON file: canonical joint name -> the rig's joint name.
    #[arg(long, value_name = "FILE")]
    pub mapping: Option<PathBuf>,
    /// The ASF skeleton of AMC files (else the .asf beside them).
    #[arg(long, value_name = "ASF")]
    pub skeleton: Option<PathBuf>,
    /// Frame rate of AMC files (they carry none; default 120).
    #[arg(long, value_name = "F")]
    pub amc_fps: Option<f64>,
    /// Search these curves only (names as `inspect` lists them, comma-separated), e.g.
    /// `--curves r_upper_arm` for a one-dimensional search like other tools'.
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    pub curves: Vec<String>,
    /// Also write the curves searched (the query's and every take's, at the working rate) as
    /// JSON to FILE, so other tools can search exactly the same numbers.
    #[arg(long, value_name = "FILE")]
    pub write_curves: Option<PathBuf>,
}

/// What `--write-curves` writes.
#[derive(Debug, Serialize)]
struct SearchedCurves<'a> {
    curve_names: Vec<String>,
    fps: f64,
    band: usize,
    query: &'a [Vec<f64>],
    takes: Vec<SearchedTake<'a>>,
}

#[derive(Debug, Serialize)]
struct SearchedTake<'a> {
    file: String,
    curves: &'a [Vec<f64>],
}

#[derive(Debug, Serialize)]
pub struct FindReport {
    pub query: FindQuery,
    pub params: FindParams,
    pub matches: Vec<FindMatch>,
    pub stats: FindStatsInfo,
}

#[derive(Debug, Serialize)]
pub struct FindQuery {
    pub file: String,
    pub frames: [usize; 2],
    /// Frames at the working rate.
    pub working_frames: usize,
}

#[derive(Debug, Serialize)]
pub struct FindParams {
    pub fps: f64,
    pub epsilon: f64,
    pub band: usize,
    pub cost: &'static str,
    pub bound: &'static str,
    pub k: Option<usize>,
    pub range: bool,
    pub delta: f64,
    pub exclusion: f64,
    pub threads: usize,
}

#[derive(Debug, Serialize)]
pub struct FindMatch {
    pub rank: usize,
    pub file: String,
    /// Frames in the take's own numbering, end exclusive.
    pub start_frame: usize,
    pub end_frame: usize,
    pub start_secs: f64,
    pub end_secs: f64,
    pub distance: f64,
    pub lower_bound: f64,
    /// The label of the segment (segments.csv) the place overlaps most.
    pub label: Option<String>,
    /// The share of the place that segment covers (0 without one).
    pub label_overlap: f64,
}

#[derive(Debug, Serialize)]
pub struct FindStatsInfo {
    pub takes: usize,
    pub windows: usize,
    pub excluded: usize,
    pub pruned_by_bound: usize,
    pub abandoned: usize,
    pub full_dtw: usize,
    pub elapsed_ms: f64,
    pub exact: bool,
    pub failed_files: Vec<String>,
    /// Takes shorter than the query, which hold no window.
    pub short_takes: Vec<String>,
    /// Rows of segments.csv files that could not be read (file:line: why).
    pub segment_errors: Vec<String>,
    /// Takes read from the feature index without parsing (null without the index).
    pub reused_from_index: Option<usize>,
}

/// The query's curves at the working rate, its file frames [start, end), its timing and the
/// curves' names.
type QueryCurves = (Vec<Vec<f64>>, (usize, usize), Timing, Vec<String>);

/// The library's takes at the working rate.
struct Takes {
    files: Vec<PathBuf>,
    takes: Vec<Take>,
    timings: Vec<Timing>,
    failures: Vec<LoadFailure>,
    segments: HashMap<PathBuf, Vec<Segment>>,
    segment_errors: Vec<String>,
    /// Takes taken from the feature index as they were (None: no index).
    reused: Option<usize>,
}

impl FindCommand {
    pub fn run(&self, out: &mut dyn Write) -> Result<u8, CliError> {
        let options = LoadArgs {
            mapping: self.mapping.clone(),
            skeleton: self.skeleton.clone(),
            fps: self.amc_fps,
        }
        .options()?;
        let (report, code) = self.report(&options)?;
        if self.json {
            print_json(out, &report)?;
        } else {
            print_table(&report, out).map_err(CliError::stdout)?;
        }
        Ok(code)
    }

    /// Runs the search; returns its report and the exit code (1 when some files failed).
    pub fn report(&self, options: &LoadOptions) -> Result<(FindReport, u8), CliError> {
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(CliError::usage(format!(
                "--fps {}: expected a positive frame rate",
                self.fps
            )));
        }
        let (query, frames, query_timing, names) = self.query_curves(options)?;
        let mut library = self.takes(options)?;
        let (query, names) = self.select_curves(query, names, &mut library)?;
        let n = query.first().map_or(0, Vec::len);
        let short_takes: Vec<String> = library
            .takes
            .iter()
            .zip(&library.files)
            .filter(|(t, _)| t.len() < n)
            .map(|(_, f)| f.display().to_string())
            .collect();
        if short_takes.len() == library.takes.len() {
            return Err(CliError::usage(format!(
                "the query ({n} frames at {} fps) is longer than every take of {}",
                self.fps,
                self.library.display()
            )));
        }
        if let Some(path) = &self.write_curves {
            self.write_searched(path, &query, names, &library)?;
        }
        let result = self.search(&query, &library, frames)?;
        let code = if library.failures.is_empty() {
            EXIT_OK
        } else {
            EXIT_SOME_FAILED
        };
        let report = self.report_of(&library, &result, frames, query_timing, short_takes);
        Ok((report, code))
    }

    /// With `--curves`, the named curves only, of the query and of every take (in the order
    /// named); returns the query's curves and their names.
    fn select_curves(
        &self,
        query: Vec<Vec<f64>>,
        names: Vec<String>,
        library: &mut Takes,
    ) -> Result<(Vec<Vec<f64>>, Vec<String>), CliError> {
        if self.curves.is_empty() {
            return Ok((query, names));
        }
        let picks: Vec<usize> = self
            .curves
            .iter()
            .map(|want| {
                names.iter().position(|n| n == want).ok_or_else(|| {
                    CliError::usage(format!(
                        "--curves: no curve {want:?} (curves: {})",
                        names.join(", ")
                    ))
                })
            })
            .collect::<Result<_, _>>()?;
        let pick = |curves: &[Vec<f64>]| -> Vec<Vec<f64>> {
            picks
                .iter()
                .filter_map(|&k| curves.get(k).cloned())
                .collect()
        };
        for take in &mut library.takes {
            *take = Take::new(pick(&take.curves)).unwrap_or_default();
        }
        Ok((pick(&query), self.curves.clone()))
    }

    /// `--write-curves`: the curves searched, as JSON.
    fn write_searched(
        &self,
        path: &std::path::Path,
        query: &[Vec<f64>],
        curve_names: Vec<String>,
        library: &Takes,
    ) -> Result<(), CliError> {
        let n = query.first().map_or(0, Vec::len);
        let searched = SearchedCurves {
            curve_names,
            fps: self.fps,
            band: band_radius(self.epsilon, n),
            query,
            takes: library
                .files
                .iter()
                .zip(&library.takes)
                .map(|(f, t)| SearchedTake {
                    file: f.display().to_string(),
                    curves: &t.curves,
                })
                .collect(),
        };
        let text = serde_json::to_string(&searched).map_err(|e| CliError::usage(e.to_string()))?;
        std::fs::write(path, text).map_err(CliError::io("write", path))
    }

    /// The query's curves at the working rate, its frame range, its timing and the curves'
    /// names.
    fn query_curves(&self, options: &LoadOptions) -> Result<QueryCurves, CliError> {
        let clip = load_clip(&self.query, options)?;
        let frames = clip.curves.len();
        let (start, end) = self.query_frames.unwrap_or((0, frames));
        if start >= end || end > frames || end - start < 2 {
            return Err(crate::search::SearchError::QueryRange { start, end, frames }.into());
        }
        let timing = Timing::new(end - start, clip.motion.frame_time_secs, self.fps);
        let curves = at_rate(&clip.curves.slice(start..end), &timing);
        if timing.working_frames < 2 {
            return Err(CliError::usage(format!(
                "frames {start}..{end} are under 2 frames at {} fps",
                self.fps
            )));
        }
        Ok((curves, (start, end), timing, clip.curves.names().to_vec()))
    }

    /// Every take of the library at the working rate, with its segments.
    fn takes(&self, options: &LoadOptions) -> Result<Takes, CliError> {
        if !self.library.exists() {
            return Err(CliError::usage(format!(
                "{}: no such file or directory",
                self.library.display()
            )));
        }
        let (mut files, mut takes, mut timings) = (Vec::new(), Vec::new(), Vec::new());
        let (failures, reused) = match self.cache.dir() {
            Some(dir) => {
                let opened = FeatureCache::new(dir).open(
                    &self.library,
                    options,
                    crate::search::IndexParams::default(),
                )?;
                for entry in &opened.entries {
                    let (take, timing) = take_of_entry(entry, self.fps);
                    files.push(entry.path.clone());
                    takes.push(take);
                    timings.push(timing);
                }
                (opened.failures, Some(opened.report.reused))
            }
            None => {
                let library = Library::load(&self.library, options, &|_| {});
                for clip in &library.clips {
                    let (take, timing) = take_of(clip, &clip.curves, self.fps);
                    files.push(clip.motion.source.clone());
                    takes.push(take);
                    timings.push(timing);
                }
                (library.failures, None)
            }
        };
        if takes.is_empty() {
            return Err(CliError::usage(format!(
                "{}: no take loaded ({} files failed)",
                self.library.display(),
                failures.len()
            )));
        }
        let (segments, segment_errors) = read_segments(files.iter().map(PathBuf::as_path));
        Ok(Takes {
            files,
            takes,
            timings,
            failures,
            segments,
            segment_errors,
            reused,
        })
    }

    fn search(
        &self,
        query: &[Vec<f64>],
        library: &Takes,
        frames: (usize, usize),
    ) -> Result<FindResult, CliError> {
        let occurrence = library
            .files
            .iter()
            .position(|f| same_file(f, &self.query))
            .map(|take| Occurrence {
                take,
                start: working_frame(&library.timings[take], frames.0),
            });
        let options = FindOptions {
            kind: if self.range {
                QueryKind::Range
            } else {
                QueryKind::Nearest(self.k)
            },
            delta: self.delta,
            epsilon: self.epsilon,
            cost: self.cost,
            exclusion: self.exclusion,
            occurrence,
            threads: self.threads,
        };
        let cancel = AtomicBool::new(false);
        Ok(match self.bound {
            FindBound::None => subseq::brute(query, &library.takes, &options, &cancel)?,
            FindBound::Cascade => subseq::find(query, &library.takes, &options, &cancel, &NoSink)?,
        })
    }

    fn report_of(
        &self,
        library: &Takes,
        result: &FindResult,
        frames: (usize, usize),
        query_timing: Timing,
        short_takes: Vec<String>,
    ) -> FindReport {
        let n = query_timing.working_frames;
        let matches = result
            .matches
            .iter()
            .enumerate()
            .map(|(rank, m)| {
                let timing = &library.timings[m.take];
                let (start, end) = timing.file_range(m.start, n);
                let file = &library.files[m.take];
                let segment = library
                    .segments
                    .get(file)
                    .and_then(|s| most_overlapped(s, start, end));
                FindMatch {
                    rank: rank + 1,
                    file: file.display().to_string(),
                    start_frame: start,
                    end_frame: end,
                    start_secs: timing.seconds(start),
                    end_secs: timing.seconds(end),
                    distance: m.distance,
                    lower_bound: m.lower_bound,
                    label: segment.as_ref().map(|(label, _)| label.clone()),
                    label_overlap: segment.map_or(0.0, |(_, overlap)| {
                        overlap as f64 / (end - start).max(1) as f64
                    }),
                }
            })
            .collect();
        let s = &result.stats;
        FindReport {
            query: FindQuery {
                file: self.query.display().to_string(),
                frames: [frames.0, frames.1],
                working_frames: n,
            },
            params: FindParams {
                fps: self.fps,
                epsilon: self.epsilon,
                band: band_radius(self.epsilon, n),
                cost: self.cost.name(),
                bound: match self.bound {
                    FindBound::None => "none",
                    FindBound::Cascade => "cascade",
                },
                k: (!self.range).then_some(self.k),
                range: self.range,
                delta: self.delta,
                exclusion: self.exclusion,
                threads: self.threads,
            },
            matches,
            stats: FindStatsInfo {
                takes: s.takes,
                windows: s.windows,
                excluded: s.excluded,
                pruned_by_bound: s.pruned_by_bound,
                abandoned: s.abandoned,
                full_dtw: s.full_dtw,
                elapsed_ms: s.elapsed_ms,
                exact: result.exact,
                failed_files: library.failures.iter().map(|f| f.to_string()).collect(),
                short_takes,
                segment_errors: library.segment_errors.clone(),
                reused_from_index: library.reused,
            },
        }
    }
}

/// The working frame nearest to file frame `frame`.
pub fn working_frame(timing: &Timing, frame: usize) -> usize {
    if timing.frames < 2 || timing.working_frames < 2 {
        return 0;
    }
    let scale = (timing.working_frames - 1) as f64 / (timing.frames - 1) as f64;
    (frame as f64 * scale).round() as usize
}

/// The label of the segment that overlaps file frames [start, end) most, and the frames it
/// overlaps.
pub fn most_overlapped(segments: &[Segment], start: usize, end: usize) -> Option<(String, usize)> {
    segments
        .iter()
        .map(|s| (s.end.min(end).saturating_sub(s.start.max(start)), s))
        .filter(|(overlap, _)| *overlap > 0)
        .max_by_key(|(overlap, _)| *overlap)
        .map(|(overlap, s)| (s.label.clone(), overlap))
}

fn print_table(report: &FindReport, out: &mut dyn Write) -> std::io::Result<()> {
    let p = &report.params;
    writeln!(
        out,
        "query {} frames {}..{} ({} frames at {} fps) · epsilon {} (band {}) · cost {} · {}",
        report.query.file,
        report.query.frames[0],
        report.query.frames[1],
        report.query.working_frames,
        p.fps,
        p.epsilon,
        p.band,
        p.cost,
        if p.bound == "none" {
            "brute force"
        } else {
            "exact"
        }
    )?;
    writeln!(
        out,
        "{:>4}  {:>12}  {:>15}  {:>15}  {:<12} take",
        "rank", "distance", "frames", "seconds", "label"
    )?;
    for m in &report.matches {
        writeln!(
            out,
            "{:>4}  {:>12.2}  {:>15}  {:>15}  {:<12} {}",
            m.rank,
            m.distance,
            format!("{}..{}", m.start_frame, m.end_frame),
            format!("{:.2}..{:.2}", m.start_secs, m.end_secs),
            m.label.as_deref().unwrap_or("-"),
            m.file
        )?;
    }
    let s = &report.stats;
    writeln!(
        out,
        "{} takes · {} windows · {} pruned by bounds · {} abandoned · {} full cDTW · {:.2} ms",
        s.takes, s.windows, s.pruned_by_bound, s.abandoned, s.full_dtw, s.elapsed_ms
    )?;
    for f in &s.failed_files {
        writeln!(out, "failed: {f}")?;
    }
    for t in &s.short_takes {
        writeln!(out, "shorter than the query: {t}")?;
    }
    for e in &s.segment_errors {
        writeln!(out, "segments: {e}")?;
    }
    Ok(())
}
