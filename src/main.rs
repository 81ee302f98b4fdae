//! The `mocurve` command line: argument parsing only; the commands live in `mocurve::cli`.

use clap::{Args as ClapArgs, Parser, Subcommand};
use mocurve::cli::{self, EXIT_USAGE};
use mocurve::search::{BoundMode, CostMode, IndexParams, QueryKind};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "mocurve",
    version,
    about = "Find motion-capture clips by similarity"
)]
struct Args {
    /// Without a command: open the explorer (as `mocurve gui`).
    #[command(subcommand)]
    command: Option<Command>,
    /// Open this file or folder in the explorer instead of the last library or the demo.
    #[arg(long, value_name = "PATH")]
    open: Option<PathBuf>,
    /// Where the explorer keeps libraries' feature indexes (default: the user's cache folder).
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
    /// Open folders without the feature index (parse every file at every open).
    #[arg(long, conflicts_with = "cache_dir")]
    no_cache: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Open the desktop explorer (the default when no command is given).
    Gui {
        /// A motion file or folder to open instead of the last library or the demo.
        #[arg(long, value_name = "PATH")]
        open: Option<PathBuf>,
        /// Where libraries' feature indexes live (default: the user's cache folder).
        #[arg(long, value_name = "DIR")]
        cache_dir: Option<PathBuf>,
        /// Open folders without the feature index (parse every file at every open).
        #[arg(long, conflicts_with = "cache_dir")]
        no_cache: bool,
    },
    /// Reproduce the paper's experiments (figures 13-15, false dismissals) on sets built from
    /// the clips of DIR; writes CSV, SVG charts and report.md.
    Experiment {
        /// Folder of clips (searched recursively).
        dir: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "experiment")]
        out: PathBuf,
        /// Motions per set.
        #[arg(long, default_value_t = 270)]
        motions: usize,
        /// Queries per length.
        #[arg(long, default_value_t = 50)]
        queries: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Working lengths, comma-separated.
        #[arg(long, default_value = "32,64,128,256,512,1024", value_delimiter = ',')]
        lengths: Vec<usize>,
        /// Threads of the parallel scans.
        #[arg(long, default_value_t = 2)]
        threads: usize,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        load: LoadArgs,
    },
    /// Leave-one-out retrieval quality over labelled clips: 1-NN accuracy, precision@k, MAP
    /// and confusion matrices, for bone-angle cDTW in each cost mode and for baselines.
    Evaluate {
        /// Folder of clips (searched recursively).
        dir: PathBuf,
        /// A CSV with a `file` column and a label column (default: labels.csv beside clips).
        #[arg(long, value_name = "CSV")]
        labels: Option<PathBuf>,
        /// The label column.
        #[arg(long, default_value = "content")]
        label_column: String,
        /// Precision at these k, comma-separated.
        #[arg(long = "k", default_value = "1,5,10", value_delimiter = ',')]
        ks: Vec<usize>,
        /// Working length m.
        #[arg(long, default_value_t = 128)]
        length: usize,
        /// Band: r = floor(epsilon * m).
        #[arg(long, default_value_t = 0.2)]
        epsilon: f64,
        /// Also write confusion matrices (CSV, SVG) and evaluation.md here.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        load: LoadArgs,
    },
    /// Write the curves a scan sees (each clip resampled to M) as NumPy .npy (with a
    /// .files.txt of file and curve names) or CSV, for other tools.
    ExportCurves {
        /// Folder of clips (searched recursively).
        dir: PathBuf,
        #[arg(long, default_value_t = 128)]
        length: usize,
        /// Output file: .npy, else CSV.
        #[arg(long)]
        out: PathBuf,
        /// Add the heading curves.
        #[arg(long)]
        heading: bool,
        #[command(flatten)]
        load: LoadArgs,
    },
    /// Leave-one-out exact 1-NN of the first N motions of an exported .npy, timed per query
    /// (JSON): the mocurve side of bench/peers.
    Knn {
        /// A .npy written by export-curves.
        curves: PathBuf,
        #[arg(long, default_value_t = 50)]
        queries: usize,
        #[arg(long, default_value_t = 0.2)]
        epsilon: f64,
        /// paper | abs | squared
        #[arg(long, default_value = "squared")]
        cost: String,
        /// none | kim | keogh | lowe | lowe-paper | cascade
        #[arg(long, default_value = "cascade")]
        bound: String,
        #[arg(long, default_value_t = 0)]
        threads: usize,
    },
    /// Write the procedural demo library (walk, run, jump, wave, kick, squat, bow) as BVH files
    /// with a labels.csv.
    ///
    /// With --from DIR: write COUNT variants of DIR's clips (cropped, time-warped, mixed,
    /// noised) as curves, OUT being an .npy (with a .files.txt beside it) or a .csv.
    Synth {
        /// Folder to write (created; must hold nothing but an earlier demo), or with --from the
        /// .npy or .csv file.
        out: PathBuf,
        /// Seed of every random choice (the embedded demo uses the default).
        #[arg(long, default_value_t = mocurve::synth::DEMO_SEED)]
        seed: u64,
        /// Build a large library of curves from the clips of this folder.
        #[arg(long, value_name = "DIR")]
        from: Option<PathBuf>,
        /// Variants to write (with --from).
        #[arg(long, default_value_t = 1000, requires = "from")]
        count: usize,
        /// Working length of the variants (with --from).
        #[arg(long, default_value_t = 128, requires = "from")]
        length: usize,
        #[command(flatten)]
        load: LoadArgs,
    },
    /// Benchmark a large library: index COUNT variants of DIR's clips (see synth --from), then
    /// time exact 1-NN queries by fresh variants; brute force checks the first --check answers.
    Scale {
        /// Folder of source clips (searched recursively).
        dir: PathBuf,
        #[arg(long, default_value_t = 100_000)]
        count: usize,
        #[arg(long, default_value_t = 50)]
        queries: usize,
        /// Queries also answered by brute force (which must agree).
        #[arg(long, default_value_t = 3)]
        check: usize,
        #[arg(long, default_value_t = 128)]
        length: usize,
        #[arg(long, default_value_t = 0.2)]
        epsilon: f64,
        /// none | kim | keogh | lowe | lowe-paper | cascade
        #[arg(long, default_value = "cascade")]
        bound: String,
        /// paper | abs | squared
        #[arg(long, default_value = "paper")]
        cost: String,
        #[arg(long, default_value_t = 2)]
        threads: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        load: LoadArgs,
    },
    /// Load motion files and show their frames, joints, 14-joint mapping and curves.
    Inspect {
        /// Files (.bvh, .amc) or folders (searched recursively).
        #[arg(required = true)]
        paths: Vec<PathBuf>,
        /// Print JSON: one object per file.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        load: LoadArgs,
    },
    /// Find the motions of a library nearest to a query clip (exact unless --bound lowe-paper).
    Query {
        /// The library: a folder (searched recursively) or one file.
        #[arg(long, value_name = "PATH")]
        library: PathBuf,
        /// The query clip.
        #[arg(long, value_name = "FILE")]
        query: PathBuf,
        /// Use frames A..B of the query (end exclusive).
        #[arg(long, value_name = "A..B")]
        query_frames: Option<String>,
        /// How many nearest motions.
        #[arg(short = 'k', default_value_t = 1, conflicts_with = "range")]
        k: usize,
        /// Every motion within delta instead of the k nearest.
        #[arg(long)]
        range: bool,
        /// Working length m.
        #[arg(long, default_value_t = 128)]
        length: usize,
        /// Band: r = floor(epsilon * m).
        #[arg(long, default_value_t = 0.2)]
        epsilon: f64,
        /// Envelope simplification threshold, degrees.
        #[arg(long, default_value_t = 5.0)]
        sigma_envelope: f64,
        /// Curve simplification threshold, degrees.
        #[arg(long, default_value_t = 10.0)]
        sigma_curve: f64,
        /// Range threshold, degrees per frame and curve.
        #[arg(long, default_value_t = 10.0)]
        delta: f64,
        /// none | kim | keogh | lowe | lowe-paper | cascade
        #[arg(long, default_value = "cascade")]
        bound: String,
        /// paper | abs | squared
        #[arg(long, default_value = "paper")]
        cost: String,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Keep the query's own file among the results.
        #[arg(long)]
        include_self: bool,
        /// Add four heading curves (travel direction, turn rate, facing) to the ten bone
        /// angles, so walks to the left and right differ (beyond the paper).
        #[arg(long)]
        heading: bool,
        /// Folder of the feature index (default: XDG_CACHE_HOME/mocurve or ~/.cache/mocurve).
        #[arg(long, value_name = "DIR")]
        cache_dir: Option<PathBuf>,
        /// Load every file afresh; neither read nor write the feature index.
        #[arg(long, conflicts_with = "cache_dir")]
        no_cache: bool,
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        load: LoadArgs,
    },
}

