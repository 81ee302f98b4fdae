//! The `mocurve` command line: argument parsing only; the commands live in `mocurve::cli`.

use clap::{Parser, Subcommand};
use mocurve::cli::{self, EXIT_USAGE};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "mocurve",
    version,
    about = "Find motion-capture clips by similarity"
)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Load motion files and show their frames, joints, 14-joint mapping and curves.
    Inspect {
        /// Files (.bvh, .amc) or folders (searched recursively).
        #[arg(required = true)]
        paths: Vec<PathBuf>,
        /// Print JSON: one object per file.
        #[arg(long)]
        json: bool,
        /// A TOML or JSON file: canonical joint name -> the rig's joint name.
        #[arg(long, value_name = "FILE")]
        mapping: Option<PathBuf>,
        /// The ASF skeleton of AMC files (else the .asf beside them).
        #[arg(long, value_name = "ASF")]
        skeleton: Option<PathBuf>,
        /// Frame rate of AMC files (they carry none; default 120).
        #[arg(long, value_name = "F")]
        fps: Option<f64>,
    },
}

fn main() -> ExitCode {
    let args = Args::parse();
    match args.command {
        Command::Inspect {
            paths,
            json,
            mapping,
            skeleton,
            fps,
        } => {
            let options = match cli::load_options(mapping.as_deref(), skeleton.as_deref(), fps) {
                Ok(options) => options,
                Err(error) => {
                    eprintln!("mocurve: {error}");
                    return ExitCode::from(EXIT_USAGE);
                }
            };
            let records = cli::inspect::inspect_paths(&paths, &options);
            match cli::inspect::print(&records, json, &mut std::io::stdout().lock()) {
                Ok(code) => ExitCode::from(code),
                Err(error) => {
                    eprintln!("mocurve: {error}");
                    ExitCode::from(EXIT_USAGE)
                }
            }
        }
    }
}
