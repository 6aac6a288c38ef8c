//! `strahl`: a Phong ray tracer for glTF 2.0 scenes.
//!
//! Exit codes: 0 success; 1 the scene could not be loaded or rendered, or
//! an output could not be written (`compare`: a `--fail-above` bound was
//! exceeded); 2 the command line is invalid (`compare`: also a file
//! error); 130 interrupted (Ctrl-C); 101 an internal error (a bug).
mod cmd_compare;
mod cmd_export;
mod cmd_farm;
mod cmd_info;
mod cmd_merge;
mod cmd_render;
mod farm_plan;
mod frame_claim;
mod frames;
mod image_args;
mod interrupt;
mod numeric_flags;
mod output;
mod progress;
mod scene_args;
mod settings;
mod slurm_jobs;
mod slurm_script;
mod tile;

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser};

#[derive(Parser, Debug)]
#[command(name = "strahl", version, about = "A Phong ray tracer for glTF 2.0 scenes, writing linear EXR and PNG")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Subcommand, Debug)]
enum Command {
    /// Render a scene to one or more images.
    Render(cmd_render::RenderArgs),
    /// Show what was loaded from a scene: counts, the mapped lights and
    /// materials, the cameras and the warnings.
    Info(cmd_info::InfoArgs),
    /// Compare an image with a reference: error metrics, FLIP, scale fit,
    /// diff image.
    Compare(cmd_compare::CompareArgs),
    /// Write the scene for POV-Ray 3.7 or Mitsuba 3, mapped for the image
    /// `render` would make with the same flags.
    Export(cmd_export::ExportArgs),
    /// Join the bands of `render --tile K/N` into the whole image.
    Merge(cmd_merge::MergeArgs),
    /// Render on a cluster: write (and submit) a job array, one task per frame or tile.
    Farm(cmd_farm::FarmArgs),
}

fn main() -> ExitCode {
    install_panic_hook();
    // Parsed once: farm reads the matches (which flags were given) too.
    let command = numeric_flags::accept_leading_minus(Cli::command());
    let matches = match command.clone().try_get_matches() {
        Ok(matches) => matches,
        Err(e) => {
            if let Some(message) = numeric_flags::rewrite_error(&command, &e) {
                eprintln!("strahl: {message}");
                return ExitCode::from(2);
            }
            return parse_error(&e);
        }
    };
    if let Err(message) = numeric_flags::check_matches(&command, &matches) {
        eprintln!("strahl: {message}");
        return ExitCode::from(2);
    }
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        // As try_parse would: the message formatted for this command.
        Err(e) => return parse_error(&e.format(&mut Cli::command())),
    };
    let result = match &cli.command {
        Command::Render(args) => cmd_render::run(args),
        Command::Info(args) => cmd_info::run(args).map(|()| ExitCode::SUCCESS),
        Command::Compare(args) => cmd_compare::run(args),
        Command::Export(args) => cmd_export::run(args),
        Command::Merge(args) => cmd_merge::run(args),
        Command::Farm(args) => {
            let slurm = matches.subcommand_matches("farm").and_then(|farm| farm.subcommand_matches("slurm"));
            cmd_farm::run(args, slurm)
        }
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("strahl: {e:#}");
            // compare: 1 means "a bound was exceeded", so its errors are 2.
            let usage =
                e.downcast_ref::<settings::UsageError>().is_some() || matches!(cli.command, Command::Compare(_));
            ExitCode::from(if usage { 2 } else { 1 })
        }
    }
}

/// --help and --version print and succeed; a usage error is one line, exit 2.
fn parse_error(e: &clap::Error) -> ExitCode {
    if !e.use_stderr() {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    eprintln!("strahl: {}", one_line_usage(&e.to_string()));
    ExitCode::from(2)
}

/// clap's message in one line: its first line, plus the indented lines
/// right below it ("the following required arguments were not provided:
/// --output <FILE>").
fn one_line_usage(message: &str) -> String {
    let mut lines = message.lines();
    let mut text = lines.next().unwrap_or("invalid command line").trim_start_matches("error: ").to_string();
    for line in lines.take_while(|l| l.starts_with("  ")) {
        text.push(' ');
        text.push_str(line.trim());
    }
    text
}

/// A bug must still end in one line, not a backtrace.
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let location = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        let payload = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        eprintln!("strahl: internal error{location}: {payload} (this is a bug; please report it)");
        interrupt::remove_temporary_files();
        std::process::exit(101);
    }));
}
