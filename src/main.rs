//! The `mocurve` binary: parses the command line (`mocurve::cli`), opens the explorer or runs a
//! command, and prints an error's chain of causes once. Exit codes: see `mocurve::cli`.

use clap::Parser;
use mocurve::cli::{Cli, CliError, Command, EXIT_USAGE, GuiArgs};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => return argument_error(&error),
    };
    match run(cli) {
        Ok(code) => ExitCode::from(code),
        Err(error) => {
            let cli_error = error.downcast_ref::<CliError>();
            if cli_error.is_some_and(CliError::is_broken_pipe) {
                // The reader of our output went away (`| head`): nothing more to say.
                return ExitCode::SUCCESS;
            }
            eprintln!("mocurve: {error:#}");
            ExitCode::from(cli_error.map_or(EXIT_USAGE, CliError::exit_code))
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<u8> {
    match cli.command {
        None => gui(&cli.gui),
        Some(Command::Gui(args)) => gui(&args),
        Some(command) => Ok(command.run(&mut std::io::stdout().lock())?),
    }
}

/// Help and version go to stdout with exit 0; anything else is a usage error (exit 2).
fn argument_error(error: &clap::Error) -> ExitCode {
    if !error.use_stderr() {
        let _ = error.print();
        return ExitCode::SUCCESS;
    }
    let text = error.render().to_string();
    eprint!("mocurve: {}", text.strip_prefix("error: ").unwrap_or(&text));
    ExitCode::from(EXIT_USAGE)
}

#[cfg(feature = "gui")]
fn gui(args: &GuiArgs) -> anyhow::Result<u8> {
    use anyhow::Context as _;
    use mocurve::app::script::StartQuery;
    use mocurve::cli::StartView;
    let options = mocurve::app::RunOptions {
        open: args.open.first().cloned(),
        also_open: args.open.iter().skip(1).cloned().collect(),
        cache_dir: args.cache.dir(),
        query: args.query.clone().map(|file| StartQuery {
            file,
            frames: args.query_frames,
        }),
        view: args.view.map(|v| match v {
            StartView::Motion => mocurve::app::View::Motion,
            StartView::Comparison => mocurve::app::View::Comparison,
            StartView::Takes => mocurve::app::View::Takes,
        }),
        screenshot: args.screenshot.clone(),
        size: args.window_size.map(|(w, h)| [w as f32, h as f32]),
        epsilon: args.epsilon,
        find_k: args.find_k,
    };
    mocurve::app::run(options).context("the explorer failed")?;
    Ok(mocurve::cli::EXIT_OK)
}

#[cfg(not(feature = "gui"))]
fn gui(_args: &GuiArgs) -> anyhow::Result<u8> {
    Err(CliError::usage(
        "this build has no explorer (built without the `gui` feature); see `mocurve --help`",
    )
    .into())
}
