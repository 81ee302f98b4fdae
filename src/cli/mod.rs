//! The command line: arguments (clap derive, one struct per command beside the code that runs
//! it), each command's work and output, and its error with the exit code it earns. The binary
//! (`main.rs`) parses, opens the explorer or runs a command, and prints the error chain once.
//!
//! Exit codes: 0 done; 1 some inputs failed, the rest done; 2 usage or bad parameters; 3 a file
//! could not be read or written (named in the message).

pub mod curves_io;
mod error;
pub mod evaluate;
pub mod evaluate_takes;
pub mod experiment;
pub mod find;
pub mod inspect;
pub mod query;
mod query_index;
pub mod scale;
pub mod synth;
pub mod synth_takes;

pub use error::{CliError, EXIT_IO, EXIT_OK, EXIT_SOME_FAILED, EXIT_USAGE};

use crate::library::{Library, LoadOptions};
use crate::motion::UserMapping;
use crate::search::{BoundMode, CostMode};
use clap::builder::PossibleValue;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Parser, Debug)]
#[command(
    name = "mocurve",
    version,
    about = "Find motion-capture clips by similarity"
)]
pub struct Cli {
    /// Without a command: open the explorer (as `mocurve gui`).
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub gui: GuiArgs,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Open the desktop explorer (the default when no command is given).
    Gui(GuiArgs),
    /// Reproduce the paper's experiments (figures 13-15, false dismissals) on sets built from
    /// the clips of DIR; writes CSV, SVG charts and report.md.
    Experiment(experiment::ExperimentCommand),
    /// Leave-one-out retrieval quality over labelled clips: 1-NN accuracy, precision@k, MAP
    /// and confusion matrices, for bone-angle cDTW in each cost mode and for baselines.
    Evaluate(evaluate::EvaluateCommand),
    /// Write the curves a scan sees (each clip resampled to M) as NumPy .npy (with a
    /// .files.txt of file and curve names) or CSV, for other tools.
    ExportCurves(curves_io::ExportCommand),
    /// Leave-one-out exact 1-NN of the first N motions of an exported .npy, timed per query
    /// (JSON): the mocurve side of bench/peers.
    Knn(curves_io::KnnCommand),
    /// Write the procedural demo library (walk, run, jump, wave, kick, squat, bow) as BVH files
    /// with a labels.csv.
    ///
    /// With --from DIR: write COUNT variants of DIR's clips (cropped, time-warped, mixed,
    /// noised) as curves, OUT being an .npy (with a .files.txt beside it) or a .csv.
    Synth(synth::SynthCommand),
    /// Benchmark a large library: index COUNT variants of DIR's clips (see synth --from), then
    /// time exact 1-NN queries by fresh variants; brute force checks the first --check answers.
    Scale(scale::ScaleCommand),
    /// Load motion files and show their frames, joints, 14-joint mapping and curves.
    Inspect(inspect::InspectCommand),
    /// Find the motions of a library nearest to a query clip (exact unless --bound lowe-paper).
    Query(query::QueryCommand),
    /// Find where, inside the takes of a library, something like the query happens: every
    /// window of every take, k nearest places or all within a range, exact.
    Find(find::FindCommand),
    /// Score `find` on labelled takes: for each labelled query clip of QDIR, the k places found
    /// in DIR's takes against DIR's segments.csv (precision at k, mean overlap).
    EvaluateTakes(evaluate_takes::EvaluateTakesCommand),
}

impl Command {
    /// Runs a command other than `gui` (which the binary opens), writing its output to `out`;
    /// returns the exit code (0, or 1 when some inputs failed).
    pub fn run(&self, out: &mut dyn Write) -> Result<u8, CliError> {
        SKIPPED.with(|s| s.set(0));
        let code = self.run_command(out)?;
        // Inputs that batch commands skipped (load_clips named each on stderr) make it 1.
        let skipped = SKIPPED.with(|s| s.replace(0));
        Ok(if code == EXIT_OK && skipped > 0 {
            EXIT_SOME_FAILED
        } else {
            code
        })
    }

    fn run_command(&self, out: &mut dyn Write) -> Result<u8, CliError> {
        match self {
            Command::Gui(_) => Err(CliError::usage("the explorer is opened by the binary")),
            Command::Experiment(c) => c.run(out),
            Command::Evaluate(c) => c.run(out),
            Command::ExportCurves(c) => c.run(out),
            Command::Knn(c) => c.run(out),
            Command::Synth(c) => c.run(out),
            Command::Scale(c) => c.run(out),
            Command::Inspect(c) => c.run(out),
            Command::Query(c) => c.run(out),
            Command::Find(c) => c.run(out),
            Command::EvaluateTakes(c) => c.run(out),
        }
    }
}

/// Where the explorer starts.
#[derive(Args, Debug, Clone, Default)]
pub struct GuiArgs {
    /// Open this file or folder in the explorer instead of the last library or the demo;
    /// given more than once (`--open A --open B`), all of them as one library.
    #[arg(long, value_name = "PATH")]
    pub open: Vec<PathBuf>,
    /// Once the library has loaded, run this clip of it (its path or file name) as the query
    /// and open the comparison with the first match.
    #[arg(long, value_name = "FILE")]
    pub query: Option<PathBuf>,
    /// Use frames A..B of the query (end exclusive).
    #[arg(long, value_name = "A..B", value_parser = query::parse_frames, requires = "query")]
    pub query_frames: Option<(usize, usize)>,
    /// Once every background job is idle, save a PNG of the window here and exit (starts
    /// from the default parameters and saves no settings).
    #[arg(long, value_name = "OUT.png")]
    pub screenshot: Option<PathBuf>,
    /// The view to start on (default: the comparison with --query, else the motion).
    #[arg(long, value_enum)]
    pub view: Option<StartView>,
    /// The window's inner size, e.g. 1600x1000.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub window_size: Option<(u32, u32)>,
    /// Start with this envelope width (epsilon, a fraction of the working length).
    #[arg(long, value_name = "E")]
    pub epsilon: Option<f64>,
    /// How many places the takes view finds (its k; default 1, as `find`'s).
    #[arg(long, value_name = "K")]
    pub find_k: Option<usize>,
    #[command(flatten)]
    pub cache: CacheArgs,
}