/// How motion files are read.
#[derive(ClapArgs)]
struct LoadArgs {
    /// A TOML or JSON file: canonical joint name -> the rig's joint name.
    #[arg(long, value_name = "FILE")]
    mapping: Option<PathBuf>,
    /// The ASF skeleton of AMC files (else the .asf beside them).
    #[arg(long, value_name = "ASF")]
    skeleton: Option<PathBuf>,
    /// Frame rate of AMC files (they carry none; default 120).
    #[arg(long, value_name = "F")]
    fps: Option<f64>,
}

impl LoadArgs {
    fn options(&self) -> Result<mocurve::library::LoadOptions, cli::UsageError> {
        cli::load_options(self.mapping.as_deref(), self.skeleton.as_deref(), self.fps)
    }
}

fn parse_cost(name: &str) -> Result<CostMode, String> {
    CostMode::from_name(name)
        .ok_or_else(|| format!("--cost {name}: expected paper, abs or squared"))
}

fn parse_bound(name: &str) -> Result<BoundMode, String> {
    BoundMode::from_name(name).ok_or_else(|| {
        format!("--bound {name}: expected none, kim, keogh, lowe, lowe-paper or cascade")
    })
}

/// Prints the files a command wrote, one per line; a usage error exits 2.
fn print_files(written: Result<Vec<PathBuf>, cli::UsageError>) -> ExitCode {
    match written {
        Ok(files) => {
            for f in files {
                println!("{}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(error) => usage(error),
    }
}

fn usage(error: impl std::fmt::Display) -> ExitCode {
    eprintln!("mocurve: {error}");
    ExitCode::from(EXIT_USAGE)
}

fn main() -> ExitCode {
    let args = Args::parse();
    let command = args.command.unwrap_or(Command::Gui {
        open: args.open,
        cache_dir: args.cache_dir,
        no_cache: args.no_cache,
    });
    match command {
        Command::Gui {
            open,
            cache_dir,
            no_cache,
        } => gui(
            open,
            if no_cache {
                None
            } else {
                cache_dir.or_else(mocurve::library::cache::FeatureCache::default_dir)
            },
        ),
        Command::Experiment {
            dir,
            out,
            motions,
            queries,
            seed,
            lengths,
            threads,
            quiet,
            load,
        } => {
            let options = match load.options() {
                Ok(options) => options,
                Err(error) => return usage(error),
            };
            if lengths.iter().any(|&m| m < 2) || lengths.is_empty() {
                return usage("--lengths: every length must be at least 2");
            }
            if motions < 2 || queries == 0 {
                return usage("--motions must be at least 2 and --queries at least 1");
            }
            let config = mocurve::eval::experiment::ExperimentConfig {
                motions,
                queries,
                seed,
                lengths,
                threads,
                ..Default::default()
            };
            print_files(cli::experiment::run(&dir, &out, &config, &options, quiet))
        }
        Command::Evaluate {
            dir,
            labels,
            label_column,
            ks,
            length,
            epsilon,
            out,
            json,
            load,
        } => {
            let options = match load.options() {
                Ok(options) => options,
                Err(error) => return usage(error),
            };
            if !(0.0..=1.0).contains(&epsilon) {
                return usage(format!("--epsilon {epsilon}: must be in [0, 1]"));
            }
            let args = cli::evaluate::EvaluateArgs {
                dir,
                labels,
                label_column,
                ks,
                length,
                epsilon,
                out,
            };
            match cli::evaluate::run(&args, &options) {
                Ok((scores, clips)) => {
                    if json {
                        match serde_json::to_string_pretty(&scores) {
                            Ok(text) => println!("{text}"),
                            Err(error) => return usage(error),
                        }
                    } else {
                        print!("{}", cli::evaluate::table(&scores, clips));
                    }
                    if let Some(dir) = &args.out
                        && let Err(error) = cli::evaluate::write_outputs(&scores, clips, dir)
                    {
                        return usage(format!("{}: {error}", dir.display()));
                    }
                    ExitCode::SUCCESS
                }
                Err(error) => usage(error),
            }
        }
        Command::ExportCurves {
            dir,
            length,
            out,
            heading,
            load,
        } => {
            let options = match load.options() {
                Ok(options) => options,
                Err(error) => return usage(error),
            };
            print_files(
                cli::curves_io::CurveSet::from_folder(&dir, length, heading, &options)
                    .and_then(|set| cli::curves_io::write(&set, &out)),
            )
        }
        Command::Knn {
            curves,
            queries,
            epsilon,
            cost,
            bound,
            threads,
        } => {
            let (cost, bound) = match (parse_cost(&cost), parse_bound(&bound)) {
                (Ok(cost), Ok(bound)) => (cost, bound),
                (Err(error), _) | (_, Err(error)) => return usage(error),
            };
            let report = cli::curves_io::read_npy(&curves)
                .and_then(|set| cli::curves_io::knn(&set, queries, epsilon, cost, bound, threads));
            match report.map(|r| serde_json::to_string_pretty(&r)) {
                Ok(Ok(text)) => {
                    println!("{text}");
                    ExitCode::SUCCESS
                }
                Ok(Err(error)) => usage(error),
                Err(error) => usage(error),
            }
        }
        Command::Synth {
            out,
            seed,
            from: Some(dir),
            count,
            length,
            load,
        } => match load.options() {
            Ok(options) => print_files(cli::synth::run_from(
                &dir, count, length, seed, &options, &out,
            )),
            Err(error) => usage(error),
        },
        Command::Scale {
            dir,
            count,
            queries,
            check,
            length,
            epsilon,
            bound,
            cost,
            threads,
            seed,
            json,
            load,
        } => {
            let (cost, bound) = match (parse_cost(&cost), parse_bound(&bound)) {
                (Ok(cost), Ok(bound)) => (cost, bound),
                (Err(error), _) | (_, Err(error)) => return usage(error),
            };
            let options = match load.options() {
                Ok(options) => options,
                Err(error) => return usage(error),
            };
            let config = mocurve::eval::scale::ScaleConfig {
                count,
                queries,
                check,
                seed,
                threads,
                index: IndexParams {
                    length,
                    epsilon,
                    ..IndexParams::default()
                },
                bound,
                cost,
                ..Default::default()
            };
            match cli::scale::run(&dir, &config, &options, json) {
                Ok(()) => ExitCode::SUCCESS,
                Err(error) => usage(error),
            }
        }
        Command::Synth {
            out: out_dir, seed, ..
        } => match cli::synth::run(&out_dir, seed) {
            Ok(count) => {
                println!(
                    "wrote {count} clips and labels.csv to {}",
                    out_dir.display()
                );
                ExitCode::SUCCESS
            }
            Err(error) => usage(error),
        },
        Command::Inspect { paths, json, load } => {
            let options = match load.options() {
                Ok(options) => options,
                Err(error) => {
                    eprintln!("mocurve: {error}");
                    return ExitCode::from(EXIT_USAGE);
                }
            };
            let records = cli::inspect::inspect_paths(&paths, &options);
            match cli::inspect::print(&records, json, &mut std::io::stdout().lock()) {
                Ok(code) => ExitCode::from(code),
                Err(error) => usage(error),
            }
        }
        Command::Query {
            library,
            query,
            query_frames,
            k,
            range,
            length,
            epsilon,
            sigma_envelope,
            sigma_curve,
            delta,
            bound,
            cost,
            threads,
            include_self,
            heading,
            cache_dir,
            no_cache,
            json,
            load,
        } => {
            let options = match load.options() {
                Ok(options) => options,
                Err(error) => return usage(error),
            };
            let (cost, bound) = match (parse_cost(&cost), parse_bound(&bound)) {
                (Ok(cost), Ok(bound)) => (cost, bound),
                (Err(error), _) | (_, Err(error)) => return usage(error),
            };
            let frames = match query_frames
                .as_deref()
                .map(cli::query::parse_frames)
                .transpose()
            {
                Ok(f) => f,
                Err(error) => return usage(error),
            };
            if !range && k == 0 {
                return usage("-k 0: k must be at least 1");
            }
            let args = cli::query::QueryArgs {
                library,
                query,
                frames,
                kind: if range {
                    QueryKind::Range
                } else {
                    QueryKind::Nearest(k)
                },
                params: IndexParams {
                    length,
                    epsilon,
                    sigma_envelope,
                    sigma_curve,
                },
                delta,
                bound,
                cost,
                threads,
                include_self,
                heading,
                cache_dir: if no_cache {
                    None
                } else {
                    cache_dir.or_else(mocurve::library::cache::FeatureCache::default_dir)
                },
            };
            match cli::query::run(&args, &options) {
                Ok((report, code)) => {
                    match cli::query::print(&report, json, &mut std::io::stdout().lock()) {
                        Ok(()) => ExitCode::from(code),
                        Err(error) => usage(error),
                    }
                }
                Err(error) => usage(error),
            }
        }
    }
}

#[cfg(feature = "gui")]
fn gui(open: Option<PathBuf>, cache_dir: Option<PathBuf>) -> ExitCode {
    match mocurve::app::run(open, cache_dir) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("mocurve: {error}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(not(feature = "gui"))]
fn gui(_open: Option<PathBuf>, _cache_dir: Option<PathBuf>) -> ExitCode {
    usage("this build has no explorer (built without the `gui` feature); see `mocurve --help`")
}
