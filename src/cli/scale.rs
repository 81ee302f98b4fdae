//! `mocurve scale DIR`: the large-library benchmark of [`crate::eval::scale`], printed as a
//! table or JSON.

use super::{CliError, EXIT_OK, LoadArgs, print_json};
use crate::eval::scale::{ScaleConfig, ScaleReport};
use crate::eval::takes::TakesConfig;
use crate::library::LoadOptions;
use crate::search::{BoundMode, CostMode, IndexParams};
use clap::Args;
use std::io::Write;
use std::path::{Path, PathBuf};

/// `mocurve scale DIR`.
#[derive(Args, Debug)]
pub struct ScaleCommand {
    /// Folder of source clips (searched recursively).
    pub dir: PathBuf,
    #[arg(long, default_value_t = 100_000)]
    pub count: usize,
    #[arg(long, default_value_t = 50)]
    pub queries: usize,
    /// Queries also answered by brute force (which must agree).
    #[arg(long, default_value_t = 3)]
    pub check: usize,
    #[arg(long, default_value_t = 128)]
    pub length: usize,
    #[arg(long, default_value_t = 0.2)]
    pub epsilon: f64,
    #[arg(long, value_enum, default_value_t = BoundMode::Cascade)]
    pub bound: BoundMode,
    #[arg(long, value_enum, default_value_t = CostMode::Paper)]
    pub cost: CostMode,
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Also save the generated library's index as DIR/index.arrow, for `query --index`.
    #[arg(long, value_name = "DIR", conflicts_with = "takes")]
    pub save_index: Option<PathBuf>,
    /// Benchmark the subsequence search instead: this many long takes of variants of DIR's
    /// clips at 30 fps, exact 1-NN of --queries fresh variants over every window.
    #[arg(long, value_name = "N")]
    pub takes: Option<usize>,
    /// Minutes of each take (with --takes).
    #[arg(long, default_value_t = 60.0, requires = "takes")]
    pub minutes: f64,
    /// Seconds of each query (with --takes).
    #[arg(long, default_value_t = 4.0, requires = "takes")]
    pub query_secs: f64,
    #[command(flatten)]
    pub load: LoadArgs,
}

impl ScaleCommand {
    pub fn run(&self, out: &mut dyn Write) -> Result<u8, CliError> {
        let options = self.load.options()?;
        if let Some(takes) = self.takes {
            return self.run_takes(takes, &options, out);
        }
        let config = ScaleConfig {
            count: self.count,
            queries: self.queries,
            check: self.check,
            seed: self.seed,
            threads: self.threads,
            index: IndexParams {
                length: self.length,
                epsilon: self.epsilon,
                ..IndexParams::default()
            },
            bound: self.bound,
            cost: self.cost,
            save_index: self.save_index.clone(),
            ..Default::default()
        };
        run(&self.dir, &config, &options, self.json, out)?;
        Ok(EXIT_OK)
    }
}

fn mib(bytes: u64) -> String {
    format!("{:.1} MiB", bytes as f64 / (1024.0 * 1024.0))
}

/// The report as a readable table.
pub fn table(r: &ScaleReport) -> String {
    let memory = |m: Option<crate::eval::scale::Memory>| {
        m.map_or("n/a".to_string(), |m| {
            format!("{} resident, {} peak", mib(m.resident), mib(m.peak))
        })
    };
    let mut lines = vec![
        format!("machine            {}", r.machine),
        format!(
            "library            {} motions x {} curves, length {}, epsilon {}",
            r.motions, r.curves, r.length, r.epsilon
        ),
        format!(
            "index build        {:.0} ms (generate, features, first-pass table; all cores)",
            r.build_ms
        ),
        format!("curves+envelopes   {}", mib(r.curve_envelope_bytes)),
        format!("index heap         {}", mib(r.index_bytes)),
        format!("memory before      {}", memory(r.memory_before)),
        format!("memory after build {}", memory(r.memory_after_build)),
    ];
    if let (Some(peak), Some(ratio)) = (r.peak_resident, r.peak_ratio) {
        lines.push(format!(
            "peak resident      {} = {ratio:.2} x curves+envelopes",
            mib(peak)
        ));
    }
    lines.push(format!(
        "exact 1-NN ({}, {} threads, {} queries): median {:.2} ms, p90 {:.2}, min {:.2}, max {:.2}",
        r.bound,
        r.threads,
        r.queries,
        r.query_ms.median,
        r.query_ms.p90,
        r.query_ms.min,
        r.query_ms.max
    ));
    lines.push(format!(
        "pruning power      {:.2}%; per query: {:.0} never visited, {:.0} pruned by a bound, {:.1} abandoned, {:.1} full cDTWs",
        100.0 * r.mean_pruning_power,
        r.mean_pruned_by_order,
        r.mean_pruned_by_bound,
        r.mean_abandoned,
        r.mean_full_dtw
    ));
    lines.push(format!(
        "brute force        {} of {} answers agree; median {:.0} ms",
        r.agreed, r.checked, r.brute_force_ms.median
    ));
    if let Some(s) = &r.saved_index {
        lines.push(format!(
            "saved index        {} ({}, written in {:.0} ms): {:.0} bytes per motion = {:.2} x the curves' {:.0}",
            s.file.display(),
            mib(s.bytes),
            s.write_ms,
            s.bytes_per_motion,
            s.ratio,
            s.curve_bytes_per_motion
        ));
        let columns: Vec<String> = s
            .columns
            .iter()
            .filter(|(_, b)| *b > 0.0)
            .map(|(name, b)| format!("{name} {b:.0}"))
            .collect();
        lines.push(format!("  bytes per motion {}", columns.join(", ")));
    }
    lines.join("\n")
}