/// The explorer's central views.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum StartView {
    Motion,
    Comparison,
    /// The takes view: with --query, the query found in every take (Find in takes).
    Takes,
}

/// Parses `WxH` (pixels, each 100..=8192).
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("expected WxH, e.g. 1600x1000, each 100 to 8192, not {text:?}");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if !(100..=8192).contains(&w) || !(100..=8192).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

/// Where libraries' feature indexes live.
#[derive(Args, Debug, Clone, Default)]
pub struct CacheArgs {
    /// Folder of the feature index (default: XDG_CACHE_HOME/mocurve or ~/.cache/mocurve).
    #[arg(long, value_name = "DIR")]
    pub cache_dir: Option<PathBuf>,
    /// Load every file afresh; neither read nor write the feature index.
    #[arg(long, conflicts_with = "cache_dir")]
    pub no_cache: bool,
}

impl CacheArgs {
    /// The folder of the feature index (None: no index).
    pub fn dir(&self) -> Option<PathBuf> {
        if self.no_cache {
            None
        } else {
            self.cache_dir
                .clone()
                .or_else(crate::library::cache::FeatureCache::default_dir)
        }
    }
}

/// How motion files are read.
#[derive(Args, Debug, Clone)]
pub struct LoadArgs {
    /// A TOML or JSON file: canonical joint name -> the rig's joint name.
    #[arg(long, value_name = "FILE")]
    pub mapping: Option<PathBuf>,
    /// The ASF skeleton of AMC files (else the .asf beside them).
    #[arg(long, value_name = "ASF")]
    pub skeleton: Option<PathBuf>,
    /// Frame rate of AMC files (they carry none; default 120), and the rate FBX and glTF
    /// animations are sampled at (default: the file's own).
    #[arg(long, value_name = "F")]
    pub fps: Option<f64>,
}

impl LoadArgs {
    /// The load options these flags give.
    pub fn options(&self) -> Result<LoadOptions, CliError> {
        let mut options = LoadOptions::default();
        if let Some(path) = &self.mapping {
            let text = std::fs::read_to_string(path).map_err(|e| {
                CliError::usage(format!("{}: cannot read mapping: {e}", path.display()))
            })?;
            options.mapping = Some(
                UserMapping::parse(&text)
                    .map_err(|e| CliError::usage(format!("{}: {e}", path.display())))?,
            );
        }
        if let Some(path) = &self.skeleton {
            if !path.is_file() {
                return Err(CliError::usage(format!(
                    "{}: no such skeleton file",
                    path.display()
                )));
            }
            options.skeleton = Some(path.clone());
        }
        if let Some(fps) = self.fps {
            if !(fps.is_finite() && fps > 0.0) {
                return Err(CliError::usage(format!(
                    "--fps {fps}: expected a positive frame rate"
                )));
            }
            options.amc_fps = fps;
            options.sample_fps = Some(fps);
        }
        Ok(options)
    }
}

impl ValueEnum for CostMode {
    fn value_variants<'a>() -> &'a [Self] {
        &[CostMode::Paper, CostMode::Abs, CostMode::Squared]
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.name()))
    }
}

impl ValueEnum for BoundMode {
    fn value_variants<'a>() -> &'a [Self] {
        &BoundMode::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.name()))
    }
}

impl ValueEnum for crate::eval::dataset::SetKind {
    fn value_variants<'a>() -> &'a [Self] {
        &[Self::Clip, Self::Spec9]
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.name()))
    }
}

thread_local! {
    /// The input files the command running on this thread skipped (see [`load_clips`]).
    static SKIPPED: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Loads the clips of `dir`, reporting the files skipped on stderr, and how many clips loaded
/// and how many files failed; an error when none loaded. A command that skipped files exits 1
/// ([`Command::run`]).
pub fn load_clips(dir: &Path, options: &LoadOptions) -> Result<Library, CliError> {
    if !dir.exists() {
        return Err(CliError::usage(format!(
            "{}: no such file or directory",
            dir.display()
        )));
    }
    let library = Library::load(dir, options, &|_| {});
    for failure in &library.failures {
        eprintln!("mocurve: skipped {}", failure.error);
    }
    if !library.failures.is_empty() {
        eprintln!(
            "mocurve: {}: {} clips loaded, {} file{} failed",
            dir.display(),
            library.clips.len(),
            library.failures.len(),
            if library.failures.len() == 1 { "" } else { "s" }
        );
        SKIPPED.with(|s| s.set(s.get() + library.failures.len()));
    }
    if library.clips.is_empty() {
        return Err(CliError::usage(format!(
            "{}: no motion loaded",
            dir.display()
        )));
    }
    Ok(library)
}

/// Prints the files a command wrote, one per line.
fn print_files(out: &mut dyn Write, files: &[PathBuf]) -> Result<u8, CliError> {
    for f in files {
        writeln!(out, "{}", f.display()).map_err(CliError::stdout)?;
    }
    Ok(EXIT_OK)
}

/// Prints a value as pretty JSON with a final newline.
fn print_json(out: &mut dyn Write, value: &impl serde::Serialize) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| CliError::stdout(std::io::Error::other(e)))?;
    writeln!(out, "{text}").map_err(CliError::stdout)
}
