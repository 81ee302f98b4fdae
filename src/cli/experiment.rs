//! `mocurve experiment DIR`: the paper's figures 13-15 on sets built from DIR's clips, with a
//! progress bar; writes CSV, SVG and report.md into the output folder.

use super::{CliError, LoadArgs, load_clips, print_files};
use crate::eval::experiment::{self, ExperimentConfig, Progress};
use crate::eval::report::write_experiment;
use crate::library::LoadOptions;
use crate::search::IndexParams;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

struct Bar(ProgressBar);

impl Progress for Bar {
    fn start(&self, total: usize) {
        self.0.set_length(total as u64);
    }

    fn step(&self, what: &str) {
        self.0.set_message(what.to_string());
        self.0.inc(1);
    }
}

/// `mocurve experiment DIR`.
#[derive(Args, Debug)]
pub struct ExperimentCommand {
    /// Folder of clips (searched recursively).
    pub dir: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "experiment")]
    pub out: PathBuf,
    /// Motions per set.
    #[arg(long, default_value_t = 270)]
    pub motions: usize,
    /// Queries per length.
    #[arg(long, default_value_t = 50)]
    pub queries: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Working lengths, comma-separated.
    #[arg(long, default_value = "32,64,128,256,512,1024", value_delimiter = ',')]
    pub lengths: Vec<usize>,
    /// Threads of the parallel scans.
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

impl ExperimentCommand {
    pub fn run(&self, out: &mut dyn Write) -> Result<u8, CliError> {
        let options = self.load.options()?;
        if self.lengths.is_empty() {
            return Err(CliError::usage("--lengths: give at least one length"));
        }
        for &length in &self.lengths {
            IndexParams {
                length,
                ..IndexParams::default()
            }
            .validate()?;
        }
        if self.motions < 2 || self.queries == 0 {
            return Err(CliError::usage(
                "--motions must be at least 2 and --queries at least 1",
            ));
        }
        let config = ExperimentConfig {
            motions: self.motions,
            queries: self.queries,
            seed: self.seed,
            lengths: self.lengths.clone(),
            threads: self.threads,
            ..Default::default()
        };
        let files = run(&self.dir, &self.out, &config, &options, self.quiet)?;
        print_files(out, &files)
    }
}

/// Runs the experiment on the clips of `dir` and writes its files into `out`.
pub fn run(
    dir: &Path,
    out: &Path,
    config: &ExperimentConfig,
    options: &LoadOptions,
    quiet: bool,
) -> Result<Vec<PathBuf>, CliError> {
    let started = Instant::now();
    let library = load_clips(dir, options)?;
    let clips: Vec<_> = library.clips.into_iter().map(|c| c.curves).collect();
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(0)
    };
    if let Ok(style) =
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} {msg}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    let results = experiment::run(&clips, config, &Bar(bar.clone()))?;
    bar.finish_and_clear();
    write_experiment(&results, config, out, started.elapsed().as_secs_f64())
        .map_err(CliError::io("write the experiment into", out))
}
