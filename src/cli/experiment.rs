//! `mocurve experiment DIR`: the paper's figures 13-15 on sets built from DIR's clips, with a
//! progress bar; writes CSV, SVG and report.md into the output folder.

use super::UsageError;
use crate::eval::experiment::{self, ExperimentConfig, Progress};
use crate::eval::report::write_experiment;
use crate::library::{Library, LoadOptions};
use indicatif::{ProgressBar, ProgressStyle};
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

/// Runs the experiment on the clips of `dir` and writes its files into `out`.
pub fn run(
    dir: &Path,
    out: &Path,
    config: &ExperimentConfig,
    options: &LoadOptions,
    quiet: bool,
) -> Result<Vec<PathBuf>, UsageError> {
    let started = Instant::now();
    let library = Library::load(dir, options, &|_| {});
    for failure in &library.failures {
        eprintln!("mocurve: skipped {}", failure.error);
    }
    if library.clips.is_empty() {
        return Err(UsageError(format!("{}: no motion loaded", dir.display())));
    }
    let clips: Vec<_> = library.clips.into_iter().map(|c| c.curves).collect();
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(0)
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} {msg}")
            .map_err(|e| UsageError(e.to_string()))?
            .progress_chars("=> "),
    );
    let results = experiment::run(&clips, config, &Bar(bar.clone()))
        .map_err(|e| UsageError(e.to_string()))?;
    bar.finish_and_clear();
    write_experiment(&results, config, out, started.elapsed().as_secs_f64())
        .map_err(|e| UsageError(format!("{}: {e}", out.display())))
}