impl ScaleCommand {
    /// `scale --takes N`: the long-take benchmark of [`crate::eval::takes`].
    fn run_takes(
        &self,
        takes: usize,
        options: &LoadOptions,
        out: &mut dyn Write,
    ) -> Result<u8, CliError> {
        if takes == 0 || !(self.minutes.is_finite() && self.minutes > 0.0) {
            return Err(CliError::usage("--takes and --minutes must be positive"));
        }
        if !(self.query_secs.is_finite() && self.query_secs * 30.0 >= 2.0) {
            return Err(CliError::usage("--query-secs must give at least 2 frames"));
        }
        let config = TakesConfig {
            takes,
            minutes: self.minutes,
            queries: self.queries,
            query_secs: self.query_secs,
            check: self.check,
            epsilon: self.epsilon,
            cost: self.cost,
            threads: self.threads,
            seed: self.seed,
            ..TakesConfig::default()
        };
        let (sources, _) = super::synth::sources(&self.dir, options)?;
        eprintln!(
            "mocurve: building {takes} takes of {} minutes",
            self.minutes
        );
        let report = crate::eval::takes::run(&sources, &config)?;
        if self.json {
            print_json(out, &report)?;
        } else {
            let r = &report;
            let text = format!(
                "takes              {} x {:.0} min at 30 fps = {} frames x {} curves ({}), built in {:.0} ms\n\
                 windows            {} of {} frames, band {}\n\
                 memory after build {}\n\
                 exact 1-NN ({} threads, {} queries): median {:.1} ms, p90 {:.1}, min {:.1}, max {:.1}\n\
                 per query          {:.0} pruned by a bound, {:.0} abandoned, {:.0} full cDTWs\n\
                 brute force        {} of {} answers agree; median {:.0} ms",
                r.takes,
                self.minutes,
                r.frames,
                r.curves,
                mib(r.curve_bytes),
                r.build_ms,
                r.windows,
                r.query_frames,
                r.band,
                r.memory_after_build.map_or("n/a".into(), |m| format!(
                    "{} resident, {} peak",
                    mib(m.resident),
                    mib(m.peak)
                )),
                self.threads,
                self.queries,
                r.find_ms.median,
                r.find_ms.p90,
                r.find_ms.min,
                r.find_ms.max,
                r.mean_pruned_by_bound,
                r.mean_abandoned,
                r.mean_full_dtw,
                r.agreed,
                r.checked,
                r.brute_force_ms.median,
            );
            writeln!(out, "{text}").map_err(CliError::stdout)?;
        }
        if report.agreed != report.checked {
            return Err(CliError::usage(format!(
                "only {} of {} answers agree with brute force",
                report.agreed, report.checked
            )));
        }
        Ok(EXIT_OK)
    }
}

/// Loads the sources, runs the benchmark and prints it. Disagreeing answers are an error.
pub fn run(
    dir: &Path,
    config: &ScaleConfig,
    options: &LoadOptions,
    json: bool,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    if config.count == 0 {
        return Err(CliError::usage("--count must be at least 1"));
    }
    config.index.validate()?;
    let (sources, _) = super::synth::sources(dir, options)?;
    let report = crate::eval::scale::run(&sources, config, &|phase| eprintln!("mocurve: {phase}"))?;
    if json {
        print_json(out, &report)?;
    } else {
        writeln!(out, "{}", table(&report)).map_err(CliError::stdout)?;
    }
    if let (Some(error), Some(dir)) = (&report.save_error, &config.save_index) {
        return Err(CliError::Io {
            action: "save the index in",
            path: dir.clone(),
            source: std::io::Error::other(error.clone()),
        });
    }
    if report.agreed != report.checked {
        return Err(CliError::usage(format!(
            "only {} of {} answers agree with brute force",
            report.agreed, report.checked
        )));
    }
    Ok(())
}
